"""The render side of the command line: ``run --video``, ``render DIR`` and ``plot DIR``.

``assembly_sim.cli`` stays a thin dispatcher; the options and glue live here. Importing
this module does not import matplotlib (only rendering does).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..config.schema import ScenarioError
from .frames import default_stride
from .output import output_kind, parse_size, validate_fps

if TYPE_CHECKING:
    from tqdm import tqdm

    from .scene import Glyph

__all__ = ["RenderOptions", "add_render_args", "add_render_commands", "prepare_scenario",
           "render_outputs", "scenario_extras"]


@dataclass(frozen=True)
class RenderOptions:
    """What to render, checked: see :func:`add_render_args` for the meaning of each."""

    video: str | None
    still: str | None
    frame: int
    fps: float
    stride: int | None
    size: tuple[int, int]
    trails: tuple[int, ...]
    glyph: Glyph

    @property
    def wanted(self) -> bool:
        return self.video is not None or self.still is not None

    @classmethod
    def from_args(cls, args: argparse.Namespace) -> RenderOptions:
        """Check every render option before any work; bad input is a ScenarioError."""
        try:
            fps = float(args.fps)
        except ValueError:
            raise ScenarioError(
                f"--fps {args.fps}: expected a number of frames per second") from None
        if args.stride is not None and args.stride < 1:
            raise ScenarioError(f"--stride {args.stride}: expected a whole number >= 1")
        try:
            trails = tuple(int(t) for t in args.trails.split(",") if t.strip())
        except ValueError:
            raise ScenarioError(
                f"--trails {args.trails}: expected robot indices, e.g. 0,7,42") from None
        options = cls(video=args.video, still=args.still, frame=args.frame,
                      fps=validate_fps(fps), stride=args.stride, size=parse_size(args.size),
                      trails=trails, glyph=args.glyph)
        if options.video is not None:
            output_kind(options.video)
        if options.still is not None and Path(options.still).suffix.lower() != ".png":
            raise ScenarioError(f"--still {options.still}: a still is a PNG; end it in .png")
        return options


def add_render_args(p: argparse.ArgumentParser) -> None:
    """The options shared by ``run`` and ``render``."""
    g = p.add_argument_group("rendering (matplotlib; only when --video or --still is given)")
    g.add_argument("--video", metavar="FILE",
                   help="write a video: NAME.mp4 (H.264), NAME.gif, or FOLDER/ of PNG frames")
    g.add_argument("--still", metavar="FILE.png", help="write one frame (see --frame) as PNG")
    g.add_argument("--frame", type=int, default=-1,
                   help="pose sample drawn by --still; negative counts from the end (-1)")
    g.add_argument("--fps", default="30", help="frames per second of the video (30)")
    g.add_argument("--stride", type=int, metavar="K",
                   help="control steps per frame (run: about 20 s of video; render: every "
                        "recorded sample)")
    g.add_argument("--size", default="640x640", metavar="WxH",
                   help="frame size in pixels, even numbers (640x640)")
    g.add_argument("--trails", default="", metavar="I,J,...",
                   help="draw the path so far of these robots (kinematic runs)")
    g.add_argument("--glyph", choices=("auto", "unicycle", "point"), default="auto",
                   help="robots as unicycle triangles or points (kinematic runs)")


def prepare_scenario(scenario: Any, options: RenderOptions) -> tuple[Any, RenderOptions]:
    """Make the run record the poses a video needs (``record.poses_every``).

    The stride defaults to about 20 s of video at ``fps``; a ``poses_every`` already set
    is kept when the stride is a multiple of it.
    """
    if options.video is None:
        return scenario, options
    stride = options.stride or default_stride(scenario.steps, options.fps)
    every = scenario.record.poses_every
    if not every or stride % every:
        scenario = replace(scenario, record=replace(scenario.record, poses_every=stride))
    return scenario, replace(options, stride=stride)


def scenario_extras(summary: dict[str, Any], scenario: Any) -> dict[str, Any]:
    """``summary`` plus what the drawing needs from ``scenario`` if the run left it out.

    Today that is ``obstacles`` (``[[obstacles]]`` x, y, radius).
    """
    obstacles = getattr(scenario, "obstacles", ())
    if "obstacles" in summary or not obstacles:
        return summary
    rows = [{"x": o.x, "y": o.y, "radius": o.radius} for o in obstacles]
    return {**summary, "obstacles": rows}


class _Bar:
    """A tqdm bar of frames on a TTY only, made at the first frame (when the total is known)."""

    def __init__(self, quiet: bool, desc: str) -> None:
        self.enabled = not quiet and sys.stderr.isatty()
        self.desc = desc
        self.bar: tqdm | None = None

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled:
            return
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc=self.desc, unit="frame", file=sys.stderr,
                            leave=False)
        self.bar.update(done - self.bar.n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def render_outputs(summary: dict[str, Any], history: dict[str, Any], options: RenderOptions,
                   *, quiet: bool = False) -> list[Path]:
    """Write the video and / or still that ``options`` ask for; returns the paths."""
    from . import render_still, render_video

    written = []
    if options.video is not None:
        bar = _Bar(quiet, f"render {Path(options.video).name}")
        try:
            written.append(render_video(
                summary, history, options.video, fps=options.fps, stride=options.stride,
                size=options.size, trails=options.trails, glyph=options.glyph,
                progress=bar))
        finally:
            bar.close()
    if options.still is not None:
        written.append(render_still(summary, history, options.still, frame=options.frame,
                                    size=options.size, trails=options.trails,
                                    glyph=options.glyph))
    if not quiet:
        for path in written:
            print(f"wrote {path}{'/' if path.is_dir() else ''}")
    return written


def cmd_render(args: argparse.Namespace) -> int:
    from ..storage import read_history, read_summary

    options = RenderOptions.from_args(args)
    if not options.wanted:
        raise ScenarioError("render: nothing to do; give --video FILE and/or --still FILE.png")
    if not Path(args.run_dir).is_dir():
        raise ScenarioError(f"{args.run_dir}: no such run directory")
    render_outputs(read_summary(args.run_dir), read_history(args.run_dir), options,
                   quiet=args.quiet)
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    from ..storage import read_history, read_summary
    from . import plot_errors

    if not Path(args.run_dir).is_dir():
        raise ScenarioError(f"{args.run_dir}: no such run directory")
    out = Path(args.out) if args.out else Path(args.run_dir) / "errors.png"
    path = plot_errors(read_summary(args.run_dir), read_history(args.run_dir), out)
    if not args.quiet:
        print(f"wrote {path}")
    return 0


def add_render_commands(sub: Any) -> None:
    """Add ``render`` and ``plot`` to the CLI's subparsers."""
    p = sub.add_parser("render", help="render a saved run to a video and / or a still PNG")
    p.add_argument("run_dir", metavar="DIR", help="a run directory (summary.json, history.npz)")
    add_render_args(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar, no 'wrote' line")
    p.set_defaults(func=cmd_render)

    p = sub.add_parser("plot", help="plot a saved run's error curves (semilogy) to PNG")
    p.add_argument("run_dir", metavar="DIR", help="a run directory (summary.json, history.npz)")
    p.add_argument("--out", metavar="FILE.png", help="where the plot goes (DIR/errors.png)")
    p.add_argument("--quiet", action="store_true", help="no 'wrote' line")
    p.set_defaults(func=cmd_plot)
