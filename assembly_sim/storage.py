"""Writing and reading run directories: ``summary.json`` and ``history.npz``.

Writing: every output is made under a temporary name next to its target and renamed
into place, so an interrupted run never leaves a half-written file under a final name.
:class:`Outputs` does that for a set of files that belong together (a run's results and
its video): nothing appears under any final name until all of them are complete, and
folders are created only when there is something to write. Targets are checked before a
run (:func:`check_out_dir`, :func:`check_target`) so that a bad one costs no run time.
JSON is strict (:func:`dumps_strict`): a non-finite number is a :class:`RunError` naming
it, never a ``NaN`` token that other readers reject.

Reading (:func:`read_summary`, :func:`read_history`) treats the files as untrusted: the
only exception either raises is :class:`ScenarioError`, nothing is unpickled, and no
allocation is sized by a number read from the file without a cap.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import stat
import struct
import sys
import tempfile
import zipfile
import zlib
from collections.abc import Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from .core.errors import RunError, ScenarioError
from .core.results import Result
from .core.signals import held_signals
from .runtime.summary import PER_ROBOT_KEYS

__all__ = [
    "COMPRESS_MAX_BYTES", "MAX_HISTORY_BYTES", "MAX_JSON_BYTES", "Outputs", "atomic_path",
    "check_out_dir", "check_target", "dumps_strict", "prepare_out_dir", "read_history",
    "read_json_file", "read_summary", "shareable", "write_npz_stored", "write_result",
]

#: Largest ``summary.json`` (or other JSON input) read [bytes].
MAX_JSON_BYTES = 512 * 1024 * 1024
#: Largest total of the arrays in a ``history.npz`` read [bytes] (before a memory check).
MAX_HISTORY_BYTES = 64 * 1024**3
#: Largest history [bytes] written compressed: above it ``history.npz`` is stored without
#: compression (deflating 10^6-robot poses takes ~0.5 s per 10 MB and saves ~6 %).
COMPRESS_MAX_BYTES = 32 * 1024**2


def shareable(path: Path) -> None:
    """Give a finished temporary file or folder the usual permissions (umask applied).

    Temporary names are created private (0600 / 0700); results are meant to be shared.
    """
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(path, (0o777 if Path(path).is_dir() else 0o666) & ~mask)


def _cannot_write(target: Path, err: OSError) -> RunError:
    return RunError(f"{target}: cannot write it ({err.strerror or err})")


def _temp_file(target: Path, suffix: str, folder: bool = False) -> Path:
    """A new empty file (or ``folder``) ``.<target name>.<random><suffix>`` beside
    ``target``; a :class:`RunError` naming ``target`` if it cannot be made."""
    try:
        if folder:
            return Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=suffix,
                                         dir=target.parent))
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix,
                                   dir=target.parent)
    except OSError as err:
        raise _cannot_write(target, err) from None
    os.close(fd)
    return Path(tmp)


@contextmanager
def atomic_path(target: Path, suffix: str = ""):
    """Yield a temporary path next to ``target``; rename it onto ``target`` on success.

    An OS error (permissions, a full disk, a vanished folder) is a :class:`RunError`
    naming ``target``; the temporary file is removed whatever happens.
    """
    target = Path(target)
    tmp_path = _temp_file(target, suffix + ".part")
    try:
        try:
            yield tmp_path
            shareable(tmp_path)
            os.replace(tmp_path, target)
        except OSError as err:
            raise _cannot_write(target, err) from None
    finally:
        tmp_path.unlink(missing_ok=True)


# -- checking targets before a run --------------------------------------------------------
def _nearest_existing(path: Path) -> Path:
    probe = path
    while not os.path.lexists(probe) and probe != probe.parent:
        probe = probe.parent
    return probe


def _writable_dir(folder: Path, option: str, shown: Path) -> None:
    """``folder`` (existing) must be a directory this process may create files in."""
    if not folder.is_dir():
        raise ScenarioError(f"{option} {shown}: {folder} is a file, not a directory")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ScenarioError(f"{option} {shown}: cannot create files in {folder} "
                            "(permission denied)")
    # Permission bits do not tell everything (root passes them; /proc, read-only mounts
    # and full quotas refuse anyway): create and remove an empty folder to be sure, with
    # SIGINT/SIGTERM held so that a signal between the two never leaves the probe behind.
    with held_signals():
        try:
            probe = tempfile.mkdtemp(prefix=".assembly_sim-probe-", dir=folder)
        except OSError as err:
            raise ScenarioError(f"{option} {shown}: cannot create it in {folder} "
                                f"({err.strerror or err})") from None
        os.rmdir(probe)


def check_out_dir(out_dir: str | Path, option: str = "--out") -> Path:
    """Check that ``out_dir`` can hold results, without creating anything.

    It must be a writable directory, or not exist yet under a writable directory. Bad
    targets are a one-line :class:`ScenarioError` (exit 2), raised before any run.
    """
    out = Path(out_dir)
    if os.path.lexists(out):
        if not out.is_dir():
            raise ScenarioError(f"{option} {out}: exists and is not a directory")
        _writable_dir(out, option, out)
    else:
        _writable_dir(_nearest_existing(out.parent), option, out)
    return out


def check_target(path: str | Path, option: str, *, folder: bool = False) -> Path:
    """Check that the output ``path`` can be written (replaced), without writing anything.

    A file target must not be an existing directory; a ``folder`` target must not exist
    or be an empty directory. Its folder must be writable (or creatable).
    """
    target = Path(path)
    if folder:
        if os.path.lexists(target) and (not target.is_dir() or any(target.iterdir())):
            raise ScenarioError(f"{option} {target}/: exists and is not an empty folder")
    elif target.is_dir():
        raise ScenarioError(f"{option} {target}: is a directory; give a file name")
    elif os.path.lexists(target) and not stat.S_ISREG(target.lstat().st_mode):
        # a device, pipe or link is never replaced by a result (as root: /dev/null!)
        raise ScenarioError(f"{option} {target}: exists and is not a regular file")
    _writable_dir(_nearest_existing(target.parent), option, target)
    return target


def prepare_out_dir(out_dir: str | Path) -> Path:
    """Check ``out_dir`` and create it (and parents): a one-line :class:`ScenarioError`.

    Prefer :func:`check_out_dir` before a run and :class:`Outputs` to write: this one
    creates the folder at once, even if the run then fails.
    """
    out = check_out_dir(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ScenarioError(f"--out {out}: cannot create it ({err.strerror})") from None
    return out


# -- writing a set of outputs together ----------------------------------------------------
class Outputs:
    """Files and folders written under temporary names, renamed into place together.

    >>> with Outputs() as outputs:                               # doctest: +SKIP
    ...     tmp = outputs.file(Path("out/summary.json"))
    ...     tmp.write_text("{}")
    ... # out/summary.json appears here, or (after an exception) nothing does

    :meth:`file` and :meth:`folder` return a temporary path next to the target (creating
    the target's missing parent folders, which are removed again if nothing is committed).
    Leaving the ``with`` block normally commits: every temporary is renamed onto its
    target while SIGINT and SIGTERM are held back, so a signal never splits the set. An
    exception discards them all. OS errors are :class:`RunError` naming the target.
    """

    def __init__(self) -> None:
        self._staged: list[tuple[Path, Path, bool]] = []  # (temporary, target, is folder)
        self._made: list[Path] = []  # folders created for the targets, outermost first
        self._scratch: list[Path] = []
        self.committed: list[Path] = []

    def _parent(self, target: Path) -> None:
        missing = []
        probe = target.parent
        while not os.path.lexists(probe) and probe != probe.parent:
            missing.append(probe)
            probe = probe.parent
        for folder in reversed(missing):
            with held_signals():  # made and recorded (for removal) as one step
                try:
                    folder.mkdir()
                except FileExistsError:
                    continue
                except OSError as err:
                    raise _cannot_write(target, err) from None
                self._made.append(folder)

    def file(self, target: str | Path, suffix: str = "") -> Path:
        """A new empty temporary file that becomes ``target`` on commit.

        ``suffix`` ends the temporary name (``".mp4"``: tools that pick a format by the
        name see the target's).
        """
        target = Path(target)
        self._parent(target)
        with held_signals():  # made and recorded (for removal) as one step
            tmp = _temp_file(target, ".part" + suffix)
            self._staged.append((tmp, target, False))
        return tmp

    def folder(self, target: str | Path) -> Path:
        """A new empty temporary folder that becomes ``target`` (absent or empty) on commit."""
        target = Path(target)
        self._parent(target)
        with held_signals():
            tmp = _temp_file(target, ".part", folder=True)
            self._staged.append((tmp, target, True))
        return tmp

    def scratch(self, near: str | Path) -> Path:
        """A temporary folder beside the folder ``near`` for files to :meth:`adopt`.

        Removed (with whatever is left in it) when the set is committed or discarded.
        """
        near = Path(near)
        self._parent(near)
        with held_signals():
            tmp = _temp_file(near, ".part", folder=True)
            self._scratch.append(tmp)
        return tmp

    def adopt(self, written: str | Path, target: str | Path) -> None:
        """Stage the finished file ``written`` (in a :meth:`scratch` folder) for ``target``."""
        target = Path(target)
        self._parent(target)
        self._staged.append((Path(written), target, False))

    def write_text(self, target: str | Path, text: str) -> Path:
        """Stage ``text`` (UTF-8) for ``target``."""
        tmp = self.file(target)
        try:
            tmp.write_text(text, encoding="utf-8")
        except OSError as err:
            raise _cannot_write(Path(target), err) from None
        return tmp

    def commit(self) -> list[Path]:
        """Rename every staged temporary onto its target; returns the targets."""
        with held_signals():  # a signal never splits the set
            for tmp, target, is_folder in self._staged:
                try:
                    shareable(tmp)
                    if is_folder and target.is_dir():
                        target.rmdir()  # checked empty before the run
                    os.replace(tmp, target)
                except OSError as err:
                    raise _cannot_write(target, err) from None
                self.committed.append(target)
            self._staged = []
            self._made = []
        return self.committed

    def discard(self) -> None:
        """Remove every staged temporary and the folders made for them (if empty)."""
        for tmp, _, is_folder in self._staged:
            if is_folder:
                shutil.rmtree(tmp, ignore_errors=True)
            else:
                try:
                    tmp.unlink(missing_ok=True)
                except OSError:
                    pass
        self._staged = []
        for folder in self._scratch:
            shutil.rmtree(folder, ignore_errors=True)
        self._scratch = []
        for folder in reversed(self._made):
            try:
                folder.rmdir()
            except OSError:
                pass
        self._made = []

    def __enter__(self) -> Outputs:
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        try:
            if exc_type is None:
                self.commit()
        finally:
            self.discard()


# -- strict JSON --------------------------------------------------------------------------
def _non_finite(value: Any, where: str = "") -> str | None:
    """The dotted path of the first non-finite number in ``value``, or None."""
    if isinstance(value, float | np.floating):
        return None if math.isfinite(value) else (where or "(the value)")
    if isinstance(value, Mapping):
        for key, item in value.items():
            found = _non_finite(item, f"{where}.{key}" if where else str(key))
            if found is not None:
                return found
    elif isinstance(value, list | tuple):
        for i, item in enumerate(value):
            found = _non_finite(item, f"{where}[{i}]")
            if found is not None:
                return found
    return None


def dumps_strict(data: Any, what: str, **kwargs: Any) -> str:
    """``json.dumps(data, allow_nan=False)``; a NaN or infinity is a :class:`RunError`.

    ``what`` names the document in the message (``"summary.json"``), which also names
    the first non-finite entry (``final_error``, ``robots_final[3][0]``).
    """
    try:
        return json.dumps(data, allow_nan=False, **kwargs)
    except ValueError:
        where = _non_finite(data)
        if where is None:
            raise
        raise RunError(f"{what}: {where} is not a finite number; the run diverged "
                       "(nothing was written)") from None


def _contiguous_pieces(a: np.ndarray) -> list[np.ndarray] | None:
    """``a``'s data in C order as C-contiguous pieces that are views (no copy), or None.

    A C-contiguous array is one piece; a 2-D array with contiguous rows (the fast path's
    fixed goals are one row broadcast over the pose samples) is its rows.
    """
    if a.flags.c_contiguous:
        return [a]
    if a.ndim == 2 and a.shape[1] > 0 and a[0].flags.c_contiguous:
        return list(a)
    return None


def write_npz_stored(fh: Any, arrays: Mapping[str, np.ndarray]) -> None:
    """``np.savez(fh, **arrays)``, the same bytes, without its copies of large arrays.

    ``np.savez`` writes an array into a zip member 16 MiB at a time through
    ``tobytes`` copies (and a broadcast array by expanding it); this writes each array's
    own memory (or its contiguous rows), which saves ~0.05 s of a 10^6-robot history.
    Arrays of other layouts or dtypes (none in a run's history) go through numpy.
    """
    with zipfile.ZipFile(fh, mode="w", compression=zipfile.ZIP_STORED,
                         allowZip64=True) as zf:
        for key, value in arrays.items():
            a = np.asanyarray(value)
            plain = a.dtype.kind in "biufc"  # bools, integers, floats: written raw
            pieces = _contiguous_pieces(a) if plain else None
            # always zip64, as numpy does (gh-10776)
            with zf.open(key + ".npy", "w", force_zip64=True) as member:
                if pieces is None:
                    np.lib.format.write_array(member, a, allow_pickle=False)
                    continue
                # numpy's default header: version 1.0 whenever it fits (it always does
                # for the few keys of a plain array's header)
                np.lib.format.write_array_header_1_0(
                    member, np.lib.format.header_data_from_array_1_0(a))
                for piece in pieces:
                    if piece.size:
                        member.write(piece.data.cast("B"))


def write_result(result: Result, out_dir: str | Path, outputs: Outputs | None = None) -> Path:
    """Write ``summary.json`` and ``history.npz`` into ``out_dir`` (created if needed).

    With ``outputs`` the two files are only staged there (committed with the rest of the
    set); without, they are committed together at once. A non-finite summary value or
    history array is a :class:`RunError` and nothing is written. A history of more than
    :data:`COMPRESS_MAX_BYTES` is stored uncompressed (``np.load`` reads both alike).
    """
    out = Path(out_dir)
    text = dumps_strict(result.summary, "summary.json", indent=1) + "\n"
    arrays: dict[str, Any] = {k: np.asarray(v) for k, v in result.history.items()}
    for key, value in arrays.items():
        if value.dtype.kind in "fc" and not np.isfinite(value).all():
            raise RunError(f"history.npz: {key} holds non-finite values; the run diverged "
                           "(nothing was written)")
    own = outputs is None
    stage = Outputs() if outputs is None else outputs
    try:
        stage.write_text(out / "summary.json", text)
        history_tmp = stage.file(out / "history.npz", ".npz")
        try:
            with open(history_tmp, "wb") as fh:
                # Values typed Any: numpy's stub lets ``**`` also fill its ``allow_pickle``.
                big = sum(a.nbytes for a in arrays.values()) > COMPRESS_MAX_BYTES
                # numpy's zip writer cannot be abandoned half-way (a later close raises
                # ValueError over the interrupt): the signal waits for the write
                with held_signals():
                    if big:
                        write_npz_stored(fh, arrays)
                    else:
                        np.savez_compressed(fh, **arrays)
        except OSError as err:
            raise _cannot_write(out / "history.npz", err) from None
        if own:
            stage.commit()
    finally:
        if own:
            stage.discard()
    return out


# -- reading (untrusted) ------------------------------------------------------------------
def _regular_file(path: Path, max_bytes: int, hint: str) -> int:
    """Size of ``path`` if it is a regular file no larger than ``max_bytes``."""
    try:
        info = path.stat()
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such file{hint}") from None
    except OSError as err:
        raise ScenarioError(f"{path}: cannot read it ({err.strerror})") from None
    if not stat.S_ISREG(info.st_mode):
        raise ScenarioError(f"{path}: not a regular file (a folder, pipe or device)")
    if info.st_size > max_bytes:
        raise ScenarioError(f"{path}: {info.st_size} bytes is more than this reader takes "
                            f"({max_bytes})")
    return info.st_size


def _reject_constant(token: str) -> Any:
    raise ValueError(f"non-standard JSON token {token}")


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"number {text[:40]} is out of range")
    return value


def _bounded_int(text: str) -> int:
    # int() refuses more digits than sys.get_int_max_str_digits() with advice for a
    # programmer (raise the limit); a file's reader needs to hear what is wrong with it
    if len(text.lstrip("-")) > sys.get_int_max_str_digits() > 0:
        raise ValueError(f"an integer has more than {sys.get_int_max_str_digits()} digits")
    return int(text)


def read_json_file(path: str | Path, hint: str = "", max_bytes: int = MAX_JSON_BYTES) -> Any:
    """Strict JSON from an untrusted file, or a one-line :class:`ScenarioError`.

    ``NaN`` / ``Infinity`` tokens and numbers that overflow a float are rejected, so what
    comes back holds only finite numbers.
    """
    path = Path(path)
    _regular_file(path, max_bytes, hint)
    try:
        text = path.read_bytes().decode("utf-8")
    except OSError as err:
        raise ScenarioError(f"{path}: cannot read it ({err.strerror})") from None
    except UnicodeDecodeError as err:
        raise ScenarioError(f"{path}: not UTF-8 text (byte {err.start})") from None
    try:
        return json.loads(text, parse_constant=_reject_constant, parse_float=_finite_float,
                          parse_int=_bounded_int)
    except json.JSONDecodeError as err:
        raise ScenarioError(f"{path}: not valid JSON (line {err.lineno}): {err.msg}") from None
    except ValueError as err:  # a rejected token, an int of more than 4300 digits
        raise ScenarioError(f"{path}: not valid JSON: {err}") from None
    except RecursionError:
        raise ScenarioError(f"{path}: not valid JSON: nested too deeply") from None


#: summary keys the readers use, with the types they must have when present
_SUMMARY_TYPES: dict[str, tuple[type, ...]] = {
    "format": (str,), "scenario": (str,), "engine": (str,), "steps": (int,), "seed": (int,),
    "robots": (int,), "initial_error": (int, float), "final_error": (int, float),
    "wall_seconds": (int, float), "error": (dict,), "world": (dict,), "obstacles": (list,),
    # a list, or above summary.INLINE_ROBOTS {"in": "history.npz", "keys": [...]} (with
    # "row": -1 for the last pose sample, format run/3)
    "robots_final": (list, dict), "goals_final": (list, dict), "epsilon": (list, dict),
    "parts_final": (list,), "assembly": (dict,),
}
#: keys every summary has
_SUMMARY_REQUIRED = ("scenario", "engine", "steps")


def _type_name(types: tuple[type, ...]) -> str:
    names = {int: "an integer", float: "a number", str: "a string", dict: "an object",
             list: "a list"}
    return " or ".join(names[t] for t in types if not (t is int and float in types))


def read_summary(run_dir: str | Path) -> dict[str, Any]:
    """The summary of a saved run, checked, or a one-line :class:`ScenarioError`.

    It must be a JSON object with at least ``scenario``, ``engine`` and ``steps``, and the
    keys the readers use must have their types (``steps`` a whole number >= 0, ...).
    """
    path = Path(run_dir) / "summary.json"
    data = read_json_file(path, f"; is {run_dir} a run directory?")
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: expected a JSON object (a run summary), got "
                            f"{type(data).__name__}")
    missing = [key for key in _SUMMARY_REQUIRED if key not in data]
    if missing:
        raise ScenarioError(f"{path}: not a run summary (no {', '.join(missing)})")
    for key, types in _SUMMARY_TYPES.items():
        value = data.get(key)
        if key in data and (not isinstance(value, types) or isinstance(value, bool)):
            raise ScenarioError(f"{path}: {key} = {json.dumps(value)[:60]}: expected "
                                f"{_type_name(types)}")
    if data["steps"] < 0:
        raise ScenarioError(f"{path}: steps = {data['steps']}: expected a whole number >= 0")
    for key in PER_ROBOT_KEYS:  # above summary.INLINE_ROBOTS they name history arrays
        value = data.get(key)
        if isinstance(value, dict) and not _pointer(value):
            raise ScenarioError(f"{path}: {key} = {json.dumps(value)[:80]}: expected "
                                '{"in": "history.npz", "keys": [array names]} and optionally '
                                '"row": -1')
    _check_shapes(path, data)
    return data


#: inline rows the readers (plot, golden, view) take apart: key -> the row's fields
_ROWS = {"robots_final": "[x, y, theta]", "goals_final": "[x, y]", "parts_final": "[x, y, angle]"}


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _rows_of(value: Any, width: int) -> bool:
    return isinstance(value, list) and all(
        isinstance(row, list) and len(row) == width and all(map(_number, row)) for row in value)


def _outline(value: Any) -> bool:
    return _rows_of(value, 2) and len(value) >= 3


def _check_shapes(path: Path, data: Mapping[str, Any]) -> None:
    """The inline per-robot rows, ``parts_final`` and the ``world`` block have the shapes
    the readers index (a damaged file is one line, not an IndexError in a plot)."""
    def bad(key: str, value: Any, expected: str) -> ScenarioError:
        return ScenarioError(f"{path}: {key} = {json.dumps(value)[:60]}: expected {expected}")

    for key, fields in _ROWS.items():
        value = data.get(key)
        if value is not None and not isinstance(value, dict) \
                and not _rows_of(value, fields.count(",") + 1):
            raise bad(key, value, f"a list of {fields} rows of numbers")
    eps = data.get("epsilon")
    if eps is not None and not isinstance(eps, dict) \
            and not (isinstance(eps, list) and all(map(_number, eps))):
        raise bad("epsilon", eps, "a list of numbers, one a robot")
    world = data.get("world")
    if world is None:
        return
    if not isinstance(world, dict):
        raise bad("world", world, "an object with box, robot_radius and the parts' outlines")
    for key, ok, expected in (
            ("box", lambda v: isinstance(v, list) and len(v) == 4 and all(map(_number, v))
             and all(map(math.isfinite, v)), "[xmin, ymin, xmax, ymax]"),
            ("robot_radius", _number, "a number"),
            ("part_vertices", _outline, "an outline [[x, y], ...] of 3 or more points"),
            ("diamond", _outline, "an outline [[x, y], ...] of 3 or more points"),  # run/1
            ("parts_vertices", lambda v: v is None or (isinstance(v, list)
                                                        and all(map(_outline, v))),
             "one outline [[x, y], ...] a part")):
        if key in world and not ok(world[key]):
            raise bad(f"world.{key}", world[key], expected)
    parts = data.get("parts_final")
    shared = "part_vertices" in world or "diamond" in world
    if parts and not shared and len(world.get("parts_vertices") or ()) < len(parts):
        raise bad("parts_final", parts, "an outline for each part in world.part_vertices "
                                        "or world.parts_vertices")


def _pointer(value: dict[str, Any]) -> bool:
    """Whether ``value`` is ``{"in": "history.npz", "keys": [...], "row": -1}`` (no row:
    (n,) arrays; row -1: the last row of (S, n) arrays, from format run/3 on)."""
    keys = value.get("keys")
    return (value.get("in") == "history.npz" and isinstance(keys, list) and bool(keys)
            and all(isinstance(k, str) for k in keys)
            and ("row" not in value or (value["row"] == -1
                                        and not isinstance(value["row"], bool))))


# history keys and the axes they share: S pose samples, E error samples, n robots, ...
_HISTORY_SHAPES: dict[str, tuple[str | int, ...]] = {
    "pose_step": ("S",), "pose_time": ("S",), "time": ("S",), "phase": ("S",),
    "x": ("S", "n"), "y": ("S", "n"), "theta": ("S", "n"), "goal_x": ("S", "n"),
    "goal_y": ("S", "n"), "eps_estimate": ("S", "n"), "parts": ("S", "k", 3),
    "error_step": ("E",), "error_time": ("E",), "mean_distance": ("E",),
    "mean_squared_distance": ("E",), "lyapunov": ("E",),
    "command_step": ("C",), "command_kind": ("C",), "command_value": ("C",),
    # a large run's final state: one value a robot
    **{name: ("n",) for names in PER_ROBOT_KEYS.values() for name in names},
}
_STEP_KEYS = ("pose_step", "error_step", "command_step")
_MAX_NDIM = 4
#: largest member header read from the archive [bytes] (numpy's own limit is 10 000)
_MAX_HEADER = 10_000


def _memory_bytes() -> int:
    try:
        return int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return MAX_HISTORY_BYTES


def _member_header(z: zipfile.ZipFile, info: zipfile.ZipInfo) -> tuple[tuple[int, ...], Any]:
    """(shape, dtype) claimed by one ``.npy`` member, read without loading its data."""
    with z.open(info) as fh:
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_1_0(
                fh, max_header_size=_MAX_HEADER)
        elif version == (2, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_2_0(
                fh, max_header_size=_MAX_HEADER)
        else:
            raise ValueError(f"unsupported .npy version {version}")
    return tuple(int(v) for v in shape), np.dtype(dtype)


def _check_history(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Shapes that agree, numbers only, finite values, whole non-negative step numbers."""
    sizes: dict[str, tuple[int, str]] = {}
    for key, value in arrays.items():
        dims = _HISTORY_SHAPES.get(key)
        if dims is None:
            continue
        if value.ndim != len(dims):
            raise ScenarioError(f"{path}: {key} has shape {value.shape}; expected "
                                f"{len(dims)} axes ({', '.join(map(str, dims))})")
        for axis, (dim, size) in enumerate(zip(dims, value.shape, strict=True)):
            if isinstance(dim, int):
                if size != dim:
                    raise ScenarioError(f"{path}: {key} has shape {value.shape}; axis {axis} "
                                        f"must be {dim}")
                continue
            if dim in sizes and sizes[dim][0] != size:
                raise ScenarioError(f"{path}: {key} has shape {value.shape}, which does not "
                                    f"match {sizes[dim][1]} ({sizes[dim][0]} along {dim})")
            sizes.setdefault(dim, (size, key))
    for key in _STEP_KEYS:
        found = arrays.get(key)
        if found is None:
            continue
        value = found
        if value.dtype.kind not in "iu":
            raise ScenarioError(f"{path}: {key} holds {value.dtype} values; expected whole "
                                "step numbers")
        if value.size and (value.min() < 0 or np.any(np.diff(value) < 0)):
            raise ScenarioError(f"{path}: {key} must be non-negative and non-decreasing")
    if "pose_step" in arrays and arrays["pose_step"].size == 0:
        raise ScenarioError(f"{path}: pose_step is empty; a run records at least one sample")


def read_history(run_dir: str | Path) -> dict[str, np.ndarray]:
    """The history arrays of a saved run, checked, or a one-line :class:`ScenarioError`.

    Only plain numeric arrays (bool, integer, float) of at most 4 axes are read, nothing
    is unpickled, and every array's size is checked against the archive and this
    machine's memory before it is allocated. Known keys must have consistent shapes
    (poses (S, n) with S = len(pose_step), parts (S, k, 3), ...), float values must be
    finite, and step numbers whole, non-negative and non-decreasing.
    """
    path = Path(run_dir) / "history.npz"
    _regular_file(path, MAX_HISTORY_BYTES, f"; is {run_dir} a run directory?")
    try:
        with zipfile.ZipFile(path) as z:
            members = [i for i in z.infolist() if not i.is_dir()]
            total = 0
            for info in members:
                if not info.filename.endswith(".npy"):
                    raise ValueError(f"member {info.filename!r} is not an .npy array")
                shape, dtype = _member_header(z, info)
                if dtype.kind not in "biuf" or dtype.hasobject or len(shape) > _MAX_NDIM:
                    raise ValueError(f"{info.filename[:-4]} is a {dtype} array of "
                                     f"{len(shape)} axes; expected numbers, at most "
                                     f"{_MAX_NDIM} axes")
                nbytes = math.prod(shape) * dtype.itemsize
                if nbytes > info.file_size:  # the data cannot be there
                    raise ValueError(f"{info.filename[:-4]} claims {nbytes} bytes of data "
                                     f"but its member holds {info.file_size}")
                total += nbytes
            limit = min(MAX_HISTORY_BYTES, _memory_bytes() // 2)
            if total > limit:
                raise ValueError(f"its arrays need {total} bytes, more than {limit} "
                                 "(half this machine's memory)")
        with np.load(path, allow_pickle=False) as data:
            arrays = {key: np.asarray(data[key]) for key in data.files}
    except ScenarioError:
        raise
    except (ValueError, OSError, EOFError, KeyError, IndexError, OverflowError, TypeError,
            SyntaxError, NotImplementedError, RuntimeError, struct.error, zlib.error,
            zipfile.BadZipFile, zipfile.LargeZipFile, MemoryError) as err:
        what = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise ScenarioError(f"{path}: not a readable history .npz file ({what})") from None
    if not arrays:
        raise ScenarioError(f"{path}: holds no arrays; not a run history")
    for key, value in arrays.items():
        if value.dtype.kind == "f" and not np.isfinite(value).all():
            raise ScenarioError(f"{path}: {key} holds non-finite values (NaN or infinity)")
    _check_history(path, arrays)
    return arrays
