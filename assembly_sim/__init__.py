"""assembly_sim: steer many robots with one shared command.

One policy emits global ``Turn`` / ``Translate`` commands; three plants execute them: a
kinematic ensemble (numpy), a pymunk world of disc robots pushing parts, and a Segbot
fleet. ``import assembly_sim`` stays light: no matplotlib, pyserial or pymunk until used.
"""

__version__ = "0.1.0"

from .commands import Command, Translate, Turn  # noqa: E402
from .policy import EnsemblePolicy, Observation  # noqa: E402
from .runner import Result, run  # noqa: E402
from .scenario import Scenario, ScenarioError, load, loads  # noqa: E402
from .storage import write_result  # noqa: E402

__all__ = [
    "Command",
    "EnsemblePolicy",
    "Observation",
    "Result",
    "Scenario",
    "ScenarioError",
    "Translate",
    "Turn",
    "__version__",
    "load",
    "loads",
    "run",
    "write_result",
]
