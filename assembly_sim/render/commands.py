"""The render side of the command line: ``run --video``, ``render DIR`` and ``plot DIR``.

``assembly_sim.cli`` stays a thin dispatcher; the options and glue live here. Importing
this module does not import matplotlib (only rendering does).

``--frame N`` counts control steps (negative from the end: -1 is the last step); before
0.2 it counted pose samples (CHANGELOG). ``run --still`` records the step it draws, and
``--trails`` records the path it draws (``record.poses_every``); ``render`` of a saved
run says when the run did not record what is asked for. Rendering options given without
``--video`` / ``--still``, or to an engine they do not apply to, are one-line errors.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..config.schema import ScenarioError
from ..core.registry import check_options
from .frames import RunView, default_stride
from .output import output_kind, parse_size, validate_fps

if TYPE_CHECKING:
    from tqdm import tqdm

    from ..storage import Outputs
    from .scene import Glyph

__all__ = ["RenderOptions", "add_render_args", "add_render_commands", "prepare_scenario",
           "refuse_unused_render_options", "render_outputs", "sample_of_step",
           "scenario_extras"]

#: Each rendering option's default, and which output it applies to.
_DEFAULTS: dict[str, Any] = {"frame": -1, "fps": "30", "stride": None, "size": "640x640",
                             "trails": "", "glyph": "auto"}
_APPLIES = {"frame": "--still", "fps": "--video", "stride": "--video", "size": "--video/--still",
            "trails": "--video/--still", "glyph": "--video/--still"}


def refuse_unused_render_options(args: argparse.Namespace) -> None:
    """A rendering option given without the output it shapes is a one-line error."""
    wants = {"--video": args.video is not None, "--still": args.still is not None}
    wants["--video/--still"] = wants["--video"] or wants["--still"]
    for name, output in _APPLIES.items():
        if getattr(args, name, None) is not None and not wants[output]:
            raise ScenarioError(f"--{name} applies to {output}; give {output.split('/')[0]} "
                                f"FILE, or leave --{name} out")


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
        args = argparse.Namespace(**{**vars(args), **{
            key: value for key, value in _DEFAULTS.items() if getattr(args, key, None) is None}})
        try:
            fps = float(args.fps)
        except ValueError:
            raise ScenarioError(
                f"--fps {args.fps}: expected a number of frames per second") from None
        if args.stride is not None and args.stride < 1:
            raise ScenarioError(f"--stride {args.stride}: expected a whole number >= 1")
        try:
            trails = tuple(int(t) for t in args.trails.split(",") if t.strip())
            if any(t < 0 for t in trails):  # -1 would silently mean the last robot
                raise ValueError
        except ValueError:
            raise ScenarioError(
                f"--trails {args.trails}: expected robot indices >= 0, e.g. 0,7,42") from None
        options = cls(video=args.video, still=args.still, frame=args.frame,
                      fps=validate_fps(fps), stride=args.stride, size=parse_size(args.size),
                      trails=trails, glyph=args.glyph)
        if options.video is not None:
            output_kind(options.video)
        if options.still is not None and Path(options.still).suffix.lower() != ".png":
            raise ScenarioError(f"--still {options.still}: a still is a PNG; end it in .png")
        options.check_targets()
        return options

    def check_targets(self) -> None:
        """Each output can be written (its folder writable, a frames folder empty), checked
        before any run or rendering: a bad target costs nothing."""
        from ..storage import check_target

        if self.video is not None:
            folder = output_kind(self.video) == "png-dir"
            check_target(_video_target(self.video), "--video", folder=folder)
        if self.still is not None:
            check_target(self.still, "--still")


def _video_target(video: str) -> Path:
    """The path a ``--video`` name writes (a frames folder without its trailing /)."""
    return Path(video.rstrip("/")) if output_kind(video) == "png-dir" else Path(video)


def add_render_args(p: argparse.ArgumentParser) -> None:
    """The options shared by ``run`` and ``render``."""
    g = p.add_argument_group("rendering (matplotlib; only when --video or --still is given)")
    g.add_argument("--video", metavar="FILE",
                   help="write a video: NAME.mp4 (H.264), NAME.gif, or FOLDER/ of PNG frames")
    g.add_argument("--still", metavar="FILE.png", help="write one frame (see --frame) as PNG")
    g.add_argument("--frame", type=int, metavar="STEP",
                   help="control step drawn by --still; negative counts from the end (-1, "
                        "the last step)")
    g.add_argument("--fps", help="frames per second of the video (30)")
    g.add_argument("--stride", type=int, metavar="K",
                   help="control steps per frame (run: about 20 s of video; render: every "
                        "recorded sample)")
    g.add_argument("--size", metavar="WxH",
                   help="frame size in pixels, even numbers (640x640)")
    g.add_argument("--trails", metavar="I,J,...",
                   help="draw the path so far of these robots (kinematic runs; run records "
                        "the poses it needs)")
    g.add_argument("--glyph", choices=("auto", "unicycle", "point"),
                   help="robots as unicycle triangles or points (kinematic runs; auto)")


#: Pose samples a ``--still --trails`` run records at most (about; prime step counts get more).
TRAIL_SAMPLES = 2000


def still_step(frame: int, steps: int) -> int:
    """The control step ``--frame`` names (negative counts from the end: -1 is ``steps``).

    >>> still_step(-1, 100), still_step(0, 100), still_step(-101, 100)
    (100, 0, 0)
    """
    step = frame if frame >= 0 else steps + 1 + frame
    if not 0 <= step <= steps:
        raise ScenarioError(f"--frame {frame}: the run has control steps 0..{steps} "
                            f"(or -1..-{steps + 1} from the end)")
    return step


def _largest_divisor(n: int, limit: int) -> int:
    """The largest divisor of ``n`` (> 0) that is at most ``limit`` (>= 1)."""
    best = 1
    for d in range(1, math.isqrt(n) + 1):
        if n % d == 0:
            for c in (d, n // d):
                if c <= limit:
                    best = max(best, c)
    return best


def prepare_scenario(scenario: Any, options: RenderOptions) -> tuple[Any, RenderOptions]:
    """Make the run record the poses its outputs need (``record.poses_every``).

    A video needs a sample every ``stride`` control steps (default: about 20 s of video
    at ``fps``). A still needs the step it draws (``--frame``) and, with ``--trails``, the
    path up to it: about :data:`TRAIL_SAMPLES` samples. One spacing serves all of them
    (a common divisor); a ``poses_every`` already set is kept when it serves them.
    """
    steps = scenario.steps
    needs: list[int] = []  # every spacing the outputs need (each must divide poses_every')
    if options.video is not None:
        stride = options.stride or default_stride(steps, options.fps)
        options = replace(options, stride=stride)
        needs.append(stride)
    if options.still is not None:
        step = still_step(options.frame, steps)
        if options.trails:
            limit = max(1, math.ceil(steps / TRAIL_SAMPLES))
            needs.append(_largest_divisor(step, limit) if step else limit)
        elif step not in (0, steps):
            needs.append(step)
    if not needs:
        return scenario, options
    every = scenario.record.poses_every
    if every and all(n % every == 0 for n in needs):
        return scenario, options
    spacing = math.gcd(*needs)
    return replace(scenario, record=replace(scenario.record, poses_every=spacing)), options


def sample_of_step(view: RunView, step: int) -> int:
    """The index of the pose sample of control ``step`` in ``view``, or a one-line error."""
    hits = np.flatnonzero(view.pose_step == step)
    if not len(hits):
        every = view.recorded_every()
        raise ScenarioError(
            f"--frame: step {step} was not recorded (this run has poses every {every} "
            f"control steps and at its last step {int(view.pose_step[-1])}); pick a recorded "
            "step, or re-run with run --still FILE --frame STEP, which records it")
    return int(hits[0])


def refuse_straight_trails(view: RunView, trails: tuple[int, ...]) -> None:
    """Trails need the path: two samples steps apart would draw invented straight lines."""
    if trails and view.samples <= 2 and int(view.pose_step[-1] - view.pose_step[0]) > 1:
        raise ScenarioError(
            "--trails: this run recorded its poses only at the start and the end, so it has "
            "no paths to draw; re-run it with run --still FILE --trails ... (that records "
            "them) or --set record.poses_every=K")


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
                   *, quiet: bool = False, outputs: Outputs | None = None) -> list[Path]:
    """Write the video and / or still that ``options`` ask for; returns their paths.

    Both are rendered under temporary names and appear together, or (after an error or
    an interrupt) neither does. With ``outputs`` they are only staged there, to appear
    with the rest of that set when it is committed (``run`` adds the results), and
    nothing is printed.
    """
    from ..storage import Outputs
    from . import render_still, render_video

    stage = Outputs() if outputs is None else outputs
    written = []
    try:
        if options.video is not None:
            target = _video_target(options.video)
            if output_kind(options.video) == "png-dir":
                dest = f"{stage.folder(target)}/"
            else:
                dest = str(stage.file(target, target.suffix))
            bar = _Bar(quiet, f"render {target.name}")
            try:
                render_video(summary, history, dest, fps=options.fps, stride=options.stride,
                             size=options.size, trails=options.trails, glyph=options.glyph,
                             progress=bar)
            finally:
                bar.close()
            written.append(target)
        if options.still is not None:
            view = RunView.from_run(summary, history)
            refuse_straight_trails(view, options.trails)
            index = sample_of_step(view, still_step(options.frame, view.steps))
            render_still(summary, history, stage.file(options.still, ".png"), frame=index,
                         size=options.size, trails=options.trails, glyph=options.glyph)
            written.append(Path(options.still))
        if outputs is None:
            stage.commit()
    finally:
        if outputs is None:
            stage.discard()
    if not quiet and outputs is None:
        for path in written:
            print(f"wrote {path}{'/' if path.is_dir() else ''}")
    return written


def cmd_render(args: argparse.Namespace) -> int:
    from ..storage import read_history, read_summary

    refuse_unused_render_options(args)
    options = RenderOptions.from_args(args)
    if not options.wanted:
        raise ScenarioError("render: nothing to do; give --video FILE and/or --still FILE.png")
    if not Path(args.run_dir).is_dir():
        raise ScenarioError(f"{args.run_dir}: no such run directory")
    summary = read_summary(args.run_dir)
    check_options(str(summary.get("engine", "")),
                  [f"--{name}" for name in ("trails", "glyph") if getattr(args, name)])
    history = read_history(args.run_dir)
    if options.video is not None:
        refuse_straight_trails(RunView.from_run(summary, history), options.trails)
    render_outputs(summary, history, options, quiet=args.quiet)
    return 0


#: The file each kind of plot goes to by default (in the first run directory).
PLOT_NAMES = {"error": "errors.png", "trajectories": "trajectories.png", "final": "final.png"}
#: The file a sweep folder's plot goes to by default (in the sweep folder).
SWEEP_PLOT = "sweep.png"


def cmd_plot(args: argparse.Namespace) -> int:
    from ..storage import check_target, read_history, read_summary
    from .plot import plot_run, plot_runs, save_figure

    for run_dir in args.run_dirs:
        if not Path(run_dir).is_dir():
            raise ScenarioError(f"{run_dir}: no such run directory")
    sweeps = [d for d in args.run_dirs if (Path(d) / "sweep.json").is_file()]
    if sweeps:
        return _plot_sweep(args, sweeps)
    if args.metric is not None:
        raise ScenarioError("--metric applies to a sweep folder (one with sweep.json)")
    out = Path(args.out) if args.out else Path(args.run_dirs[0]) / PLOT_NAMES[args.kind]
    if out.suffix.lower() != ".png":
        raise ScenarioError(f"--out {out}: plots are PNG; use a name ending in .png")
    check_target(out, "--out")  # before reading and drawing anything
    robots = _robot_list(args.robots) if args.robots else None
    if robots is not None and args.kind != "trajectories":
        raise ScenarioError("--robots applies to --kind trajectories")
    runs = [(read_summary(d), read_history(d)) for d in args.run_dirs]
    labels = [_label(d, len(runs)) for d in args.run_dirs]
    if args.kind == "error":
        fig = plot_runs(runs, labels=labels)
    elif len(runs) == 1:
        fig = plot_run(*runs[0], kind=args.kind, robots=robots)
    else:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        fig = Figure(figsize=(5.0 * len(runs), 5.0), dpi=110, layout="constrained")
        FigureCanvasAgg(fig)
        for ax, (summary, history), label in zip(fig.subplots(1, len(runs), squeeze=False)[0],
                                                 runs, labels, strict=True):
            plot_run(summary, history, kind=args.kind, ax=ax, robots=robots)
            ax.set_title(f"{label}\n{ax.get_title()}", fontsize=9)
    path = save_figure(fig, out)
    if not args.quiet:
        print(f"wrote {path}")
    return 0


def _plot_sweep(args: argparse.Namespace, sweeps: list[str]) -> int:
    """``plot DIR`` on a sweep's --out: the metric against each grid key (sweep.plot)."""
    from ..storage import check_target
    from ..sweep import plot_sweep

    if len(args.run_dirs) > 1:
        raise ScenarioError(f"plot: {sweeps[0]} is a sweep folder; plot it alone (overlays "
                            "are for run directories)")
    if args.kind != "error" or args.robots:
        raise ScenarioError("--kind and --robots apply to run directories, not to a sweep "
                            "folder; use --metric NAME")
    out = Path(args.out) if args.out else Path(sweeps[0]) / SWEEP_PLOT
    if out.suffix.lower() != ".png":
        raise ScenarioError(f"--out {out}: plots are PNG; use a name ending in .png")
    check_target(out, "--out")  # before reading and drawing anything
    path = plot_sweep(sweeps[0], out, args.metric)
    if not args.quiet:
        print(f"wrote {path}")
    return 0


def _label(run_dir: str, count: int) -> str:
    """A run's legend label: its folder name (the path when names repeat)."""
    return Path(run_dir).name or str(run_dir)


def _robot_list(text: str) -> list[int]:
    try:
        return [int(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise ScenarioError(f"--robots {text}: expected robot indices, e.g. 0,7,42") from None


def add_render_commands(sub: Any) -> None:
    """Add ``render`` and ``plot`` to the CLI's subparsers."""
    p = sub.add_parser("render", help="render a saved run to a video and / or a still PNG")
    p.add_argument("run_dir", metavar="DIR", help="a run directory (summary.json, history.npz)")
    add_render_args(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar, no 'wrote' line")
    p.set_defaults(func=cmd_render)

    p = sub.add_parser("plot", help="plot saved runs to PNG: error curves overlaid, "
                                    "trajectories, final frame")
    p.add_argument("run_dirs", nargs="+", metavar="DIR",
                   help="run directories (summary.json, history.npz): several share one "
                        "plot (error curves overlaid, trajectories and final frames side by "
                        "side). A sweep's --out (sweep.json): the metric against each grid key")
    p.add_argument("--kind", choices=tuple(PLOT_NAMES), default="error",
                   help="error: error curves (semilogy, one line per run when several); "
                        "trajectories: paths, start '+', end 'o', a panel per run; final: the "
                        "last frame, a panel per run")
    p.add_argument("--robots", metavar="I,J,...", help="robots drawn by --kind trajectories")
    p.add_argument("--metric", metavar="NAME",
                   help="a sweep folder's metric to draw, e.g. final_error (default: "
                        "assembly.success if the runs have it, else final_error)")
    p.add_argument("--out", metavar="FILE.png",
                   help="where the plot goes (default: errors.png, trajectories.png or "
                        "final.png in the first DIR; sweep.png in a sweep folder)")
    p.add_argument("--quiet", action="store_true", help="no 'wrote' line")
    p.set_defaults(func=cmd_plot)
