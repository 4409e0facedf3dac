"""A damaged sweep folder given to ``plot`` or ``sweep --resume``: exit 2, one line.

Found by a CLI fuzz of sweep folders: ``sweep.json`` with a grid key that is not a
string, a point that is not an object, fewer points than the grid has, and a kept run's
``history.npz`` truncated or without its error curve each reached the CLI as exit 70
(TypeError, ValueError, BadZipFile, KeyError).
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from assembly_sim.cli import main

DISC = str(Path(__file__).resolve().parent / "cases" / "disc.toml")


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("sweep") / "sw"
    code = main(["sweep", DISC, "--grid", "noise.alpha1=0,0.1", "--seeds", "2", "--set",
                 "steps=3", "--out", str(out), "--workers", "1", "--keep-runs", "--quiet"])
    assert code == 0
    return out


def _edit_json(change: Callable[[dict[str, Any]], None]) -> Callable[[Path], None]:
    def edit(folder: Path) -> None:
        data = json.loads((folder / "sweep.json").read_text("utf-8"))
        change(data)
        (folder / "sweep.json").write_text(json.dumps(data), "utf-8")
    return edit


def _set_keys(d: dict[str, Any]) -> None:
    d["definition"]["grid"][0]["keys"] = [[1.0]]


def _set_point(d: dict[str, Any]) -> None:
    d["points"][0]["point"] = [[1]]


def _drop_point(d: dict[str, Any]) -> None:
    d["points"] = d["points"][:1]


def _set_metrics(d: dict[str, Any]) -> None:
    d["points"][0]["metrics"]["final_error"] = [1, 2]


def _set_stat(d: dict[str, Any]) -> None:
    d["points"][0]["metrics"]["final_error"]["median"] = "x"


def _truncate_history(folder: Path) -> None:
    path = folder / "runs" / "000000" / "history.npz"
    path.write_bytes(path.read_bytes()[:100])


def _history_without_curve(folder: Path) -> None:
    np.savez(folder / "runs" / "000001" / "history.npz", foo=np.zeros(3))


DAMAGE = {
    "grid-key-not-a-string": _edit_json(_set_keys),
    "point-not-an-object": _edit_json(_set_point),
    "fewer-points-than-the-grid": _edit_json(_drop_point),
    "metric-not-an-object": _edit_json(_set_metrics),
    "statistic-not-a-number": _edit_json(_set_stat),
    "kept-history-truncated": _truncate_history,
    "kept-history-without-curve": _history_without_curve,
}


@pytest.mark.parametrize("damage", sorted(DAMAGE))
def test_plot_damaged_sweep(damage: str, sweep_dir: Path, tmp_path: Path,
                            capsys: pytest.CaptureFixture[str]) -> None:
    folder = tmp_path / "sw"
    shutil.copytree(sweep_dir, folder)
    DAMAGE[damage](folder)
    capsys.readouterr()
    code = main(["plot", str(folder), "--out", str(tmp_path / "p.png"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "p.png").exists()


def test_resume_with_a_grid_key_that_is_not_a_string(sweep_dir: Path, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    folder = tmp_path / "sw"
    shutil.copytree(sweep_dir, folder)
    _edit_json(_set_keys)(folder)
    before = (folder / "sweep.json").read_bytes()
    capsys.readouterr()
    code = main(["sweep", "--resume", "--out", str(folder), "--workers", "1", "--quiet"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "sweep.json" in err
    assert (folder / "sweep.json").read_bytes() == before
