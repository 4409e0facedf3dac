"""Did three diamonds form the hexagon? Pure functions on a (3, 3) part-pose array.

A regular hexagon splits into three 60/120-degree rhombi that share one 120-degree corner
at the hexagon's centre and are rotated by 120 degrees from each other. A diamond of the
demo has its long axis along the part x axis and its 120-degree corners at
``(0, +-h)``, ``h = 5 / sqrt(3)``, in the part frame. So the hexagon is formed when

1. one 120-degree corner of each diamond meets at a common point: the *corner spread*,
   the largest pairwise distance between the three chosen corners (the choice, one of
   the two corners per diamond, minimises it), is ~0 [length];
2. the long axes pairwise differ by 60 degrees modulo 180 (120 is -60 modulo 180): the
   *orientation error* is the largest deviation from that over the three pairs [deg].

Overlap is impossible for rigid bodies, so these two conditions pin down the hexagon.
Poses are ``[x, y, angle]`` rows in the world frame (lengths, radians).
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass

import numpy as np

from ..config.parts import HEXAGON_ANGLE_TOL_DEG as ANGLE_TOL_DEG
from ..config.parts import HEXAGON_SPREAD_TOL as SPREAD_TOL
from .poses import wrap

__all__ = [
    "AssemblyScore",
    "assembly_score",
    "fitted_placement",
    "placement_of",
    "score_of",
    "slot_poses",
    "corner_points",
    "corner_spread",
    "orientation_error_deg",
]

#: Half the short diagonal of the demo's diamond: its 120-degree corners are at (0, +-H).
H = 5.0 / math.sqrt(3.0)


def corner_points(poses: np.ndarray, half_diagonal: float = H) -> np.ndarray:
    """World positions of each part's two 120-degree corners, shape (k, 2, 2).

    ``out[i, s]`` is the corner at part-frame ``(0, +h)`` (``s = 0``) or ``(0, -h)``
    (``s = 1``) of part i.

    >>> np.round(corner_points(np.array([[1.0, 2.0, math.pi / 2]]), 1.0), 6).tolist()
    [[[0.0, 2.0], [2.0, 2.0]]]
    """
    poses = np.asarray(poses, dtype=float)
    # part-frame (0, h) rotated by angle a is h * (-sin a, cos a)
    ox = half_diagonal * -np.sin(poses[:, 2])
    oy = half_diagonal * np.cos(poses[:, 2])
    out = np.empty((len(poses), 2, 2))
    out[:, 0, 0] = poses[:, 0] + ox
    out[:, 0, 1] = poses[:, 1] + oy
    out[:, 1, 0] = poses[:, 0] - ox
    out[:, 1, 1] = poses[:, 1] - oy
    return out


@functools.lru_cache(maxsize=8)
def _choices(k: int) -> tuple[np.ndarray, np.ndarray]:
    """Every choice of one corner per part, in ``itertools.product`` order (2^k, k), and
    the part index to pick them with (1, k): fixed per ``k``, made once."""
    choices = np.array(list(itertools.product((0, 1), repeat=k)))
    rows = np.arange(k)[None, :]
    choices.flags.writeable = rows.flags.writeable = False
    return choices, rows


def corner_spread(poses: np.ndarray, half_diagonal: float = H) -> tuple[float, np.ndarray]:
    """Smallest spread of one 120-degree corner per part, and the chosen corners.

    Parameters
    ----------
    poses : (k, 3) part poses.
    half_diagonal : h [length].

    Returns
    -------
    spread : largest pairwise distance between the chosen corners [length].
    corners : (k, 2) the chosen corners.
    """
    corners = corner_points(poses, half_diagonal)
    k = corners.shape[0]
    if not k:
        return math.inf, corners[:, 0]
    # every choice of one corner per part at once, in itertools.product order (the first
    # smallest spread wins, as a loop over the choices would pick it)
    choices, rows = _choices(k)
    pts = corners[rows, choices]                                     # (2^k, k, 2)
    diff = pts[:, :, None, :] - pts[:, None, :, :]
    spreads = np.sqrt((diff * diff).sum(axis=-1)).max(axis=(1, 2))
    i = int(np.argmin(spreads))
    return float(spreads[i]), pts[i]


def orientation_error_deg(angles: np.ndarray) -> float:
    """Largest pairwise deviation of the long axes from 60 degrees modulo 180 [deg].

    >>> orientation_error_deg(np.radians([-90.0, -30.0, 30.0]))
    0.0
    >>> round(orientation_error_deg(np.radians([0.0, 62.0, 119.0])), 6)  # 119 - 62 = 57
    3.0
    """
    axis = np.degrees(np.asarray(angles, dtype=float)) % 180.0
    worst = 0.0
    for i, j in itertools.combinations(range(axis.size), 2):
        diff = (axis[i] - axis[j]) % 180.0
        worst = max(worst, min(abs(diff - 60.0), abs(diff - 120.0)))
    return float(worst)


@dataclass(frozen=True)
class AssemblyScore:
    """The hexagon metric of one final part configuration.

    Attributes
    ----------
    corner_spread : largest distance between the three meeting corners [length].
    orientation_error_deg : largest deviation from 60 deg mod 180 between long axes [deg].
    meeting_point : (x, y) centroid of the meeting corners, the hexagon's centre [length].
    success : both within their tolerances.
    spread_tol, angle_tol_deg : the tolerances used.
    """

    corner_spread: float
    orientation_error_deg: float
    meeting_point: tuple[float, float]
    success: bool
    spread_tol: float
    angle_tol_deg: float

    def to_dict(self) -> dict[str, object]:
        """Plain JSON-ready data (the ``assembly`` block of summary.json)."""
        return {
            "corner_spread": self.corner_spread,
            "orientation_error_deg": self.orientation_error_deg,
            "meeting_point": list(self.meeting_point),
            "success": self.success,
            "spread_tol": self.spread_tol,
            "angle_tol_deg": self.angle_tol_deg,
        }


def assembly_score(
    poses: np.ndarray,
    spread_tol: float = SPREAD_TOL,
    angle_tol_deg: float = ANGLE_TOL_DEG,
    half_diagonal: float = H,
) -> AssemblyScore:
    """Score (3, 3) part poses ``[x, y, angle]`` against the hexagon.

    >>> hexagon = [[0.0, -H, 0.0], [H * 0.8660254, H / 2, 2 * math.pi / 3],
    ...            [-H * 0.8660254, H / 2, -2 * math.pi / 3]]
    >>> score = assembly_score(np.array(hexagon))
    >>> score.success, round(score.corner_spread, 6), round(score.orientation_error_deg, 6)
    (True, 0.0, 0.0)
    """
    poses = np.asarray(poses, dtype=float)
    if poses.ndim != 2 or poses.shape[1] != 3:
        raise ValueError(f"part poses must have shape (k, 3), got {poses.shape}")
    spread, corners = corner_spread(poses, half_diagonal)
    return score_of(poses, spread, corners, spread_tol, angle_tol_deg)


def score_of(poses: np.ndarray, spread: float, corners: np.ndarray,
             spread_tol: float = SPREAD_TOL, angle_tol_deg: float = ANGLE_TOL_DEG
             ) -> AssemblyScore:
    """:func:`assembly_score` from the :func:`corner_spread` of ``poses`` (``spread``,
    ``corners``), for a caller that has it already: the same floats."""
    error = orientation_error_deg(poses[:, 2])
    centre = corners.mean(axis=0)
    return AssemblyScore(
        corner_spread=spread,
        orientation_error_deg=error,
        meeting_point=(float(centre[0]), float(centre[1])),
        success=bool(spread <= spread_tol and error <= angle_tol_deg),
        spread_tol=float(spread_tol),
        angle_tol_deg=float(angle_tol_deg),
    )


def slot_poses(centre: tuple[float, float], rotation: float,
               half_diagonal: float = H) -> np.ndarray:
    """The hexagon's three slots as part poses ``[x, y, angle]``, shape (3, 3).

    Slot k holds a diamond whose long axis is at ``rotation + 2 pi k / 3`` [rad] and whose
    part-frame corner ``(0, +h)`` lies on ``centre``.

    >>> s = slot_poses((0.0, 0.0), 0.0)
    >>> corner_spread(s)[0] < 1e-12, orientation_error_deg(s[:, 2]) < 1e-9
    (True, True)
    """
    angles = rotation + _THIRDS
    cx, cy = centre
    out = np.empty((3, 3))
    out[:, 0] = cx + half_diagonal * np.sin(angles)
    out[:, 1] = cy - half_diagonal * np.cos(angles)
    out[:, 2] = angles
    return out


#: the slots' directions from the first [rad]
_THIRDS = 2.0 * math.pi * np.arange(3) / 3.0
_THIRDS.flags.writeable = False


def fitted_placement(poses: np.ndarray, half_diagonal: float = H
                     ) -> tuple[tuple[float, float], float, np.ndarray]:
    """The hexagon closest to three diamonds where they are: ``(centre, rotation, slots)``.

    The centre is the meeting point of their chosen corners (:func:`corner_spread`); each
    diamond's slot direction is that of its centre seen from there (a slot's centre lies
    ``h`` from the meeting point at ``angle - 90`` degrees), and the rotation is the
    circular mean over the three of that direction less its slot's ``2 pi k / 3``, the
    slots assigned by direction. ``slots[i]`` is part i's slot, its angle the equivalent
    (modulo the diamond's half turn) nearest to the part's own.

    >>> poses = slot_poses((1.0, 2.0), 0.3)[[2, 0, 1]]
    >>> centre, rotation, slots = fitted_placement(poses)
    >>> np.allclose(centre, (1.0, 2.0)), round(rotation, 9), np.allclose(slots, poses)
    (True, 0.3, True)
    """
    poses = np.asarray(poses, dtype=float)
    _, corners = corner_spread(poses, half_diagonal)
    return placement_of(poses, corners, half_diagonal)


#: the slot orders :func:`fitted_placement` tries, in ``itertools.permutations`` order, and
#: their slot directions ``2 pi k / 3`` (6, 3) [rad]
_ORDERS = np.array(list(itertools.permutations(range(3))))
_ORDER_SLOTS = 2.0 * math.pi * _ORDERS / 3.0
_ORDER_SLOTS.flags.writeable = False


def placement_of(poses: np.ndarray, corners: np.ndarray, half_diagonal: float = H
                 ) -> tuple[tuple[float, float], float, np.ndarray]:
    """:func:`fitted_placement` from the corners :func:`corner_spread` chose for ``poses``
    (for a caller that has them already: the same floats)."""
    centre = corners.mean(axis=0)
    seen = np.arctan2(poses[:, 1] - centre[1], poses[:, 0] - centre[0]) + math.pi / 2
    # every slot order at once: row r is what a loop over the orders computes for order r
    # (each element the same operations; a row's mean sums its three in order)
    zs = np.exp(1j * (seen[None, :] - _ORDER_SLOTS)).mean(axis=1)
    sizes = [abs(z) for z in zs]  # the scalar abs: np.abs on the array may round otherwise
    best = 0
    for r in range(1, len(sizes)):  # the first largest wins, as in a loop (NaN never wins)
        if sizes[r] > sizes[best]:
            best = r
    angle = float(np.angle(zs[best]))
    # the three slots turned by 120 degrees are the same hexagon: keep |rotation| <= 60
    rotation = float(wrap(angle, 2.0 * math.pi / 3.0))
    slot = (_ORDER_SLOTS[best] + angle - rotation) % (2.0 * math.pi)
    slots = slot_poses((float(centre[0]), float(centre[1])), rotation, half_diagonal)
    # slots[k] with k = order[i] belongs to part i
    k = np.rint(slot / (2.0 * math.pi / 3.0)).astype(int) % 3
    mine = slots[k].copy()
    mine[:, 2] = poses[:, 2] + wrap(mine[:, 2] - poses[:, 2], math.pi)
    return (float(centre[0]), float(centre[1])), rotation, mine
