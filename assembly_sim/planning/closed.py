"""A plan run closed loop (``goal.plan = "closed"``): checked at checkpoints, re-planned.

The plan runs as planned: its phases are the open-loop ones (:func:`fragment.goal_phases`),
timed exactly as ``goal.plan = "auto"`` runs them, handed to the closed-loop
:class:`assembly.supervisor.Supervisor` as :class:`assembly.checks.CheckedPhase` objects.
Every phase that ends with a part staged (the hold after its team has walked behind it,
``wait behind part k``) is a checkpoint: the supervisor compares the observed part poses
with the plan's (:attr:`timeline.PlannedPhase.parts`, every part, not only the one just
staged) and, when one is off by more than its tolerance, :class:`PlanReplanner` plans
again through the same planner (:func:`planner.plan_assembly`) from the observed part poses
and robot positions, with the same targets, teams and eps. The tolerances are scenario
keys (``[supervisor]``, handed to the planner's settings by
``scenario.planner_settings``): the part just turned may be ``turned_tol`` off and
``turned_angle_tol_deg`` out (modulo its symmetry; the planner's ``stray_tol`` and
``stray_deg``), every other part ``part_tol`` and ``part_angle_tol_deg`` (``staged_tol``,
``staged_deg``). Parts within the latter of their staging poses are left where they are
(the planner's *staged* parts); the others are brought in again. The new plan's phases are
checked the same way.

Re-plans are functions of the observed poses only, so the same seed re-plans at the same
steps; every one is recorded in the summary's ``supervisor`` block (its step and why).

The re-planner starts from the first plan's own problem (``scenario.planned_scenario``
hands over the one cached with the plan) and a copy of its part shapes, so it reuses the
push searches that plan made (a re-plan asks for most of them again: a part's quality
table is 360 searches). That is safe because those caches are pure: each is a memo keyed
by the exact query (direction, radius, count, gap, reach) of a function of the query and
the part's outline only, and no caller changes what they return; so a re-plan is the
same whatever they hold, and a sweep worker that runs many seeds on one cached plan gets
the same results in any order (``tests/planning/test_closed.py`` re-plans on cold
caches, on the first plan's and on filled ones, in several orders, bit for bit).
"""

from __future__ import annotations

import copy
import dataclasses

import numpy as np

from ..assembly.checks import CheckedPhase
from ..config.goalspec import GoalPhase
from .fragment import goal_phases
from .planner import Plan, Problem, plan_assembly, pose_error

__all__ = ["PlanReplanner", "checked_phases"]

def checked_phases(plan: Plan, per: int, replanner: PlanReplanner
                   ) -> tuple[CheckedPhase, ...]:
    """The plan's open-loop goal phases as checked phases: each checkpoint carries the part
    poses the plan has at its end."""
    out = []
    for planned, phase in zip(plan.phases, goal_phases(plan, per), strict=True):
        expect: tuple[tuple[float, float, float], ...] = ()
        checkpoint = planned.meta.get("checkpoint", "")  # set by the planner's holds
        if checkpoint:
            expect = tuple((float(p[0]), float(p[1]), float(p[2])) for p in planned.parts)
        out.append(CheckedPhase(until=phase.until, segments=phase.segments, expect=expect,
                                label=planned.label, replanner=replanner,
                                checkpoint=checkpoint, part=planned.meta.get("part", -1)))
    return tuple(out)


class PlanReplanner:
    """Checks observed part poses against a plan and plans again from them.

    Parameters
    ----------
    problem : the first plan's problem (box, parts and targets, robots, eps).
    plan : its plan (its teams are kept).
    per : goal steps per control step.
    """

    def __init__(self, problem: Problem, plan: Plan, per: int) -> None:
        # The part shapes' push searches (shapes.PartShape, memos of the outline and the
        # query only) that planned the plan are kept: a re-plan asks for many of them again.
        # A copy: this run's re-plans add to their own, and ``problem``, which may be cached
        # with its plan and shared by later runs, keeps only the plan's own searches.
        parts = copy.deepcopy(problem.parts)
        self.problem = dataclasses.replace(problem, parts=parts, teams=plan.teams)
        self.per = int(per)
        self.settings = problem.settings

    def stray(self, phase: CheckedPhase, parts: np.ndarray) -> str | None:
        """The first part off its planned pose at the end of ``phase``, in words (None:
        none strayed): the part just turned farther than ``stray_tol`` or turned by more
        than ``stray_deg`` (``supervisor.turned_tol`` / ``turned_angle_tol_deg``;
        correcting it there is another turn), any other part by more than ``staged_tol``
        / ``staged_deg`` (``supervisor.part_tol`` / ``part_angle_tol_deg``; correcting a
        staged part means bringing it in again)."""
        s = self.settings
        staged = phase.checkpoint == "staged"
        checked = phase.part  # the part just turned or staged
        for j, (part, planned) in enumerate(zip(self.problem.parts, phase.expect,
                                                strict=True)):
            # the other parts are staged, or wait where they started
            strict = j == checked and not staged
            tol, deg = (s.stray_tol, s.stray_deg) if strict else (s.staged_tol, s.staged_deg)
            off, turn = pose_error(part.shape, parts[j], np.array(planned))
            if off > tol or turn > deg:
                return (f"part {j} is {off:.2f} from its planned pose and {turn:.1f} deg "
                        f"askew (tolerance {tol:g}, {deg:g} deg)")
        return None

    def replan(self, parts: np.ndarray, robots: np.ndarray
               ) -> tuple[np.ndarray, tuple[GoalPhase, ...]]:
        """A new plan from the observed part poses (k, 3) and robot positions (n, 2)."""
        poses = np.asarray(parts, dtype=float)
        problem = dataclasses.replace(
            self.problem, robots=np.asarray(robots, float)[:, :2].copy(),
            parts=tuple(dataclasses.replace(part, start=(float(p[0]), float(p[1]), float(p[2])))
                        for part, p in zip(self.problem.parts, poses, strict=True)))
        plan = plan_assembly(problem)
        return plan.start, checked_phases(plan, self.per, self)
