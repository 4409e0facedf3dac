"""The targets' fast paths against their plain definitions, bit for bit.

``assembly.hexagon`` (corners, spread, fitted placement), ``assembly.poses.wrap`` and
``assembly.targets.Targets`` (its kept fits, its slot orders evaluated at once) were made
faster for closed-loop runs, which ask for them every control step. The plain definitions
below are the code as it was before (each a loop or a numpy expression on one item); every
fast path must give the same floats for any poses, or a closed-loop run's results change.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from assembly_sim.assembly import hexagon, poses
from assembly_sim.assembly.targets import Targets
from assembly_sim.config.parts import Part, Target

# -- the plain definitions ---------------------------------------------------------------


def plain_wrap(angle, period=2.0 * math.pi):
    with np.errstate(invalid="ignore"):  # inf: NaN, as the fast path gives
        out = (np.asarray(angle, dtype=float) + period / 2) % period - period / 2
    return float(out) if np.ndim(out) == 0 else out


def plain_corner_points(p, h):
    p = np.asarray(p, dtype=float)
    offset = h * np.stack([-np.sin(p[:, 2]), np.cos(p[:, 2])], axis=-1)
    centre = p[:, :2]
    return np.stack([centre + offset, centre - offset], axis=1)


def plain_corner_spread(p, h):
    corners = plain_corner_points(p, h)
    k = corners.shape[0]
    best = None
    for choice in itertools.product((0, 1), repeat=k):  # one corner per part, each choice
        pts = corners[np.arange(k), list(choice)]
        diff = pts[:, None, :] - pts[None, :, :]
        spread = float(np.sqrt((diff * diff).sum(axis=-1)).max())
        if best is None or spread < best[0]:
            best = (spread, pts)
    assert best is not None
    return best


def plain_fitted_placement(p, h):
    p = np.asarray(p, dtype=float)
    _, corners = plain_corner_spread(p, h)
    centre = corners.mean(axis=0)
    seen = np.arctan2(p[:, 1] - centre[1], p[:, 0] - centre[0]) + math.pi / 2
    best = None
    for order in itertools.permutations(range(3)):
        slot = 2.0 * math.pi * np.array(order) / 3.0
        z = np.exp(1j * (seen - slot)).mean()
        if best is None or abs(z) > abs(best[0]):
            best = (z, slot)
    assert best is not None
    z, slot = best
    rotation = float(plain_wrap(np.angle(z), 2.0 * math.pi / 3.0))
    slot = (slot + float(np.angle(z)) - rotation) % (2.0 * math.pi)
    angles = rotation + 2.0 * math.pi * np.arange(3) / 3.0
    cx, cy = float(centre[0]), float(centre[1])
    slots = np.column_stack([cx + h * np.sin(angles), cy - h * np.cos(angles), angles])
    k = np.rint(slot / (2.0 * math.pi / 3.0)).astype(int) % 3
    mine = slots[k].copy()
    mine[:, 2] = p[:, 2] + plain_wrap(mine[:, 2] - p[:, 2], math.pi)
    return (cx, cy), rotation, mine


class PlainTargets(Targets):
    """:class:`Targets` with nothing kept and each slot order tried in a loop."""

    def met(self, parts, scale=1.0):
        return self._verdict(np.asarray(parts, dtype=float), scale)

    def _fit(self, group, mine):
        spread, corners = plain_corner_spread(mine, group.half_diagonal)
        return spread, corners, plain_fitted_placement(mine, group.half_diagonal)

    def _slots(self, group, parts, fitted, fit=None):
        mine = parts[list(group.parts)]
        if fitted or group.centre is None or group.rotation_deg is None:
            fit = fit or plain_fitted_placement(mine, group.half_diagonal)
        if fitted or group.centre is None:
            centre, rotation, slots = fit
            return ({j: slots[i] for i, j in enumerate(group.parts)}, centre, rotation)
        rotation = math.radians(group.rotation_deg) if group.rotation_deg is not None \
            else fit[1]
        angles = rotation + 2.0 * math.pi * np.arange(3) / 3.0
        h, (cx, cy) = group.half_diagonal, group.centre
        slots = np.column_stack([cx + h * np.sin(angles), cy - h * np.cos(angles), angles])
        best = None
        for order in itertools.permutations(range(len(group.parts))):
            cost = float(np.hypot(*(mine[:, :2] - slots[list(order), :2]).T).sum())
            if best is None or cost < best[0]:
                best = (cost, order)
        out = {}
        for i, j in enumerate(group.parts):
            target = slots[best[1][i]].astype(float).copy()
            period = 2.0 * math.pi / self.symmetry[j]
            target[2] = parts[j, 2] + float(plain_wrap(target[2] - parts[j, 2], period))
            out[j] = target
        return out, group.centre, rotation


# -- poses to try ------------------------------------------------------------------------


def hexagon_poses(rng, n):
    """Poses of three parts: near a hexagon (all scales of error), exactly one, wild ones,
    and ones with ties (equal parts, turned by a half or a whole turn)."""
    out = []
    for i in range(n):
        kind = i % 5
        if kind == 0:
            p = rng.normal(0.0, 10.0, (3, 3))
        elif kind == 1:
            slots = hexagon.slot_poses(tuple(rng.normal(0.0, 5.0, 2)), rng.uniform(-7.0, 7.0))
            p = slots[rng.permutation(3)] + rng.normal(0.0, 10.0 ** rng.uniform(-12, -1), (3, 3))
        elif kind == 2:
            p = hexagon.slot_poses((0.0, 0.0), 0.0)[rng.permutation(3)]
        elif kind == 3:
            p = rng.normal(0.0, 1.0, (3, 3)) * 10.0 ** rng.uniform(-5, 5)
        else:
            p = np.repeat(rng.normal(0.0, 3.0, (1, 3)), 3, axis=0)
            p[:, 2] += rng.integers(-2, 3, 3) * math.pi
        out.append(p)
    return out


def same(a, b):
    """Bit for bit: the same bytes (NaN equal to NaN, -0.0 not equal to 0.0)."""
    return np.asarray(a, dtype=float).tobytes() == np.asarray(b, dtype=float).tobytes()


# -- the tests ---------------------------------------------------------------------------


def test_wrap_of_one_angle_is_the_array_definition():
    rng = np.random.default_rng(11)
    angles = list(rng.normal(0.0, 10.0, 3000)) + list(rng.normal(0.0, 1e-9, 300)) + [
        0.0, -0.0, math.pi, -math.pi, 2 * math.pi, 1e308, -1e308, 5e-324, -5e-324,
        math.inf, -math.inf, math.nan]
    periods = [2 * math.pi, math.pi, 2 * math.pi / 3, 2 * math.pi / 4, 360.0, 120.0, 60.0]
    for period in periods:
        for a in angles:
            for given in (float(a), np.float64(a)):
                got, want = poses.wrap(given, period), plain_wrap(given, period)
                assert type(got) is float
                assert same(got, want), (a, period)
    assert same(poses.wrap(np.array([3.5, -7.0])), plain_wrap(np.array([3.5, -7.0])))


@pytest.mark.parametrize("h", [hexagon.H, 1.0, 0.37])
def test_corners_spread_and_fitted_placement_are_the_plain_definitions(h):
    rng = np.random.default_rng(int(h * 1000))
    for p in hexagon_poses(rng, 1500):
        assert same(hexagon.corner_points(p, h), plain_corner_points(p, h))
        spread, corners = hexagon.corner_spread(p, h)
        want_spread, want_corners = plain_corner_spread(p, h)
        assert same(spread, want_spread) and same(corners, want_corners), p.tolist()
        (cx, cy), rotation, slots = hexagon.fitted_placement(p, h)
        (wx, wy), want_rotation, want_slots = plain_fitted_placement(p, h)
        assert same([cx, cy, rotation], [wx, wy, want_rotation]), p.tolist()
        assert same(slots, want_slots), p.tolist()
        score = hexagon.assembly_score(p, 0.3, 3.0, h)
        assert same(score.meeting_point, want_corners.mean(axis=0))
        assert same(score.corner_spread, want_spread)


def test_not_finite_poses_give_what_the_plain_definitions_give():
    for bad in (math.nan, math.inf):
        p = hexagon.slot_poses((1.0, 2.0), 0.3)
        p[1, 0] = bad
        with np.errstate(invalid="ignore"):
            assert same(hexagon.corner_spread(p)[1], plain_corner_spread(p, hexagon.H)[1])
            got, want = hexagon.fitted_placement(p), plain_fitted_placement(p, hexagon.H)
        assert same(got[2], want[2]) and same(got[1], want[1])


def diamond_targets(cls, group):
    outline = hexagon_outline()
    parts = tuple(Part(start=(0.0, 0.0, 0.0)) for _ in range(3))
    return cls(parts, [outline] * 3, (group,), 0.3, 3.0)


def hexagon_outline():
    h = hexagon.H
    return ((-5.0, 0.0), (0.0, -h), (5.0, 0.0), (0.0, h))


GROUPS = [
    Target(kind="hexagon", parts=(0, 1, 2)),
    Target(kind="hexagon", parts=(0, 1, 2), centre=(20.0, 20.0), rotation_deg=11.5),
    Target(kind="hexagon", parts=(2, 0, 1), centre=(-3.0, 4.0)),
]


@pytest.mark.parametrize("group", GROUPS, ids=["anywhere", "placed", "centred"])
def test_targets_report_met_and_poses_are_the_plain_definitions(group):
    fast, plain = diamond_targets(Targets, group), diamond_targets(PlainTargets, group)
    rng = np.random.default_rng(3)
    centre = group.centre or (20.0, 20.0)
    cases = [hexagon.slot_poses(centre, 0.2)[rng.permutation(3)]
             + rng.normal(0.0, 10.0 ** rng.uniform(-6, 0.5), (3, 3)) for _ in range(400)]
    cases += hexagon_poses(rng, 200)
    for p in cases + cases[:50]:  # the repeats: from the kept fits
        for scale in (1.0, 1.5):
            assert fast.report(p, scale) == plain.report(p, scale), p.tolist()
            assert fast.met(p, scale) == plain.met(p, scale)
        for fitted in (False, True):
            got, want = fast.poses(p, fitted), plain.poses(p, fitted)
            assert got.keys() == want.keys()
            assert all(same(got[j], want[j]) for j in got), p.tolist()


def test_kept_fits_are_not_changed_by_their_users():
    targets = diamond_targets(Targets, GROUPS[0])
    p = hexagon.slot_poses((1.0, 2.0), 0.3) + 0.01
    first = targets.poses(p, fitted=True)
    first[0][:] = 99.0  # a caller changing what it got
    again = targets.poses(p, fitted=True)
    assert same(again[0], plain_fitted_placement(p, hexagon.H)[2][0])


def test_placed_frames_and_anchor_distances_are_the_plain_definitions():
    """``poses.Placed`` (a frame's cos and sin once) and the anchors' ``*_at`` forms give
    the floats ``to_world``/``to_local`` and ``np.linalg.norm`` give."""
    from assembly_sim.assembly.anchors import AnchorFrame
    from assembly_sim.assembly.poses import Placed, to_local, to_world

    rng = np.random.default_rng(17)
    outline = np.array(hexagon_outline())
    for _ in range(3000):
        pose = rng.normal(0.0, 10.0 ** rng.uniform(-3, 3), 3)
        point = rng.normal(0.0, 10.0 ** rng.uniform(-3, 3), 2)
        robot = pose[:2] + rng.normal(0.0, 10.0 ** rng.uniform(-6, 2), 2)
        placed = Placed(pose)
        assert same(placed.world(float(point[0]), float(point[1])), to_world(pose, point))
        assert same(placed.local(robot), to_local(pose, robot))
        frame = AnchorFrame.of(outline, (float(point[0]), float(point[1])))
        assert same(frame.world(placed), to_world(pose, frame.point))
        assert same(frame.distance_at(placed, robot),
                    float(np.linalg.norm(to_world(pose, frame.point) - robot)))
        assert same(frame.side_at(placed, robot), frame.side(pose, robot))


def test_route_points_and_progress_are_the_numpy_definitions():
    """``Route.point``/``tau`` find the leg with bisect on floats; the definition is
    np.searchsorted and numpy rows (also for routes with legs of no length)."""
    from assembly_sim.assembly.supervisor import Route

    def plain_point(route, s):
        if route.legs == 0:
            return route.poses[0].copy()
        s = min(max(s, 0.0), route.length)
        a = min(int(np.searchsorted(route.ends, s, side="right")) - 1, route.legs - 1)
        span = route.ends[a + 1] - route.ends[a]
        t = (s - route.ends[a]) / span if span > 0 else 1.0
        return route.poses[a] + t * (route.poses[a + 1] - route.poses[a])

    def plain_tau(route):
        if route.legs == 0:
            return 0.0
        a = min(int(np.searchsorted(route.ends, route.s, side="right")) - 1, route.legs - 1)
        span = route.ends[a + 1] - route.ends[a]
        return a + ((route.s - route.ends[a]) / span if span > 0 else 1.0)

    rng = np.random.default_rng(23)
    for n in range(300):
        poses = rng.normal(0.0, 5.0, (1 + n % 6, 3))
        if n % 4 == 0 and len(poses) > 2:
            poses[2] = poses[1]  # a leg of no length
        route = Route(poses, rng.uniform(0.5, 3.0))
        ss = list(rng.uniform(-1.0, route.length + 1.0, 20)) + list(route.ends) + [
            0.0, route.length, math.nan]
        for s in ss:
            assert same(route.point(s), plain_point(route, s)), (n, s)
            route.s = s
            assert same(route.tau(), plain_tau(route)), (n, s)
