"""tools/_timing.py: the timed subprocesses import this checkout, bytecode cached aside."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))

from _timing import checkout_env  # noqa: E402

WHERE = "import assembly_sim, sys; print(assembly_sim.__file__)"


def test_the_checkout_comes_before_another_assembly_sim(tmp_path, monkeypatch):
    other = tmp_path / "site" / "assembly_sim"
    other.mkdir(parents=True)
    (other / "__init__.py").write_text("")
    monkeypatch.setenv("PYTHONPATH", str(other.parent))
    env = checkout_env()
    assert env["PYTHONPATH"].split(":")[-1] == str(other.parent)  # kept, after the checkout
    out = subprocess.run([sys.executable, "-c", WHERE], cwd=tmp_path, env=env, check=True,
                         capture_output=True, text=True).stdout.strip()
    assert Path(out) == ROOT / "assembly_sim" / "__init__.py"


def test_bytecode_is_cached_under_the_prefix_even_if_the_environment_says_not_to(
        tmp_path, monkeypatch):
    monkeypatch.setenv("PYTHONDONTWRITEBYTECODE", "1")
    assert checkout_env()["PYTHONDONTWRITEBYTECODE"] == "1"  # no prefix: as it was
    cache = tmp_path / "pycache"
    env = checkout_env(str(cache))
    assert "PYTHONDONTWRITEBYTECODE" not in env
    subprocess.run([sys.executable, "-c", "import assembly_sim.core.errors"], cwd=tmp_path,
                   env=env, check=True)
    # the prefix mirrors the source's absolute folder: the work tree gets no new .pyc
    assert list((cache / str(ROOT).lstrip("/") / "assembly_sim" / "core").glob("errors.*.pyc"))
