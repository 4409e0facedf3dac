"""Every bundled physics scenario's final poses against its committed golden.

These use the package's own pytest plugin (``assert_final_poses``), as a user's suite
would; refresh with ``pytest tests/test_goldens.py --update-goldens``.
"""

from __future__ import annotations

import pytest

from assembly_sim.config.bundled import bundled_names
from assembly_sim.config.scenario import load

from .conftest import ROOT, SCENARIOS

GOLDENS = ROOT / "tests" / "goldens"
#: Chaotic at scale (a last-bit change moves single diamonds ~100 units); its effect is
#: checked in tests/physics/test_swarm.py instead of by final poses.
NO_GOLDEN = {"swarm_clearing"}
PHYSICS = [SCENARIOS / f"{name}.toml" for name, _ in bundled_names()
           if load(name).engine == "physics" and name not in NO_GOLDEN]
#: The planner's scenarios run 10^4 to 3.4 x 10^4 control steps (2 to 9 s each).
SLOW = ("planned/",)


def test_there_are_physics_scenarios_to_check():
    assert PHYSICS and all((GOLDENS / f"{load(p).name}.json").exists() for p in PHYSICS)


@pytest.mark.parametrize("path", [
    pytest.param(p, marks=pytest.mark.slow) if str(p.relative_to(SCENARIOS)).startswith(SLOW)
    else p for p in PHYSICS], ids=lambda p: str(p.relative_to(SCENARIOS)))
def test_final_poses_match_the_golden(path, assert_final_poses):
    assert_final_poses(path, GOLDENS / f"{load(path).name}.json")


def test_halving_the_translation_gain_is_a_regression_with_a_table(cli):
    """Gains within about 25 % leave the hexagon where it was (the feedback absorbs them);
    halving the translation gain breaks the assembly and must be reported."""
    proc = cli("check", "assembly_hexagon", "--set", "physics.translate_gain=0.4")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    lines = proc.stdout.splitlines()
    assert "moved beyond tolerance" in lines[0]
    assert lines[1].split() == ["item", "quantity", "golden", "got", "difference", "tolerance"]
    assert any(line.startswith("part 0") for line in lines[3:])
