"""A large run's summary stays small: per-robot lists move to history.npz above 10^4 robots."""

from __future__ import annotations

import json
import zipfile

import numpy as np

import assembly_sim as a
from assembly_sim import storage
from assembly_sim.runtime.summary import INLINE_ROBOTS, PER_ROBOT_KEYS

WHERE = {"epsilon": ["epsilon"], "robots_final": ["final_x", "final_y", "final_theta"],
         "goals_final": ["final_goal_x", "final_goal_y"]}


def _run(n: int, **extra) -> a.Result:
    return a.run(a.load("thesis/robotics_to_illinois", {
        "robots.count": n, "steps": 3, "noise.alpha1": 1e-3, "noise.alpha3": 1e-3, **extra}))


def test_above_the_limit_the_final_state_is_in_the_history(tmp_path):
    n = INLINE_ROBOTS + 1
    r = _run(n)
    s, h = r.summary, r.history
    assert {k: s[k] for k in WHERE} == {k: {"in": "history.npz", "keys": v}
                                        for k, v in WHERE.items()}
    assert {k: list(v) for k, v in PER_ROBOT_KEYS.items()} == WHERE
    assert s["robots"] == n and s["parts_final"] == []
    for key in ("final_x", "final_y", "final_theta", "final_goal_x", "final_goal_y",
                "epsilon"):
        assert h[key].shape == (n,), key
    # the final state is the last pose sample, the goals are the recorded ones
    assert np.array_equal(h["final_x"], h["x"][-1])
    assert np.array_equal(h["final_theta"], h["theta"][-1])
    assert np.array_equal(h["final_goal_y"], h["goal_y"][-1])
    assert np.array_equal(h["epsilon"], np.linspace(0.5, 1.5, n))
    a.write_result(r, tmp_path)
    assert (tmp_path / "summary.json").stat().st_size < 100_000  # ~0.8 MB if inline
    again = storage.read_history(tmp_path)
    assert np.array_equal(again["final_y"], h["final_y"])
    summary = storage.read_summary(tmp_path)
    assert summary["robots_final"]["keys"] == WHERE["robots_final"]
    assert summary["format"] == "assembly_sim.run/2"


def test_up_to_the_limit_the_summary_lists_them():
    n = INLINE_ROBOTS
    r = _run(n, **{"kinematic.path": "plain"})  # the limit applies to either path
    s = r.summary
    assert len(s["robots_final"]) == n and len(s["robots_final"][0]) == 3
    assert len(s["goals_final"]) == n and len(s["epsilon"]) == n
    assert "final_x" not in r.history and "epsilon" not in r.history


def test_a_big_history_is_stored_uncompressed(tmp_path, monkeypatch):
    r = _run(50)
    a.write_result(r, tmp_path / "small")
    monkeypatch.setattr(storage, "COMPRESS_MAX_BYTES", 1000)
    a.write_result(r, tmp_path / "big")
    kinds = {}
    for name in ("small", "big"):
        with zipfile.ZipFile(tmp_path / name / "history.npz") as z:
            kinds[name] = {i.compress_type for i in z.infolist()}
        assert np.array_equal(storage.read_history(tmp_path / name)["x"], r.history["x"])
    assert kinds == {"small": {zipfile.ZIP_DEFLATED}, "big": {zipfile.ZIP_STORED}}
    assert json.loads((tmp_path / "big" / "summary.json").read_text())["robots"] == 50
