"""The ``assembly-sim`` command line: thin calls into the library.

Exit codes (README, Reliability), decided in one place, :func:`main`:

* 0 success; 1 a regression found (``check``);
* 2 input rejected before anything ran (:class:`ScenarioError`);
* 3 the run failed while running (:class:`RunError`, an OS error while writing outputs,
  out of memory);
* 130 / 143 interrupted by SIGINT / SIGTERM (both raise :class:`Interrupted`, so every
  cleanup written for Ctrl-C also runs on SIGTERM).

Every failure is one line on stderr; ``--debug`` adds the traceback.
"""

from __future__ import annotations

import os
import signal
import sys
from contextlib import contextmanager

from .core.errors import Interrupted, RunError, ScenarioError

# Only what main() needs before its signal handling is imported here (argparse, typing,
# pathlib and every command's code come later, inside main's handling): a Ctrl-C during
# an import that precedes it would print a traceback (mypy reads TYPE_CHECKING as True).
TYPE_CHECKING = False
if TYPE_CHECKING:
    import argparse
    from collections.abc import Callable, Iterator, Sequence
    from typing import Any, NoReturn

__all__ = ["main"]

def _engine_options(args: argparse.Namespace) -> list[str]:
    """The options given on this command line whose meaning depends on the engine."""
    given = ["--steps"] if getattr(args, "steps", None) is not None else []
    given += [f"--{name}" for name in ("trails", "glyph") if getattr(args, name, None)]
    return given


def _load(args: argparse.Namespace):
    """The scenario with ``--set``, ``--seed`` and ``--steps`` applied and validated.

    An option that does not apply to the scenario's engine (``--steps`` on the
    continuous engine, ``--trails`` on physics) is a one-line error, not ignored.
    """
    from .config.scenario import load_command_line

    return load_command_line(args.scenario, args.set, args.seed, args.steps,
                             _engine_options(args))


def _progress_bar(total: int, quiet: bool, desc: str):
    """A tqdm bar that appears only on a TTY and only for runs longer than a second."""
    if quiet or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="step", delay=1.0, file=sys.stderr, leave=False)


def cmd_run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .core.registry import engine
    from .render.commands import refuse_unused_render_options
    from .runtime.loop import run
    from .storage import Outputs, check_out_dir, write_result

    scenario = _load(args)
    refuse_unused_render_options(args)
    options = None  # what to render, if anything (matplotlib only when asked for)
    if args.video is not None or args.still is not None:
        from .render.commands import RenderOptions, prepare_scenario

        scenario, options = prepare_scenario(scenario, RenderOptions.from_args(args))
    if args.out is not None:
        check_out_dir(args.out)  # a bad --out fails now, not after the run; made at the end
    bar = _progress_bar(scenario.steps, args.quiet, scenario.name)
    done = 0

    def progress(k: int) -> None:
        nonlocal done
        if bar is not None and k - done >= max(1, scenario.steps // 200):
            bar.update(k - done)
            done = k

    try:
        result = run(scenario, progress=progress if bar is not None else None)
    finally:
        if bar is not None:
            bar.close()
    # Video, still and results appear together, the results last, or none of them does.
    with Outputs() as outputs:
        if options is not None:
            from .render.commands import render_outputs, scenario_extras

            summary = scenario_extras(result.summary, scenario)
            render_outputs(summary, result.history, options, quiet=args.quiet,
                           outputs=outputs)
        if args.out is not None:
            write_result(result, args.out, outputs)
    if not args.quiet:
        wrote = ("nothing written (--out DIR keeps the run)" if args.out is None
                 else f"wrote {args.out}/summary.json")
        s = result.summary
        unit = engine(scenario.engine).time_axis  # continuous runs count solver samples
        print(
            f"{s['scenario']}: {s['robots']} robots, {s['steps']} {unit}s, mean error "
            f"{s['initial_error']:.4g} -> {s['final_error']:.4g} in {s['wall_seconds']:.2f} s;"
            f" {wrote}"
        )
        if "assembly" in s:
            from .assembly.targets import describe

            print(describe(s["assembly"]))
        for path in outputs.committed:
            if args.out is None or path.parent != Path(args.out):
                print(f"wrote {path}{'/' if path.is_dir() else ''}")
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    from .golden import check

    scenario = _load(args)
    outcome = check(scenario, args.golden, tuple(args.set or ()), update=args.update)
    print(outcome.report())
    return 0 if outcome.passed else 1


def _describe(text: str) -> str:
    import tomllib

    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        return "(unreadable)"
    lines = str(table.get("description", "")).strip().splitlines()
    return lines[0] if lines else ""


def cmd_list(args: argparse.Namespace) -> int:
    from .config.bundled import bundled_names

    rows = bundled_names()
    if not rows:
        raise ScenarioError("no bundled scenarios found: the package data is missing; "
                            "reinstall assembly_sim")
    width = max(len(name) for name, _ in rows)
    for name, resource in rows:
        print(f"{name:<{width}}  {_describe(resource.read_text(encoding='utf-8'))}")
    return 0


def _parser(**kwargs: Any) -> argparse.ArgumentParser:
    """An argparse parser whose usage error is one line (exit 2), not the whole usage
    block. Sub-commands' parsers are made with the parser's own class, so this covers
    them too."""
    import argparse

    class _Parser(argparse.ArgumentParser):
        def error(self, message: str) -> NoReturn:
            self.exit(2, f"{self.prog}: error: {message}{_did_you_mean(self, message)} "
                         f"(see {self.prog} --help)\n")

    return _Parser(**kwargs)


def _did_you_mean(parser: argparse.ArgumentParser, message: str) -> str:
    """``; did you mean '--set'?`` for the first unrecognized option (``--sett``), from the
    options of the subcommand named on the command line (else of every subcommand)."""
    import argparse
    import difflib

    prefix = "unrecognized arguments: "
    if not message.startswith(prefix):
        return ""
    given = next((w.split("=")[0] for w in message[len(prefix):].split()
                  if w.startswith("--")), None)
    if given is None:
        return ""
    words = set(sys.argv[1:])
    options: list[str] = []
    chosen: list[str] = []

    def collect(p: argparse.ArgumentParser, named: bool) -> None:
        for action in p._actions:
            (chosen if named else options).extend(
                o for o in action.option_strings if o.startswith("--"))
            if isinstance(action, argparse._SubParsersAction):
                for name, child in action.choices.items():
                    collect(child, named or name in words)

    collect(parser, False)
    close = difflib.get_close_matches(given, chosen or options, n=1)
    return f"; did you mean {close[0]!r}?" if close else ""


#: Subcommands that live in their own modules, imported only when named (or for --help),
#: so a plain ``run`` does not pay for the sweep, reproduce or hardware code.
LAZY_COMMANDS: dict[str, tuple[str, str]] = {
    "view": ("assembly_sim.render.view", "add_view_command"),
    "reproduce": ("assembly_sim.reproduce.command", "add_reproduce_command"),
    "hw": ("assembly_sim.hw_command", "add_hw_command"),
    "sweep": ("assembly_sim.sweep.command", "add_sweep_command"),
    "validate": ("assembly_sim.runtime.validate", "add_validate_command"),
    "plan": ("assembly_sim.plan_command", "add_plan_command"),
}
_EAGER_COMMANDS = ("run", "check", "list", "render", "plot")


def _named_command(argv: Sequence[str] | None) -> str | None:
    """The subcommand ``argv`` names, if it is one whose parser alone will do."""
    words = [a for a in (sys.argv[1:] if argv is None else argv) if not a.startswith("-")]
    if not words or any(a in ("-h", "--help") for a in (argv or sys.argv[1:])):
        return None
    return words[0] if words[0] in LAZY_COMMANDS or words[0] in _EAGER_COMMANDS else None


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The CLI's parser; with ``only``, of the lazy subcommands just that one is added."""
    import importlib

    from .config.scenario import add_scenario_arguments
    from .core.version import __version__
    from .render.commands import add_render_args, add_render_commands

    parser = _parser(
        prog="assembly-sim",
        description="Steer many robots with one shared command.",
    )
    parser.add_argument("--version", action="version", version=f"assembly-sim {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="show the traceback of a failure (give it before COMMAND)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("run", help="run a scenario headless (and write its results)")
    add_scenario_arguments(p)
    p.add_argument("--out", metavar="DIR",
                   help="write summary.json and history.npz here (default: write nothing, "
                        "print the summary line)")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary line")
    add_render_args(p)
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("check", help="run a scenario and compare its final poses with a golden")
    add_scenario_arguments(p)
    p.add_argument("--golden", metavar="FILE",
                   help="golden file (default: tests/goldens/<scenario name>.json under the "
                        "current folder if it exists, else the golden bundled with "
                        "assembly_sim)")
    p.add_argument("--update", action="store_true",
                   help="rewrite this seed's golden entry from the run, keeping tolerances")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("list", help="list the bundled scenarios")
    p.set_defaults(func=cmd_list)
    add_render_commands(sub)
    for name, (module, adder) in LAZY_COMMANDS.items():
        if only is None or name == only:
            getattr(importlib.import_module(module), adder)(sub)
    return parser


@contextmanager
def _signals_raise() -> Iterator[None]:
    """Turn the first SIGINT or SIGTERM into :class:`Interrupted`; restore on exit.

    Later signals are ignored, so the cleanup that the first one starts (temporary files
    removed, ports closed) is not itself cut short. A SIGINT that the parent process set
    to be ignored (a background job) stays ignored. Outside the main thread (``main``
    called from a thread) signals cannot be handled and nothing is changed.
    """
    fired: list[int] = []

    def handler(signum: int, frame: Any) -> None:
        if not fired:
            fired.append(signum)
            raise Interrupted(signum)

    wanted = [signal.SIGTERM]
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        wanted.append(signal.SIGINT)
    previous: dict[int, Any] = {}
    try:
        for signum in wanted:
            previous[signum] = signal.signal(signum, handler)
    except ValueError:  # not the main thread
        pass
    try:
        yield
    finally:
        for number, old in previous.items():
            signal.signal(number, old)


def _one_line(err: BaseException) -> str:
    """The error's message as one printable line (user text may hold newlines)."""
    text = str(err) or type(err).__name__
    text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text.strip())
    return text if len(text) <= 1000 else text[:1000] + "..."


def _os_error_line(err: OSError) -> str:
    """An OS error while writing outputs, naming the path."""
    where = err.filename if err.filename is not None else None
    what = err.strerror or _one_line(err)
    return f"{where}: {what}" if where is not None else what


def _exit_code(err: BaseException) -> tuple[int, str | None]:
    """(exit code, line for stderr) of an exception that reached :func:`main`."""
    if isinstance(err, ScenarioError):
        return 2, f"error: {_one_line(err)}"
    if isinstance(err, RunError):
        return 3, f"run failed: {_one_line(err)}"
    if isinstance(err, Interrupted):
        code = 128 + err.signum
        return code, (f"interrupted ({signal.Signals(err.signum).name}); nothing was written "
                      "under the final names")
    if isinstance(err, KeyboardInterrupt):
        return 130, "interrupted; nothing was written under the final names"
    if isinstance(err, MemoryError):
        return 3, "run failed: out of memory"
    if isinstance(err, OSError):
        return 3, f"run failed: {_one_line(RuntimeError(_os_error_line(err)))}"
    return 70, (f"internal error (a bug; --debug shows the traceback): "
                f"{type(err).__name__}: {_one_line(err)}")


def _quiet_stdout() -> None:
    """The reader of stdout went away (``assembly-sim list | head``): stop quietly."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (see the module docstring).

    The signal handling comes first: a Ctrl-C while the parser or a command's modules are
    still being imported is the same one-line exit 130 as one during the run (this module
    and ``assembly_sim/__init__`` import nothing heavy, so that it is reached at once).
    """
    args: argparse.Namespace | None = None
    try:
        with _signals_raise():
            try:
                args = build_parser(_named_command(argv)).parse_args(argv)
                func: Callable[[argparse.Namespace], int] = args.func
                return func(args)
            finally:
                # Flushed here, so a closed pipe shows up while BrokenPipeError is handled.
                sys.stdout.flush()
    except BrokenPipeError:
        _quiet_stdout()
        return 0
    except (Exception, KeyboardInterrupt) as err:  # noqa: BLE001  (the one place exit codes are decided)
        code, line = _exit_code(err)
        if getattr(args, "debug", False):
            import traceback

            traceback.print_exc()
        if line is not None:
            print(f"assembly-sim: {line}", file=sys.stderr)
        return code
    finally:
        if argv is None:  # the program itself, about to exit (not a caller's process)
            _skip_final_collections()


def _skip_final_collections() -> None:
    """Leave every object to the interpreter's exit without its garbage-collector passes.

    At exit Python collects every tracked object; after a kinematic fast-path run that
    is numba's and LLVM's object graph, ~0.1-0.2 s of a 1-2 s process. Frozen objects are
    skipped. Files are closed and outputs committed before this; atexit handlers still
    run; only cyclic garbage's ``__del__`` is not called at exit (Python never promises it).
    """
    import gc

    gc.freeze()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
