"""Where frames go: the output kind chosen by the file name, and the ffmpeg pipe.

This module imports neither matplotlib nor anything heavy, so the CLI can check a
``--video`` name before it spends time on a run.

File-name rules (never a silent fallback; anything else is a :class:`ScenarioError`):

========================  ===============================================================
name                      output
========================  ===============================================================
``out.mp4``               H.264 (libx264), yuv420p, even frame sizes, ``+faststart``
``out.gif``               an animated GIF with one palette made for the whole clip
``frames/`` (ends in /)   a new folder of PNG frames ``frame_000000.png``, ``...001.png``
========================  ===============================================================

Every kind is written through the ffmpeg binary that the imageio-ffmpeg wheel ships
(``imageio_ffmpeg.get_ffmpeg_exe()``); no system ffmpeg is needed. Frames are piped as
raw RGBA bytes. Output first goes to a temporary name next to the target (a hidden
``.<name>.*.part`` file or folder) and is renamed onto the target only once ffmpeg has
finished cleanly, so Ctrl-C or an error mid-render leaves nothing under the final name.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Literal

from ..config.schema import ScenarioError
from ..storage import shareable

__all__ = [
    "FrameWriter",
    "Kind",
    "atomic_dir",
    "output_kind",
    "parse_size",
    "shareable",
    "validate_fps",
]

Kind = Literal["mp4", "gif", "png-dir"]

_EXTENSIONS: dict[str, Kind] = {".mp4": "mp4", ".gif": "gif"}
#: smallest frame side [pixels] a frame lays out in (label, colour bar, drawing)
MIN_SIZE = 160


def output_kind(name: str | os.PathLike[str]) -> Kind:
    """The output kind that the file name ``name`` asks for.

    >>> output_kind("out.mp4"), output_kind("anim.GIF"), output_kind("frames/")
    ('mp4', 'gif', 'png-dir')
    """
    text = os.fspath(name)
    if text.endswith(("/", os.sep)):
        return "png-dir"
    suffix = Path(text).suffix.lower()
    if suffix in _EXTENSIONS:
        return _EXTENSIONS[suffix]
    if suffix == ".png":
        raise ScenarioError(
            f"--video {text}: a .png name is one picture; use --still {text} for one frame "
            f"or a folder name ending in / (e.g. frames/) for every frame as PNG"
        )
    raise ScenarioError(
        f"--video {text}: unknown output type {suffix or '(no extension)'!r}; use .mp4, "
        f".gif, or a folder name ending in / for PNG frames"
    )


def validate_fps(fps: float) -> float:
    """``fps`` as a float if it is a usable frame rate (0 < fps <= 240), else an error."""
    if not (isinstance(fps, int | float) and 0 < fps <= 240):
        raise ScenarioError(f"--fps {fps}: expected frames per second in (0, 240]")
    return float(fps)


def parse_size(text: str) -> tuple[int, int]:
    """``"640x480"`` as ``(640, 480)``: even numbers from 160 to 4096 (H.264 yuv420p).

    >>> parse_size("640x640")
    (640, 640)
    """
    w, sep, h = text.lower().partition("x")
    try:
        size = (int(w), int(h)) if sep else None
    except ValueError:
        size = None
    # below ~140 px the label and colour bar leave the drawing no room (matplotlib fails)
    if size is None or not all(MIN_SIZE <= v <= 4096 and v % 2 == 0 for v in size):
        raise ScenarioError(
            f"--size {text}: expected WIDTHxHEIGHT with even numbers in {MIN_SIZE}..4096, "
            "e.g. 640x640")
    return size


@contextmanager
def atomic_dir(target: Path) -> Iterator[Path]:
    """Yield a new temporary folder next to ``target``; rename it onto ``target`` on success.

    ``target`` must not exist, or be an empty folder (replaced); anything else is an error
    raised before any work is done.
    """
    target = Path(target)
    if target.exists() and (not target.is_dir() or any(target.iterdir())):
        raise ScenarioError(f"--video {target}/: exists and is not an empty folder")
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent))
    try:
        yield tmp
        if target.exists():
            target.rmdir()
        os.replace(tmp, target)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _ffmpeg_command(kind: Kind, size: tuple[int, int], fps: float, dest: Path) -> list[str]:
    import imageio_ffmpeg

    w, h = size
    cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-loglevel", "error", "-y",
           "-f", "rawvideo", "-pix_fmt", "rgba", "-s", f"{w}x{h}", "-r", f"{fps:g}",
           "-i", "-", "-an"]
    if kind == "mp4":
        cmd += ["-c:v", "libx264", "-pix_fmt", "yuv420p", "-preset", "veryfast",
                "-crf", "23", "-movflags", "+faststart", "-f", "mp4", str(dest)]
    elif kind == "gif":
        palette = "split[a][b];[a]palettegen=stats_mode=diff[p];[b][p]paletteuse=dither=none"
        cmd += ["-filter_complex", palette, "-f", "gif", str(dest)]
    else:
        cmd += ["-c:v", "png", "-f", "image2", "-start_number", "0",
                str(dest / "frame_%06d.png")]
    return cmd


class FrameWriter:
    """Pipe same-sized RGBA frames to the bundled ffmpeg; ``close()`` waits for it.

    Parameters
    ----------
    kind : the output kind (see :func:`output_kind`).
    dest : the temporary file (or folder, for ``"png-dir"``) that ffmpeg writes.
    size : (width, height) of every frame [pixels]; even for ``"mp4"``.
    fps : frames per second of the clip.
    """

    def __init__(self, kind: Kind, dest: Path, size: tuple[int, int], fps: float) -> None:
        if kind == "mp4" and (size[0] % 2 or size[1] % 2):
            raise ScenarioError(f"frame size {size[0]}x{size[1]}: H.264 needs even sizes")
        self.size = size
        self.frames = 0
        self._nbytes = size[0] * size[1] * 4
        self._proc = subprocess.Popen(
            _ffmpeg_command(kind, size, fps, dest),
            stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
            start_new_session=True,  # Ctrl-C reaches Python, which then aborts ffmpeg
        )

    def write(self, rgba: memoryview | bytes) -> None:
        """Send one frame: ``height * width * 4`` bytes, rows top to bottom."""
        if len(memoryview(rgba).cast("B")) != self._nbytes:
            raise ValueError(f"frame has {len(rgba)} bytes; expected {self._nbytes}")
        assert self._proc.stdin is not None
        try:
            self._proc.stdin.write(rgba)
        except BrokenPipeError:
            self._fail()
        self.frames += 1

    def close(self) -> None:
        """Finish the stream and wait; a failed ffmpeg is a :class:`ScenarioError`.

        Closing twice is harmless.
        """
        assert self._proc.stdin is not None
        if self._proc.returncode == 0:
            return
        try:
            self._proc.stdin.close()
        except BrokenPipeError:
            pass
        if self._proc.wait() != 0:
            self._fail()

    def abort(self) -> None:
        """Stop ffmpeg without finishing the file (after an error or Ctrl-C)."""
        if self._proc.poll() is None:
            self._proc.kill()
        self._proc.wait()
        for stream in (self._proc.stdin, self._proc.stderr):
            if stream is not None:
                try:
                    stream.close()
                except OSError:
                    pass

    def _fail(self) -> None:
        self._proc.wait()
        assert self._proc.stderr is not None
        lines = self._proc.stderr.read().decode(errors="replace").strip().splitlines()
        raise ScenarioError(f"ffmpeg failed: {lines[-1] if lines else 'no message'}")

    def __enter__(self) -> FrameWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()
