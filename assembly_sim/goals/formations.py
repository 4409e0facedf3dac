"""Formations: n points spelling a word, on a line, a box, a circle or a grid.

Every function returns an ``(n, 2)`` float array in scenario length units. Points are
ordered along the shape, so robot i of one formation is sent to point i of the next.
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from ..config.scenario import Formation

__all__ = ["box", "circle", "formation_points", "grid", "line", "word", "word_outline"]


def _sample_polylines(polylines: list[np.ndarray], n: int) -> np.ndarray:
    """n points evenly spaced by arc length along closed polylines, shape (n, 2).

    O(n) in one pass per coordinate: the points are sorted by arc length, so each
    segment's run of points is found by m searches into them (not n into the segments),
    and every coordinate is a 1-D gather (10^6 points in ~30 ms).
    """
    segments = []
    for poly in polylines:
        closed = np.vstack([poly, poly[:1]])
        segments.append(np.stack([closed[:-1], closed[1:]], axis=1))
    seg = np.concatenate(segments)  # (m, 2, 2)
    lengths = np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1)
    keep = lengths > 0
    if not keep.any():
        # A shape so small (1e-300 wide) that its lengths squared underflow to 0: sample
        # it scaled up to size 1, then scale the points back (normal sizes skip this).
        scale = float(np.abs(seg).max())
        if not 0 < scale < 1e-100 or not math.isfinite(1 / scale):
            return np.repeat(seg[:1, 0], n, axis=0)  # every vertex the same point
        return _sample_polylines([p / scale for p in polylines], n) * scale
    seg, lengths = seg[keep], lengths[keep]
    ends = np.cumsum(lengths)
    at = (np.arange(n) + 0.5) * (ends[-1] / n)
    # index[i] = #(ends <= at[i]) (searchsorted(ends, at, "right")), clipped to the last
    below = np.searchsorted(at, ends, side="left")  # #(at < ends[j]), non-decreasing
    runs = np.diff(below, prepend=0)
    index = np.repeat(np.arange(len(seg)), runs)
    index = np.concatenate([index, np.full(n - len(index), len(seg) - 1)])
    frac = (at - (ends - lengths)[index]) / lengths[index]
    out = np.empty((n, 2))
    for c in range(2):
        start, end = seg[:, 0, c], seg[:, 1, c]
        out[:, c] = start[index] + frac * (end - start)[index]
    return out


#: Where outlines are kept between processes (as numba keeps its JIT cache): next to
#: this module; a read-only install just computes them each time.
OUTLINE_CACHE = Path(__file__).resolve().parent / "__pycache__" / "outlines"


def _outline_key(text: str) -> str | None:
    """The cache file name of ``text``'s outline: a hash of the text, matplotlib's version
    and its font file's size and time (found without importing matplotlib), or None."""
    import hashlib
    import importlib.util
    from importlib import metadata

    try:
        spec = importlib.util.find_spec("matplotlib")
        if spec is None or not spec.submodule_search_locations:
            return None
        font = (Path(spec.submodule_search_locations[0]) / "mpl-data" / "fonts" / "ttf"
                / "DejaVuSans-Bold.ttf").stat()
        version = metadata.version("matplotlib")
    except (OSError, ValueError, metadata.PackageNotFoundError):
        return None
    ident = repr((text, version, font.st_size, font.st_mtime_ns, 1))
    return hashlib.sha256(ident.encode()).hexdigest()[:32] + ".npz"


def _cached_outline(name: str) -> tuple[np.ndarray, ...] | None:
    try:
        with np.load(OUTLINE_CACHE / name, allow_pickle=False) as data:
            return tuple(data[f"p{i}"] for i in range(len(data.files)))
    except Exception:  # noqa: BLE001 - absent, partial or foreign: compute it again
        return None


def _keep_outline(name: str, polygons: tuple[np.ndarray, ...]) -> None:
    import os
    import tempfile

    try:
        OUTLINE_CACHE.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=OUTLINE_CACHE, suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            # typed Any: numpy's stub lets ``**`` also fill its ``allow_pickle``
            arrays: dict[str, Any] = {f"p{i}": p for i, p in enumerate(polygons)}
            np.savez(fh, **arrays)
        os.replace(tmp, OUTLINE_CACHE / name)  # whole or not at all, for other processes
    except OSError:
        pass  # a read-only install: no cache


@lru_cache(maxsize=32)
def word_outline(text: str) -> tuple[np.ndarray, ...]:
    """The glyph outlines of ``text`` as closed polylines, 1 unit wide, centred at 0.

    matplotlib's bundled DejaVu Sans Bold supplies the glyphs, so every machine gets
    the same points (the thesis does not print its own word coordinates). They are kept
    on disk (:data:`OUTLINE_CACHE`, keyed by matplotlib's version and font file), so a
    run of a word formation does not import matplotlib (~0.2 s) after the first.
    """
    name = _outline_key(text)
    cached = _cached_outline(name) if name is not None else None
    if cached is not None:
        return cached
    polygons = _font_outline(text)
    if name is not None:
        _keep_outline(name, polygons)
    return polygons


def _font_outline(text: str) -> tuple[np.ndarray, ...]:
    """``word_outline`` computed from the font with matplotlib's TextPath."""
    import matplotlib
    from matplotlib.font_manager import FontProperties
    from matplotlib.textpath import TextPath

    # The font file matplotlib ships, never a same-named system font.
    bundled = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "DejaVuSans-Bold.ttf"
    prop = FontProperties(fname=bundled)
    path = TextPath((0.0, 0.0), text, size=1.0, prop=prop)
    polygons = [np.asarray(p, dtype=float) for p in path.to_polygons(closed_only=True)]
    polygons = [p[:-1] if np.allclose(p[0], p[-1]) else p for p in polygons if len(p) > 2]
    allpts = np.concatenate(polygons)
    low, high = allpts.min(axis=0), allpts.max(axis=0)
    scale = 1.0 / (high[0] - low[0])
    mid = (low + high) / 2
    return tuple((p - mid) * scale for p in polygons)


def word(text: str, n: int, center: tuple[float, float], width: float) -> np.ndarray:
    """n points along the outlines of ``text``, ``width`` wide, centred at ``center``."""
    polylines = [p * width for p in word_outline(text)]
    return _sample_polylines(polylines, n) + np.asarray(center)


def line(n: int, center: tuple[float, float], length: float, angle: float = 0.0) -> np.ndarray:
    """n evenly spaced points on a segment of ``length`` through ``center`` at ``angle``."""
    s = np.linspace(-0.5, 0.5, n) * length if n > 1 else np.zeros(1)
    direction = np.array([math.cos(angle), math.sin(angle)])
    return np.asarray(center) + s[:, None] * direction


def box(n: int, center: tuple[float, float], width: float, height: float) -> np.ndarray:
    """n points evenly spaced around the outline of a ``width`` x ``height`` rectangle."""
    w, h = width / 2, height / 2
    corners = np.array([[-w, -h], [w, -h], [w, h], [-w, h]])
    return _sample_polylines([corners], n) + np.asarray(center)


def circle(n: int, center: tuple[float, float], radius: float) -> np.ndarray:
    """n points at polar angles 2 pi i / n, i = 1..n (as Fig. 3.2's initial circle)."""
    phi = 2 * math.pi * np.arange(1, n + 1) / n
    return np.asarray(center) + radius * np.stack([np.cos(phi), np.sin(phi)], axis=1)


def grid(n: int, center: tuple[float, float], width: float, height: float) -> np.ndarray:
    """n points filling a ``width`` x ``height`` rectangle row by row, as square as fits."""
    cols = max(1, math.ceil(math.sqrt(n * width / height)))
    rows = math.ceil(n / cols)
    i = np.arange(n)
    u = (i % cols + 0.5) / cols - 0.5 if cols > 1 else np.zeros(n)
    v = (i // cols + 0.5) / rows - 0.5 if rows > 1 else np.zeros(n)
    return np.asarray(center) + np.stack([u * width, v * height], axis=1)


def formation_points(spec: Formation, n: int) -> np.ndarray:
    """The (n, 2) points of a validated :class:`Formation`."""
    match spec.shape:
        case "word":
            return word(spec.text, n, spec.center, spec.width)
        case "line":
            return line(n, spec.center, spec.width, spec.angle)
        case "box":
            return box(n, spec.center, spec.width, spec.height)
        case "circle":
            return circle(n, spec.center, spec.radius)
        case "grid":
            return grid(n, spec.center, spec.width, spec.height)
        case "point":
            return np.tile(np.asarray(spec.center, dtype=float), (n, 1))
        case "points" | "trajectory":  # a trajectory's goals at step 0
            return np.asarray(spec.points, dtype=float).reshape(n, 2)
        case "mean":
            raise ValueError("the ensemble-mean goal is measured from poses, not a formation")
    raise AssertionError(spec.shape)


def formation_headings(
    spec: Formation, points: np.ndarray, rng: np.random.Generator
) -> np.ndarray:
    """Initial headings (n,) [rad] for a start formation."""
    n = len(points)
    match spec.headings:
        case "constant":
            return np.full(n, float(spec.heading))
        case "random":
            return rng.uniform(0.0, 2 * math.pi, n)
        case "polar":
            d = points - np.asarray(spec.center)
            return np.mod(np.arctan2(d[:, 1], d[:, 0]), 2 * math.pi)
    raise AssertionError(spec.headings)
