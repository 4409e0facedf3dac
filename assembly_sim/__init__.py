"""assembly_sim: steer many robots with one shared command.

One policy emits global ``Turn`` / ``Translate`` commands; three plants execute them: a
kinematic ensemble (numpy), a pymunk world of disc robots pushing parts, and a Segbot
fleet. ``import assembly_sim`` stays light: no matplotlib, pyserial or pymunk until used.
"""

from .config.scenario import Scenario, load, loads, with_changes
from .control.ensemble import EnsemblePolicy
from .core.commands import Command, Translate, Turn
from .core.contracts import EpsilonBelief, GoalSource, Observation, Plant, Policy
from .core.errors import RunError, ScenarioError
from .core.results import Result
from .core.version import __version__
from .runtime.loop import Run, run, run_many
from .storage import write_result

__all__ = [
    "Command",
    "EnsemblePolicy",
    "EpsilonBelief",
    "GoalSource",
    "Observation",
    "Plant",
    "Policy",
    "Result",
    "Run",
    "RunError",
    "Scenario",
    "ScenarioError",
    "Translate",
    "Turn",
    "__version__",
    "load",
    "loads",
    "run",
    "run_many",
    "with_changes",
    "write_result",
]
