"""A non-editable install works from any folder: bundled scenarios and goldens ship as data.

Builds a wheel of the repository, installs it into a fresh virtual environment, and runs
``list``, ``run assembly_hexagon --steps 50`` and ``check assembly_hexagon`` from an empty
folder that is not the repository. Slow (it installs the dependencies), so marked slow;
``.ci/run`` runs the slow suite.
"""

from __future__ import annotations

import subprocess
import sys
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_wheel_install_finds_bundled_data_from_another_folder(tmp_path):
    wheels = tmp_path / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", wheels,
                    ROOT], check=True, timeout=600)
    (wheel,) = wheels.glob("assembly_sim-*.whl")
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    python = env_dir / "bin" / "python"
    subprocess.run([python, "-m", "pip", "install", "-q", wheel], check=True, timeout=1200)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()

    def cli(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([python, "-m", "assembly_sim", *args], cwd=elsewhere,
                              capture_output=True, text=True, timeout=600)

    listed = cli("list")
    assert listed.returncode == 0, listed.stderr
    names = [line.split()[0] for line in listed.stdout.splitlines()]
    assert {"assembly_hexagon", "segbot_box", "thesis/robotics_to_illinois"} <= set(names)
    assert not any(name.startswith("sweeps/") for name in names)
    ran = cli("run", "assembly_hexagon", "--steps", "50", "--out", "out")
    assert ran.returncode == 0, ran.stderr
    assert (elsewhere / "out" / "summary.json").exists()
    checked = cli("check", "assembly_hexagon")
    assert checked.returncode == 0, checked.stdout + checked.stderr
    assert "final poses match" in checked.stdout
    mistyped = cli("run", "assembly_hexagn", "--out", "o2")
    assert mistyped.returncode == 2 and "did you mean 'assembly_hexagon'" in mistyped.stderr
    # the installed package is the one that ran, not the repository
    where = subprocess.run([python, "-c", "import assembly_sim; print(assembly_sim.__file__)"],
                           cwd=elsewhere, capture_output=True, text=True, check=True)
    assert str(ROOT) not in where.stdout
