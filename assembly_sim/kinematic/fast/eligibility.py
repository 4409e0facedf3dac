"""Which discrete scenarios the fast path serves: a function of the scenario alone.

The fused kernel runs the core policy (a fixed turn, then the feedback translation) on
fixed goals. A scenario that needs anything observing every command keeps the plain path
(``KinematicEnsemble`` driven by ``runtime.loop.Run``). The decision reads only the
scenario, never what is installed or how many threads there are, so a scenario and seed
give the same bits on every machine. Nothing here imports numba.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ...config.scenario import Scenario

__all__ = ["MAX_HEADING", "blocker"]

#: Largest |heading| [rad] the kernel's own sincos keeps within 2 ulp of libm (its pi/2
#: reduction is exact for k < 2^22, ``numerics.sincos``). A run whose headings could
#: drift further (steps x control.turn x the largest eps) takes the plain path.
MAX_HEADING = 4.0e6


def blocker(s: Scenario) -> str | None:
    """The first key of ``s`` that needs the plain path, worded for a message; None if none.

    >>> from assembly_sim import loads
    >>> blocker(loads('name = "x"')) is None
    True
    >>> blocker(loads('name = "x"\\n[control]\\nhorizon = 5'))
    'control.horizon = 5 (least squares)'
    """
    if s.engine != "discrete":
        return f"engine {s.engine!r}"
    if s.goal.shape in ("trajectory", "mean"):
        return f"goal.shape = {s.goal.shape!r} (moving goals)"
    if s.obstacles:
        return "obstacles"
    if s.calibration.enabled:
        return "calibration.enabled"
    if s.calibration.initial != "known":
        return "calibration.initial (a belief other than the true eps, with its report)"
    if s.robots.turning_radius:
        return f"robots.turning_radius = {s.robots.turning_radius:g}"
    if s.control.horizon:
        return f"control.horizon = {s.control.horizon} (least squares)"
    eps = s.robots.epsilon
    eps_max = max(eps) if eps is not None else 1.0 + (s.robots.delta if s.robots.count > 1
                                                       else 0.0)
    drift = s.steps * s.control.turn * eps_max
    if drift > MAX_HEADING:
        return (f"steps x control.turn x max eps = {drift:.3g} rad of heading (the kernel's "
                f"sincos is exact to {MAX_HEADING:.0e})")
    return None
