"""A finite ensemble in continuous time (eq. 2.9 / 2.10 and 3.1), integrated by RK45.

The state of n robots is one flat vector ``[x_1..x_n, y_1..y_n, theta_1..theta_n]`` (the
layout of Appendix A.1.1). The right-hand side :func:`ensemble_rhs` is a pure function
built from the same control laws as the discrete policy (``control.ensemble_feedback``,
``control.drive_distance``); :func:`run_continuous` hands it to scipy's ``solve_ivp``
(adaptive Dormand-Prince RK45, MATLAB's ``ode45``) and samples the errors on a
logarithmic time grid.

Cost (measured): with u2 = cos(sqrt(t)) and rtol = atol = 1e-7 the step size is set by
the turning, not by n, so the thesis' point_to_point run (n = 1000, t_end = 1e5) needs
~367 000 right-hand-side evaluations: ~60 s of CPU (120 s wall on a shared 2-core
machine). The cost grows linearly with t_end and only slowly with n. scipy is imported
only when a run starts.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..config.scenario import Scenario
from ..config.schema import ScenarioError
from ..control.laws import drive_distance, ensemble_feedback, lyapunov, mean_distance, mean_squared
from ..core.results import Trace
from ..goals.formations import formation_headings, formation_points

__all__ = ["continuous_trace", "ensemble_rhs", "log_times", "run_continuous", "turn_rate"]


def turn_rate(kind: str) -> Callable[[float], float]:
    """u2(t) [rad per time unit]: ``constant`` -> 1 (eq. 2.10), ``cos_sqrt`` -> cos(sqrt(t)).

    >>> turn_rate("cos_sqrt")(0.0)
    1.0
    """
    if kind == "constant":
        return lambda t: 1.0
    if kind == "cos_sqrt":
        return lambda t: float(np.cos(np.sqrt(t)))
    raise ValueError(f"unknown turning rate {kind!r}")


def ensemble_rhs(
    t: float,
    state: np.ndarray,
    eps: np.ndarray,
    goal: np.ndarray,
    u2: Callable[[float], float],
    weight: np.ndarray | None = None,
    unidirectional: bool = False,
    saturation: float = np.inf,
    dispersion: bool = False,
) -> np.ndarray:
    """d(state)/dt of eq. 2.9 under the feedback u1 = -F of eq. 2.10 (or 3.1, 3.3).

    Parameters
    ----------
    t : time [time units].
    state : (3 n,) ``[x, y, theta]`` stacked [length units, rad].
    eps : (n,) wheel scales.
    goal : (2, n) goal x and y rows [length units].
    u2 : the turning rate u2(t) [rad / time unit].
    weight : (n,) optional per-robot weight of the feedback (``1 / eps``, eq. 3.3).
    unidirectional : u1 = max(0, -F) (eq. 3.1).
    saturation : largest |u1| [length units / time unit].
    dispersion : u1 = +F instead of -F.

    Returns
    -------
    (3 n,) ``[eps u1 cos theta, eps u1 sin theta, eps u2]``.

    >>> ensemble_rhs(0.0, np.array([1.0, 0.0, 0.0]), np.ones(1), np.zeros((2, 1)),
    ...              turn_rate("constant")).tolist()
    [-1.0, -0.0, 1.0]
    """
    x, y, theta = state.reshape(3, -1)
    feedback = ensemble_feedback(x - goal[0], y - goal[1], theta, weight)
    u1 = drive_distance(-feedback if dispersion else feedback, saturation, unidirectional)
    speed = eps * u1
    return np.concatenate([speed * np.cos(theta), speed * np.sin(theta), eps * u2(t)])


def log_times(t_end: float, samples: int) -> np.ndarray:
    """t = 0 followed by ``samples`` log-spaced times from 1 to ``t_end``.

    A ``t_end`` of 1 or less starts at ``t_end / 1000`` instead, so the times still
    increase (the solver needs them sorted).

    >>> log_times(100.0, 3).tolist()
    [0.0, 1.0, 10.0, 100.0]
    >>> log_times(0.1, 2).tolist()
    [0.0, 0.0001, 0.1]
    """
    low = 1.0 if t_end > 1.0 else t_end / 1000.0
    return np.concatenate([[0.0], np.geomspace(low, t_end, samples)])


def run_continuous(
    x: np.ndarray,
    y: np.ndarray,
    theta: np.ndarray,
    eps: np.ndarray,
    goal: np.ndarray,
    *,
    t_end: float,
    rtol: float = 1e-7,
    atol: float = 1e-7,
    u2: str = "cos_sqrt",
    samples: int = 1000,
    inverse_epsilon: bool = False,
    unidirectional: bool = False,
    saturation: float = np.inf,
    dispersion: bool = False,
) -> dict[str, Any]:
    """Integrate the ensemble from t = 0 to ``t_end`` and sample it on :func:`log_times`.

    Parameters
    ----------
    x, y, theta : (n,) initial poses [length units, rad].
    eps : (n,) wheel scales.
    goal : (n, 2) fixed goals [length units].
    t_end, rtol, atol, u2, samples : see ``scenario.Continuous``.
    inverse_epsilon, unidirectional, saturation, dispersion : see ``ensemble_rhs``.

    Returns
    -------
    A history dict: ``error_time`` (m,), ``error_step`` (m,) sample index,
    ``mean_distance``, ``mean_squared_distance``, ``lyapunov`` (m,), and
    ``x``, ``y``, ``theta`` (m, n) at every sample; ``solver`` holds solve_ivp's counts.
    """
    from scipy.integrate import solve_ivp

    eps = np.asarray(eps, dtype=float)
    times = log_times(t_end, samples)
    state0 = np.concatenate([np.asarray(v, dtype=float) for v in (x, y, theta)])
    args = (
        eps,
        np.asarray(goal, dtype=float).T.copy(),
        turn_rate(u2),
        1.0 / eps if inverse_epsilon else None,
        unidirectional,
        saturation,
        dispersion,
    )
    sol = solve_ivp(
        ensemble_rhs, (0.0, t_end), state0, method="RK45", t_eval=times,
        rtol=rtol, atol=atol, args=args,
    )
    if sol.status != 0:
        raise ScenarioError(f"continuous: the solver stopped early: {sol.message}")
    xs, ys, thetas = sol.y.reshape(3, len(eps), -1).transpose(0, 2, 1)
    dx, dy = xs - goal[:, 0], ys - goal[:, 1]
    return {
        "error_step": np.arange(len(times)),
        "error_time": sol.t,
        "mean_distance": mean_distance(dx, dy),
        "mean_squared_distance": mean_squared(dx, dy),
        "lyapunov": lyapunov(dx, dy, eps),
        "x": xs,
        "y": ys,
        "theta": thetas,
        "solver": {"nfev": int(sol.nfev), "status": int(sol.status)},
    }


def continuous_trace(scenario: Scenario, rng: np.random.Generator) -> Trace:
    """Run a ``continuous`` scenario: formations -> :func:`run_continuous` -> ``Trace``.

    The continuous model has no noise and no open-loop planner; goals are fixed.
    """
    n = scenario.robots.count
    start = formation_points(scenario.start, n)
    theta = formation_headings(scenario.start, start, rng)
    goal = formation_points(scenario.goal, n)
    eps = scenario.robots.epsilons()
    c, k = scenario.control, scenario.continuous
    history = run_continuous(
        start[:, 0], start[:, 1], theta, eps, goal,
        t_end=k.t_end, rtol=k.rtol, atol=k.atol, u2=k.u2, samples=k.samples,
        inverse_epsilon=c.inverse_epsilon, unidirectional=c.unidirectional,
        saturation=c.saturation, dispersion=c.dispersion,
    )
    solver = history.pop("solver")
    # Poses as the discrete engine keeps them: first, last, and every poses_every-th sample.
    every = scenario.record.poses_every or k.samples
    keep = np.unique(np.r_[np.arange(0, k.samples + 1, every), k.samples])
    for key in ("x", "y", "theta"):
        history[key] = history[key][keep]
    history["pose_step"] = keep
    history["pose_time"] = history["error_time"][keep]
    history["goal_x"] = np.tile(goal[:, 0], (len(keep), 1))
    history["goal_y"] = np.tile(goal[:, 1], (len(keep), 1))
    report = {"t_end": k.t_end, "u2": k.u2, "solver_evaluations": solver["nfev"]}
    x, y, th = (history[key][-1] for key in ("x", "y", "theta"))
    return Trace(history, x, y, th, goal, eps, k.samples, report)
