"""Two reference agents for the environments: the ensemble controller and a random one.

An agent here is a callable ``agent(observation) -> action``; both work on single and
vectorised observations (a leading batch axis).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from ..control.ensemble import EnsemblePolicy
from ..core.contracts import Observation
from ..features.calibration import initial_belief

__all__ = ["EnsembleAgent", "RandomAgent"]


class EnsembleAgent:
    """The scenario's ensemble controller (eq. 2.14 / 3.3) acting through the action.

    The environment turns before it translates, and an agent acts on the observation
    taken before the turn; so the agent predicts each heading after the turn with the
    controller's eps belief (``theta + eps_i turn``, the kinematic model: exact without
    rotation noise) and answers the translation ``u = -F`` the controller would send,
    saturated as the scenario says. On ``Ensemble-v0`` without noise it reproduces
    ``assembly_sim.run(scenario)`` step for step. (On the physics plant a robot turns
    about ``eps_i^2`` times the command, so there it is only an approximation.)

    Parameters
    ----------
    env : an ``Ensemble-v0`` / ``Hexagon-v0`` environment (wrapped or not) or the
        vectorised one; its scenario gives the turn, the saturation and the belief.
    """

    def __init__(self, env: Any) -> None:
        scenario = env.unwrapped.scenario
        belief = initial_belief(scenario.calibration, scenario.robots.epsilons())
        self.policy = EnsemblePolicy.from_control(scenario.control, belief)
        self.turn = float(scenario.control.turn)
        space = env.unwrapped.single_action_space if hasattr(env.unwrapped, "num_envs") \
            else env.unwrapped.action_space
        self.low, self.high = float(space.low[0]), float(space.high[0])

    def __call__(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        """The action (shape (1,), or (B, 1) for a batch of observations)."""
        robots, goals = observation["robots"], observation["goals"]
        theta = robots[..., 2] + self.policy.eps_estimate * self.turn
        obs = Observation(robots[..., 0], robots[..., 1], theta, goals[..., 0], goals[..., 1],
                          stage=1)
        u = np.clip(self.policy.translation(obs), self.low, self.high)
        return np.asarray(u, dtype=np.float64).reshape(*u.shape, 1)


class RandomAgent:
    """Uniformly random actions from ``action_space``, reproducible by ``seed``."""

    def __init__(self, action_space: gym.spaces.Space[Any], seed: int | None = 0) -> None:
        self.space = action_space
        self.space.seed(seed)

    def __call__(self, observation: Any) -> Any:
        return self.space.sample()
