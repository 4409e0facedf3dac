"""A finished sweep's per-impulse-noise-level numbers, as the docs' tools record them.

``tools/docs_numbers.py`` (``measure sweeps`` and ``planned``) and
``tools/bench_assembly_robustness.py`` read them from the sweep's ``sweep.json`` (its
per-point aggregates), with ``tools/`` on ``sys.path``.
"""

from __future__ import annotations

from typing import Any


def level_key(noise: float) -> str:
    """The numbers.json key of an impulse-noise level: 0.1 -> ``noise_0_1`` (keys are
    dotted paths, so no dots)."""
    return "noise_" + f"{noise:g}".replace(".", "_")


def noise_levels(sweep: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """A ``sweep.json``'s points by :func:`level_key` of their ``physics.impulse_noise``,
    in grid order."""
    return {level_key(p["point"]["physics.impulse_noise"]): p for p in sweep["points"]}


def success(point: dict[str, Any]) -> dict[str, Any]:
    """One point's ``assembly.success``: runs, successes, rate and its 95 % Wilson interval
    (low, high)."""
    rate = point["metrics"]["assembly.success"]
    return {"runs": point["runs"], "successes": rate["successes"], "rate": rate["rate"],
            "low": rate["wilson_low"], "high": rate["wilson_high"]}
