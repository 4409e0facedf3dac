"""The thesis' figures, drawn from finished runs (matplotlib, Agg backend, imported here only).

One PNG per figure, named ``fig2_1.png`` ... ``fig3_11.png``: semilogy error curves, and
x-y trajectories with start '+' and end 'o' as in the thesis. Plotting reads results; it
never runs a simulation.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..config.scenario import load
from ..core.results import Result
from .experiments import ALPHA1_LEVELS, FIG38_OTHER_ALPHAS, NOISE_LEVELS

__all__ = ["draw_all"]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _error(r: Result, key: str = "mean_squared_distance") -> tuple[np.ndarray, np.ndarray]:
    e = r.summary["error"]
    x = e["time"] if "time" in e else e["step"]
    values = np.asarray(e[key], dtype=float)
    return np.asarray(x, dtype=float), np.where(values > 0, values, np.nan)  # log axes


def _save(fig: Any, out: Path, name: str, drawn: list[str]) -> None:
    fig.tight_layout()
    fig.savefig(out / name, dpi=110)
    _pyplot().close(fig)
    drawn.append(name)


def _xy(ax: Any, x: np.ndarray, y: np.ndarray, robots: np.ndarray, color: Any = None) -> None:
    """Trajectories of ``robots`` (indices) with start '+' and end 'o'; x, y: (T, n)."""
    for i in robots:
        ax.plot(x[:, i], y[:, i], lw=0.8, color=color)
    ax.plot(x[0], y[0], "b+", ms=5, label="start")
    ax.plot(x[-1], y[-1], "ro", ms=3, mfc="none", label="end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x")
    ax.set_ylabel("y")


def _fig2_1(res: dict[str, Result], out: Path, drawn: list[str]) -> None:
    plt = _pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(9, 6))
    for row, key in zip(axes, ("fig2_1/k=2n", "fig2_1/k=5n"), strict=True):
        r = res[key]
        step, err = _error(r, "mean_distance")
        row[0].semilogy(step, err, "r")
        row[0].set_title(f"{key.split('/')[1]}: mean error, cond = "
                         f"{r.summary['condition_number']:.2g}")
        row[0].set_xlabel("step")
        u = np.abs(r.history["u"])
        row[1].semilogy(np.arange(1, len(u) + 1), np.where(u > 0, u, np.nan), "b")
        row[1].set_title(f"|u(k)|, sum = {r.summary['control_effort']:.3g}")
        row[1].set_xlabel("step")
    _save(fig, out, "fig2_1.png", drawn)


def _continuous_fig(res: dict[str, Result], fig_key: str, sizes: Any, out: Path,
                    drawn: list[str]) -> None:
    plt = _pyplot()
    n1, n2 = sizes.continuous_n
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 8))
    for n, style in ((n1, "r-"), (n2, "b--")):
        t, md = _error(res[f"{fig_key}/n={n}"], "mean_distance")
        top.semilogy(t, md, style, label=f"n = {n}")
    top.set_xlabel("time")
    top.set_ylabel("mean distance to goal")
    top.legend()
    h = res[f"{fig_key}/n={n1}"].history
    x, y = h["x"], h["y"]
    _xy(bottom, x, y, np.round(np.linspace(0, n1 - 1, 5)).astype(int))
    for j in np.round(np.linspace(0, len(x) - 1, 5)).astype(int):
        bottom.plot(x[j], y[j], "k-", lw=2)
    bottom.set_title(f"n = {n1}: five eps values, ensemble at five instants")
    _save(fig, out, fig_key + ".png", drawn)


def _fig3_4(res: dict[str, Result], sizes: Any, out: Path, drawn: list[str]) -> None:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    for key, label, style in ((f"fig3_1/n={sizes.continuous_n[0]}", "bidirectional (2.10)", "r"),
                              ("fig3_4/unidirectional", "unidirectional (3.1)", "b")):
        t, v = _error(res[key], "lyapunov")
        ax.semilogy(t, v, style, label=label)
    ax.set_xlabel("time")
    ax.set_ylabel("Lyapunov function V")
    ax.legend()
    _save(fig, out, "fig3_4.png", drawn)


def _fig3_5(res: dict[str, Result], out: Path, drawn: list[str]) -> None:
    plt = _pyplot()
    h = res["fig3_5"].history
    fig, ax = plt.subplots(figsize=(8, 5))
    n = h["x"].shape[1]
    _xy(ax, h["x"], h["y"], np.round(np.linspace(0, n - 1, 8)).astype(int))
    ax.set_title(f"{n} unicycles")
    ax.legend(loc="upper right")
    _save(fig, out, "fig3_5.png", drawn)


def _sweep(res: dict[str, Result], prefix: str, levels: tuple[float, ...], title: str,
           legend: str, out: Path, drawn: list[str]) -> None:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5))
    colors = plt.get_cmap("viridis")(np.linspace(0, 0.9, len(levels)))
    for level, color in zip(levels, colors, strict=True):
        step, err = _error(res[f"{prefix}/{level!r}"])
        ax.semilogy(step, err, color=color, lw=1, label=f"{level:g}")
    ax.set_xlabel("step")
    ax.set_ylabel("error (mean squared distance)")
    ax.set_title(title)
    ax.legend(title=legend, loc="center left", bbox_to_anchor=(1.0, 0.5))
    _save(fig, out, prefix + ".png", drawn)


def _fig3_9(res: dict[str, Result], out: Path, drawn: list[str]) -> None:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    for key, label, color in (("fig3_9/1/eps", "1/eps", "r"), ("fig3_9/uniform", "no weighting",
                                                                "b")):
        step, err = _error(res[key])
        ax.semilogy(step, err, color, lw=1, label=label)
    ax.set_xlabel("step")
    ax.set_ylabel("error (mean squared distance)")
    ax.set_title("Effects of 1/eps")
    ax.legend()
    _save(fig, out, "fig3_9.png", drawn)


def _fig3_10(res: dict[str, Result], out: Path, drawn: list[str]) -> None:

    plt = _pyplot()
    r = res["fig3_10"]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 8))
    step, err = _error(r)
    top.semilogy(step, err, "r")
    top.set_xlabel("step")
    top.set_ylabel("error")
    top.set_title("Obstacle avoidance")
    h = r.history
    for i in range(h["x"].shape[1]):
        bottom.plot(h["x"][:, i], h["y"][:, i], "k-", lw=0.3)
    _xy(bottom, h["x"], h["y"], np.array([], dtype=int))
    p = np.linspace(0, 2 * np.pi, 200)
    for ob in getattr(load("thesis/obstacles"), "obstacles", ()):
        bottom.plot(ob.x + ob.radius * np.cos(p), ob.y + ob.radius * np.sin(p), "b")
    _save(fig, out, "fig3_10.png", drawn)


def _fig3_11(res: dict[str, Result], out: Path, drawn: list[str]) -> None:
    plt = _pyplot()
    r = res["fig3_11"]
    h = r.history
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 7))
    n = h["x"].shape[1]
    for i in range(n):
        top.plot(h["goal_x"][:, i], h["goal_y"][:, i], ":", color="0.6", lw=1)
    _xy(top, h["x"], h["y"], np.arange(n))
    top.set_title("Trajectory following (goals dotted)")
    step, v = _error(r, "lyapunov")
    bottom.semilogy(step, v, "r")
    bottom.axhline(0.37, color="k", ls="--", lw=0.8, label="thesis: 0.37")
    bottom.set_xlabel("step")
    bottom.set_ylabel("Lyapunov function V")
    bottom.legend()
    _save(fig, out, "fig3_11.png", drawn)


def draw_all(res: dict[str, Result], sizes: Any, out: Path) -> list[str]:
    """Draw every figure whose runs are in ``res`` into ``out``; return the file names."""

    drawn: list[str] = []
    figures = [
        lambda: _fig2_1(res, out, drawn),
        lambda: _continuous_fig(res, "fig3_1", sizes, out, drawn),
        lambda: _continuous_fig(res, "fig3_2", sizes, out, drawn),
        lambda: _fig3_4(res, sizes, out, drawn),
        lambda: _fig3_5(res, out, drawn),
        lambda: _sweep(res, "fig3_6", NOISE_LEVELS, "Different wheel sizes at various noise "
                       "levels", "alpha", out, drawn),
        lambda: _sweep(res, "fig3_7", NOISE_LEVELS, "Identical robots at various noise levels",
                       "alpha", out, drawn),
        lambda: _sweep(res, "fig3_8", ALPHA1_LEVELS, f"Vary alpha1, alpha2 = alpha3 = alpha4 = "
                       f"{FIG38_OTHER_ALPHAS:g}, identical robots", "alpha1", out, drawn),
        lambda: _fig3_9(res, out, drawn),
        lambda: _fig3_10(res, out, drawn),
        lambda: _fig3_11(res, out, drawn),
    ]
    for draw in figures:
        try:
            draw()
        except KeyError:  # a run this figure needs is missing (failed, or no scenario)
            _pyplot().close("all")
    return drawn
