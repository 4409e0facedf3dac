"""tools/_sweeps.py: a sweep.json's per-noise-level numbers, as docs/numbers.json keys them."""

from __future__ import annotations

import sys
from pathlib import Path

from assembly_sim.sweep.results import wilson

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))

from _sweeps import level_key, noise_levels, success  # noqa: E402


def _point(noise: float, hits: int, runs: int) -> dict:
    low, high = wilson(hits, runs) or (None, None)
    return {"point": {"physics.impulse_noise": noise}, "runs": runs, "metrics": {
        "assembly.success": {"n": runs, "successes": hits, "rate": hits / runs,
                             "wilson_low": low, "wilson_high": high}}}


def test_a_level_key_has_no_dots():
    assert [level_key(v) for v in (0.1, 0.05, 0.3, 1.0)] == [
        "noise_0_1", "noise_0_05", "noise_0_3", "noise_1"]


def test_levels_keep_grid_order_and_give_the_rate_with_its_interval():
    sweep = {"points": [_point(0.3, 2, 3), _point(0.1, 3, 3)]}
    levels = noise_levels(sweep)
    assert list(levels) == ["noise_0_3", "noise_0_1"]
    got = success(levels["noise_0_3"])
    low, high = wilson(2, 3) or (0.0, 0.0)
    assert got == {"runs": 3, "successes": 2, "rate": 2 / 3, "low": low, "high": high}
