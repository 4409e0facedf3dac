"""Import gymnasium, or fail in one line that says how to get it."""

from __future__ import annotations

from types import ModuleType

__all__ = ["MISSING", "require_gymnasium"]

MISSING = ("assembly_sim.envs needs gymnasium >= 1.0, which is not installed; install the "
           "'gym' extra (in a checkout: pip install -e '.[gym]')")


def require_gymnasium() -> ModuleType:
    """The ``gymnasium`` module; an :class:`ImportError` of one line if it is missing."""
    try:
        import gymnasium
    except ImportError:
        raise ImportError(MISSING) from None
    return gymnasium
