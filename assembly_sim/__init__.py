"""assembly_sim: steer many robots with one shared command.

One policy emits global ``Turn`` / ``Translate`` commands; three plants execute them: a
kinematic ensemble (numpy), a pymunk world of disc robots pushing parts, and a Segbot
fleet. ``import assembly_sim`` stays light: no matplotlib, pyserial or pymunk until used.

The public names below are imported on first use (PEP 562 ``__getattr__``), so that the
``assembly-sim`` command reaches its own signal handling within milliseconds of starting
instead of after numpy's import (a Ctrl-C in between printed a traceback).
"""

from __future__ import annotations

import importlib

from .core.version import __version__

TYPE_CHECKING = False  # not typing's: that import alone is ~10 ms (mypy reads it as True)
if TYPE_CHECKING:
    from typing import Any

    from .config.scenario import Scenario, load, loads, with_changes
    from .control.ensemble import EnsemblePolicy
    from .core.commands import Command, Translate, Turn
    from .core.contracts import EpsilonBelief, GoalSource, Observation, Plant, Policy
    from .core.errors import RunError, ScenarioError
    from .core.results import Result
    from .runtime.loop import Run, run, run_many
    from .storage import write_result

#: Each public name and the module that defines it.
_EXPORTS = {
    "Scenario": ".config.scenario", "load": ".config.scenario", "loads": ".config.scenario",
    "with_changes": ".config.scenario",
    "EnsemblePolicy": ".control.ensemble",
    "Command": ".core.commands", "Translate": ".core.commands", "Turn": ".core.commands",
    "EpsilonBelief": ".core.contracts", "GoalSource": ".core.contracts",
    "Observation": ".core.contracts", "Plant": ".core.contracts", "Policy": ".core.contracts",
    "RunError": ".core.errors", "ScenarioError": ".core.errors",
    "Result": ".core.results",
    "Run": ".runtime.loop", "run": ".runtime.loop", "run_many": ".runtime.loop",
    "write_result": ".storage",
}

__all__ = [
    "Command", "EnsemblePolicy", "EpsilonBelief", "GoalSource", "Observation", "Plant",
    "Policy", "Result", "Run", "RunError", "Scenario", "ScenarioError", "Translate", "Turn",
    "__version__", "load", "loads", "run", "run_many", "with_changes", "write_result",
]
assert set(__all__) == {*_EXPORTS, "__version__"}


def __getattr__(name: str) -> Any:
    """A public name, imported from its module on first use and then kept here."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS})
