"""Every script in examples/ runs, at small size (ASSEMBLY_SIM_EXAMPLES_SMALL=1).

Scripts that take ``--out DIR`` (examples/_size.py) also write their figures and
tables, which must then exist; run from an empty folder, nothing else is written.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SCRIPTS = sorted(p for p in EXAMPLES.glob("*.py") if not p.name.startswith("_"))
NEEDS = {"gym_random_vs_ensemble.py": "gymnasium"}


def test_the_examples_are_there():
    names = {p.name for p in SCRIPTS}
    assert {"custom_policy_physics.py", "custom_scenario.py",
            "gym_random_vs_ensemble.py"} <= names


@pytest.mark.parametrize("script", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_example_runs_small(script, tmp_path):
    module = NEEDS.get(script.name)
    if module and importlib.util.find_spec(module) is None:
        pytest.skip(f"needs {module}")
    takes_out = "out_dir(" in script.read_text(encoding="utf-8")
    out = tmp_path / "out"
    args = ["--out", str(out)] if takes_out else []
    env = {**os.environ, "ASSEMBLY_SIM_EXAMPLES_SMALL": "1", "MPLBACKEND": "Agg"}
    proc = subprocess.run([sys.executable, str(script), *args], capture_output=True,
                          text=True, cwd=tmp_path, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip()
    written = sorted(p.name for p in tmp_path.iterdir())
    assert written == (["out"] if takes_out else []), written
    if takes_out:
        assert [p for p in out.rglob("*") if p.is_file() and p.stat().st_size > 0]
