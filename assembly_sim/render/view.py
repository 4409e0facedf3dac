"""``assembly-sim view SCENARIO``: watch a run in a matplotlib window as it is computed.

Keys: **space** pauses and resumes; **n** or **right arrow** runs one control step (and
pauses); **+** / **-** run more / fewer control steps per frame; **q** closes the window.

:class:`ViewLoop` is the frame loop: each frame it steps the
:class:`~assembly_sim.runtime.loop.Run` by the current speed, reads the state
(:func:`~assembly_sim.render.live.read_state`, which changes nothing) and draws it with
the project's scene into an image on the window's figure. :func:`show` gives that loop a
window (matplotlib's interactive backend: Tk, Qt, GTK, macOS; no pygame or pyglet) and a
timer. Tests drive the same loop on an Agg figure, frame by frame.
"""

from __future__ import annotations

import argparse
import bisect
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from ..core import registry
from ..core.errors import ScenarioError
from .frames import default_stride

if TYPE_CHECKING:  # matplotlib (through .live and .scene) only when a view is opened
    from matplotlib.figure import Figure

    from ..runtime.loop import Run
    from .live import RunState
    from .scene import Glyph

__all__ = ["SPEEDS", "ViewLoop", "add_view_command", "show"]

#: The speeds (control steps per frame) that + and - step through.
SPEEDS = (1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000)
#: Height of the status line under the frame [pixels].
STATUS = 26
HELP = "space pause  n/\u2192 step  +/- speed  q quit"


class ViewLoop:
    """Step a run and draw its state into ``figure``, one frame per :meth:`tick`.

    Parameters
    ----------
    run : the run to watch (reset here if it was not).
    figure : where frames go: a window's figure, or an Agg ``Figure`` in tests.
    size : (width, height) of a frame [pixels].
    trails, glyph : as for videos (kinematic runs).
    speed : control steps per frame; default: the whole run in about 20 s at ``fps``.
    fps : frames per second the window's timer aims for.
    """

    def __init__(self, run: Run, figure: Figure, *, size: tuple[int, int] = (640, 640),
                 trails: Sequence[int] = (), glyph: Glyph = "auto", speed: int | None = None,
                 fps: float = 30.0) -> None:
        from .live import LiveScene, read_state

        if run.setup is None:
            run.reset()
        self.read_state = read_state
        self.run, self.figure = run, figure
        self.scene = LiveScene(run, size=size, trails=trails, glyph=glyph)
        self.speed = int(speed) if speed is not None else default_stride(run.steps, fps)
        if self.speed < 1:
            raise ScenarioError(f"--speed {speed}: expected control steps per frame >= 1")
        self.paused = False
        self.pending = 0  # single steps asked for while paused
        self.frames = 0  # frames drawn
        h = size[1] + STATUS
        ax = figure.add_axes((0.0, STATUS / h, 1.0, size[1] / h))
        ax.set_axis_off()
        self.state: RunState = self.read_state(run)
        self.frame = self.scene.draw(self.state)
        self.image = ax.imshow(self.frame, interpolation="nearest")
        self.status = figure.text(0.01, 0.5 * STATUS / h, "", va="center", fontsize=8,
                                  family="monospace")
        self._show_status()

    # -- input ------------------------------------------------------------------------

    def on_key(self, key: str | None) -> None:
        """React to a key: pause, single step, speed (matplotlib's key names)."""
        if key == " ":
            self.paused = not self.paused
        elif key in ("n", "right"):
            self.paused = True
            self.pending += 1
        elif key in ("+", "=", "up"):
            self.speed = SPEEDS[min(bisect.bisect_right(SPEEDS, self.speed), len(SPEEDS) - 1)]
        elif key in ("-", "_", "down"):
            self.speed = SPEEDS[max(bisect.bisect_left(SPEEDS, self.speed) - 1, 0)]
        self._show_status()

    # -- the frame loop ---------------------------------------------------------------

    def tick(self) -> bool:
        """One frame: run ``speed`` control steps (paused: the single steps asked for),
        draw the state if it changed; False once the run is over."""
        todo = self.pending if self.paused else self.speed
        self.pending = 0
        state = None
        for _ in range(todo):
            if self.run.done:
                break
            self.run.step()
            state = self.read_state(self.run)
            self.scene.note(state)  # the error panel gets every step, drawn or not
        if state is not None:
            self.state = state
            self.frame = self.scene.draw(state)
            self.image.set_data(self.frame)
            self.frames += 1
        self._show_status()
        return not self.run.done

    def _show_status(self) -> None:
        run = self.run
        if run.done:
            mode = "done"
        elif self.paused:
            mode = "paused"
        else:
            mode = f"{self.speed} step{'s' if self.speed > 1 else ''}/frame"
        self.status.set_text(f"step {run.k}/{run.steps}  {mode:<15} {HELP}")


def _interactive(backend: str) -> bool:
    """Whether matplotlib's ``backend`` opens windows."""
    try:
        from matplotlib.backends import BackendFilter, backend_registry

        names = backend_registry.list_builtin(BackendFilter.INTERACTIVE)
    except ImportError:  # matplotlib < 3.9
        from matplotlib import rcsetup

        names = list(getattr(rcsetup, "interactive_bk", []))
    return backend.lower() in {name.lower() for name in names}


def show(run: Run, *, size: tuple[int, int] = (640, 640), trails: Sequence[int] = (),
         glyph: Glyph = "auto", speed: int | None = None, fps: float = 30.0) -> ViewLoop:
    """Open a window that animates ``run`` as it is computed; returns when it is closed."""
    import matplotlib
    import matplotlib.pyplot as plt

    backend = matplotlib.get_backend()
    if not _interactive(backend):
        raise ScenarioError(f"view needs a window, but matplotlib's backend is {backend!r} "
                            "(no display?); run it where a display is available, or set "
                            "MPLBACKEND to an interactive backend such as TkAgg or QtAgg")
    dpi = 100
    fig = plt.figure(figsize=(size[0] / dpi, (size[1] + STATUS) / dpi), dpi=dpi)
    loop = ViewLoop(run, fig, size=size, trails=trails, glyph=glyph, speed=speed, fps=fps)
    manager = fig.canvas.manager
    if manager is not None:
        manager.set_window_title(f"assembly-sim view: {run.scenario.name}")
        # Our keys replace matplotlib's defaults (right arrow = 'forward', ...).
        if manager.key_press_handler_id is not None:
            fig.canvas.mpl_disconnect(manager.key_press_handler_id)
    timer = fig.canvas.new_timer(interval=max(1, int(1000 / fps)))

    def on_key(event: Any) -> None:
        if event.key in ("q", "escape"):
            timer.stop()
            plt.close(fig)
            return
        loop.on_key(event.key)
        fig.canvas.draw_idle()

    def on_timer() -> None:
        if not loop.tick():
            timer.stop()
        fig.canvas.draw_idle()

    fig.canvas.mpl_connect("key_press_event", on_key)
    timer.add_callback(on_timer)
    timer.start()
    try:
        plt.show()
    finally:
        timer.stop()
        run.close()
    return loop


def cmd_view(args: argparse.Namespace) -> int:
    from ..config.scenario import load_command_line
    from ..runtime.loop import Run
    from .commands import RenderOptions

    given = ["view"] + (["--steps"] if args.steps is not None else [])
    given += [f"--{name}" for name in ("trails", "glyph") if getattr(args, name)]
    scenario = load_command_line(args.scenario, args.set, args.seed, args.steps, given)
    if registry.engine(scenario.engine).kind != "commands":
        raise ScenarioError(f"view: engine {scenario.engine!r} integrates in its own loop; "
                            "there is no run to step through")
    if args.speed is not None and args.speed < 1:
        raise ScenarioError(f"--speed {args.speed}: expected control steps per frame >= 1")
    options = RenderOptions.from_args(argparse.Namespace(
        video=None, still=None, frame=None, stride=None, fps=args.fps, size=args.size,
        trails=args.trails, glyph=args.glyph))
    show(Run(scenario), size=options.size, trails=options.trails, glyph=options.glyph,
         speed=args.speed, fps=options.fps)
    return 0


def add_view_command(sub: Any) -> None:
    """Add ``view`` to the CLI's subparsers."""
    from ..config.scenario import add_scenario_arguments

    p = sub.add_parser("view", help="watch a run as it is computed (a matplotlib window; "
                                    "space pause, n step, +/- speed)")
    add_scenario_arguments(p)
    p.add_argument("--speed", type=int, metavar="K",
                   help="control steps per frame at the start (default: the run in ~20 s)")
    p.add_argument("--fps", help="frames per second the window aims for (30)")
    p.add_argument("--size", metavar="WxH", help="frame size in pixels (640x640)")
    p.add_argument("--trails", metavar="I,J,...",
                   help="draw the path so far of these robots (kinematic runs)")
    p.add_argument("--glyph", choices=("auto", "unicycle", "point"),
                   help="robots as unicycle triangles or points (kinematic runs)")
    p.set_defaults(func=cmd_view)

