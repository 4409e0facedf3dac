"""The thesis' claims about its figures, checked against our runs: one row per claim.

Each row is ``{figure, claim, measured, reproduced, numbers, note}``: ``measured`` is the
sentence for report.md (it states the criterion), ``numbers`` the values behind it for
report.json, ``reproduced`` True / False, or None when a run it needs failed or is
missing; ``note`` names the choices the row rests on that are ours, not the thesis'
(geometry, margins, letter shapes, physics constants, the emulated fleet). The criteria
are ours, since the thesis states its claims in words; each is written to test what the
claim says, no less.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..core.results import Result
from .experiments import ALPHA1_LEVELS, NOISE_LEVELS

__all__ = ["NOTES", "claims", "convergence_rate", "plateau_ratio", "steps_to", "tail"]

Row = dict[str, Any]

#: The choices rows rest on that are ours, not the thesis', by the tag rows cite.
NOTES = {
    "W": "the words ROBOTICS and ILLINOIS are DejaVu Sans Bold outlines 400 wide (the thesis "
         "does not print its word coordinates), so absolute error levels are ours",
    "A": "alpha2 = alpha3 = alpha4 = 0.01 as the text says (the appendix code uses 0.001)",
    "O": "avoidance.margin = 2 (the field predicts noise-free moves; without the margin seeds "
         "1 and 7 dip 0.3 inside an obstacle), and the start word lies below the obstacles "
         "and the goal word above them (the MATLAB puts both at the obstacles' height, so "
         "straight paths would not cross them)",
    "L": "the letter strokes are ours (block letters 40 x 60; the thesis does not print its "
         "letter paths), and V scales with the letters' size and speed",
    "P": "pymunk, not Box2D; the robot radius 0.6 and density 3.0 are tuned so that the "
         "hexagon assembles (the thesis prints neither); collision_slop 0.01, impulse_solve = "
         "box2d (free robots move as a Box2D body would) and wait = abs (Assemble waits on "
         "the signed impulse) are ours; success = corner spread <= 0.3 and orientation "
         "error <= 3 deg (our thresholds)",
    "N": "the impulse noise (a Gaussian factor 1 + s N(0, 1) per robot and command) and the "
         "seeds are ours (the thesis shows one noise-free run); control.saturation = 20 "
         "(Assemble does not saturate; none of the hexagon's translations reaches 20) so "
         "that the physics check admits noise >= 0.15",
    "F": "the emulated fleet: the firmware's motion law with 2 % wheel slip and 0.5 mm / "
         "0.005 rad mocap noise (our noise model); only the first formation change (line to "
         "box, 300 control steps) of the thesis' sequence; the default 'firmware' timing "
         "waits 1.25 x the firmware's motion time + 0.5 s (the MATLAB waits a fixed 3.0 s: "
         "the 'matlab' timing)",
}

#: Summed distance error under which the four Segbots count as at their goals [m]:
#: 0.5 ft, stricter than the thesis' "less than half a meter" (4.4.2).
SEGBOT_TOLERANCE = 0.5 * 0.3048


def _row(figure: str, claim: str, measured: str, ok: bool | None, notes: str = "",
         **numbers: Any) -> Row:
    """One claim row; ``notes``: the tags of :data:`NOTES` it rests on (``"WA"``)."""
    clean = {k: (float(v) if isinstance(v, (np.floating, np.integer)) else v)
             for k, v in numbers.items()}
    return {"figure": figure, "claim": claim, "measured": measured,
            "reproduced": None if ok is None else bool(ok), "numbers": clean,
            "notes": list(notes)}


def _err(r: Result, key: str = "mean_squared_distance") -> np.ndarray:
    return np.asarray(r.summary["error"][key], dtype=float)


def _steps(r: Result) -> np.ndarray:
    return np.asarray(r.summary["error"]["step"], dtype=float)


def tail(values: np.ndarray, fraction: float = 0.1) -> float:
    """Median of the last ``fraction`` of ``values`` (robust to noisy final steps)."""
    return float(np.median(values[-max(1, int(len(values) * fraction)):]))


def plateau_ratio(values: np.ndarray) -> float:
    """Median of the last 10 % of ``values`` over the median of the 10 % from half way.

    Near 1: the error has stopped falling (a plateau); a curve still converging
    exponentially gives a ratio of orders of magnitude below 1.
    """
    v = np.asarray(values, dtype=float)
    n = len(v)
    middle = v[n // 2:max(n // 2 + 1, int(0.6 * n))]
    return tail(v) / float(np.median(middle))


def convergence_rate(steps: np.ndarray, values: np.ndarray, fraction: float = 0.1) -> float:
    """How fast the error falls early on: decades per 1000 steps.

    Minus the least-squares slope of log10(error) against the step over the first
    ``fraction`` of the run (a window short enough that the fast levels of Fig. 3.8 are
    still well above their noise floor at its end).
    """
    s, v = np.asarray(steps, dtype=float), np.asarray(values, dtype=float)
    window = (s <= s[-1] * fraction) & (v > 0)
    return float(-np.polyfit(s[window], np.log10(v[window]), 1)[0] * 1000)


def steps_to(steps: np.ndarray, values: np.ndarray, fraction: float) -> float:
    """The first step at which ``values`` is at or below ``fraction`` of its start (inf:
    never)."""
    hit = np.nonzero(np.asarray(values) <= fraction * values[0])[0]
    return float(steps[hit[0]]) if len(hit) else math.inf


def _max_rise(values: np.ndarray) -> float:
    """Largest relative increase between consecutive samples (<= 0: never increases)."""
    v = np.asarray(values)
    return float(np.max(np.diff(v) / np.maximum(v[:-1], 1e-300)))


def _g(x: float) -> str:
    return f"{x:.3g}"


@dataclass
class Context:
    """What the claim groups read: Results, sweep rows and the hexagon sweep's aggregates."""

    res: Mapping[str, Result]
    n1: int
    n2: int
    rows: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    hexagon: list[dict[str, Any]] | None = None  # sweep.results.aggregate points


def _least_squares(c: Context) -> list[Row]:
    bad, good = c.res["fig2_1/k=2n"].summary, c.res["fig2_1/k=5n"].summary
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
             f"sum |u|: {_g(bad['control_effort'])} vs {_g(good['control_effort'])}: "
             f"{decades:.1f} decades (criterion: 15 +- 1). The effort of a solve this "
             f"ill-conditioned (cond beyond 1 / machine eps = 4.5e15) is set by rounding",
             abs(decades - 15) <= 1, effort_2n=bad["control_effort"],
             effort_5n=good["control_effort"], decades=decades),
    ]


def _continuous(c: Context, fig: str) -> list[Row]:
    a, b = c.res[f"{fig}/n={c.n1}"], c.res[f"{fig}/n={c.n2}"]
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
             f"{_g(a.summary['error']['time'][-1])} (criterion: below 1 % of the start)",
             md[-1] < 1e-2 * md[0], initial=md[0], final=md[-1]),
        _row(label, f"n = {c.n1} and n = {c.n2} give the same error curve",
             f"largest gap between the curves: {gap:.3f} decades "
             f"(final {_g(md[-1])} vs {_g(md2[-1])}; criterion: < 0.05 decades)",
             gap < 0.05, gap_decades=gap, final_n1=md[-1], final_n2=md2[-1]),
    ]


def _unidirectional(c: Context) -> list[Row]:
    bi = _err(c.res[f"fig3_1/n={c.n1}"], "lyapunov")
    uni = _err(c.res["fig3_4/unidirectional"], "lyapunov")
    t = np.asarray(c.res["fig3_4/unidirectional"].summary["error"]["time"])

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


def _levels(c: Context, fig: str, levels: tuple[float, ...]) -> dict[float, float]:
    return {lv: tail(_err(c.res[f"{fig}/{lv!r}"])) for lv in levels}


def _fig3_6(c: Context) -> list[Row]:
    rows: list[Row] = []
    e0 = _err(c.res["fig3_5"])
    rows.append(_row("3.5", "without noise the error converges exponentially to zero",
                     f"error {_g(e0[0])} -> {_g(e0[-1])} (criterion: below 1e-6 of the start)",
                     e0[-1] < 1e-6 * e0[0], "W", initial=e0[0], final=e0[-1]))
    start = float(_err(c.res["fig3_6/0.0"])[0])
    diff = _levels(c, "fig3_6", NOISE_LEVELS)
    table = ", ".join(f"{lv:g}: {_g(e)}" for lv, e in diff.items())
    small = [lv for lv in NOISE_LEVELS if 0 < lv <= 0.01]
    flat = {lv: plateau_ratio(_err(c.res[f"fig3_6/{lv!r}"])) for lv in NOISE_LEVELS}
    floor = diff[0.0]
    ok = all(diff[lv] < 0.1 * start and 0.5 <= flat[lv] <= 2 and diff[lv] > 100 * floor
             for lv in small)
    rows.append(_row(
        "3.6", "small noise: the error converges to a non-zero value",
        f"alpha {', '.join(f'{lv:g}' for lv in small)}: tail {{"
        + ", ".join(f"{_g(diff[lv])}" for lv in small) + "}, tail / median from half way "
        "{" + ", ".join(f"{flat[lv]:.2f}" for lv in small) + f"}}; noise free: tail "
        f"{_g(floor)}, ratio {_g(flat[0.0])} (still falling); start {_g(start)}. Criterion: "
        "every small level below 10 % of the start, flat over the second half (ratio 0.5 .. "
        "2) and above 100 x the noise-free tail",
        ok, "W", tail_by_alpha={str(k): v for k, v in diff.items()},
        plateau_ratio_by_alpha={str(k): v for k, v in flat.items()}, start=start))
    rows.append(_row("3.6", "large noise: the error diverges",
                     f"tail {_g(diff[1.0])} (alpha = 1) and {_g(diff[0.1])} (alpha = 0.1) vs "
                     f"start {_g(start)} (criterion: both above the start)",
                     diff[1.0] > start and diff[0.1] > start, "W", tail_alpha1=diff[1.0],
                     tail_alpha01=diff[0.1]))
    ordered = [diff[lv] for lv in sorted(NOISE_LEVELS)]
    rows.append(_row("3.6", "the least noise is best (error grows with alpha)",
                     f"tail error by alpha {{{table}}}: "
                     + ("increases with alpha" if np.all(np.diff(ordered) >= 0)
                        else "not monotone in alpha"),
                     bool(np.all(np.diff(ordered) >= 0)), "W"))
    return rows


def _fig3_7(c: Context) -> list[Row]:
    rows: list[Row] = []
    same = _levels(c, "fig3_7", NOISE_LEVELS)
    table = ", ".join(f"{lv:g}: {_g(e)}" for lv, e in same.items())
    stuck = _err(c.res["fig3_7/0.0"])
    half = stuck[len(stuck) // 2]
    rows.append(_row("3.7", "identical robots without noise get stuck",
                     f"error {_g(stuck[0])} -> {_g(half)} (half way) -> {_g(stuck[-1])}",
                     stuck[-1] > 0.1 * stuck[0] and stuck[-1] > 0.9 * half, "W",
                     initial=stuck[0], half=half, final=stuck[-1]))
    rows.append(_row("3.7", "identical robots: large alpha diverges",
                     f"alpha = 1: tail {_g(same[1.0])} vs start {_g(stuck[0])}",
                     same[1.0] > stuck[0], "W", tail_alpha1=same[1.0]))
    best = min(same, key=lambda level: same[level])
    rows.append(_row("3.7", "identical robots: least error at an intermediate noise level "
                     "(sec. 3.3.3: 0.01 performed best)",
                     f"tail error by alpha {{{table}}}; best alpha = {best:g}",
                     0 < best < max(NOISE_LEVELS), "W", best_alpha=best,
                     tail_by_alpha={str(k): v for k, v in same.items()}))
    return rows


def _fig3_8(c: Context) -> list[Row]:
    rows: list[Row] = []
    rate = {a: convergence_rate(_steps(c.res[f"fig3_8/{a!r}"]), _err(c.res[f"fig3_8/{a!r}"]))
            for a in ALPHA1_LEVELS}
    rot = _levels(c, "fig3_8", ALPHA1_LEVELS)
    window = int(_steps(c.res["fig3_8/0.0"])[-1] * 0.1)
    table = ", ".join(f"{a:g}: {rate[a]:.3g}" for a in sorted(ALPHA1_LEVELS))
    upto1 = [rate[a] for a in sorted(a for a in ALPHA1_LEVELS if a <= 1.0)]
    rows.append(_row("3.8", "identical robots: the convergence rate increases with alpha1, "
                     "up to alpha1 ~ 1",
                     f"rate (decades per 1000 steps, slope of log10 error over steps 0 .. "
                     f"{window}) by alpha1 {{{table}}} (criterion: increasing for alpha1 <= 1)",
                     bool(np.all(np.diff(upto1) > 0)), "WA",
                     rate_by_alpha1={str(k): v for k, v in rate.items()}, window_steps=window))
    below = sorted(a for a in ALPHA1_LEVELS if 0 < a <= 0.1 and rate[a] > 0)
    if len(below) >= 2 and len(below) == len([a for a in ALPHA1_LEVELS if 0 < a <= 0.1]):
        power = float(np.polyfit(np.log10(below), np.log10([rate[a] for a in below]), 1)[0])
    else:
        power = math.nan  # a rate <= 0: no power law to fit
    rows.append(_row("3.8", "the convergence rate increases proportionally with alpha1 "
                     "(below the limit ~1)",
                     f"rate ~ alpha1^{power:.2f} over alpha1 = "
                     f"{', '.join(f'{a:g}' for a in below)} (criterion: exponent 0.8 .. 1.25)",
                     0.8 <= power <= 1.25, "WA", exponent=power))
    ratio, rate_ratio = rot[2.0] / rot[1.0], rate[2.0] / rate[1.0]
    rows.append(_row("3.8", "alpha1 beyond 1 does not change performance",
                     f"alpha1 = 2 against alpha1 = 1: tail error x {ratio:.2f}, rate x "
                     f"{rate_ratio:.2f} (criterion: tail within x 2, rate within 20 %)",
                     abs(math.log10(ratio)) < math.log10(2) and abs(rate_ratio - 1) <= 0.2,
                     "WA", ratio=ratio, rate_ratio=rate_ratio))
    return rows


def _fig3_9(c: Context) -> list[Row]:
    w, u = _err(c.res["fig3_9/1/eps"]), _err(c.res["fig3_9/uniform"])
    sw, su = _steps(c.res["fig3_9/1/eps"]), _steps(c.res["fig3_9/uniform"])
    early, late = (1e-1, 1e-2, 1e-3), (1e-4, 1e-5, 1e-6, 1e-8)

    def pairs(fractions: tuple[float, ...]) -> list[tuple[float, float, float]]:
        return [(f, steps_to(sw, w, f), steps_to(su, u, f)) for f in fractions]

    def text(p: list[tuple[float, float, float]]) -> str:
        return ", ".join(f"{f:.0e}: {_g(a)} vs {_g(b)}" for f, a, b in p)

    def sooner(p: list[tuple[float, float, float]]) -> bool:
        """1/eps reaches every level (inf: never), and no later than uniform weighting."""
        return all(math.isfinite(a) and a <= b for _, a, b in p)

    first, then = pairs(early), pairs(late)
    floor = max(w[-1], u[-1]) < 1e-9 * w[0]
    finals = (f"final errors {_g(w[-1])} vs {_g(u[-1])}"
              + (" are at the numerical floor (not compared)" if floor else ""))
    return [
        _row("3.9", "weighting by 1/eps improves convergence (to 1e-3 of the start)",
             f"step at which the error falls to a fraction of its start, 1/eps vs uniform: "
             f"{text(first)} (criterion: 1/eps reaches each, no later)",
             sooner(first), "W",
             steps_weighted={f"{f:g}": a for f, a, _ in first},
             steps_uniform={f"{f:g}": b for f, _, b in first}),
        _row("3.9", "... and keeps converging faster below 1e-3 of the start",
             f"{text(then)}; {finals} (criterion: 1/eps reaches each, no later)",
             sooner(then), "W",
             steps_weighted={f"{f:g}": a for f, a, _ in then},
             steps_uniform={f"{f:g}": b for f, _, b in then},
             final_weighted=w[-1], final_uniform=u[-1]),
    ]


def _absent(c: Context, figure: str, claim: str, key: str, name: str) -> Row:
    """The row of a part-B claim without a result: its run failed, or no scenario."""
    if key in c.rows:
        return _row(figure, claim, f"run {key} failed: {c.rows[key].get('reason', '')}", None)
    return _row(figure, claim, f"scenarios/thesis/{name}.toml not found", None)


def _part_b(c: Context) -> list[Row]:
    rows: list[Row] = []
    keep_out = "potential fields keep every robot out of the obstacles"
    if "fig3_10" in c.res:
        s = c.res["fig3_10"].summary
        e = _err(c.res["fig3_10"])
        clear = s.get("min_obstacle_clearance", float("nan"))
        rows.append(_row("3.10", keep_out, f"smallest clearance {_g(clear)} (criterion: >= 0)",
                         clear >= 0, "O", clearance=clear))
        rows.append(_row("3.10", "the ensemble still reaches its goal around the obstacles",
                         f"error {_g(e[0])} -> {_g(e[-1])} (criterion: below 1 % of the start)",
                         e[-1] < 1e-2 * e[0], "O", initial=e[0], final=e[-1]))
    else:
        rows.append(_absent(c, "3.10", keep_out, "fig3_10", "obstacles"))
    track = "RMSLAB tracking: the Lyapunov function stabilizes around 0.37"
    if "fig3_11" in c.res:
        v = _err(c.res["fig3_11"], "lyapunov")
        level = float(np.median(v[len(v) // 2:]))
        rows.append(_row("3.11", track,
                         f"median V over the second half: {_g(level)} "
                         f"(range {_g(np.min(v[len(v) // 2:]))} .. {_g(np.max(v[len(v) // 2:]))};"
                         f" criterion: 0.37 within x 1.5)",
                         0.37 / 1.5 <= level <= 0.37 * 1.5, "L", median_v=level))
    else:
        rows.append(_absent(c, "3.11", track, "fig3_11", "rmslab"))
    return rows


def _summed(r: Result) -> tuple[np.ndarray, np.ndarray]:
    """(steps, summed robot-to-goal distance [m]) of a Segbot run (the thesis' error)."""
    return _steps(r), _err(r, "mean_distance") * int(r.summary["robots"])


def _first_below(steps: np.ndarray, values: np.ndarray, level: float) -> float:
    hit = np.nonzero(values < level)[0]
    return float(steps[hit[0]]) if len(hit) else math.inf


def _segbot(c: Context) -> list[Row]:
    runs = {mode: {t: c.res[f"{key}{suffix}"] for t, suffix in (("firmware", ""),
                                                              ("matlab", "/matlab"))}
            for mode, key in (("cal", "fig4_3/online_calibration"),
                              ("none", "fig4_4/no_calibration"))}
    final = {(m, t): float(_summed(r)[1][-1]) for m, by in runs.items() for t, r in by.items()}
    reach = {(m, t): _first_below(*_summed(r), SEGBOT_TOLERANCE)
             for m, by in runs.items() for t, r in by.items()}
    packets = {(m, t): r.summary["hardware"]["packets_sent"]
               for m, by in runs.items() for t, r in by.items()}
    true = np.asarray(runs["cal"]["firmware"].summary["epsilon"], dtype=float)
    learnt, gained, words = {}, {}, []
    for t, r in runs["cal"].items():
        cal = r.summary["calibration"]
        start = np.asarray(cal["initial_estimate"], dtype=float)
        end = np.asarray(cal["final_estimate"], dtype=float)
        learnt[t] = bool(np.array_equal(np.argsort(end), np.argsort(true)))
        gained[t] = (float(np.mean(np.abs(start - true))), float(np.mean(np.abs(end - true))))
        words.append(f"{t} timing: [{', '.join(f'{e:.3f}' for e in end)}], mean |error| "
                     f"{gained[t][0]:.3f} -> {gained[t][1]:.3f} after {cal['updates']} updates")

    def both(mode: str) -> str:
        return ", ".join(f"{t} timing {final[(mode, t)] / 0.3048:.3f} ft "
                         f"({packets[(mode, t)]} packets)" for t in ("firmware", "matlab"))

    note = "F"
    return [
        _row("4.4.1", "online calibration from eps = 1 learns the wheels' eps (Fig. 4.3)",
             f"true eps [{', '.join(f'{e:.3f}' for e in true)}]; learnt {'; '.join(words)} "
             "(criterion: the learnt eps rank the robots in the true wheel order and are "
             "closer to the truth than the ones, with both timings)",
             all(learnt.values()) and all(b < a for a, b in gained.values()),
             note, true_eps=true.tolist(),
             eps_error={t: list(v) for t, v in gained.items()}),
        _row("4.4.1", "with online calibration the robots converge from a line to a box",
             f"summed final error: {both('cal')} (criterion: < 0.5 ft with both timings)",
             all(final[("cal", t)] < SEGBOT_TOLERANCE for t in ("firmware", "matlab")),
             note, summed_final_m={t: final[("cal", t)] for t in ("firmware", "matlab")}),
        _row("4.4.2", "without calibration (eps = 1 throughout) the four robots still converge "
             "from a line to a box (thesis: error < half a meter)",
             f"summed final error: {both('none')} (criterion: < 0.5 ft with both timings)",
             all(final[("none", t)] < SEGBOT_TOLERANCE for t in ("firmware", "matlab")),
             note, summed_final_m={t: final[("none", t)] for t in ("firmware", "matlab")},
             packets={f"{m}/{t}": p for (m, t), p in packets.items()}),
        _row("4.4.2", "with no calibration the robots take longer to converge",
             "control steps until the summed error is below 0.5 ft, without vs with "
             "calibration: " + ", ".join(f"{t} timing {_g(reach[('none', t)])} vs "
                                         f"{_g(reach[('cal', t)])}" for t in ("firmware",
                                                                              "matlab"))
             + " (criterion: later without, with both timings)",
             all(reach[("none", t)] > reach[("cal", t)] for t in ("firmware", "matlab")),
             note, steps_to_tolerance={f"{m}/{t}": s for (m, t), s in reach.items()}),
    ]


def _hexagon(c: Context) -> list[Row]:
    if c.hexagon is None:
        raise KeyError("fig5_1")
    levels = []
    for point in c.hexagon:
        noise = float(point["point"]["physics.impulse_noise"])
        stats = point["metrics"].get("assembly.success")
        if point["failed"] or stats is None:
            raise KeyError(f"fig5_1/physics.impulse_noise={noise!r}")
        levels.append((noise, stats, point["metrics"].get("assembly.corner_spread", {})))
    clean = [s for noise, s, _ in levels if noise == 0.0]
    if not clean:
        raise KeyError("fig5_1/physics.impulse_noise=0.0")
    spread = levels[0][2]
    table = ", ".join(f"{noise:g}: {s['successes']}/{s['n']} [{s['wilson_low']:.2f}, "
                      f"{s['wilson_high']:.2f}]" for noise, s, _ in levels)
    mild = [s for noise, s, _ in levels if noise <= 0.1]
    return [
        _row("5.1", "six robots under one command push three diamonds into a hexagon",
             f"noise free: {clean[0]['successes']} of {clean[0]['n']} seeds assemble, corner "
             f"spread median {_g(spread.get('median', math.nan))} (tolerance 0.3)",
             clean[0]["successes"] == clean[0]["n"], "P",
             success=clean[0]["successes"], runs=clean[0]["n"]),
        _row("5.1", "the assembly does not rest on a lucky draw: it succeeds across seeds "
             "under impulse noise (our test; the thesis shows one run)",
             f"success rate by physics.impulse_noise (successes/seeds [95 % Wilson]): "
             f"{{{table}}} (criterion: Wilson lower bound >= 0.5 at every noise <= 0.1)",
             all(s["wilson_low"] >= 0.5 for s in mild), "PN",
             rate_by_noise={f"{noise:g}": s for noise, s, _ in levels}),
    ]


#: (figure, what the group checks, group) for the row that stands in when its runs failed
_GROUPS: tuple[tuple[str, str, Callable[[Context], list[Row]]], ...] = (
    ("2.1", "least-squares claims", _least_squares),
    ("3.1", "point-to-point claims", lambda c: _continuous(c, "fig3_1")),
    ("3.2", "circle-to-point claims", lambda c: _continuous(c, "fig3_2")),
    ("3.4", "unidirectional claims", _unidirectional),
    ("3.5-3.6", "noise claims, different wheels", _fig3_6),
    ("3.7", "noise claims, identical robots", _fig3_7),
    ("3.8", "rotational noise claims", _fig3_8),
    ("3.9", "1/eps weighting claims", _fig3_9),
    ("3.10-3.11", "obstacle and tracking claims", _part_b),
    ("4.4.1-4.4.2", "emulated Segbot fleet claims", _segbot),
    ("5.1", "hexagon assembly claims", _hexagon),
)


def claims(res: Mapping[str, Result], sizes: Any, failed: Mapping[str, str] | None = None,
           rows: Mapping[str, Mapping[str, Any]] | None = None,
           hexagon: list[dict[str, Any]] | None = None) -> list[Row]:
    """Every claim row, in figure order; a group whose runs failed gets one failed row.

    ``rows`` are the sweep rows by experiment key, ``hexagon`` the hexagon sweep's
    aggregates per noise level (:func:`assembly_sim.sweep.results.aggregate`).
    """
    n1, n2 = sizes.continuous_n
    context = Context(res, n1, n2, rows or {}, hexagon)
    out: list[Row] = []
    for figure, what, group in _GROUPS:
        try:
            out += group(context)
        except KeyError as missing:
            key = missing.args[0]
            why = (failed or {}).get(key) or next(
                (f"{k}: {v}" for k, v in (failed or {}).items() if k.startswith(key)),
                "no result")
            out.append(_row(figure, what, f"run {key} failed: {why}", None))
    return out
