"""``assembly-sim validate``: check a scenario without running it, and say what it would take.

Loading a scenario already applies every check (types, the fixed limits of
``config.limits``, cross-key checks, the engine's own check and the memory budget of
``config.budget``). This adds the checks that need the start formation (the physics
engine's robot-start geometry) and prints the estimate: memory by item, control steps,
robot-steps and the engine's own counts (physics steps). It opens no port and allocates
nothing the size of the run.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from ..config.budget import Budget, estimate, format_bytes
from ..config.limits import MEMORY_LIMIT
from ..config.scenario import Scenario, add_scenario_arguments, load_command_line
from ..config.validation import engine_load
from ..core import registry

__all__ = ["add_validate_command", "validate"]


def validate(scenario: Scenario) -> Budget:
    """Every check of ``scenario`` short of running it; returns its :class:`Budget`.

    Raises a one-line ``ScenarioError`` for anything a run would reject before starting.
    """
    load_ = engine_load(scenario)
    if load_.robot_starts is not None:
        from ..goals.formations import formation_points

        load_.robot_starts(formation_points(scenario.start, scenario.robots.count))
    return estimate(scenario, load_)


def _report(scenario: Scenario, budget: Budget) -> dict[str, Any]:
    return {
        "scenario": scenario.name,
        "engine": scenario.engine,
        "robots": scenario.robots.count,
        "control_steps": budget.control_steps,
        "robot_steps": budget.robot_steps,
        # the engine's work counts, named in snake_case like every other key here
        # ("physics steps per command (at most)" -> physics_steps_per_command_at_most)
        **{_snake(key): value for key, value in budget.work.items()},
        "memory_bytes": budget.total,
        "memory_limit_bytes": MEMORY_LIMIT,
        "memory_items": dict(budget.memory),
    }


def _snake(label: str) -> str:
    """``"physics steps (at most)"`` -> ``"physics_steps_at_most"``."""
    import re

    return re.sub(r"[^a-z0-9]+", "_", label.lower()).strip("_")


def _lines(scenario: Scenario, budget: Budget) -> list[str]:
    spec = registry.engine(scenario.engine)
    lines = [f"{scenario.name}: valid (engine {scenario.engine!r}, "
             f"{scenario.robots.count} robots)"]
    if spec.kind == "commands":
        lines.append(f"  control steps: {budget.control_steps}")
        lines.append(f"  robot-steps: {budget.robot_steps:.3g}")
    else:
        lines.append(f"  solver samples: {scenario.continuous.samples} up to t_end = "
                     f"{scenario.continuous.t_end:g}")
    lines += [f"  {key}: {value:.6g}" for key, value in budget.work.items()]
    lines.append(f"  estimated memory: {format_bytes(budget.total)} "
                 f"(limit {format_bytes(MEMORY_LIMIT)})")
    lines += [f"    {item}: {format_bytes(size)}" for item, size in budget.memory.items()]
    return lines


def cmd_validate(args: argparse.Namespace) -> int:
    scenario = load_command_line(args.scenario, args.set, args.seed, args.steps,
                                 ["--steps"] if args.steps is not None else [])
    budget = validate(scenario)
    if args.json:
        print(json.dumps(_report(scenario, budget), indent=2, allow_nan=False))
    else:
        print("\n".join(_lines(scenario, budget)))
    return 0


def add_validate_command(sub: Any) -> None:
    """Register ``validate`` on the CLI's subparsers."""
    p = sub.add_parser("validate", help="check a scenario without running it; print the "
                       "estimated memory and steps")
    add_scenario_arguments(p)
    p.add_argument("--json", action="store_true", help="print the estimate as JSON")
    p.set_defaults(func=cmd_validate)
