"""The hexagon metric, now :mod:`assembly_sim.assembly.hexagon` (kept importable here)."""

from __future__ import annotations

from ..assembly.hexagon import (
    AssemblyScore,
    H,
    assembly_score,
    corner_points,
    corner_spread,
    orientation_error_deg,
)

__all__ = ["H", "AssemblyScore", "assembly_score", "corner_points", "corner_spread",
           "orientation_error_deg"]
