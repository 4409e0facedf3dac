"""Where the parts should end up, and how close they are: the summary's ``assembly`` block.

:class:`Targets` collects a physics scenario's targets: per-part target poses
(``parts[i].target``) and group targets (``[[targets]]``; three demo diamonds without any
target are judged as a hexagon anywhere, as the thesis demo). :meth:`Targets.report` gives
the ``assembly`` block of every physics run that has targets:

- ``parts``: per targeted part, its ``target`` pose, ``position_error`` [length] and
  ``angle_error_deg`` (modulo the outline's own ``symmetry``: a diamond looks the same
  after a half turn), ``success`` (within the part's ``position_tol`` and
  ``angle_tol_deg``; a grouped part inherits its group's), and ``group``;
- ``groups``: per group its numbers; a hexagon: ``corner_spread`` and
  ``orientation_error_deg`` (the shape, against ``physics.spread_tol`` /
  ``physics.angle_tol_deg``), ``meeting_point``, and with a placement ``centre_error``
  [length] and ``rotation_error_deg`` (modulo 120) against ``position_tol`` /
  ``rotation_tol_deg``. Its parts take the slots that fit them best;
- ``success``: every group and every individually targeted part succeeds;
- the special case: with exactly one hexagon group, its ``corner_spread``,
  ``orientation_error_deg``, ``meeting_point``, ``spread_tol`` and ``angle_tol_deg`` also
  at the top level, as before.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config.geometry import is_hexagon_diamond, rotational_symmetry
from ..config.parts import Part, Target
from .hexagon import corner_spread, placement_of, score_of, slot_poses
from .poses import wrap

__all__ = ["GroupGoal", "PartGoal", "Targets", "describe"]

Outline = tuple[tuple[float, float], ...]
#: a group's corner spread, its chosen corners (k, 2) and its fitted placement
_Fit = tuple[float, np.ndarray, tuple[tuple[float, float], float, np.ndarray]]
#: how many recent fits :meth:`Targets._fit` keeps
_FITS_KEPT = 8


@dataclass(frozen=True)
class PartGoal:
    """One part's own target pose and tolerances."""

    part: int
    pose: tuple[float, float, float]
    position_tol: float
    angle_tol_deg: float


@dataclass(frozen=True)
class GroupGoal:
    """A group target, tolerances resolved (angles in degrees)."""

    kind: str
    parts: tuple[int, ...]
    half_diagonal: float
    centre: tuple[float, float] | None
    rotation_deg: float | None
    position_tol: float
    rotation_tol_deg: float
    spread_tol: float
    angle_tol_deg: float


def _angle_error_deg(angle: float, target: float, symmetry: int) -> float:
    return abs(float(wrap(math.degrees(angle - target), 360.0 / symmetry)))


class Targets:
    """The targets of a physics scenario's parts (see the module docstring).

    Parameters
    ----------
    parts : the scenario's parts (``config.parts.scenario_parts``).
    outlines : their outlines in the part frame (``config.geometry.part_outline``).
    groups : the ``[[targets]]`` entries.
    spread_tol, angle_tol_deg : the hexagon's shape thresholds (``physics.*``).
    """

    def __init__(self, parts: tuple[Part, ...], outlines: list[Outline],
                 groups: tuple[Target, ...], spread_tol: float, angle_tol_deg: float) -> None:
        self.symmetry = tuple(rotational_symmetry(o) for o in outlines)
        self.singles = tuple(PartGoal(j, p.target, p.position_tol, p.angle_tol_deg)
                             for j, p in enumerate(parts) if p.target is not None)
        if not groups and not self.singles and len(parts) == 3 and all(
                is_hexagon_diamond(o) for o in outlines) and len(set(outlines)) == 1:
            groups = (Target(kind="hexagon", parts=(0, 1, 2)),)  # the thesis demo's hexagon
        self.groups = tuple(
            GroupGoal(g.kind, tuple(g.parts), float(outlines[g.parts[0]][3][1]),
                      g.centre, g.rotation_deg,
                      g.position_tol, g.rotation_tol_deg, spread_tol, angle_tol_deg)
            for g in groups)
        #: recent groups' corner spreads and fitted placements by their part poses (see
        #: :meth:`_fit`)
        self._fits: dict[tuple[bytes, tuple[int, ...], float], _Fit] = {}
        #: placed groups' slots in every order, by group and rotation (see :meth:`_placed`)
        self._placements: dict[tuple[GroupGoal, float], tuple[np.ndarray, np.ndarray]] = {}
        #: recent :meth:`met` answers by the part poses and scale
        self._met: dict[tuple[bytes, tuple[int, ...], float], tuple[bool, str]] = {}

    def __bool__(self) -> bool:
        return bool(self.singles or self.groups)

    # -- target poses -----------------------------------------------------------------

    def poses(self, parts: np.ndarray, fitted: bool = False) -> dict[int, np.ndarray]:
        """Each targeted part's target pose ``[x, y, angle]`` (3,) now.

        A group's slots are placed as its target says (``fitted``: where its parts are,
        :func:`hexagon.fitted_placement`, also when it gives no placement), each part in
        the slot that fits it best. Angles are the equivalents, modulo the part's
        symmetry, nearest to the part's own.
        """
        parts = np.asarray(parts, dtype=float)
        out = {g.part: self._near(parts[g.part], np.array(g.pose), g.part)
               for g in self.singles}
        for group in self.groups:
            out.update(self._slots(group, parts, fitted)[0])
        return out

    def _near(self, pose: np.ndarray, target: np.ndarray, j: int) -> np.ndarray:
        out = target.astype(float).copy()
        period = 2.0 * math.pi / self.symmetry[j]
        out[2] = pose[2] + float(wrap(out[2] - pose[2], period))
        return out

    def _fit(self, group: GroupGoal, mine: np.ndarray) -> _Fit:
        """The corner spread, chosen corners and fitted placement of a group's part poses
        ``mine`` (k, 3): :func:`hexagon.corner_spread` and :func:`hexagon.fitted_placement`.

        A closed-loop run asks for them several times per control step for the same poses
        (the settle phase's aims, then whether it is through) and each step the parts
        held still; they are pure functions of the poses' floats, so the recent ones are
        kept by those floats' bytes. The arrays kept are read-only.
        """
        key = (mine.tobytes(), mine.shape, group.half_diagonal)
        hit = self._fits.get(key)
        if hit is None:
            spread, corners = corner_spread(mine, group.half_diagonal)
            fit = placement_of(mine, corners, group.half_diagonal)
            corners.flags.writeable = fit[2].flags.writeable = False
            hit = (spread, corners, fit)
            if len(self._fits) >= _FITS_KEPT:
                del self._fits[next(iter(self._fits))]  # the oldest
            self._fits[key] = hit
        return hit

    def _slots(self, group: GroupGoal, parts: np.ndarray, fitted: bool,
               fit: tuple[tuple[float, float], float, np.ndarray] | None = None
               ) -> tuple[dict[int, np.ndarray], tuple[float, float], float]:
        mine = parts[list(group.parts)]
        if fitted or group.centre is None or group.rotation_deg is None:
            fit = fit or self._fit(group, mine)[2]
        if fitted or group.centre is None:
            assert fit is not None
            centre, rotation, slots = fit
            return ({j: slots[i].copy() for i, j in enumerate(group.parts)}, centre, rotation)
        rotation = math.radians(group.rotation_deg) if group.rotation_deg is not None else \
            fit[1]  # type: ignore[index]
        orders, ordered = self._placed(group, rotation)
        # each order's cost (the parts' distances to their slots, summed) at once: row r
        # is the sum over order r a loop over the orders computes, the same floats
        d = mine[None, :, :2] - ordered[:, :, :2]
        costs = np.hypot(d[..., 0], d[..., 1]).sum(axis=1).tolist()
        best = 0
        for r in range(1, len(costs)):  # the first cheapest wins (NaN never does)
            if costs[r] < costs[best]:
                best = r
        slots = ordered[best]
        out = {j: self._near(parts[j], slots[i], j) for i, j in enumerate(group.parts)}
        return out, group.centre, rotation

    def _placed(self, group: GroupGoal, rotation: float) -> tuple[np.ndarray, np.ndarray]:
        """A placed group's slot orders (``itertools.permutations`` order, (m, k)) and its
        slots in each order (m, k, 3): fixed by the target (and ``rotation``, the fitted
        one when the target gives none), so made once per rotation."""
        key = (group, rotation)
        hit = self._placements.get(key)
        if hit is None:
            assert group.centre is not None
            orders = np.array(list(itertools.permutations(range(len(group.parts)))), dtype=int)
            ordered = slot_poses(group.centre, rotation, group.half_diagonal)[orders]
            orders.flags.writeable = ordered.flags.writeable = False
            hit = (orders, ordered)
            if len(self._placements) >= _FITS_KEPT:
                del self._placements[next(iter(self._placements))]
            self._placements[key] = hit
        return hit

    # -- the summary's assembly block -------------------------------------------------

    def report(self, parts: np.ndarray, scale: float = 1.0) -> dict[str, Any]:
        """The ``assembly`` block for final part poses ``parts`` (k, 3) (module docstring);
        ``scale`` multiplies every tolerance (the supervisor settles within a margin)."""
        parts = np.asarray(parts, dtype=float)
        rows: dict[int, dict[str, Any]] = {}
        for goal in self.singles:
            rows[goal.part] = self._row(parts, goal.part, np.array(goal.pose), None)
            row = rows[goal.part]
            row["success"] = bool(row["position_error"] <= scale * goal.position_tol
                                  and row["angle_error_deg"] <= scale * goal.angle_tol_deg)
            row["position_tol"], row["angle_tol_deg"] = goal.position_tol, goal.angle_tol_deg
        groups = []
        for g, group in enumerate(self.groups):
            block = self._group(group, parts, scale)
            slots = block.pop("slots")
            for j in group.parts:
                rows[j] = self._row(parts, j, slots[j], g)
                rows[j]["success"] = block["success"]
            groups.append(block)
        out: dict[str, Any] = {
            "success": bool(all(r["success"] for r in rows.values())),
            "parts": [rows[j] for j in sorted(rows)],
            "groups": groups,
        }
        if len(groups) == 1 and groups[0]["kind"] == "hexagon":
            for key in ("corner_spread", "orientation_error_deg", "meeting_point",
                        "spread_tol", "angle_tol_deg"):
                out[key] = groups[0][key]
        return out

    def _row(self, parts: np.ndarray, j: int, target: np.ndarray,
             group: int | None) -> dict[str, Any]:
        x, y, a = (float(v) for v in parts[j])
        return {
            "part": j,
            "target": [float(v) for v in target],
            "position_error": float(math.hypot(x - target[0], y - target[1])),
            "angle_error_deg": _angle_error_deg(a, float(target[2]), self.symmetry[j]),
            "symmetry": self.symmetry[j],
            "group": group,
        }

    def _group(self, group: GroupGoal, parts: np.ndarray, scale: float) -> dict[str, Any]:
        mine = parts[list(group.parts)]
        spread, corners, fit = self._fit(group, mine)
        score = score_of(mine, spread, corners, scale * group.spread_tol,
                       scale * group.angle_tol_deg)
        slots, centre, rotation = self._slots(group, parts, fitted=False, fit=fit)
        block: dict[str, Any] = {"kind": group.kind, "parts": list(group.parts),
                                 **score.to_dict(), "formed": score.success}
        success = score.success
        if group.centre is not None:
            error = float(math.hypot(score.meeting_point[0] - group.centre[0],
                                     score.meeting_point[1] - group.centre[1]))
            block.update(centre=list(group.centre), centre_error=error,
                         position_tol=group.position_tol)
            success = success and error <= scale * group.position_tol
        if group.rotation_deg is not None:
            error = abs(float(wrap(math.degrees(fit[1]) - group.rotation_deg, 120.0)))
            block.update(rotation_deg=group.rotation_deg, rotation_error_deg=error,
                         rotation_tol_deg=group.rotation_tol_deg)
            success = success and error <= scale * group.rotation_tol_deg
        block["success"] = bool(success)
        block["slots"] = slots
        return block

    def met(self, parts: np.ndarray, scale: float = 1.0) -> tuple[bool, str]:
        """Whether ``parts`` meet every target (each tolerance times ``scale``), and if
        not, the worst miss in words.

        A pure function of the poses' floats and ``scale``: a settling assembly's parts
        often hold still from one control step to the next, so the recent answers are
        kept by those floats' bytes.
        """
        parts = np.asarray(parts, dtype=float)
        key = (parts.tobytes(), parts.shape, float(scale))
        hit = self._met.get(key)
        if hit is None:
            hit = self._verdict(parts, scale)
            if len(self._met) >= _FITS_KEPT:
                del self._met[next(iter(self._met))]  # the oldest
            self._met[key] = hit
        return hit

    def _verdict(self, parts: np.ndarray, scale: float) -> tuple[bool, str]:
        report = self.report(parts, scale)
        if report["success"]:
            return True, "every target met"
        for group in report["groups"]:
            if not group["formed"]:
                return False, (f"{group['kind']} of parts {group['parts']} not formed: corner "
                               f"spread {group['corner_spread']:.2f} (<= {group['spread_tol']:g}"
                               f"), orientation error {group['orientation_error_deg']:.1f} deg")
            if not group["success"]:
                return False, (f"{group['kind']} of parts {group['parts']} misplaced: centre "
                               f"{group.get('centre_error', 0.0):.2f} off, rotation "
                               f"{group.get('rotation_error_deg', 0.0):.1f} deg off")
        worst = max((r for r in report["parts"] if not r["success"]),
                    key=lambda r: r["position_error"])
        return False, (f"part {worst['part']} is {worst['position_error']:.2f} from its target"
                       f" ({worst['angle_error_deg']:.1f} deg)")


def describe(block: Mapping[str, Any]) -> str:
    """A summary's ``assembly`` block in one line (``assembly-sim run``'s verdict).

    >>> describe({"success": True, "corner_spread": 0.042, "spread_tol": 0.3,
    ...           "orientation_error_deg": 0.04, "angle_tol_deg": 3.0})
    'hexagon assembled: corner spread 0.042 (<= 0.3), orientation error 0.04 deg (<= 3)'
    >>> describe({"success": False, "groups": [], "parts": [
    ...     {"part": 0, "success": True, "position_error": 0.1, "angle_error_deg": 1.0},
    ...     {"part": 1, "success": False, "position_error": 3.5, "angle_error_deg": 20.0}]})
    'NOT assembled: 1 of 2 parts on target (part 1 is 3.50 off, 20.0 deg)'
    """
    verdict = "assembled" if block.get("success") else "NOT assembled"
    if "corner_spread" in block:  # the hexagon, as before
        text = (f"hexagon {verdict}: corner spread {block['corner_spread']:.3f} (<= "
                f"{block['spread_tol']:g}), orientation error "
                f"{block['orientation_error_deg']:.2f} deg (<= {block['angle_tol_deg']:g})")
        group = (block.get("groups") or [{}])[0]
        if "centre_error" in group and group.get("formed") and not group.get("success"):
            text += (f"; but {group['centre_error']:.2f} off its centre, "
                     f"{group.get('rotation_error_deg', 0.0):.1f} deg off its rotation")
        return text
    rows = list(block.get("parts", []))
    good = sum(bool(r.get("success")) for r in rows)
    text = f"{verdict}: {good} of {len(rows)} parts on target"
    missed = [r for r in rows if not r.get("success")]
    if missed:
        worst = max(missed, key=lambda r: r["position_error"])
        text += (f" (part {worst['part']} is {worst['position_error']:.2f} off, "
                 f"{worst['angle_error_deg']:.1f} deg)")
    return text
