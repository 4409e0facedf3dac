"""``log.jsonl``: the record of a hardware run, one JSON object per line.

Every packet sent and every mocap frame received, as it happens, so a run on real robots
can be replayed and audited (the MATLAB wrote ``RobotRuns/Robot-<date>.txt`` with the
poses, goals and eps on every loop). Each line is flushed when written: a crash loses at
most the line being written. Records (``"type"`` says which; ``"t"`` is the run clock [s]):

* ``{"type": "start", "t", "version": 1, ...}``: what the caller passes (scenario, links).
* ``{"type": "command", "t", "bytes": "fd466464ff" (hex), "command": "translate" |
  "turn", "value", "links"}``: one broadcast packet; ``value`` is what it carries, in
  scenario units (length units or radians).
* ``{"type": "frame", "t", "frame", "ids": [..], "positions": [[x, y, z]..] [m],
  "quaternions": [[qx, qy, qz, qw]..], "poses": [[x, y, theta]..]}``: one mocap frame
  as received (raw) and, if given, the planar poses of the robots taken from it.
* ``{"type": "event", "t", "kind", "message"}``: pauses, resumes, stops, errors.
* ``{"type": "end", "t", "status": "ok" | "error", "commands", "frames", ...}``.

Numbers are strict JSON (``allow_nan=False``): a non-finite value (a NaN from a broken
mocap datagram) is written as ``null`` rather than making the line unreadable.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator, Mapping
from pathlib import Path
from types import TracebackType
from typing import IO, Any

__all__ = ["LOG_NAME", "RunLog", "read_log"]

LOG_NAME = "log.jsonl"
VERSION = 1


def _clean(value: Any) -> Any:
    """``value`` as strict-JSON data: numpy to Python, non-finite floats to ``None``."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, (str, int, bool)) or value is None:
        return value
    if isinstance(value, Mapping):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    tolist = getattr(value, "tolist", None)  # numpy arrays and scalars
    if tolist is not None:
        return _clean(tolist())
    if isinstance(value, bytes):
        return value.hex()
    raise TypeError(f"cannot log a {type(value).__name__}: {value!r}")


class RunLog:
    """Append records to ``path`` (a new file), one flushed JSON line each.

    Use it as a context manager (or call :meth:`close` in a ``finally``): the ``end``
    record then says whether the run finished (``"ok"``) or why it did not.

    Parameters
    ----------
    path : the file to create; an existing file is not overwritten (``FileExistsError``).
    start : fields of the ``start`` record (scenario name, links, bodies, ...).
    clock : ``now()`` for records written without an explicit ``t`` (the plant's clock).
    """

    def __init__(self, path: str | Path, start: Mapping[str, Any] | None = None,
                 clock: Any = None) -> None:
        self.path = Path(path)
        self.clock = clock
        self.commands = 0
        self.frames = 0
        self.events = 0
        self._file: IO[str] | None = open(self.path, "x", encoding="utf-8")  # noqa: SIM115
        try:
            self._write({"type": "start", "t": self._now(None), "version": VERSION,
                         **(start or {})})
        except BaseException:
            self._file.close()
            raise

    @property
    def closed(self) -> bool:
        return self._file is None

    def _now(self, t: float | None) -> float | None:
        if t is not None:
            return float(t)
        return float(self.clock.now()) if self.clock is not None else None

    def _write(self, record: Mapping[str, Any]) -> None:
        if self._file is None:
            raise ValueError(f"{self.path}: the run log is closed")
        line = json.dumps(_clean(record), allow_nan=False, separators=(",", ":"))
        self._file.write(line + "\n")
        self._file.flush()

    def command(self, data: bytes, command: Any = None, *, t: float | None = None,
                links: int | None = None) -> None:
        """One packet broadcast: its bytes and, if given, the command it carries."""
        record: dict[str, Any] = {"type": "command", "t": self._now(t), "bytes": bytes(data)}
        if command is not None:
            if hasattr(command, "angle"):
                record["command"], record["value"] = "turn", float(command.angle)
            else:
                record["command"], record["value"] = "translate", float(command.distance)
        if links is not None:
            record["links"] = int(links)
        self._write(record)
        self.commands += 1

    def frame(self, frame: Any, poses: Any = None, *, t: float | None = None) -> None:
        """One mocap frame (``mocap.MocapFrame``) and, if given, (n, 3) planar poses."""
        record: dict[str, Any] = {
            "type": "frame", "t": self._now(t), "frame": int(frame.frame),
            "ids": [b.id for b in frame.bodies],
            "positions": [list(b.position) for b in frame.bodies],
            "quaternions": [list(b.quaternion) for b in frame.bodies],
        }
        if poses is not None:
            record["poses"] = poses
        self._write(record)
        self.frames += 1

    def event(self, kind: str, message: str, *, t: float | None = None, **fields: Any) -> None:
        """Something that happened to the run (``"pause"``, ``"resume"``, ``"stop"``, ...)."""
        self._write({"type": "event", "t": self._now(t), "kind": kind, "message": message,
                     **fields})
        self.events += 1

    def close(self, status: str = "ok", *, t: float | None = None, **fields: Any) -> None:
        """Write the ``end`` record and close the file; later calls do nothing."""
        if self._file is None:
            return
        try:
            self._write({"type": "end", "t": self._now(t), "status": status,
                         "commands": self.commands, "frames": self.frames,
                         "events": self.events, **fields})
        finally:
            self._file.close()
            self._file = None

    def __enter__(self) -> RunLog:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 traceback: TracebackType | None) -> None:
        if error is None:
            self.close()
        else:
            message = str(error).splitlines()[0] if str(error) else ""
            self.close("error", error=type(error).__name__, message=message)


def read_log(path: str | Path) -> Iterator[dict[str, Any]]:
    """The records of a run log, in order; a torn last line (a crash) is skipped."""
    with open(path, encoding="utf-8") as file:
        lines = file.readlines()
    for i, line in enumerate(lines):
        try:
            yield json.loads(line)
        except json.JSONDecodeError:
            if i == len(lines) - 1:
                return  # the line being written when the run died
            raise ValueError(f"{path} line {i + 1} is not JSON") from None
