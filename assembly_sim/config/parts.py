"""Scenario sections for parts and their targets: ``[[parts]]``, ``[[targets]]``, ``[supervisor]``.

A physics world holds rigid parts pushed by the robots. Each ``[[parts]]`` table is one
part: its outline (a named shape with its sizes, or convex ``vertices``), its density, its
start pose and, optionally, a target pose::

    [[parts]]
    shape = "rect"
    size = [6.0, 3.0]                # length along the part's x axis, width along y
    start = [-20.0, 40.0, 0.0]       # [x, y, angle]: lengths, radians
    target = [10.0, 40.0, 0.0]       # optional: where the part should end up

A group target says where several parts go together instead of one pose each::

    [[targets]]
    kind = "hexagon"                 # three 60/120-degree diamonds meeting at one corner
    parts = [0, 1, 2]
    centre = [2.49, 49.93]           # optional: without it only the shape is judged
    rotation_deg = 28.5

Poses are ``[x, y, angle]`` with the angle in radians, as ``physics.parts``, the summary's
``parts_final`` and the goldens; the pose of a part is that of its centroid (pymunk turns a
body about its centre of mass, so a polygon's vertices are shifted to put the centroid at
the part frame's origin). Scalar angles are in degrees and say so (``rotation_deg``).

The old ``physics.parts`` (one pose per diamond) and ``physics.part_density`` still work as
shorthand: without ``[[parts]]`` the world holds one demo diamond per ``physics.parts``
pose (the thesis' three when neither is given). ``physics.part_density`` is also the
density of every ``[[parts]]`` entry that gives none.

``[supervisor]`` holds the thresholds of closed-loop execution (goal segments anchored to
parts, ``assembly.supervisor``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from .limits import MAX_PARTS
from .schema import ScenarioError, bound

if TYPE_CHECKING:
    from .scenario import Scenario

__all__ = ["HEXAGON_ANGLE_TOL_DEG", "HEXAGON_SPREAD_TOL", "MAX_VERTICES", "Part", "Supervisor",
           "THESIS_BOX", "THESIS_PARTS", "Target", "part_density", "scenario_parts"]

#: The thesis demo's box and diamond start poses ``[x, y, angle]`` (Appendix A.1.3).
THESIS_BOX = (-40.0, 0.0, 40.0, 80.0)
THESIS_PARTS = tuple((-30.0, 35.0 + 15.0 * i, -math.pi / 2) for i in range(3))
#: The hexagon's shape thresholds: corner spread [length] and orientation error [deg]
#: (``physics.spread_tol`` and ``physics.angle_tol_deg`` default to these).
HEXAGON_SPREAD_TOL = 0.3
HEXAGON_ANGLE_TOL_DEG = 3.0
#: vertices of one ``polygon`` part.
MAX_VERTICES = 64

PartShape = Literal["diamond", "triangle", "square", "rect", "polygon"]
Pose = tuple[float, float, float]

#: how many ``size`` numbers each named shape takes (a diamond: the long diagonal, and
#: optionally the short one; default long / sqrt(3), the demo's 60/120-degree rhombus)
SIZES = {"diamond": (1, 2), "triangle": (1, 1), "square": (1, 1), "rect": (2, 2),
         "polygon": (0, 0)}


@dataclass(frozen=True)
class Part:
    """One part (``[[parts]]``).

    Attributes
    ----------
    start : ``[x, y, angle]`` where the part starts [length, length, rad].
    shape : ``diamond`` (long diagonal along the part's x axis; ``size = [long]`` or
        ``[long, short]``, default ``[10]``: the demo's 60/120-degree diamond),
        ``triangle`` (equilateral, ``size = [side]``, a corner on the +x axis), ``square``
        (``size = [side]``), ``rect`` (``size = [length, width]``, length along x) or
        ``polygon`` (``vertices``, convex, in the part frame).
    size : the named shape's sizes [length] (see ``shape``).
    vertices : ``polygon`` only: its corners ``[[x, y], ...]``, convex, either winding.
    density : mass per area [mass / length^2]; default ``physics.part_density``.
    target : ``[x, y, angle]`` where the part should end up, or none.
    position_tol, angle_tol_deg : the target's tolerances [length], [deg]; the angle is
        compared modulo the outline's own rotational symmetry (a square looks the same
        after a quarter turn).
    """

    start: Pose
    shape: PartShape = "diamond"
    size: tuple[float, ...] = bound((), gt=0.0, items=2)
    vertices: tuple[tuple[float, float], ...] = bound((), items=MAX_VERTICES)
    density: float | None = bound(None, gt=0.0)
    target: Pose | None = None
    position_tol: float = bound(1.0, gt=0.0)
    angle_tol_deg: float = bound(5.0, gt=0.0, max=180.0)

    def __post_init__(self) -> None:
        low, high = SIZES[self.shape]
        if self.shape == "polygon":
            if self.size:
                raise ScenarioError('size does not apply to shape = "polygon"; give vertices')
            if len(self.vertices) < 3:
                raise ScenarioError(f'shape = "polygon" needs vertices, at least 3 [[x, y], '
                                    f'...]; got {len(self.vertices)}')
            return
        if self.vertices:
            raise ScenarioError(f'vertices apply to shape = "polygon" only, not '
                                f'{self.shape!r}; give size')
        if self.size and not low <= len(self.size) <= high:
            want = str(low) if low == high else f"{low} or {high}"
            raise ScenarioError(f"size has {len(self.size)} numbers; shape = {self.shape!r} "
                                f"takes {want}")
        if not self.size and self.shape == "rect":
            raise ScenarioError('shape = "rect" needs size = [length, width]')


@dataclass(frozen=True)
class Target:
    """A group target (``[[targets]]``): several parts that end up together.

    ``kind = "hexagon"``: three demo diamonds (60/120-degree rhombi, ``parts``) form a
    regular hexagon, each with a 120-degree corner at its centre. Slot k holds a diamond
    whose long axis is at ``rotation_deg + 120 k`` degrees and whose part-frame corner
    ``(0, +h)`` (``h`` half its short diagonal) lies on ``centre``; the parts take the
    slots that fit them best. The shape is judged by the corner spread and orientation
    error against ``physics.spread_tol`` and ``physics.angle_tol_deg``; with ``centre``
    (and ``rotation_deg``) the placement too: the meeting corners' centroid within
    ``position_tol`` of ``centre`` and the rotation within ``rotation_tol_deg`` (modulo
    120 degrees, the hexagon's own symmetry). Without them, any hexagon counts.
    """

    kind: Literal["hexagon"] = "hexagon"
    parts: tuple[int, ...] = bound((0, 1, 2), min=0, items=MAX_PARTS)
    centre: tuple[float, float] | None = None
    rotation_deg: float | None = None
    position_tol: float = bound(2.0, gt=0.0)
    rotation_tol_deg: float = bound(10.0, gt=0.0, max=180.0)

    def __post_init__(self) -> None:
        if self.kind == "hexagon" and len(self.parts) != 3:
            raise ScenarioError(f'kind = "hexagon" takes 3 parts; got {len(self.parts)}')
        if len(set(self.parts)) != len(self.parts):
            raise ScenarioError(f"parts has repeated indices: {list(self.parts)}")
        if self.rotation_deg is not None and self.centre is None:
            raise ScenarioError("rotation_deg needs centre (a hexagon placed by both)")


@dataclass(frozen=True)
class Supervisor:
    """Thresholds of closed-loop execution (``assembly.supervisor``): goal segments
    anchored to parts, and what the supervisor does when a part is off its plan.

    All lengths are scenario units. Pose distances add ``angle_radius x |angle
    difference|`` to the position difference (a point that far from the centre moves by
    that much when the part turns).

    Attributes
    ----------
    lead : a pushing robot's goal is its contact point moved this far along the part's
        route (the push's strength: its error, which the ensemble closes).
    lead_min, lead_gain : near a route's end the lead is ``max(lead_min, lead_gain x
        remaining route)`` if smaller, so parts settle with small pushes.
    lead_eps_power : each robot's lead is scaled by ``(1 / eps_i) ^ power`` (the policy's
        eps belief): a robot moves eps_i times as far per unit of error, so 1 makes weak
        and strong robots push their parts equally fast.
    lookahead : the pursued pose is this far along the route from the closest one.
    window : the closest pose is searched this far along the route from the last one
        (progress never goes back).
    sync : a part more than this many route legs ahead of the slowest pushed part holds,
        so parts move together as the plan choreographs them.
    arrive : an approaching robot within this of its anchor has arrived.
    lost : a pushing robot farther than this from its anchor has lost its part ...
    lost_side : ... or one this far behind its edge's line (it slid round a corner). The
        robots of that part then re-approach (a re-plan), while the others hold.
    standoff : a re-approaching robot goes this far out from its anchor first.
    step_limit : no goal is farther than this from its robot, which keeps the ensemble's
        single translation, and with it every robot's impulse noise, small.
    clearance : approach routes go round a part this far outside its circumcircle.
    route_tol : a push phase is through when every pushed part is this close (pose
        distance) to its route's end; until then every part is pushed on (with the lead
        shrinking near the end).
    max_repeats : a phase that misses its deadline is repeated (extended by its own
        length, a re-plan) at most this many times; then the plan moves on.
    angle_radius : length per radian in pose distances; default the largest anchor
        radius of the part's pushing robots.
    backoff : a holding robot's goal is its anchor moved this far outward (it stays
        clear of the part instead of leaning on it).
    settle_margin : a settle phase pushes until every target is met within this fraction
        of its tolerances, then its goals freeze; it pushes again (a re-plan) if the
        targets are no longer met within the tolerances themselves.
    turned_tol, turned_angle_tol_deg : ``goal.plan = "closed"``: at a checkpoint after a
        part is turned, that part may be this far [length] and this many degrees (modulo
        its symmetry) off the plan's pose; beyond, the planner re-plans (and turns it
        again where it is when within ``turned_tol`` of its turning place).
    part_tol, part_angle_tol_deg : the same for every other part at a checkpoint (the
        part just staged, the staged ones, the ones waiting); a re-plan leaves parts this
        near their staging poses staged and brings the others in again.
    """

    lead: float = bound(1.0, gt=0.0)
    lead_min: float = bound(0.3, min=0.0)
    lead_gain: float = bound(0.5, min=0.0)
    lead_eps_power: float = bound(1.0, min=0.0, max=4.0)
    lookahead: float = bound(2.0, gt=0.0)
    window: float = bound(4.0, gt=0.0)
    sync: float = bound(0.3, gt=0.0)
    arrive: float = bound(0.7, gt=0.0)
    lost: float = bound(5.0, gt=0.0)
    lost_side: float = bound(0.3, min=0.0)
    standoff: float = bound(1.6, min=0.0)
    step_limit: float = bound(1.2, gt=0.0, inf=True)
    clearance: float = bound(0.8, min=0.0)
    route_tol: float = bound(0.5, gt=0.0)
    max_repeats: int = bound(3, min=0, max=1000)
    angle_radius: float | None = bound(None, gt=0.0)
    backoff: float = bound(0.6, min=0.0)
    settle_margin: float = bound(0.5, gt=0.0, max=1.0)
    turned_tol: float = bound(1.0, gt=0.0)
    turned_angle_tol_deg: float = bound(6.0, gt=0.0, max=180.0)
    part_tol: float = bound(2.0, gt=0.0)
    part_angle_tol_deg: float = bound(10.0, gt=0.0, max=180.0)


def part_density(part: Part, default: float) -> float:
    """The part's density, or ``default`` (``physics.part_density``) if it gives none."""
    return part.density if part.density is not None else default


def scenario_parts(s: Scenario) -> tuple[Part, ...]:
    """The parts of a physics scenario: its ``[[parts]]``, else one demo diamond per
    ``physics.parts`` pose (default: the thesis' three), densities resolved."""
    default = s.physics.part_density
    if s.parts:
        return tuple(dataclasses.replace(p, density=part_density(p, default)) for p in s.parts)
    poses = s.physics.parts if s.physics.parts is not None else THESIS_PARTS
    return tuple(Part(start=tuple(pose), density=default) for pose in poses)  # type: ignore[arg-type]
