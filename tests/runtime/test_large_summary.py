"""A large run's summary stays small: per-robot lists move to history.npz above 10^4 robots."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest

import assembly_sim as a
from assembly_sim import storage
from assembly_sim.core.errors import ScenarioError
from assembly_sim.core.results import Trace, per_robot
from assembly_sim.runtime.summary import (
    INLINE_ROBOTS,
    PER_ROBOT_KEYS,
    in_last_sample,
    per_robot_arrays,
)

WHERE = {"epsilon": ["epsilon"], "robots_final": ["final_x", "final_y", "final_theta"],
         "goals_final": ["final_goal_x", "final_goal_y"]}
#: the final poses and goals as the last pose sample (format run/3)
LAST = {"epsilon": {"in": "history.npz", "keys": ["epsilon"]},
        "robots_final": {"in": "history.npz", "keys": ["x", "y", "theta"], "row": -1},
        "goals_final": {"in": "history.npz", "keys": ["goal_x", "goal_y"], "row": -1}}


def _run(n: int, **extra) -> a.Result:
    return a.run(a.load("thesis/robotics_to_illinois", {
        "robots.count": n, "steps": 3, "noise.alpha1": 1e-3, "noise.alpha3": 1e-3, **extra}))


def test_above_the_limit_the_final_state_is_in_the_history(tmp_path):
    n = INLINE_ROBOTS + 1
    r = _run(n)
    s, h = r.summary, r.history
    # the final state is the last pose sample, stored once
    assert {k: s[k] for k in WHERE} == LAST
    assert {k: list(v) for k, v in PER_ROBOT_KEYS.items()} == WHERE
    assert s["robots"] == n and s["parts_final"] == []
    assert not {"final_x", "final_y", "final_theta", "final_goal_x", "final_goal_y"} & set(h)
    assert h["epsilon"].shape == (n,)
    assert np.array_equal(h["epsilon"], np.linspace(0.5, 1.5, n))
    final = r.arrays()
    assert final["final_poses"].shape == (n, 3) and final["final_goals"].shape == (n, 2)
    assert np.array_equal(final["final_poses"][:, 0], h["x"][-1])
    assert np.array_equal(final["final_goals"][:, 1], h["goal_y"][-1])
    a.write_result(r, tmp_path)
    assert (tmp_path / "summary.json").stat().st_size < 100_000  # ~0.8 MB if inline
    again = storage.read_history(tmp_path)
    summary = storage.read_summary(tmp_path)
    assert summary["robots_final"] == LAST["robots_final"]
    assert summary["format"] == "assembly_sim.run/3"
    np.testing.assert_array_equal(per_robot(summary, again, "robots_final"),
                                  final["final_poses"])


def test_a_final_state_other_than_the_last_sample_gets_arrays_of_its_own():
    n = INLINE_ROBOTS + 1
    history = {"x": np.zeros((2, n)), "y": np.zeros((2, n)), "theta": np.zeros((2, n)),
               "goal_x": np.ones((2, n)), "goal_y": np.ones((2, n))}
    moved = np.full(n, 2.0)
    trace = Trace(history, moved, np.zeros(n), -np.zeros(n), np.ones((n, 2)), np.ones(n), 3)
    # theta is -0.0 where the sample holds 0.0: equal values, other bits
    assert in_last_sample(trace) == {"goals_final"}
    arrays = per_robot_arrays(trace)
    assert set(arrays) == {"final_x", "final_y", "final_theta", "epsilon"}
    assert np.signbit(arrays["final_theta"]).all()


@pytest.mark.parametrize("key", sorted(WHERE))
def test_a_summary_pointer_must_name_history_arrays(tmp_path, key):
    base = {"scenario": "s", "engine": "discrete", "steps": 1}
    for bad in ({"in": "history.npz", "keys": ["x"], "row": 0},
                {"in": "history.npz", "keys": []}, {"in": "other.npz", "keys": ["x"]},
                {"in": "history.npz", "keys": ["x"], "row": True}):
        (tmp_path / "summary.json").write_text(json.dumps({**base, key: bad}))
        with pytest.raises(ScenarioError, match=key):
            storage.read_summary(tmp_path)
    for good in (LAST[key], {"in": "history.npz", "keys": WHERE[key]}):
        (tmp_path / "summary.json").write_text(json.dumps({**base, key: good}))
        assert storage.read_summary(tmp_path)[key] == good


@pytest.mark.parametrize("name", [n for names in WHERE.values() for n in names])
def test_a_large_runs_final_arrays_must_have_one_value_a_robot(tmp_path, name):
    arrays = {"x": np.zeros((2, 3)), name: np.zeros((3, 1))}
    np.savez(tmp_path / "history.npz", **arrays)
    with pytest.raises(ScenarioError, match=f"{name} has shape"):
        storage.read_history(tmp_path)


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
