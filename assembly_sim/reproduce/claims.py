"""The thesis' claims about its figures, checked against our runs: one row per claim.

Each row is ``{figure, claim, measured, reproduced, numbers}``: ``measured`` is the
sentence for report.md, ``numbers`` the values behind it for report.json, ``reproduced``
True / False, or None when the run is missing (a scenario not in the repository). The
criteria are written next to each claim; they are ours, since the thesis states its
claims in words.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..core.results import Result
from .experiments import ALPHA1_LEVELS, NOISE_LEVELS

__all__ = ["claims"]

Row = dict[str, Any]


def _row(figure: str, claim: str, measured: str, ok: bool | None, **numbers: Any) -> Row:
    clean = {k: (float(v) if isinstance(v, (np.floating, np.integer)) else v)
             for k, v in numbers.items()}
    return {"figure": figure, "claim": claim, "measured": measured,
            "reproduced": None if ok is None else bool(ok), "numbers": clean}


def _err(r: Result, key: str = "mean_squared_distance") -> np.ndarray:
    return np.asarray(r.summary["error"][key], dtype=float)


def tail(values: np.ndarray, fraction: float = 0.1) -> float:
    """Median of the last ``fraction`` of ``values`` (robust to noisy final steps)."""
    return float(np.median(values[-max(1, int(len(values) * fraction)):]))


def _max_rise(values: np.ndarray) -> float:
    """Largest relative increase between consecutive samples (<= 0: never increases)."""
    v = np.asarray(values)
    return float(np.max(np.diff(v) / np.maximum(v[:-1], 1e-300)))


def _g(x: float) -> str:
    return f"{x:.3g}"


def _least_squares(res: dict[str, Result]) -> list[Row]:
    bad, good = res["fig2_1/k=2n"].summary, res["fig2_1/k=5n"].summary
    decades = math.log10(bad["control_effort"] / good["control_effort"])
    return [
        _row("2.1", "k = 5n converges exactly (final error 0)",
             f"mean error {_g(good['initial_error'])} -> {_g(good['final_error'])}, "
             f"cond(C_k) = {_g(good['condition_number'])}",
             good["final_error"] < 1e-6 * good["initial_error"],
             initial=good["initial_error"], final=good["final_error"],
             condition_number=good["condition_number"]),
        _row("2.1", "k = 2n is ill-conditioned and does not converge (thesis: 100 -> 58)",
             f"cond(C_k) = {_g(bad['condition_number'])}, mean error "
             f"{_g(bad['initial_error'])} -> {_g(bad['final_error'])} "
             f"({bad['final_error'] / bad['initial_error']:.0%} left; thesis 58 %)",
             bad["condition_number"] > 1e10 and bad["final_error"] > 0.1 * bad["initial_error"],
             initial=bad["initial_error"], final=bad["final_error"],
             condition_number=bad["condition_number"]),
        _row("2.1", "k = 2n takes ~15 orders of magnitude more control effort than k = 5n",
             f"sum |u|: {_g(bad['control_effort'])} vs {_g(good['control_effort'])} "
             f"({decades:.1f} decades)",
             abs(decades - 15) <= 3, effort_2n=bad["control_effort"],
             effort_5n=good["control_effort"], decades=decades),
    ]


def _continuous(res: dict[str, Result], fig: str, n1: int, n2: int) -> list[Row]:
    a, b = res[f"{fig}/n={n1}"], res[f"{fig}/n={n2}"]
    md, v = _err(a, "mean_distance"), _err(a, "lyapunov")
    md2 = _err(b, "mean_distance")
    gap = float(np.max(np.abs(np.log10(md[1:] / md2[1:]))))
    label = fig.replace("fig", "").replace("_", ".")
    rise_md, rise_v = _max_rise(md), _max_rise(v)
    return [
        _row(label, "the error never increases",
             f"largest rise between samples: mean distance {rise_md:+.2g}, "
             f"V {rise_v:+.2g} (relative)",
             rise_md <= 1e-6, rise_mean_distance=rise_md, rise_lyapunov=rise_v),
        _row(label, "the Lyapunov function V never increases (eq. 2.11 proof)",
             f"largest relative rise of V: {rise_v:+.2g}", rise_v <= 1e-6,
             rise_lyapunov=rise_v),
        _row(label, "the error approaches zero asymptotically",
             f"mean distance {_g(md[0])} -> {_g(md[-1])} at t = "
             f"{_g(a.summary['error']['time'][-1])}",
             md[-1] < 1e-2 * md[0], initial=md[0], final=md[-1]),
        _row(label, f"n = {n1} and n = {n2} give the same error curve",
             f"largest gap between the curves: {gap:.3f} decades "
             f"(final {_g(md[-1])} vs {_g(md2[-1])})",
             gap < 0.05, gap_decades=gap, final_n1=md[-1], final_n2=md2[-1]),
    ]


def _unidirectional(res: dict[str, Result], n1: int) -> list[Row]:
    bi, uni = _err(res[f"fig3_1/n={n1}"], "lyapunov"), _err(res["fig3_4/unidirectional"],
                                                               "lyapunov")
    t = np.asarray(res["fig3_4/unidirectional"].summary["error"]["time"])

    def reach(v: np.ndarray) -> float:
        hit = np.nonzero(v <= 1e-2 * v[0])[0]
        return float(t[hit[0]]) if len(hit) else math.inf

    return [
        _row("3.4", "unidirectional inputs still converge asymptotically",
             f"V {_g(uni[0])} -> {_g(uni[-1])}", uni[-1] < 1e-2 * uni[0],
             initial=uni[0], final=uni[-1]),
        _row("3.4", "unidirectional converges slower than bidirectional",
             f"final V {_g(uni[-1])} vs {_g(bi[-1])}; V reaches 1 % at t = "
             f"{_g(reach(uni))} vs {_g(reach(bi))}",
             uni[-1] > bi[-1] and reach(uni) >= reach(bi),
             final_uni=uni[-1], final_bi=bi[-1], t1pct_uni=reach(uni), t1pct_bi=reach(bi)),
    ]


def _levels(res: dict[str, Result], fig: str, levels: tuple[float, ...]) -> dict[float, float]:
    return {lv: tail(_err(res[f"{fig}/{lv!r}"])) for lv in levels}


def _noise(res: dict[str, Result]) -> list[Row]:

    rows: list[Row] = []
    e0 = _err(res["fig3_5"])
    rows.append(_row("3.5", "without noise the error converges exponentially to zero",
                     f"error {_g(e0[0])} -> {_g(e0[-1])}", e0[-1] < 1e-6 * e0[0],
                     initial=e0[0], final=e0[-1]))
    start = float(_err(res["fig3_6/0.0"])[0])
    diff = _levels(res, "fig3_6", NOISE_LEVELS)
    table = ", ".join(f"{lv:g}: {_g(e)}" for lv, e in diff.items())
    small = [lv for lv in NOISE_LEVELS if 0 < lv <= 0.001]
    rows.append(_row("3.6", "small noise: the error converges to a non-zero value",
                     f"tail error by alpha {{{table}}}; start {_g(start)}",
                     all(0 < diff[lv] < 0.1 * start for lv in small),
                     tail_by_alpha={str(k): v for k, v in diff.items()}, start=start))
    rows.append(_row("3.6", "large noise: the error diverges",
                     f"alpha = 1: tail {_g(diff[1.0])} vs start {_g(start)}; alpha = 0.1: "
                     f"{_g(diff[0.1])}", diff[1.0] > start, tail_alpha1=diff[1.0]))
    ordered = [diff[lv] for lv in sorted(NOISE_LEVELS)]
    rows.append(_row("3.6", "the least noise is best (error grows with alpha)",
                     "tail error increases with alpha" if np.all(np.diff(ordered) >= 0)
                     else "tail error is not monotone in alpha",
                     bool(np.all(np.diff(ordered) >= 0))))
    same = _levels(res, "fig3_7", NOISE_LEVELS)
    table = ", ".join(f"{lv:g}: {_g(e)}" for lv, e in same.items())
    stuck = _err(res["fig3_7/0.0"])
    half = stuck[len(stuck) // 2]
    rows.append(_row("3.7", "identical robots without noise get stuck",
                     f"error {_g(stuck[0])} -> {_g(half)} (half way) -> {_g(stuck[-1])}",
                     stuck[-1] > 0.1 * stuck[0] and stuck[-1] > 0.9 * half,
                     initial=stuck[0], half=half, final=stuck[-1]))
    rows.append(_row("3.7", "identical robots: large alpha diverges",
                     f"alpha = 1: tail {_g(same[1.0])} vs start {_g(stuck[0])}",
                     same[1.0] > stuck[0], tail_alpha1=same[1.0]))
    best = min(same, key=lambda level: same[level])
    rows.append(_row("3.7", "identical robots: least error at an intermediate noise level "
                     "(sec. 3.3.3: 0.01 performed best)",
                     f"tail error by alpha {{{table}}}; best alpha = {best:g}",
                     0 < best < max(NOISE_LEVELS), best_alpha=best,
                     tail_by_alpha={str(k): v for k, v in same.items()}))
    rot = _levels(res, "fig3_8", ALPHA1_LEVELS)
    table = ", ".join(f"{lv:g}: {_g(e)}" for lv, e in rot.items())
    upto1 = [rot[a] for a in sorted(a for a in ALPHA1_LEVELS if a <= 1.0)]
    rows.append(_row("3.8", "identical robots: more rotational noise alpha1 converges faster, "
                     "up to alpha1 ~ 1", f"tail error by alpha1 {{{table}}}",
                     bool(np.all(np.diff(upto1) <= 0)),
                     tail_by_alpha1={str(k): v for k, v in rot.items()}))
    ratio = rot[2.0] / rot[1.0]
    rows.append(_row("3.8", "alpha1 beyond 1 does not change performance",
                     f"tail error alpha1 = 2 / alpha1 = 1: {ratio:.2f}",
                     abs(math.log10(ratio)) < math.log10(2), ratio=ratio))
    w, u = _err(res["fig3_9/1/eps"]), _err(res["fig3_9/uniform"])
    steps = np.asarray(res["fig3_9/1/eps"].summary["error"]["step"])

    def first(e: np.ndarray, fraction: float) -> float:
        hit = np.nonzero(e <= fraction * e[0])[0]
        return float(steps[hit[0]]) if len(hit) else math.inf

    early = (first(w, 1e-3), first(u, 1e-3))
    rows.append(_row("3.9", "weighting by 1/eps improves convergence",
                     f"final error {_g(w[-1])} (1/eps) vs {_g(u[-1])} (uniform); error "
                     f"below 1e-3 of its start at step {_g(early[0])} vs {_g(early[1])}",
                     w[-1] < u[-1], final_weighted=w[-1], final_uniform=u[-1],
                     step_1e3_weighted=early[0], step_1e3_uniform=early[1]))
    return rows


def _part_b(res: dict[str, Result]) -> list[Row]:
    rows: list[Row] = []
    if "fig3_10" in res:
        s = res["fig3_10"].summary
        e = _err(res["fig3_10"])
        clear = s.get("min_obstacle_clearance", float("nan"))
        rows.append(_row("3.10", "potential fields keep every robot out of the obstacles",
                         f"smallest clearance {_g(clear)}", clear >= 0, clearance=clear))
        rows.append(_row("3.10", "the ensemble still reaches its goal around the obstacles",
                         f"error {_g(e[0])} -> {_g(e[-1])}", e[-1] < 1e-2 * e[0],
                         initial=e[0], final=e[-1]))
    else:
        rows += [_row("3.10", "potential fields keep every robot out of the obstacles",
                      "scenarios/thesis/obstacles.toml not found", None)]
    if "fig3_11" in res:
        v = _err(res["fig3_11"], "lyapunov")
        level = float(np.median(v[len(v) // 2:]))
        rows.append(_row("3.11", "RMSLAB tracking: the Lyapunov function stabilizes around 0.37",
                         f"median V over the second half: {_g(level)} "
                         f"(V scales with the letters' size and speed, which the thesis "
                         f"does not print) "
                         f"(range {_g(np.min(v[len(v) // 2:]))} .. {_g(np.max(v[len(v) // 2:]))})",
                         0.37 / 1.5 <= level <= 0.37 * 1.5, median_v=level))
    else:
        rows.append(_row("3.11", "RMSLAB tracking: the Lyapunov function stabilizes around 0.37",
                         "scenarios/thesis/rmslab.toml not found", None))
    return rows


#: (figure, what the group checks) for the row that stands in when a group's runs failed
_GROUPS = (
    ("2.1", "least-squares claims", lambda r, n1, n2: _least_squares(r)),
    ("3.1", "point-to-point claims", lambda r, n1, n2: _continuous(r, "fig3_1", n1, n2)),
    ("3.2", "circle-to-point claims", lambda r, n1, n2: _continuous(r, "fig3_2", n1, n2)),
    ("3.4", "unidirectional claims", lambda r, n1, n2: _unidirectional(r, n1)),
    ("3.5-3.9", "discrete noise and 1/eps claims", lambda r, n1, n2: _noise(r)),
    ("3.10-3.11", "obstacle and tracking claims", lambda r, n1, n2: _part_b(r)),
)


def claims(res: dict[str, Result], sizes: Any, failed: dict[str, str] | None = None) -> list[Row]:
    """Every claim row, in figure order; a group whose runs failed gets one failed row."""
    n1, n2 = sizes.continuous_n
    rows: list[Row] = []
    for figure, what, group in _GROUPS:
        try:
            rows += group(res, n1, n2)
        except KeyError as missing:
            why = (failed or {}).get(missing.args[0], "no result")
            rows.append(_row(figure, what, f"run {missing.args[0]} failed: {why}", None))
    return rows
