"""The committed reproduction report (docs/reproduction/) was made from today's scenarios.

reproduce takes minutes, so it is not re-run here; instead report.json records a
fingerprint of what it was made from (package version, every scenario as resolved, the
experiment list) and this compares it with the current one in well under a second. It
failed on the report of 5efa98a, made before 9fdbef2 set the hexagon's physics.iterations
from 10 to 8, whose numbers were then no longer what the code gives.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from assembly_sim.config import bundled
from assembly_sim.reproduce.experiments import Sizes, experiments
from assembly_sim.reproduce.fingerprint import fingerprint, fingerprint_changes

REPORT = Path(__file__).resolve().parents[2] / "docs" / "reproduction" / "report.json"
RERUN = ("re-run `assembly-sim reproduce --out docs/reproduction` (about 5 min on 2 cores), "
         "then `python tools/docs_numbers.py measure reproduce` and "
         "`python tools/docs_numbers.py render`, and commit docs/reproduction/ and the pages")


def test_committed_report_was_made_from_the_current_scenarios():
    if not REPORT.exists():
        pytest.skip("no committed report (installed package without the docs)")
    report = json.loads(REPORT.read_text())
    current = fingerprint(experiments(Sizes.pick(report["quick"])))
    changes = fingerprint_changes(report.get("fingerprint"), current)
    assert not changes, (f"{REPORT.relative_to(REPORT.parents[2])} is stale: "
                         + "; ".join(changes) + f". {RERUN}")


@pytest.fixture
def full():
    return experiments(Sizes.pick(quick=False))


def test_a_changed_scenario_key_is_seen_and_named(full, monkeypatch):
    """The very change that made the old report stale: the hexagon's solver iterations."""
    before = fingerprint(full)
    read = bundled.read_scenario_text

    def ten_iterations(source):
        text, where = read(source)
        if source == "assembly_hexagon":
            assert "\niterations = 8 " in text
            text = text.replace("\niterations = 8 ", "\niterations = 10 ")
        return text, where

    monkeypatch.setattr(bundled, "read_scenario_text", ten_iterations)
    assert fingerprint_changes(before, fingerprint(full)) == ["scenario assembly_hexagon changed"]


def test_a_changed_default_is_seen(full, monkeypatch):
    """Keys a scenario file leaves out count too: the resolved scenario is hashed."""
    from assembly_sim.config import scenario as scenario_mod

    before = fingerprint(full)
    table = scenario_mod.scenario_table

    def other_default(value, json_safe=False):
        out = table(value, json_safe)
        out["physics"] = {**out.get("physics", {}), "iterations": 99}
        return out

    monkeypatch.setattr(scenario_mod, "scenario_table", other_default)
    changes = fingerprint_changes(before, fingerprint(full))
    assert len(changes) == len(before["scenarios"])  # every scenario resolved differently


def test_changed_experiments_version_and_a_missing_fingerprint_are_seen(full):
    now = fingerprint(full)
    assert fingerprint_changes(now, now) == []
    assert fingerprint_changes(None, now) == [
        "the report records no fingerprint (made before reproduce wrote one)"]
    quick = fingerprint(experiments(Sizes.pick(quick=True)))
    assert fingerprint_changes(now, quick) == [
        "the experiment list (keys, overrides, seeds) changed"]
    older = {**now, "assembly_sim": "0.1.0"}
    assert fingerprint_changes(older, now) == ["assembly_sim 0.1.0 -> " + now["assembly_sim"]]
    fewer = {**now, "scenarios": {k: v for k, v in now["scenarios"].items()
                                  if k != "segbot_box"}}
    assert fingerprint_changes(fewer, now) == ["scenario segbot_box is new"]
