"""A part as the planner sees it: its outline, pivot, symmetry, and where discs push it.

Every position here is in the part's own (body) frame unless a name says ``world``. The
body frame is the frame of the part's pose ``[x, y, angle]`` (pymunk's body origin); the
*pivot* is the outline's centroid, about which the planner turns the part and through
which it pushes it (a uniform part's centre of mass and of friction).

Contacts are where a robot's centre is when the disc of radius ``r`` just touches the
outline: a push in direction ``d`` places the disc behind the part and slides it along
``d`` until it touches (:func:`contact`). Two robots push a part without turning it when
they sit on either side of the line through the pivot along ``d`` (:meth:`PartShape.push_contacts`);
two robots on opposite faces near opposite ends, pushing in opposite directions, turn
it about the pivot (a couple; :meth:`PartShape.turn_contacts`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..config.geometry import rotational_symmetry
from .geometry import area_centroid, convex_hull, rotate

__all__ = ["Contact", "PartShape", "contact", "contacts_along"]


#: Half-angle of the friction cone a contact force may lean within [deg]: atan(0.2) is
#: 11.3 for the default robot-part friction; a smaller value keeps a margin.
FRICTION_DEG = 5.0
#: Pushing robots touch the outline at least this far from a corner [length].
CORNER_MARGIN = 0.8
#: Two robots on one face push it only if neither side of the line through the pivot has
#: less than this fraction of the face.
FACE_CENTRE = 0.35


def _ray_hits(origins: np.ndarray, direction: np.ndarray, polygon: np.ndarray,
              radius: float) -> np.ndarray:
    """For each of ``origins`` (m, 2), the smallest t >= 0 at which a disc of ``radius``
    centred at ``origin + t direction`` touches the convex ``polygon`` (inf if never);
    ``direction`` is a unit vector. Shape (m,)."""
    o = np.asarray(origins, dtype=float).reshape(-1, 2)
    d = np.asarray(direction, dtype=float)
    p = polygon
    e = np.roll(p, -1, axis=0) - p
    lengths = np.hypot(e[:, 0], e[:, 1])
    normals = np.stack([e[:, 1], -e[:, 0]], axis=-1) / lengths[:, None]
    best = np.full(len(o), np.inf)
    # offset edges a_i + s e_i (s in [0, 1]) against o + t d: solve [d, -e] (t, s) = a - o
    a = p + radius * normals
    det = d[0] * (-e[:, 1]) - d[1] * (-e[:, 0])  # (v,)
    rel = a[None, :, :] - o[:, None, :]  # (m, v, 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (rel[..., 0] * (-e[:, 1]) - rel[..., 1] * (-e[:, 0])) / det
        s = (d[0] * rel[..., 1] - d[1] * rel[..., 0]) / det
    ok = (np.abs(det) > 1e-12) & (s >= -1e-12) & (s <= 1.0 + 1e-12) & (t >= 0.0)
    best = np.minimum(best, np.where(ok, t, np.inf).min(axis=1))
    # rounded corners |o + t d - p_i| = r
    w = o[:, None, :] - p[None, :, :]
    b = (w * d).sum(axis=-1)
    disc = b * b - ((w * w).sum(axis=-1) - radius * radius)
    with np.errstate(invalid="ignore"):
        tc = -b - np.sqrt(disc)
    okc = (disc >= 0.0) & (tc >= 0.0)
    return np.minimum(best, np.where(okc, tc, np.inf).min(axis=1))


def _closest_points(polygon: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The boundary point of ``polygon`` nearest each of ``points`` (m, 2), shape (m, 2)."""
    return _closest_edges(polygon, points)[0]


def _closest_edges(polygon: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The boundary point of ``polygon`` nearest each of ``points`` (m, 2), and the index
    of its edge (edge i runs from vertex i to i + 1): shapes (m, 2) and (m,)."""
    p = polygon
    d = np.roll(p, -1, axis=0) - p
    x = np.asarray(points, dtype=float).reshape(-1, 2)
    rel = x[:, None, :] - p[None, :, :]
    t = np.clip((rel * d).sum(axis=-1) / (d * d).sum(axis=1), 0.0, 1.0)
    closest = p[None] + t[..., None] * d[None]
    dist = np.hypot(*(closest - x[:, None, :]).transpose(2, 0, 1))
    edge = np.argmin(dist, axis=1)
    return closest[np.arange(len(x)), edge], edge


def contacts_along(polygon: np.ndarray, pivot: np.ndarray, direction: np.ndarray,
                   laterals: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Robot centres (m, 2) touching ``polygon`` from behind for a push along
    ``direction`` on the lines ``laterals`` (m,) to the left of the pivot, and the signed
    angle from the push to the inward surface normal there (m,) [deg, counter-clockwise
    positive]; NaN / 180 where a line misses."""
    d = np.asarray(direction, dtype=float)
    d = d / math.hypot(d[0], d[1])
    n = np.array([-d[1], d[0]])
    lat = np.asarray(laterals, dtype=float).reshape(-1)
    reach = float(np.abs(polygon - pivot).max()) * 2.0 + 4.0 * radius + 1.0
    origins = pivot[None] + lat[:, None] * n[None] - reach * d[None]
    t = _ray_hits(origins, d, polygon, radius)
    points = origins + np.where(np.isfinite(t), t, np.nan)[:, None] * d[None]
    angles = np.full(len(lat), 180.0)
    hit = np.isfinite(t)
    if hit.any():
        normal = points[hit] - _closest_points(polygon, points[hit])
        norm = np.maximum(np.hypot(normal[:, 0], normal[:, 1]), 1e-12)
        inward = -normal / norm[:, None]
        angles[hit] = np.degrees(np.arctan2(d[0] * inward[:, 1] - d[1] * inward[:, 0],
                                            inward @ d))
    return points, angles


def contact(polygon: np.ndarray, pivot: np.ndarray, direction: np.ndarray, lateral: float,
            radius: float) -> np.ndarray | None:
    """Robot centre (2,) touching ``polygon`` from behind for a push along ``direction``.

    The disc travels along ``direction`` on the line ``lateral`` to the left of the pivot
    (left of ``direction``) and stops where it first touches; None if that line misses.
    """
    points, _ = contacts_along(polygon, pivot, direction, np.array([lateral]), radius)
    return None if np.isnan(points[0, 0]) else points[0]


@dataclass(frozen=True)
class Contact:
    """Where one robot pushes: its centre at contact and the direction it pushes in,
    both in the part frame (length; unit vector)."""

    point: np.ndarray
    push: np.ndarray

    def standoff(self, gap: float) -> np.ndarray:
        """The centre ``gap`` back from contact, against the push (part frame)."""
        return self.point - gap * self.push


@dataclass(frozen=True)
class PartShape:
    """A convex part outline in its body frame.

    Parameters
    ----------
    vertices : (v, 2) outline [length]; any order (the convex hull is taken).

    Attributes
    ----------
    hull : (h, 2) counter-clockwise convex hull.
    pivot : (2,) centroid of the hull, the point the planner turns the part about.
    symmetry : rotational symmetry order of the hull (2 for a diamond or a rectangle, 4 for
        a square): ``config.geometry.rotational_symmetry``, as the assembly metric uses.
    radius : largest distance from the pivot to a vertex [length].
    """

    vertices: np.ndarray
    hull: np.ndarray = field(init=False, repr=False)
    pivot: np.ndarray = field(init=False, repr=False)
    symmetry: int = field(init=False)
    radius: float = field(init=False)
    _pushes: dict = field(init=False, repr=False, compare=False, default_factory=dict)

    def __post_init__(self) -> None:
        hull = convex_hull(np.asarray(self.vertices, dtype=float))
        _, pivot = area_centroid(hull)
        object.__setattr__(self, "hull", hull)
        object.__setattr__(self, "pivot", pivot)
        object.__setattr__(self, "symmetry", rotational_symmetry(hull))
        object.__setattr__(self, "radius", float(np.hypot(*(hull - pivot).T).max()))

    # -- poses ----------------------------------------------------------------------------

    def world(self, pose: np.ndarray) -> np.ndarray:
        """The hull in the world at ``pose`` ``[x, y, angle]``, shape (h, 2)."""
        return rotate(self.hull, float(pose[2])) + np.asarray(pose[:2], dtype=float)

    def pivot_world(self, pose: np.ndarray) -> np.ndarray:
        """The pivot in the world at ``pose``, shape (2,)."""
        return rotate(self.pivot, float(pose[2])) + np.asarray(pose[:2], dtype=float)

    def pose_at(self, pivot_world: np.ndarray, angle: float) -> np.ndarray:
        """The pose ``[x, y, angle]`` that puts the pivot at ``pivot_world``, shape (3,)."""
        origin = np.asarray(pivot_world, dtype=float) - rotate(self.pivot, angle)
        return np.array([origin[0], origin[1], angle])

    def nearest_angle(self, target: float, current: float) -> float:
        """The angle equivalent to ``target`` under the part's symmetry that is nearest
        ``current`` [rad] (a diamond never needs to turn by more than 90 degrees)."""
        period = 2.0 * math.pi / self.symmetry
        return target + period * round((current - target) / period)

    def width(self, direction: np.ndarray) -> tuple[float, float]:
        """The hull's extent to the right and left of the line through the pivot along
        ``direction`` (part frame): (right >= 0, left >= 0) [length]."""
        d = np.asarray(direction, dtype=float)
        n = np.array([-d[1], d[0]]) / math.hypot(d[0], d[1])
        side = (self.hull - self.pivot) @ n
        return float(max(-side.min(), 0.0)), float(max(side.max(), 0.0))

    # -- contacts ---------------------------------------------------------------------------

    def push_contacts(self, direction: np.ndarray, radius: float, count: int = 2,
                      gap: float = 0.2, reach: float = 0.75) -> tuple[Contact, ...]:
        """Robots that push the part along ``direction`` (part frame) without turning it.

        Two robots go on either side of the line through the pivot along ``direction``,
        each at least a quarter of the narrower half-width off it (so the part cannot
        turn away from either), within ``reach`` of the half-widths, at least
        ``2 radius + gap`` apart and touching at least :data:`CORNER_MARGIN` from a
        corner, where the outline faces the push most squarely: the pair whose worst
        contact normal (within a robot radius either side of each robot, for robots that
        land a little off) is nearest the push, the wider among equally square pairs. A
        part too narrow for two, or ``count = 1``: one robot on the line.
        """
        return self._push(direction, radius, count, gap, reach)[0]

    def push_quality(self, direction: np.ndarray, radius: float, count: int = 2,
                     reach: float = 0.75) -> float:
        """How squarely :meth:`push_contacts` push along ``direction`` (part frame): the
        largest angle between the push and a contact's surface normal near it [deg]
        (0: both robots on a face square to the push; 30: a diamond pushed across its
        long axis, from its blunt corner), plus 90 when both normals lean to the same
        side (a single slanted face: the part slides off sideways)."""
        return self._push(direction, radius, count, 0.2, reach)[1]

    def push_alignment(self, direction: np.ndarray, radius: float, count: int = 2,
                       reach: float = 0.75) -> float:
        """How far the part turns while :meth:`push_contacts` push it along
        ``direction`` [deg, counter-clockwise]: on a corner, until the push bisects the
        corner's two faces (they turn it back from either side); on a face, not at all."""
        return self._push(direction, radius, count, 0.2, reach)[2]

    def quality_table(self, radius: float, reach: float = 0.75, faces: bool = True
                      ) -> np.ndarray:
        """:meth:`push_quality` of the pushes along part-frame angles 0, 1, ..., 359 deg,
        shape (360,); with ``faces = False`` face pushes score 100 more (cached)."""
        key = ("table", float(radius), float(reach), bool(faces))
        if key not in self._pushes:
            out = np.empty(360)
            for deg in range(360):
                d = np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg))])
                _, q, _, face = self._push(d, radius, 2, 0.2, reach)
                out[deg] = q + (100.0 if face and not faces else 0.0)
            self._pushes[key] = out
        table: np.ndarray = self._pushes[key]
        return table

    def push_on_face(self, direction: np.ndarray, radius: float, count: int = 2,
                     reach: float = 0.75) -> bool:
        """Whether :meth:`push_contacts` push on one face (else on a corner, two faces).

        A corner push is self-aligning: the part turns until the push bisects the
        corner and stays so. A face push is only neutral: small turns add up over a long
        push until the part slides off one robot (a triangle pushed 50 units on its long
        face turned 90 degrees), so long pushes go on corners."""
        return self._push(direction, radius, count, 0.2, reach)[3]

    def _push(self, direction: np.ndarray, radius: float, count: int, gap: float,
              reach: float) -> tuple[tuple[Contact, ...], float, float, bool]:
        d = np.asarray(direction, dtype=float)
        d = d / math.hypot(d[0], d[1])
        # the planner asks about the same pushes often (turns are searched degree by degree)
        key = (float(d[0]), float(d[1]), float(radius), int(count), float(gap), float(reach))
        if key not in self._pushes:
            self._pushes[key] = self._search_push(d, radius, count, gap, reach)
        return self._pushes[key]

    def _search_push(self, d: np.ndarray, radius: float, count: int, gap: float,
                     reach: float) -> tuple[tuple[Contact, ...], float, float, bool]:
        right, left = self.width(d)
        step = 0.05
        offsets = np.arange(-reach * right, reach * left + 1e-9, step)
        points, angles = contacts_along(self.hull, self.pivot, d, offsets, radius)
        width = max(1, int(round(radius / step)))

        def window(values: np.ndarray, how: str) -> np.ndarray:
            padded = np.pad(values, width, mode="edge")
            view = np.lib.stride_tricks.sliding_window_view(padded, 2 * width + 1)
            return view.max(axis=1) if how == "max" else view.min(axis=1)

        worst = window(np.abs(angles), "max")
        high, low = window(angles, "max"), window(angles, "min")
        # a robot that touches near a corner slips round it when the part turns a little
        touch, edge = _closest_edges(self.hull, np.nan_to_num(points))
        corner = np.hypot(*(touch[:, None, :] - self.hull[None]).transpose(2, 0, 1)).min(axis=1)
        worst = np.where(corner >= CORNER_MARGIN, worst, 180.0)
        centre = int(np.argmin(np.abs(offsets)))
        single = ((Contact(points[centre], d),), float(worst[centre]), 0.0, True) \
            if not np.isnan(points[centre, 0]) else ((), 180.0, 0.0, True)
        if count < 2:
            return single
        neg = np.flatnonzero(offsets < -0.5 * gap)
        pos = np.flatnonzero(offsets > 0.5 * gap)
        if not len(neg) or not len(pos):
            return single
        grid_a, grid_b = np.meshgrid(neg, pos, indexing="ij")
        a, b = grid_a.ravel(), grid_b.ravel()
        fits = offsets[b] - offsets[a] >= 2 * radius + gap
        if not fits.any():
            return single
        # both robots well off the pivot line: a robot near it has no lever against turning
        lever = 0.25 * min(right, left)
        fits &= (-offsets[a] >= lever) & (offsets[b] >= lever)
        if not fits.any():
            return single
        a, b = a[fits], b[fits]
        # The two contact forces (each within FRICTION_DEG of its normal) must be able to
        # add up along the push for every normal within the window: their normals may not
        # both lean to one side, or the part slides off sideways (a single slanted face).
        cone = FRICTION_DEG
        balanced = (np.minimum(high[a], high[b]) <= cone) & (np.maximum(low[a], low[b]) >= -cone)
        # Two robots on one face hold the part only when the pivot is near the face's
        # middle: off-centre, the nearer robot carries most of the load, and when the
        # other lags the part spins about it (the friction torque is that of the force,
        # not of a lever). A corner (two faces) cradles the part and turns it back.
        n = np.array([-d[1], d[0]])
        ends = np.stack([self.hull, np.roll(self.hull, -1, axis=0)], axis=1)  # (v, 2, 2)
        span = (ends - self.pivot) @ n  # lateral coordinates of each edge's ends
        lo, hi = span.min(axis=1), span.max(axis=1)
        centred = np.minimum(-lo, hi) >= FACE_CENTRE * (hi - lo)
        same = edge[a] == edge[b]
        balanced &= ~same | centred[edge[a]]
        quality = np.maximum(worst[a], worst[b]) + np.where(balanced, 0.0, 90.0)
        square = np.round(quality / 5.0)
        wide = np.minimum(-offsets[a], offsets[b])
        j = int(np.lexsort((-wide, square))[0])  # squarest, then widest (first on ties)
        pair = (int(a[j]), int(b[j]))
        if np.isnan(points[list(pair), 0]).any():
            return single
        # on a corner the part turns until the push bisects its two faces
        align = 0.0 if same[j] else -0.5 * float(angles[pair[0]] + angles[pair[1]])
        return (tuple(Contact(points[i], d) for i in pair), float(quality[j]), align,
                bool(same[j]))

    def principal_axis(self) -> np.ndarray:
        """Unit vector (part frame) along which the hull is longest through the pivot."""
        rel = self.hull - self.pivot
        best, axis = -1.0, np.array([1.0, 0.0])
        for v in rel:  # the longest axis of a convex polygon runs through a vertex
            norm = math.hypot(v[0], v[1])
            if norm < 1e-12:
                continue
            u = v / norm
            extent = float((rel @ u).max() - (rel @ u).min())
            if extent > best + 1e-9:
                best, axis = extent, u
        return axis

    def turn_contacts(self, sign: float, radius: float, gap: float = 0.4) -> tuple[Contact, ...]:
        """Two robots that turn the part about its pivot, counter-clockwise for
        ``sign > 0``, each pushing square to a face (a robot that pushes a face at a
        slant slides along it).

        Every pair of points on two different faces (at least :data:`CORNER_MARGIN`
        from a corner, the robots ``2 radius + gap`` apart) whose face normals both turn
        the part the right way is scored by the smaller of the two levers (the torque of a
        unit push) times how nearly the two pushes cancel (``1 - |n1 + n2| / 2``: a couple
        turns the part without pushing it away); the best pair is taken.
        """
        s = 1.0 if sign > 0 else -1.0
        hull = self.hull
        ends = np.roll(hull, -1, axis=0)
        points, normals, edges = [], [], []
        for e, (a, b) in enumerate(zip(hull, ends, strict=True)):
            length = float(math.hypot(*(b - a)))
            if length <= 2 * CORNER_MARGIN:
                continue
            t = np.arange(CORNER_MARGIN, length - CORNER_MARGIN + 1e-9, 0.1) / length
            pts = a + t[:, None] * (b - a)
            tangent = (b - a) / length
            inward = np.array([-tangent[1], tangent[0]])  # left of a CCW edge: inside
            points.append(pts)
            normals.append(np.broadcast_to(inward, pts.shape))
            edges.append(np.full(len(pts), e))
        if not points:
            return ()
        p = np.vstack(points)
        n = np.vstack(normals)
        edge = np.concatenate(edges)
        rel = p - self.pivot
        lever = s * (rel[:, 0] * n[:, 1] - rel[:, 1] * n[:, 0])
        good = np.flatnonzero(lever > 1e-6)
        if len(good) < 2:
            return ()
        centre = p - radius * n  # robot centres touching each face from outside
        grid_i, grid_j = np.meshgrid(good, good, indexing="ij")
        i, j = grid_i.ravel(), grid_j.ravel()
        keep = (edge[i] < edge[j]) & (np.hypot(*(centre[i] - centre[j]).T) >= 2 * radius + gap)
        if not keep.any():
            return ()
        i, j = i[keep], j[keep]
        cancel = 1.0 - 0.5 * np.hypot(*(n[i] + n[j]).T)
        score = np.minimum(lever[i], lever[j]) * cancel
        best = int(np.argmax(score))  # first of equal scores: deterministic
        return tuple(Contact(centre[m], n[m]) for m in (int(i[best]), int(j[best])))
