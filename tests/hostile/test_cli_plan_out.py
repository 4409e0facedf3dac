"""``assembly-sim plan --out``: the target is checked before planning; missing folders are
made, as for every other output."""

from __future__ import annotations

import pytest

from assembly_sim import plan_command
from assembly_sim.cli import main


def test_plan_makes_the_missing_folders_of_its_output(tmp_path):
    target = tmp_path / "nodir" / "sub" / "x.toml"
    assert main(["plan", "planned/hexagon", "--out", str(target), "--quiet"]) == 0
    assert target.read_text().startswith("# The automatic assembly plan")


def test_a_bad_target_is_refused_before_planning(tmp_path, monkeypatch, capsys):
    def no_planning(*args, **kwargs):
        raise AssertionError("planned before checking --out")

    monkeypatch.setattr(plan_command, "plan_text", no_planning)
    (tmp_path / "afile").write_text("")
    assert main(["plan", "planned/hexagon", "--out", str(tmp_path / "afile" / "x.toml")]) == 2
    assert "is a file, not a directory" in capsys.readouterr().err


def test_a_directory_target_is_refused_before_planning(tmp_path, monkeypatch):
    monkeypatch.setattr(plan_command, "plan_text", lambda *a, **k: pytest.fail("planned"))
    assert main(["plan", "planned/hexagon", "--out", str(tmp_path)]) == 2
