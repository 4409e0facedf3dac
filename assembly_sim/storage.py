"""Writing and reading run directories: ``summary.json`` and ``history.npz``.

Files are written under a temporary name in the same directory and renamed into place,
so an interrupted run never leaves a half-written file under the final name.
"""

from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from .config.schema import ScenarioError
from .core.results import Result

__all__ = [
    "atomic_path", "prepare_out_dir", "read_history", "read_summary", "shareable", "write_result",
]


def shareable(path: Path) -> None:
    """Give a finished temporary file or folder the usual permissions (umask applied).

    Temporary names are created private (0600 / 0700); results are meant to be shared.
    """
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(path, (0o777 if Path(path).is_dir() else 0o666) & ~mask)


@contextmanager
def atomic_path(target: Path, suffix: str = ""):
    """Yield a temporary path next to ``target``; rename it onto ``target`` on success."""
    target = Path(target)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix + ".part",
                               dir=target.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        shareable(tmp_path)
        os.replace(tmp_path, target)
    finally:
        tmp_path.unlink(missing_ok=True)


def prepare_out_dir(out_dir: str | Path) -> Path:
    """Create ``out_dir`` (and parents) or raise a one-line :class:`ScenarioError`.

    The CLI calls this before a run, so a bad ``--out`` fails at once, not after it.
    """
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise ScenarioError(f"--out {out}: exists and is not a directory") from None
    except NotADirectoryError:
        raise ScenarioError(f"--out {out}: a parent of it is a file, not a directory") from None
    except OSError as err:
        raise ScenarioError(f"--out {out}: cannot create it ({err.strerror})") from None
    return out


def write_result(result: Result, out_dir: str | Path) -> Path:
    """Write ``summary.json`` and ``history.npz`` into ``out_dir`` (created if needed)."""
    out = prepare_out_dir(out_dir)
    # Both files are complete before either is renamed: a failure while writing leaves the
    # previous pair (or nothing) in place, never a new history beside an old summary.
    with atomic_path(out / "summary.json") as summary_tmp:
        summary_tmp.write_text(json.dumps(result.summary, indent=1) + "\n", encoding="utf-8")
        with atomic_path(out / "history.npz", ".npz") as history_tmp:
            # Values typed Any: numpy's stub lets ``**`` also fill its ``allow_pickle`` flag.
            arrays: dict[str, Any] = dict(result.history)
            with open(history_tmp, "wb") as fh:
                np.savez_compressed(fh, **arrays)
    return out


def read_summary(run_dir: str | Path) -> dict[str, Any]:
    """The summary of a saved run, or a one-line :class:`ScenarioError`."""
    path = Path(run_dir) / "summary.json"
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such file; is {run_dir} a run directory?") from None
    except json.JSONDecodeError as err:
        raise ScenarioError(f"{path}: not valid JSON (line {err.lineno}): {err.msg}") from None


def read_history(run_dir: str | Path) -> dict[str, np.ndarray]:
    """The history arrays of a saved run."""
    path = Path(run_dir) / "history.npz"
    try:
        with np.load(path) as data:
            return {key: data[key] for key in data.files}
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such file; is {run_dir} a run directory?") from None
    except (ValueError, OSError) as err:
        raise ScenarioError(f"{path}: not a readable .npz file ({err})") from None
