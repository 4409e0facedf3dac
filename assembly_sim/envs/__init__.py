"""Gymnasium environments: the kinematic ensemble and the hexagon, one control step a step.

Importing this package registers two ids (``import assembly_sim`` does not import it, nor
gymnasium)::

    import gymnasium as gym
    import assembly_sim.envs  # registers the ids; or gym.make("assembly_sim.envs:<id>")

    env = gym.make("assembly_sim/Ensemble-v0")            # kinematic plant (numpy)
    env = gym.make("assembly_sim/Hexagon-v0")             # physics plant (pymunk)
    envs = gym.make_vec("assembly_sim/Ensemble-v0", num_envs=8)  # one batched plant

Each step is one control step of a :class:`~assembly_sim.runtime.loop.Run`: the
scenario's turn, then a translation by the action. Observations, rewards and
termination are documented in :mod:`.kinematic`, :mod:`.physics` and :mod:`.vector`;
``docs/gym.md`` has the whole contract. Needs the ``gym`` extra (gymnasium >= 1.0).
"""

from ._gym import require_gymnasium

require_gymnasium()  # one line if gymnasium is missing, before anything imports it

from .agents import EnsembleAgent, RandomAgent  # noqa: E402
from .base import ActionPolicy, RunEnv  # noqa: E402
from .kinematic import EnsembleEnv  # noqa: E402
from .physics import HexagonEnv  # noqa: E402
from .registration import ENV_IDS, register_envs  # noqa: E402
from .vector import EnsembleVectorEnv  # noqa: E402

register_envs()

__all__ = [
    "ENV_IDS",
    "ActionPolicy",
    "EnsembleAgent",
    "EnsembleEnv",
    "EnsembleVectorEnv",
    "HexagonEnv",
    "RandomAgent",
    "RunEnv",
    "register_envs",
]
