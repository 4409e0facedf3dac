"""One matplotlib Agg figure per render: artists made once, moved per frame, blitted.

``Scene(view)`` draws everything that never changes (box, obstacles, axes, the whole error
curve in grey) once into a cached background. Every frame restores that background,
moves the animated artists in place (``set_offsets`` / ``set_verts`` / ``set_segments``
on collections, not new artists) and draws only them; ``frame(i)`` then hands out the
canvas' RGBA buffer. ``animated=False`` turns blitting off: the same artists are drawn by
a full ``savefig``, which is what the benchmark's naive path does.

Physics runs (Fig. 5.1): the box, parts as filled polygons (each its own outline), their
targets as dashed outlines (drawn once, with the box), robots as red discs with a heading
tick, goals as yellow circles, a time / phase / re-plans label. Kinematic runs (Fig. 3.5):
robots as unicycle triangles (or points), goals as small rings, obstacles, optional trails
of selected robots, and a panel with the mean-distance error so far (semilogy).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal, cast

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import (
    EllipseCollection,
    LineCollection,
    PathCollection,
    PolyCollection,
)
from matplotlib.figure import Figure
from matplotlib.patches import Circle, PathPatch, Rectangle
from matplotlib.path import Path

from ..core import registry
from .frames import RunView
from .label import GlyphLabel

__all__ = ["Glyph", "Scene"]

Glyph = Literal["auto", "unicycle", "point"]
Rect = tuple[float, float, float, float]
"""An axes rectangle ``(left, bottom, width, height)`` as fractions of the figure."""

ROBOT_RED = "#e31a1c"
GOAL_YELLOW = "#ffd92f"
PART_FILL = "#4f7cac"
TARGET_EDGE = "#2b8c3e"


def _place(outlines: Sequence[np.ndarray] | np.ndarray, poses: np.ndarray
           ) -> Sequence[np.ndarray]:
    """Each part's outline placed at its pose ``[x, y, angle]``: world polygons.

    ``outlines`` is one (k, v, 2) array when every part has v vertices (one vectorised
    placement per frame, as for a swarm of equal parts), else a list of (v_i, 2).
    """
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    if isinstance(outlines, np.ndarray):
        return _shapes(_rotate(outlines, poses))
    return [_rotate(np.asarray(o, dtype=float), p[None])[0]
            for o, p in zip(outlines, poses, strict=True)]


def _rotate(verts: np.ndarray, pose: np.ndarray) -> np.ndarray:
    """Body-frame ``verts`` placed at poses (k, 3) ``[x, y, angle]`` -> (k, m, 2): one
    outline (m, 2) at every pose, or (k, m, 2), outline i at pose i."""
    c, s = np.cos(pose[:, 2])[:, None], np.sin(pose[:, 2])[:, None]
    vx, vy = verts[..., 0], verts[..., 1]
    return np.stack([pose[:, :1] + c * vx - s * vy, pose[:, 1:2] + s * vx + c * vy], axis=-1)


def _shapes(polygons: np.ndarray) -> Sequence[np.ndarray]:
    """(k, m, 2) polygons or segments, as the collections take them.

    Matplotlib's stubs ask for a sequence of arrays, but its collections take the 3-D array
    as it is (a fast path); splitting it into k arrays per frame would only cost time.
    """
    return cast(Sequence[np.ndarray], polygons)


def _stack(size: tuple[int, int], bounds: Sequence[float], panel: bool) -> tuple[Rect, Rect | None]:
    """Figure rects (fractions) of the main axes and, below it, the error panel.

    The main axes keep the data's aspect at full width when they fit; the panel takes
    what is left under them, between 18 % and 30 % of the height.
    """
    w, h = size
    top, left, width = 40.0, 0.03 * w, 0.94 * w
    if not panel:
        return (0.03, 0.03, 0.94, (h - top - 0.03 * h) / h), None
    aspect = (bounds[3] - bounds[1]) / max(bounds[2] - bounds[0], 1e-9)
    foot, gap = 48.0, 18.0  # room for the panel's x label, space between the two
    main_h = min(width * aspect, h - top - foot - gap - 0.18 * h)
    panel_h = min(h - top - foot - gap - main_h, 0.30 * h)
    spare = h - top - foot - gap - main_h - panel_h
    main_y = h - top - spare / 2 - main_h
    panel_y = main_y - gap - panel_h
    px = 70.0
    return ((left / w, main_y / h, width / w, main_h / h),
            (px / w, panel_y / h, (w - px - 0.03 * w) / w, panel_h / h))


def _log_ticks(ax, values: np.ndarray) -> None:
    """Readable log-axis labels, also when the curve spans less than a decade."""
    from matplotlib.ticker import FixedLocator, FormatStrFormatter, NullFormatter

    finite = values[np.isfinite(values)]
    ax.yaxis.set_minor_formatter(NullFormatter())
    if len(finite) and finite.max() / finite.min() < 10.0:
        ticks = np.geomspace(finite.min(), finite.max(), 3)
        ax.yaxis.set_major_locator(FixedLocator(ticks.tolist()))
        ax.yaxis.set_major_formatter(FormatStrFormatter("%.3g"))


def _compound(polygons: np.ndarray) -> Path:
    """(k, m, 2) polygons as ONE closed compound path: one Agg call draws them all.

    A collection of k paths costs matplotlib a few ms of Python per draw at k ~ 100; a
    single ``PathPatch`` costs one ``draw_path``.
    """
    k, m, _ = polygons.shape
    verts = np.concatenate([polygons, polygons[:, :1]], axis=1).reshape(-1, 2)
    codes = np.full((k, m + 1), Path.LINETO, dtype=Path.code_type)
    codes[:, 0], codes[:, -1] = Path.MOVETO, Path.CLOSEPOLY
    return Path(verts, codes.ravel())


class Scene:
    """The figure of one run, ready to draw any of its pose samples.

    Parameters
    ----------
    view : the run (see :class:`~assembly_sim.render.frames.RunView`).
    size : (width, height) of a frame [pixels].
    trails : robot indices whose path so far is drawn (kinematic runs).
    glyph : robots as ``"unicycle"`` triangles or ``"point"`` dots (kinematic runs);
        ``"auto"`` uses triangles up to 300 robots.
    animated : blit on a cached background (True) or leave every artist to a full draw.
    """

    def __init__(
        self,
        view: RunView,
        size: tuple[int, int] = (640, 640),
        *,
        trails: Sequence[int] = (),
        glyph: Glyph = "auto",
        animated: bool = True,
    ) -> None:
        self.view, self.size, self.animated = view, size, animated
        dpi = 100
        self.fig = Figure(figsize=(size[0] / dpi, size[1] / dpi), dpi=dpi, facecolor="white")
        self.canvas = FigureCanvasAgg(self.fig)
        self.trails = [int(i) for i in trails]
        n = view.x.shape[1]
        bad = [i for i in self.trails if not -n <= i < n]
        if bad:
            from ..config.schema import ScenarioError

            raise ScenarioError(f"--trails {bad[0]}: the run has robots 0..{n - 1}")
        self._moving: list = []
        if view.physics:
            self._build_physics()
        else:
            if glyph == "auto":
                glyph = "unicycle" if n <= 300 else "point"
            self._build_kinematic(glyph)
        for artist in self._moving:
            artist.set_animated(animated)
        if self.canvas.get_width_height() != tuple(size):
            raise ValueError(f"canvas is {self.canvas.get_width_height()}, expected {size}")
        self._background = None
        if animated:
            self.canvas.draw()
            self._background = self.canvas.copy_from_bbox(self.fig.bbox)

    # -- building ---------------------------------------------------------------------

    def _main_axes(self, rect: Rect, bounds: Sequence[float]):
        ax = self.fig.add_axes(rect)
        ax.set_xlim(bounds[0], bounds[2])
        ax.set_ylim(bounds[1], bounds[3])
        ax.set_aspect("equal", adjustable="box")
        ax.set_xticks([])
        ax.set_yticks([])
        return ax

    def _label(self) -> GlyphLabel:
        w, h = self.size
        label = GlyphLabel((0.03 * w, h - 22.0), fontsize=11, dpi=self.fig.dpi)
        # The run's name sits right of the label; when the longest label would reach it
        # (a long name, re-plans counted), it moves to the bottom right corner.
        longest = len(self._label_text(self.view.samples - 1)) + 6  # digits still to come
        name_width = 0.62 * 11 * self.fig.dpi / 72.0 * len(self.view.name)
        top = 0.03 * w + longest * label.advance + name_width <= 0.97 * w
        self.fig.text(0.97, 1.0 - 22.0 / h if top else 5.0 / h, self.view.name, ha="right",
                      va="baseline", fontsize=11 if top else 9)
        self.fig.add_artist(label)
        self._moving.append(label)
        return label

    def _build_physics(self) -> None:
        view, world = self.view, self.view.world
        assert world is not None and view.parts is not None
        xmin, ymin, xmax, ymax = world.box
        pad = 0.03 * max(xmax - xmin, ymax - ymin)
        bounds = (xmin - pad, ymin - pad, xmax + pad, ymax + pad)
        ax = self.ax = self._main_axes((0.03, 0.03, 0.94, 0.90), bounds)
        ax.set_axis_off()
        ax.add_patch(Rectangle((xmin, ymin), xmax - xmin, ymax - ymin, facecolor="#f7f7f2",
                               edgecolor="black", linewidth=2.0, zorder=0))
        k = view.parts.shape[1]
        outlines = [world.outline(i) for i in range(k)]
        self._outlines: list[np.ndarray] | np.ndarray = outlines
        if len({len(o) for o in outlines}) <= 1:
            self._outlines = np.array(outlines, dtype=float).reshape(k, -1, 2)
        targets = [(outlines[i], t) for i, t in enumerate(world.targets[:k]) if t is not None]
        # Targets do not move, but they are drawn over the parts (a part that misses
        # its target shows it), so they are redrawn with the moving artists.
        self.targets = PolyCollection(
            _place([o for o, _ in targets], np.array([t for _, t in targets])) if targets
            else [], facecolors="none", edgecolors=TARGET_EDGE, linewidths=1.2,
            linestyles="--")
        d = 2 * world.robot_radius
        n = view.x.shape[1]
        g = 1.5 * d  # goals a little larger: a robot on its goal keeps a yellow ring
        self.goal_discs = EllipseCollection(
            np.full(n, g), np.full(n, g), np.zeros(n), units="xy", offsets=np.zeros((n, 2)),
            offset_transform=ax.transData, facecolors=GOAL_YELLOW, edgecolors="#b8860b",
            linewidths=0.8)
        self.parts = PolyCollection(_place(self._outlines, view.parts[0]),
                                    facecolors=PART_FILL, edgecolors="#1f3b5a", linewidths=1.0)
        self.robot_discs = EllipseCollection(
            np.full(n, d), np.full(n, d), np.zeros(n), units="xy", offsets=np.zeros((n, 2)),
            offset_transform=ax.transData, facecolors=ROBOT_RED, edgecolors="#7f0000",
            linewidths=0.6)
        self.ticks = LineCollection(_shapes(np.zeros((n, 2, 2))), colors="black", linewidths=1.2)
        for artist in (self.goal_discs, self.parts, self.targets, self.robot_discs, self.ticks):
            ax.add_collection(artist, autolim=False)
        self._moving += [self.goal_discs, self.parts, self.targets, self.robot_discs,
                         self.ticks]
        self.text = self._label()

    def _build_kinematic(self, glyph: str) -> None:
        view = self.view
        xs = [view.x, view.goal_x, view.obstacles[:, 0] - view.obstacles[:, 2],
              view.obstacles[:, 0] + view.obstacles[:, 2]]
        ys = [view.y, view.goal_y, view.obstacles[:, 1] - view.obstacles[:, 2],
              view.obstacles[:, 1] + view.obstacles[:, 2]]
        allx = np.concatenate([np.ravel(a) for a in xs])
        ally = np.concatenate([np.ravel(a) for a in ys])
        allx, ally = allx[np.isfinite(allx)], ally[np.isfinite(ally)]
        pad = 0.04 * max(np.ptp(allx), np.ptp(ally), 1e-9)
        bounds = (allx.min() - pad, ally.min() - pad, allx.max() + pad, ally.max() + pad)
        has_panel = len(view.error) > 1
        main, panel = _stack(self.size, bounds, has_panel)
        ax = self.ax = self._main_axes(main, bounds)
        for ox, oy, r in view.obstacles:
            ax.add_patch(Circle((ox, oy), r, facecolor="#9e9e9e", edgecolor="#424242", zorder=0))
        n = view.x.shape[1]
        span = max(bounds[2] - bounds[0], bounds[3] - bounds[1], 1e-9)
        a = np.linspace(0, 2 * np.pi, 12, endpoint=False)
        self._ring = 0.005 * span * np.column_stack([np.cos(a), np.sin(a)])
        self.goal_rings = PathPatch(_compound(np.zeros((n, 12, 2))), facecolor="none",
                                    edgecolor="#7f7f7f", linewidth=0.7)
        ax.add_patch(self.goal_rings)
        self.trail_lines = LineCollection([], colors="#1f77b4", linewidths=1.0)
        ax.add_collection(self.trail_lines, autolim=False)
        # Triangles are one compound path; points are a scatter whose offsets move.
        self.robot_glyphs: PathPatch | PathCollection
        if glyph == "unicycle":
            L = 0.009 * span
            self._triangle = np.array([[L, 0.0], [-0.6 * L, 0.45 * L], [-0.6 * L, -0.45 * L]])
            self.robot_glyphs = PathPatch(_compound(np.zeros((n, 3, 2))), facecolor=ROBOT_RED,
                                          edgecolor="none", linewidth=0)
            ax.add_patch(self.robot_glyphs)
        else:
            self.robot_glyphs = ax.scatter(np.zeros(n), np.zeros(n), s=9, c=ROBOT_RED,
                                           linewidths=0)
        self._moving += [self.goal_rings, self.trail_lines, self.robot_glyphs]
        self.text = self._label()
        if panel is not None:
            self._build_panel(panel)

    def _build_panel(self, rect: Rect) -> None:
        view = self.view
        self.panel = panel = self.fig.add_axes(rect)
        err = np.where(view.error > 0, view.error, np.nan)
        panel.semilogy(view.error_step, err, color="#cccccc", linewidth=1.0)
        panel.set_xlim(0, max(float(view.error_step[-1]), 1.0))
        spec = registry.ENGINES.get(view.engine)  # what one error sample is, per engine
        unit = spec.time_axis if spec is not None else "control step"
        panel.set_xlabel(unit, fontsize=9)
        panel.set_ylabel("mean distance", fontsize=9)
        panel.tick_params(labelsize=8)
        (self.curve,) = panel.semilogy([], [], color="#1f77b4", linewidth=1.5)
        (self.dot,) = panel.semilogy([], [], "o", color="#1f77b4", markersize=4)
        _log_ticks(panel, err)
        self._err = err
        self._moving += [self.curve, self.dot]

    # -- per frame --------------------------------------------------------------------

    def _label_text(self, i: int) -> str:
        view = self.view
        parts = [f"step {view.pose_step[i]:>{len(str(view.steps))}d}/{view.steps}"]
        if view.time is not None:
            width = len(f"{np.nanmax(view.time):.1f}")
            parts.append(f"t = {view.time[i]:{width}.1f} s")
        if view.phase is not None:
            parts.append(f"phase {view.phase[i]}")
        if view.replans is not None:
            parts.append(f"re-plans {view.replans[i]}")
        return "   ".join(parts)

    def update(self, i: int) -> None:
        """Move every animated artist to pose sample ``i`` (no drawing)."""
        view = self.view
        xy = np.column_stack([view.x[i], view.y[i]])
        goals = np.column_stack([view.goal_x[i], view.goal_y[i]])
        self.text.set_text(self._label_text(i))
        if view.physics:
            self.goal_discs.set_offsets(goals)
            assert view.world is not None and view.parts is not None
            self.robot_discs.set_offsets(xy)
            r = view.world.robot_radius
            tip = xy + r * np.column_stack([np.cos(view.theta[i]), np.sin(view.theta[i])])
            self.ticks.set_segments(_shapes(np.stack([xy, tip], axis=1)))
            self.parts.set_verts(_place(self._outlines, view.parts[i]))
            return
        self.goal_rings.set_path(_compound(goals[:, None, :] + self._ring[None]))
        if isinstance(self.robot_glyphs, PathPatch):
            pose = np.column_stack([xy, view.theta[i]])
            self.robot_glyphs.set_path(_compound(_rotate(self._triangle, pose)))
        else:
            self.robot_glyphs.set_offsets(xy)
        if self.trails:
            upto = slice(0, i + 1)
            self.trail_lines.set_segments(
                [np.column_stack([view.x[upto, j], view.y[upto, j]]) for j in self.trails])
        if hasattr(self, "curve"):
            k = int(np.searchsorted(view.error_step, view.pose_step[i], side="right"))
            self.curve.set_data(view.error_step[:k], self._err[:k])
            self.dot.set_data(view.error_step[k - 1:k], self._err[k - 1:k])

    def frame(self, i: int) -> memoryview:
        """Pose sample ``i`` drawn; the canvas' (height, width, 4) RGBA buffer (no copy)."""
        self.update(i)
        if not self.animated:
            self.canvas.draw()
            return self.canvas.buffer_rgba()
        self.canvas.restore_region(self._background)
        for artist in self._moving:
            self.fig.draw_artist(artist)
        return self.canvas.buffer_rgba()

    def to_pixels(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Data coordinates -> (column, row) of a frame's pixel array (row 0 at the top)."""
        disp = self.ax.transData.transform(np.column_stack([np.ravel(x), np.ravel(y)]))
        return disp[:, 0], self.size[1] - disp[:, 1]
