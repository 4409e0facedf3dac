"""Shared fixtures: paths to the repository's scenarios and a CLI runner."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"


@pytest.fixture
def cli():
    """Run ``python -m assembly_sim ARGS`` in a subprocess; returns CompletedProcess."""

    def run(*args: str, check: bool = False) -> subprocess.CompletedProcess:
        proc = subprocess.run(
            [sys.executable, "-m", "assembly_sim", *map(str, args)],
            capture_output=True, text=True, cwd=ROOT, timeout=600,
        )
        if check and proc.returncode != 0:
            raise AssertionError(f"exit {proc.returncode}: {proc.stderr}")
        return proc

    return run
