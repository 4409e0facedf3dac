"""Each engine's own scenario checks, named by the engine registry.

They run when a scenario is loaded and import no plant package: loading a scenario never
loads pymunk or pyserial.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..core.errors import ScenarioError
from ..core.wire import MAX_MAGNITUDE, SCALE, max_distance

if TYPE_CHECKING:
    from .scenario import Scenario

__all__ = ["check_hardware", "check_physics"]


def check_hardware(s: Scenario) -> None:
    """Raise a one-line :class:`ScenarioError` for a segbot scenario that cannot run."""
    hw, n = s.hardware, s.robots.count
    for key, values, allowed in (
        ("hardware.wheel_diameters_mm", hw.wheel_diameters_mm, (0, n)),
        ("hardware.rigid_bodies", hw.rigid_bodies, (0, n)),
        ("hardware.links", hw.links, (1, n)),
    ):
        if len(values) not in allowed:
            want = " or ".join(str(a) for a in sorted(set(allowed)))
            raise ScenarioError(f"{key} has {len(values)} entries; expected {want} "
                                f"(robots.count = {n})")
    for i, url in enumerate(hw.links):
        if not url.strip():
            raise ScenarioError(f"hardware.links[{i}] is empty; expected a serial port or URL")
    if s.robots.epsilon is not None:
        raise ScenarioError("robots.epsilon is not used by engine 'segbot'; eps come from "
                            "hardware.wheel_diameters_mm / hardware.nominal_diameter_mm")
    # noise.* and control.horizon: the registry's features rule them out for 'segbot'.
    largest = max_distance(hw.unit_m)
    if not s.control.saturation <= largest:
        raise ScenarioError(
            f"control.saturation = {s.control.saturation:g} exceeds the largest distance a "
            f"packet carries, {MAX_MAGNITUDE / SCALE:g} ft = {largest:.4g} units at hardware."
            f"unit_m = {hw.unit_m:g}"
        )
    if s.control.turn > MAX_MAGNITUDE / SCALE:
        raise ScenarioError(f"control.turn = {s.control.turn:g} rad exceeds the largest turn a "
                            f"packet carries, {MAX_MAGNITUDE / SCALE:g} rad")
    if not hw.emulate:
        for key in ("slip", "mocap_noise", "heading_noise"):
            if getattr(hw, key):
                raise ScenarioError(f"hardware.{key} applies to the emulated fleet only; set "
                                    "hardware.emulate = true")


def check_physics(s: Scenario) -> None:
    """The box must be a box, and every part must start inside it."""
    p = s.physics
    x_min, y_min, x_max, y_max = p.box
    if not (x_min < x_max and y_min < y_max):
        raise ScenarioError(f"physics.box = {list(p.box)}: expected [x_min, y_min, x_max, y_max]"
                            " with x_min < x_max and y_min < y_max")
    for i, (x, y, _) in enumerate(p.parts):
        if not (x_min < x < x_max and y_min < y < y_max):
            raise ScenarioError(f"physics.parts[{i}] = [{x:g}, {y:g}, ...] is outside physics.box")
