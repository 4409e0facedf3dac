"""docs/scenarios.md lists every scenario key: the reference is generated from the schema.

``tools/_scenario_keys.py`` reads the config dataclasses; these tests check the rendered
page against the schema's own key list (``config.schema.dotted_keys``, what ``--set``
accepts) and the list tables' dataclasses, so a key added to the schema without a
meaning, or a page not re-rendered, fails here.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import sys
from pathlib import Path

import pytest

from assembly_sim.config import goalspec, limits, parts, scenario
from assembly_sim.config.schema import dotted_keys

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "scenarios.md"


def _keys_tool():
    """tools/_scenario_keys.py (tools/ is not a package: imported by its folder)."""
    sys.path.insert(0, str(ROOT / "tools"))
    try:
        return importlib.import_module("_scenario_keys")
    finally:
        sys.path.remove(str(ROOT / "tools"))


def _rows(page: str) -> dict[str, str]:
    """Each table row of the page by the first key it names."""
    rows = {}
    for line in page.splitlines():
        if line.startswith("| `"):
            for name in line.split("|")[1].split(","):
                rows.setdefault(name.strip().strip("`"), line)
    return rows


def test_every_key_of_the_schema_has_a_row():
    rows = _rows(PAGE.read_text(encoding="utf-8"))
    missing = [k for k in dotted_keys(scenario.Scenario) if k not in rows]
    assert not missing, f"keys without a row in docs/scenarios.md: {missing}"


@pytest.mark.parametrize("prefix, cls", [
    ("parts[]", parts.Part), ("targets[]", parts.Target), ("obstacles[]", scenario.Obstacle),
    ("goal.phases[]", goalspec.GoalPhase), ("goal.phases[].segments[]", goalspec.GoalSegment),
    ("goal.phases[].segments[].arc", goalspec.ArcSpec),
    ("goal.phases[].segments[].anchor", goalspec.Anchor),
    ("goal.phases[].routes[]", goalspec.Route),
])
def test_every_key_of_a_list_table_has_a_row(prefix, cls):
    rows = _rows(PAGE.read_text(encoding="utf-8"))
    missing = [f.name for f in dataclasses.fields(cls) if f"{prefix}.{f.name}" not in rows]
    assert not missing, f"{prefix}: keys without a row: {missing}"


def test_rows_show_the_schema_default_and_bounds():
    rows = _rows(PAGE.read_text(encoding="utf-8"))
    count = rows["robots.count"].split("|")
    assert count[3].strip() == f"`{scenario.Robots().count}`"
    assert count[4].strip() == f">= 1, <= {limits.MAX_ROBOTS:,}"
    assert "`[200, 60]` (start), `[200, 180]` (goal)" in rows["start.center"]
    assert rows["supervisor.route_tol"].split("|")[3].strip() == \
        f"`{parts.Supervisor().route_tol:g}`"
    assert "required" in rows["parts[].start"]


def test_a_key_without_a_meaning_stops_the_render(monkeypatch):
    tool = _keys_tool()
    monkeypatch.delitem(tool.MEANINGS, "supervisor.lookahead")
    with pytest.raises(SystemExit, match="supervisor.lookahead"):
        tool.render("reference")


def test_a_meaning_of_a_key_that_does_not_exist_stops_the_render(monkeypatch):
    tool = _keys_tool()
    monkeypatch.setitem(tool.MEANINGS, "robots.colour", "no such key")
    with pytest.raises(SystemExit, match="robots.colour"):
        tool.render("reference")


def test_every_fixed_limit_is_listed():
    page = PAGE.read_text(encoding="utf-8")
    missing = [name for name in limits.__all__ if f"| `{name}` |" not in page]
    assert not missing, f"limits not in docs/scenarios.md: {missing}"
