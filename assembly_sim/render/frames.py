"""What a renderer reads from a run, checked once: :class:`RunView` and frame selection.

A run is ``(summary, history)``: the ``Result`` of a live run, or ``summary.json`` and
``history.npz`` of a saved one. Only numpy is imported here (the CLI uses it before a
run starts).

History keys read (S pose samples, n robots, k parts):

- ``pose_step`` (S,) control step of each sample; ``x``, ``y``, ``theta``, ``goal_x``,
  ``goal_y`` (S, n) [length, rad];
- ``error_step``, ``mean_distance`` (E,) the error curve;
- optional ``parts`` (S, k, 3) part ``[x, y, angle]`` (physics runs), ``time`` (S,)
  simulated seconds (or ``pose_time``, continuous runs), ``phase`` (S,) goal-plan
  phase index and ``replans`` (S,) the closed-loop supervisor's re-plans so far, shown
  in the label.

Summary keys read: ``scenario``, ``engine``, ``steps``, optional ``obstacles``
(a list of ``{"x", "y", "radius"}`` or ``[x, y, radius]``) and, for physics runs,
``world`` = ``{"box": [xmin, ymin, xmax, ymax], "robot_radius": r,
"part_vertices": [[x, y], ...]}`` (``"diamond"`` is accepted for ``part_vertices``),
optionally with ``"parts_vertices"`` (one outline per part, when parts differ) and
``"targets"`` (one ``[x, y, angle]`` or null per part: drawn as outlines).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config.schema import ScenarioError

__all__ = ["RunView", "World", "default_stride", "select_frames"]

_POSE_KEYS = ("pose_step", "x", "y", "theta", "goal_x", "goal_y")


@dataclass(frozen=True)
class World:
    """The physics box, robot radius and part outlines (body frame), from ``summary["world"]``.

    ``outlines`` holds one (v_i, 2) outline per part when the summary lists them (else
    every part is ``part_vertices``); ``targets`` one ``[x, y, angle]`` (3,) or None per
    part.
    """

    box: tuple[float, float, float, float]
    robot_radius: float
    part_vertices: np.ndarray
    outlines: tuple[np.ndarray, ...] | None = None
    targets: tuple[np.ndarray | None, ...] = ()

    def outline(self, i: int) -> np.ndarray:
        """Part i's outline in its frame."""
        if self.outlines is not None and i < len(self.outlines):
            return self.outlines[i]
        return self.part_vertices


@dataclass(frozen=True)
class RunView:
    """The arrays of one run that rendering needs, validated (see the module docstring)."""

    name: str
    engine: str
    steps: int
    pose_step: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    goal_x: np.ndarray
    goal_y: np.ndarray
    error_step: np.ndarray
    error: np.ndarray
    obstacles: np.ndarray
    parts: np.ndarray | None
    world: World | None
    time: np.ndarray | None
    phase: np.ndarray | None
    replans: np.ndarray | None = None

    @property
    def physics(self) -> bool:
        """True for a run of the pymunk world (box, parts, disc robots)."""
        return self.world is not None

    @property
    def samples(self) -> int:
        return len(self.pose_step)

    @classmethod
    def from_run(cls, summary: Mapping[str, Any], history: Mapping[str, Any]) -> RunView:
        """Check and collect what rendering reads; a missing piece is a ScenarioError."""
        missing = [key for key in _POSE_KEYS if key not in history]
        if missing:
            raise ScenarioError(f"history has no {', '.join(missing)}; not a run history")
        arrays = {key: np.asarray(history[key], dtype=float) for key in _POSE_KEYS[1:]}
        pose_step = np.asarray(history["pose_step"], dtype=int)
        shape = (len(pose_step), arrays["x"].shape[-1] if arrays["x"].ndim == 2 else -1)
        bad = [key for key, value in arrays.items() if value.shape != shape]
        if len(pose_step) < 1 or shape[1] < 1 or bad:
            raise ScenarioError(
                f"history poses do not match pose_step {len(pose_step)} samples: {bad}"
            )
        error = history.get("mean_distance", summary.get("error", {}).get("mean_distance"))
        error_step = history.get("error_step", summary.get("error", {}).get("step"))
        parts = history.get("parts")
        world = _world(summary.get("world")) if parts is not None or "world" in summary else None
        if world is not None and parts is None:
            raise ScenarioError("summary has a world block but history has no 'parts'")
        if parts is not None:
            parts = np.asarray(parts, dtype=float)
            if parts.ndim != 3 or parts.shape[0] != len(pose_step) or parts.shape[2] != 3:
                raise ScenarioError(f"history 'parts' has shape {parts.shape}; expected (S, k, 3)")
        optional = {key: history.get(key) for key in ("time", "phase", "replans")}
        if optional["time"] is None:  # the continuous engine's sample times
            optional["time"] = history.get("pose_time")
        return cls(
            name=str(summary.get("scenario", "run")),
            engine=str(summary.get("engine", "")),
            steps=int(summary.get("steps", pose_step[-1])),
            pose_step=pose_step,
            error_step=np.asarray(error_step if error_step is not None else [], dtype=float),
            error=np.asarray(error if error is not None else [], dtype=float),
            obstacles=_obstacles(summary.get("obstacles", ())),
            parts=parts,
            world=world,
            time=None if optional["time"] is None else np.asarray(optional["time"], float),
            phase=None if optional["phase"] is None else np.asarray(optional["phase"], int),
            replans=None if optional["replans"] is None else
            np.asarray(optional["replans"], int),
            **arrays,
        )

    def recorded_every(self) -> int:
        """The smallest spacing of the pose samples [control steps] (0 for one sample)."""
        gaps = np.diff(self.pose_step)
        return int(gaps.min()) if len(gaps) else 0


def _world(block: Any) -> World:
    if not isinstance(block, Mapping):
        raise ScenarioError("history has 'parts' but the summary has no 'world' block")
    try:
        box = tuple(float(v) for v in block["box"])
        radius = float(block["robot_radius"])
        verts = np.asarray(block.get("part_vertices", block.get("diamond")), dtype=float)
    except (KeyError, TypeError, ValueError) as err:
        raise ScenarioError(f"summary 'world' block is incomplete or malformed ({err})") from None
    if len(box) != 4 or verts.ndim != 2 or verts.shape[1] != 2 or len(verts) < 3:
        raise ScenarioError("summary 'world': expected box [4] and part_vertices [[x, y], ...]")
    outlines = None
    if block.get("parts_vertices") is not None:
        try:
            outlines = tuple(np.asarray(o, dtype=float) for o in block["parts_vertices"])
        except (TypeError, ValueError) as err:
            raise ScenarioError(f"summary 'world': parts_vertices is malformed ({err})") from None
        if any(o.ndim != 2 or o.shape[1] != 2 or len(o) < 3 for o in outlines):
            raise ScenarioError("summary 'world': parts_vertices: expected one [[x, y], ...] "
                                "outline per part")
    targets: list[np.ndarray | None] = []
    for t in block.get("targets") or ():
        try:
            pose = None if t is None else np.asarray(t, dtype=float)
        except (TypeError, ValueError):
            pose = np.zeros(0)
        if pose is not None and (pose.shape != (3,) or not np.isfinite(pose).all()):
            raise ScenarioError("summary 'world': targets: expected [x, y, angle] or null per "
                                "part")
        targets.append(pose)
    x0, y0, x1, y1 = box
    return World(box=(x0, y0, x1, y1), robot_radius=radius, part_vertices=verts,
                 outlines=outlines, targets=tuple(targets))


def _obstacles(items: Any) -> np.ndarray:
    rows = []
    for item in items or ():
        if isinstance(item, Mapping):
            rows.append((item["x"], item["y"], item["radius"]))
        else:
            rows.append(tuple(item)[:3])
    return np.asarray(rows, dtype=float).reshape(-1, 3)


def default_stride(steps: int, fps: float, seconds: float = 20.0) -> int:
    """Control steps per frame so a whole run lasts about ``seconds`` at ``fps``.

    >>> default_stride(2600, 30.0), default_stride(100, 30.0)
    (5, 1)
    """
    return max(1, math.ceil(steps / (fps * seconds)))


def select_frames(view: RunView, stride: int | None = None) -> np.ndarray:
    """Indices of the pose samples to draw: every ``stride`` control steps and the last.

    ``None`` draws every recorded sample. A stride the history cannot serve (poses were
    recorded more sparsely) is a :class:`ScenarioError`: rendering never re-simulates.
    """
    if stride is None:
        return np.arange(view.samples)
    if stride < 1:
        raise ScenarioError(f"--stride {stride}: expected a whole number >= 1")
    last = int(view.pose_step[-1])
    targets = np.arange(0, last + 1, stride)
    if targets[-1] != last:
        targets = np.append(targets, last)
    idx = np.minimum(np.searchsorted(view.pose_step, targets), view.samples - 1)
    if not np.array_equal(view.pose_step[idx], targets):
        every = view.recorded_every()
        raise ScenarioError(
            f"--stride {stride}: this run recorded poses every {every} control steps; use a "
            f"multiple of {every}, or re-run with --video (it records what the video needs)"
        )
    return idx
