"""Drawing a run while it is computed: :class:`RunState` snapshots and :class:`LiveScene`.

The live view (``assembly-sim view``) and the Gymnasium environments' ``render()`` draw
the state a :class:`~assembly_sim.runtime.loop.Run` is in now, not a finished history.
:func:`read_state` copies what drawing needs out of the run (poses, goals, parts, the
simulated time) and never calls anything that changes it. :class:`LiveScene` is the
project's :class:`~assembly_sim.render.scene.Scene`, built once with bounds chosen from
the first state and the goal plan, drawing each new state into a growing pose buffer
(so trails and the error panel show the run so far).

matplotlib is imported with this module; import it only when drawing.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..core import registry
from .frames import RunView, World, _obstacles, _world
from .scene import Glyph, Rect, Scene

if TYPE_CHECKING:
    from ..runtime.loop import Run

__all__ = ["LiveScene", "RunState", "read_state"]


@dataclass(frozen=True)
class RunState:
    """What a run looks like after control step ``step``: copies, safe to keep.

    ``x``, ``y``, ``theta``, ``goal_x``, ``goal_y`` have shape (n,) [length, rad];
    ``parts`` (k, 3) ``[x, y, angle]`` on plants with parts; ``time`` the simulated
    seconds, ``phase`` the goal-plan phase and ``replans`` the closed-loop supervisor's
    re-plans so far, where the engine records them.
    """

    step: int
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    goal_x: np.ndarray
    goal_y: np.ndarray
    parts: np.ndarray | None = None
    time: float | None = None
    phase: int | None = None
    replans: int | None = None

    @property
    def mean_distance(self) -> float:
        """The mean robot-to-goal distance [length] (the error curve's measure)."""
        return float(np.hypot(self.x - self.goal_x, self.y - self.goal_y).mean())


def read_state(run: Run) -> RunState:
    """The current state of ``run`` (after ``reset()``), read without changing it."""
    obs = run.observe()
    setup = run.setup
    assert setup is not None  # observe() has checked
    snap = setup.snapshot(run.k) if setup.snapshot is not None else {}
    time, phase, replans = snap.get("time"), snap.get("phase"), snap.get("replans")
    return RunState(
        step=run.k,
        x=np.array(obs.x, dtype=float), y=np.array(obs.y, dtype=float),
        theta=np.array(obs.theta, dtype=float),
        goal_x=np.array(obs.goal_x, dtype=float), goal_y=np.array(obs.goal_y, dtype=float),
        parts=None if obs.parts is None else np.array(obs.parts, dtype=float),
        time=None if time is None else float(time),
        phase=None if phase is None else int(phase),
        replans=None if replans is None else int(replans),
    )


def _goal_extent(run: Run, samples: int = 64) -> np.ndarray:
    """Goal points (m, 2) at a few control steps over the run: the plan's extent."""
    setup = run.setup
    assert setup is not None
    poses = setup.plant.poses()
    steps = np.unique(np.linspace(0, run.steps, samples).round().astype(int))
    return np.concatenate([np.asarray(setup.goals.at(int(k), poses), float).reshape(-1, 2)
                           for k in steps])


class _LiveSceneArtists(Scene):
    """A :class:`Scene` whose error panel has fixed limits and fills in as the run goes."""

    def __init__(self, view: RunView, size: tuple[int, int], *, trails: Sequence[int],
                 glyph: Glyph, error: np.ndarray, error_range: tuple[float, float]) -> None:
        self._live_error, self._error_range = error, error_range
        super().__init__(view, size, trails=trails, glyph=glyph)

    def _build_panel(self, rect: Rect) -> None:
        from matplotlib.ticker import LogFormatterSciNotation, LogLocator

        super()._build_panel(rect)
        self.panel.set_ylim(*self._error_range)
        self.panel.yaxis.set_major_locator(LogLocator())
        self.panel.yaxis.set_major_formatter(LogFormatterSciNotation())
        self._err = self._live_error  # the buffer the live scene writes into

    def refresh_background(self) -> None:
        """Redraw and cache the static parts (after limits changed)."""
        self.canvas.draw()
        self._background = self.canvas.copy_from_bbox(self.fig.bbox)


class LiveScene:
    """The project's scene drawing a run's states as they come.

    Parameters
    ----------
    run : a run after ``reset()``; read for its first state, goal plan, world and
        obstacles (nothing is changed).
    size : (width, height) of a frame [pixels].
    trails : robot indices whose path so far is drawn (kinematic runs).
    glyph : robots as ``"unicycle"`` triangles or ``"point"`` dots (kinematic runs).
    panel : draw the mean-distance panel under a kinematic run.
    """

    def __init__(self, run: Run, *, size: tuple[int, int] = (640, 640),
                 trails: Sequence[int] = (), glyph: Glyph = "auto", panel: bool = True) -> None:
        setup = run.setup
        if setup is None:
            raise RuntimeError("call run.reset() before drawing it")
        first = read_state(run)
        scenario = run.scenario
        self.steps = run.steps
        n = first.x.shape[-1]
        report: dict[str, Any] = setup.report()
        world: World | None = _world(report["world"]) if "world" in report else None
        obstacles = _obstacles([{"x": o.x, "y": o.y, "radius": o.radius}
                                for o in getattr(scenario, "obstacles", ())])
        self._capacity = 16
        self._buffers = self._empty(self._capacity, n, first.parts)
        self.samples = 0
        # The error of every control step so far (NaN until reached), for the panel.
        self.error = np.full(self.steps + 1, np.nan)
        self.error[0] = first.mean_distance
        e0 = max(first.mean_distance, 1e-12)
        self._error_range = (e0 * 1e-4, e0 * 2.0)
        # Bounds are chosen once (moving artists are not re-laid out): the first state and
        # the goal plan, handed to the scene as extra goal rows of the view it is built on.
        extent = np.zeros((0, 2))
        if world is None:
            # Room for the ensemble to wander: the box of start and goals, 10 % larger.
            pts = np.concatenate([_goal_extent(run), np.column_stack([first.x, first.y])])
            lo, hi = pts.min(axis=0), pts.max(axis=0)
            margin = 0.1 * max(float(np.max(hi - lo)), 1e-9)
            extent = np.concatenate([pts, [lo - margin, hi + margin]])
        rows = -(-len(extent) // n) if len(extent) else 0
        pad = np.concatenate([extent, np.repeat(extent[:1], rows * n - len(extent), axis=0)]) \
            if rows else np.zeros((0, 2))
        self._write(0, first)
        self.samples = 1
        build = self._view(first, scenario, world, obstacles, self._buffers, 1,
                           extra_goals=pad.reshape(rows, n, 2) if rows else None,
                           with_panel=panel and world is None)
        self._meta = (str(scenario.name), str(scenario.engine), world, obstacles,
                      panel and world is None)
        self.scene = _LiveSceneArtists(build, size, trails=trails, glyph=glyph,
                                       error=self.error, error_range=self._error_range)
        self.scene.view = self._live_view()
        self.size = size

    # -- buffers ----------------------------------------------------------------------

    @staticmethod
    def _empty(capacity: int, n: int, parts: np.ndarray | None) -> dict[str, np.ndarray]:
        buffers: dict[str, np.ndarray] = {
            key: np.zeros((capacity, n)) for key in ("x", "y", "theta", "goal_x", "goal_y")}
        buffers["pose_step"] = np.zeros(capacity, dtype=int)
        buffers["time"] = np.zeros(capacity)
        buffers["phase"] = np.ones(capacity, dtype=int)
        buffers["replans"] = np.zeros(capacity, dtype=int)
        if parts is not None:
            buffers["parts"] = np.zeros((capacity, *parts.shape))
        return buffers

    def _write(self, i: int, state: RunState) -> None:
        b = self._buffers
        for key in ("x", "y", "theta", "goal_x", "goal_y"):
            b[key][i] = getattr(state, key)
        b["pose_step"][i] = state.step
        b["time"][i] = state.time if state.time is not None else np.nan
        b["phase"][i] = state.phase if state.phase is not None else 1
        b["replans"][i] = state.replans if state.replans is not None else 0
        if "parts" in b and state.parts is not None:
            b["parts"][i] = state.parts

    def _view(self, first: RunState, scenario: Any, world: World | None,
              obstacles: np.ndarray, buffers: dict[str, np.ndarray], samples: int, *,
              extra_goals: np.ndarray | None = None, with_panel: bool = True) -> RunView:
        take = {key: value[:samples] for key, value in buffers.items()}
        if extra_goals is not None:
            for key, axis in (("goal_x", 0), ("goal_y", 1)):
                take[key] = np.concatenate([take[key], extra_goals[..., axis]])
            for key in ("x", "y", "theta"):
                take[key] = np.concatenate([take[key], np.repeat(take[key][:1],
                                                                   len(extra_goals), 0)])
        has_time = first.time is not None
        return RunView(
            name=str(scenario.name), engine=str(scenario.engine), steps=self.steps,
            pose_step=take["pose_step"], x=take["x"], y=take["y"], theta=take["theta"],
            goal_x=take["goal_x"], goal_y=take["goal_y"],
            error_step=np.arange(self.steps + 1, dtype=float) if with_panel else np.zeros(0),
            error=self.error if with_panel else np.zeros(0),
            obstacles=obstacles, parts=take.get("parts"), world=world,
            time=take["time"] if has_time else None,
            phase=take["phase"] if first.phase is not None else None,
            replans=take["replans"] if first.replans is not None else None,
        )

    def _live_view(self) -> RunView:
        # The scene reads the buffers through this view: full-capacity arrays, so that
        # writing row i shows up without rebuilding anything.
        name, engine, world, obstacles, panel = self._meta
        b = self._buffers
        return RunView(
            name=name, engine=engine, steps=self.steps, pose_step=b["pose_step"],
            x=b["x"], y=b["y"], theta=b["theta"], goal_x=b["goal_x"], goal_y=b["goal_y"],
            error_step=np.arange(self.steps + 1, dtype=float) if panel else np.zeros(0),
            error=self.error if panel else np.zeros(0), obstacles=obstacles,
            parts=b.get("parts"), world=world,
            time=b["time"] if self.scene.view.time is not None else None,
            phase=b["phase"] if self.scene.view.phase is not None else None,
            replans=b["replans"] if self.scene.view.replans is not None else None,
        )

    # -- drawing ----------------------------------------------------------------------

    def note(self, state: RunState) -> None:
        """Record the error of ``state`` for the panel (call after every control step)."""
        if 0 <= state.step <= self.steps:
            self.error[state.step] = state.mean_distance

    def draw(self, state: RunState) -> np.ndarray:
        """``state`` drawn; the frame as a (height, width, 4) uint8 RGBA array (a copy)."""
        self.note(state)
        if self.samples and self._buffers["pose_step"][self.samples - 1] == state.step:
            i = self.samples - 1  # the same step again: redraw it, do not extend the trail
        else:
            if self.samples == self._capacity:
                self._grow()
            i = self.samples
            self.samples += 1
        self._write(i, state)
        self._fit(state)
        return np.array(self.scene.frame(i), dtype=np.uint8)

    def _grow(self) -> None:
        self._capacity *= 2
        old = self._buffers
        self._buffers = {key: np.concatenate([value, np.zeros_like(value)])
                         for key, value in old.items()}
        self.scene.view = self._live_view()

    def _fit(self, state: RunState) -> None:
        """Widen the limits when robots leave them or the error leaves the panel's range."""
        scene, changed = self.scene, False
        if self._meta[2] is None:  # kinematic: physics robots stay in their box
            (x0, x1), (y0, y1) = scene.ax.get_xlim(), scene.ax.get_ylim()
            if (state.x.min() < x0 or state.x.max() > x1 or state.y.min() < y0
                    or state.y.max() > y1):
                xs = np.r_[x0, x1, state.x.min(), state.x.max()]
                ys = np.r_[y0, y1, state.y.min(), state.y.max()]
                pad = 0.05 * max(np.ptp(xs), np.ptp(ys))
                scene.ax.set_xlim(xs.min() - pad, xs.max() + pad)
                scene.ax.set_ylim(ys.min() - pad, ys.max() + pad)
                changed = True
        if hasattr(scene, "panel"):
            lo, hi = self._error_range
            e = state.mean_distance
            if np.isfinite(e) and e > 0 and not lo <= e <= hi:
                self._error_range = (min(lo, e / 10.0), max(hi, e * 2.0))
                scene.panel.set_ylim(*self._error_range)
                changed = True
        if changed:
            scene.refresh_background()

    def time_axis(self) -> str:
        """What the panel's x axis counts (the engine registry's ``time_axis``)."""
        return registry.engine(self._meta[1]).time_axis
