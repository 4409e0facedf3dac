"""``assembly-sim plan SCENARIO --out plan.toml``: the automatic assembly plan, written out.

The planner (:mod:`assembly_sim.planning`) builds goal phases for a physics scenario's
parts and targets. This command writes the scenario with those phases in its ``[goal]``
(``goal.plan`` no longer ``"auto"``, ``steps`` long enough), as TOML that can be read,
edited, rendered and replayed like any scenario: ``assembly-sim run plan.toml``. Each
phase carries a comment saying what it does. The text depends only on the scenario, so
the same scenario gives the same file byte for byte.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from .core.errors import RunError, ScenarioError

__all__ = ["add_plan_command", "cmd_plan", "plan_inputs", "plan_text"]


def plan_inputs(scenario: Any) -> tuple[list[Any], list[Any], Any]:
    """The parts' outlines, start poses and targets of a physics scenario, as the physics
    engine resolves them (``assembly.targets.Targets``)."""
    from .assembly.targets import Targets
    from .config.checks import physics_outlines

    if scenario.engine != "physics":
        raise ScenarioError(f"plan: {scenario.name} runs engine = {scenario.engine!r}; the "
                            "planner moves parts, which only the physics engine has")
    parts, outlines, _ = physics_outlines(scenario)
    starts = [tuple(float(v) for v in part.start) for part in parts]
    p = scenario.physics
    targets = Targets(parts, outlines, scenario.targets, p.spread_tol, p.angle_tol_deg)
    return list(outlines), starts, targets


def plan_text(scenario: Any, source: str) -> tuple[str, Any]:
    """The planned scenario as TOML text, and its plan."""
    from .config.scenario import loads, scenario_table
    from .planning.fragment import phases_toml, scenario_toml
    from .planning.scenario import SETTLE_STEPS, planned_scenario, scenario_plan

    if scenario.goal.plan == "closed":  # the same plan, written as its open-loop phases
        scenario = scenario.with_changes({"goal.plan": "auto"})
    outlines, starts, targets = plan_inputs(scenario)
    plan = scenario_plan(scenario, outlines, starts, targets)
    planned = planned_scenario(scenario, outlines, starts, targets, steps="fit")
    per = scenario.physics.goal_steps_per_control_step
    table = scenario_table(planned)
    # the written phases run open loop, where no [supervisor] key counts (loading the file
    # would refuse one, e.g. a closed-loop tolerance the source set)
    table.pop("supervisor", None)
    defaults = scenario_table(loads('name = "defaults"'))
    teams = "; ".join(f"part {j}: robots {', '.join(map(str, t))}"
                      for j, t in enumerate(plan.teams) if t)
    header = [
        f"# The automatic assembly plan of {source}, written by `assembly-sim plan`:",
        "# the goal phases the planner made for its parts, targets and robots. Run, render",
        "# or edit it like any scenario; it does not plan again. Each phase says what it does",
        "# (timed, open loop). To run the plan closed loop (checked against the parts and",
        "# re-planned when one strays), run the source scenario with goal.plan = \"closed\".",
        f"# {len(plan.phases)} phases, {plan.steps} control steps (a run needs "
        f"{SETTLE_STEPS} more at least);",
        f"# parts staged in the order {', '.join(map(str, plan.order))}; {teams}.",
    ]
    # the open-loop phases, whichever mode the scenario runs the plan in (closed loop
    # runs these phases too, checking and re-planning them as it goes)
    body = scenario_toml(table, defaults, phases_toml(plan, per))
    return "\n".join(header) + "\n" + body, plan


def cmd_plan(args: argparse.Namespace) -> int:
    from .config.scenario import load
    from .storage import atomic_path, check_target

    scenario = load(args.scenario, tuple(args.set or ()))
    if args.out != "-":
        check_target(args.out, "--out")
    text, plan = plan_text(scenario, str(args.scenario))
    if args.out == "-":
        sys.stdout.write(text)
    else:
        target = check_target(args.out, "--out")
        try:  # missing folders are made, as for every other output (run --video nd/x.gif)
            target.parent.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise RunError(f"{target}: cannot create its folder ({err.strerror or err})") \
                from None
        with atomic_path(target) as tmp:
            tmp.write_text(text, encoding="utf-8")
    if not args.quiet:
        where = "stdout" if args.out == "-" else args.out
        print(f"plan: {len(plan.phases)} phases, {plan.steps} control steps, parts in the "
              f"order {', '.join(map(str, plan.order))} -> {where}", file=sys.stderr)
    return 0


def add_plan_command(sub: Any) -> None:
    """Register ``plan`` on the CLI's subparsers."""
    p = sub.add_parser("plan", help="write the automatic assembly plan of a physics scenario "
                       "as a scenario with its goal phases")
    p.add_argument("scenario", help="scenario file, or a bundled name (see `assembly-sim list`)")
    p.add_argument("--out", metavar="FILE", required=True,
                   help="where to write the planned scenario (TOML); - for stdout")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override any scenario key by its dotted name, e.g. --set "
                        "physics.robot_radius=0.5")
    p.add_argument("--quiet", action="store_true", help="no summary line on stderr")
    p.set_defaults(func=cmd_plan)
