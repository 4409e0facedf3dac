"""A run folder whose summary.json has a per-robot or world value of the wrong shape.

``plot --kind final`` reads
``robots_final``, ``parts_final``, ``world.box`` and ``world.parts_vertices`` from the
summary; a damaged one must be a one-line error, exit 2, with nothing written. Found by
a CLI fuzz of run folders: each case below was exit 70 (ValueError, TypeError,
IndexError in ``core.results.per_robot`` / ``render.plot``).

``storage.read_summary`` checks these shapes (``_check_shapes``).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import pytest

from assembly_sim.cli import main

CASES = Path(__file__).resolve().parent / "cases"

#: (base scenario, dotted path into summary.json, value put there)
DAMAGE: dict[str, tuple[str, tuple[Any, ...], Any]] = {
    "robots_final-nested": ("disc", ("robots_final",), [[1]]),
    "robots_final-pose-nested": ("disc", ("robots_final", 0), [[1]]),
    "parts_final-pose-a-string": ("phys", ("parts_final", 0), "x"),
    "parts_final-pose-an-object": ("phys", ("parts_final", 0), {}),
    "world-empty": ("phys", ("world",), {}),
    "world.box-null": ("phys", ("world", "box"), None),
    "world.box-empty": ("phys", ("world", "box"), []),
    "world.box-a-number": ("phys", ("world", "box"), -1),
    "world.parts_vertices-a-number": ("phys", ("world", "parts_vertices"), -1),
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("runs")
    made = {}
    for name in ("disc", "phys"):
        assert main(["run", str(CASES / f"{name}.toml"), "--out", str(root / name),
                     "--quiet"]) == 0
        made[name] = root / name
    return made


@pytest.mark.parametrize("damage", sorted(DAMAGE))
def test_plot_final_of_a_damaged_summary(damage: str, runs: dict[str, Path],
                                   tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    base, path, value = DAMAGE[damage]
    folder = tmp_path / "run"
    shutil.copytree(runs[base], folder)
    summary = json.loads((folder / "summary.json").read_text("utf-8"))
    node = summary
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    (folder / "summary.json").write_text(json.dumps(summary), "utf-8")
    capsys.readouterr()
    code = main(["plot", str(folder), "--kind", "final", "--out", str(tmp_path / "p.png"),
                 "--quiet"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "p.png").exists()
