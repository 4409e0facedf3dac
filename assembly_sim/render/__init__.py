"""Render runs to video, stills and plots (matplotlib Agg; nothing in the simulation imports it).

Every function takes a run as ``(summary, history)``: the two fields of a live
``Result``, or ``read_summary(dir)`` / ``read_history(dir)`` of a saved run.

>>> from assembly_sim import load, run                                  # doctest: +SKIP
>>> result = run(load("scenarios/thesis/robotics_to_illinois.toml"))   # doctest: +SKIP
>>> render_video(result.summary, result.history, "out.mp4")            # doctest: +SKIP

The output kind follows the file name (:func:`output_kind`): ``.mp4``, ``.gif`` or a
folder name ending in ``/`` for PNG frames. This package imports matplotlib only when a
function here is called, so ``from assembly_sim.render import output_kind`` stays light.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..config.schema import ScenarioError
from .frames import RunView, default_stride, select_frames
from .output import FrameWriter, atomic_dir, output_kind, parse_size, shareable, validate_fps

if TYPE_CHECKING:  # the scene module imports matplotlib
    from .scene import Glyph

__all__ = [
    "RunView",
    "default_stride",
    "output_kind",
    "parse_size",
    "plot_errors",
    "render_still",
    "render_video",
    "select_frames",
    "validate_fps",
]

#: called as ``progress(frames_done, frames_total)`` after every frame
Progress = Callable[[int, int], None]


def render_video(
    summary: Mapping[str, Any],
    history: Mapping[str, Any],
    path: str | Path,
    *,
    fps: float = 30.0,
    stride: int | None = None,
    size: tuple[int, int] = (640, 640),
    trails: Sequence[int] = (),
    glyph: Glyph = "auto",
    progress: Progress | None = None,
) -> Path:
    """Render a run's pose samples to ``path`` (.mp4, .gif, or ``folder/`` of PNGs).

    Parameters
    ----------
    summary, history : the run.
    path : the output; its name picks the kind (see :func:`output_kind`).
    fps : frames per second of the clip, in (0, 240].
    stride : control steps per frame; ``None`` draws every recorded pose sample. It must
        be a multiple of the spacing the run recorded poses at.
    size : (width, height) of a frame [pixels], even numbers.
    trails : indices of robots whose path so far is drawn (kinematic runs).
    glyph : ``"auto"``, ``"unicycle"`` or ``"point"`` (kinematic runs).
    progress : optional callback ``progress(done, total)``.

    Returns
    -------
    The path written. Nothing exists under it until the last frame is encoded.
    """
    from .scene import Scene

    kind = output_kind(path)
    fps = validate_fps(fps)
    view = RunView.from_run(summary, history)
    if view.samples <= 2 and view.steps > 1:
        raise ScenarioError(
            "this run recorded only its first and last poses; re-run it with --video "
            "(or --set record.poses_every=K) so its history holds the frames"
        )
    frames = select_frames(view, stride)
    scene = Scene(view, size, trails=trails, glyph=glyph)
    target = Path(str(path).rstrip("/")) if kind == "png-dir" else Path(path)
    if kind == "png-dir":
        context = atomic_dir(target)
    else:
        from ..storage import atomic_path

        target.parent.mkdir(parents=True, exist_ok=True)
        context = atomic_path(target, "." + kind)
    with context as tmp, FrameWriter(kind, tmp, size, fps) as writer:
        for done, i in enumerate(frames, start=1):
            writer.write(scene.frame(int(i)))
            if progress is not None:
                progress(done, len(frames))
        writer.close()
        shareable(tmp)
    return target


def render_still(
    summary: Mapping[str, Any],
    history: Mapping[str, Any],
    path: str | Path,
    *,
    frame: int = -1,
    size: tuple[int, int] = (640, 640),
    trails: Sequence[int] = (),
    glyph: Glyph = "auto",
) -> Path:
    """Render one pose sample (``frame``, negative counts from the end) to a PNG."""
    from matplotlib.image import imsave

    from ..storage import atomic_path
    from .scene import Scene

    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ScenarioError(f"--still {path}: a still is a PNG; use a name ending in .png")
    view = RunView.from_run(summary, history)
    if not -view.samples <= frame < view.samples:
        raise ScenarioError(
            f"--frame {frame}: the run has {view.samples} pose samples "
            f"({-view.samples}..{view.samples - 1})"
        )
    scene = Scene(view, size, trails=trails, glyph=glyph)
    import numpy as np

    pixels = np.asarray(scene.frame(frame % view.samples))
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path, ".png") as tmp:
        imsave(tmp, pixels, format="png")
    return path


def plot_errors(summary: Mapping[str, Any], history: Mapping[str, Any], path: str | Path):
    """Draw the run's error curves (semilogy) to a PNG; see :mod:`.plot`."""
    from .plot import plot_errors as _plot

    return _plot(summary, history, path)
