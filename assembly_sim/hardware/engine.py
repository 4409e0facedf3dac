"""``engine = "segbot"``: build the Segbot plant (real or emulated), goals and policy.

With ``hardware.emulate = true`` the links are opened as given (``loop://`` or
``memory://``), an :class:`emulator.EmulatedFleet` listens on them from the robots' side,
starts at the scenario's start formation and publishes mocap frames in memory, and a
:class:`clock.ManualClock` drives both: no hardware, no wall time. Otherwise the links are
the robots' radio ports, mocap frames arrive on UDP ``mocap_host:mocap_port`` and the
wall clock paces the run; the start formation is then wherever the robots stand.
Calibration, obstacles and moving goals come from :func:`features.extend.extend`, as on the
other plants; calibration skips translations shorter than
``hardware.calibration_min_distance`` (the MATLAB's 0.084 ft guard, see :class:`_Guarded`).
``hardware.timing = "matlab"`` waits a fixed 3.0 s after every command and, for the
scenario's own policy, sends the straight before the turn (:class:`StraightFirst`), as
the MATLAB's ``CL.state`` loop does; a policy passed in keeps its own order.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from ..config.scenario import Scenario
from ..config.schema import ScenarioError
from ..control.ensemble import EnsemblePolicy
from ..core.commands import Command, Translate
from ..core.contracts import Observation, Policy, Poses, Setup
from ..features.calibration import OnlineCalibration, initial_belief
from ..features.extend import extend
from ..goals.fixed import goals_for
from ..goals.formations import formation_headings, formation_points
from .clock import ManualClock, WallClock
from .emulator import EmulatedFleet, ReadableLink
from .links import Link, open_link
from .mocap import MemoryMocap, UdpMocapReceiver
from .packets import FOOT_M, WheelGeometry
from .plant import FixedWait, SegbotPlant, Wait, WaitModel

__all__ = ["StraightFirst", "build_segbot", "wheel_diameters", "workspace_of"]


def wheel_diameters(scenario: Scenario) -> np.ndarray:
    """(n,) wheel diameters [mm]: the listed ones, else all nominal."""
    hw = scenario.hardware
    if hw.wheel_diameters_mm:
        return np.array(hw.wheel_diameters_mm, dtype=float)
    return np.full(scenario.robots.count, hw.nominal_diameter_mm)


def workspace_of(scenario: Scenario) -> tuple[float, float] | None:
    """``hardware.workspace_ft`` in scenario length units, or None (no limit)."""
    hw = scenario.hardware
    if not hw.workspace_ft:
        return None
    x_lim, y_lim = (v * FOOT_M / hw.unit_m for v in hw.workspace_ft)
    return x_lim, y_lim


def wait_of(scenario: Scenario, geometry: WheelGeometry) -> Wait:
    """The post-command wait of ``hardware.timing``."""
    hw = scenario.hardware
    if hw.timing == "matlab":
        return FixedWait()
    return WaitModel(hw.wait_scale, hw.settle, geometry)


class StraightFirst:
    """A turn-then-translate policy's two commands in the MATLAB's order: straight, turn.

    Stage 0 answers what the inner policy answers at stage 1 (its translation, from the
    poses now) and stage 1 what it answers at stage 0 (its turn); later stages pass
    through. The MATLAB computes ``dpos`` from the poses read just before the straight,
    and so does this.
    """

    def __init__(self, inner: Policy) -> None:
        self.inner = inner

    def reset(self) -> None:
        self.inner.reset()

    def act(self, obs: Observation) -> Command | None:
        if obs.stage in (0, 1):
            return self.inner.act(dataclasses.replace(obs, stage=1 - obs.stage))
        return self.inner.act(obs)


def _open_links(scenario: Scenario) -> list[Link]:
    hw, links = scenario.hardware, []
    for i, url in enumerate(hw.links):
        try:
            links.append(open_link(url, hw.baud))
        except (OSError, ImportError) as err:
            for link in links:
                link.close()
            raise ScenarioError(f"{scenario.name}: hardware.links[{i}]: {err}") from None
    return links


def _robot_ends(scenario: Scenario, links: list[Link]) -> list[ReadableLink]:
    """The links as the emulated robots read them (``loop://`` reads back what is written)."""
    ends: list[ReadableLink] = []
    for i, link in enumerate(links):
        if not isinstance(link, ReadableLink):
            raise ScenarioError(f"{scenario.name}: hardware.links[{i}]: the emulated fleet "
                                f"cannot read from {scenario.hardware.links[i]!r}")
        ends.append(link)
    return ends


def build_segbot(scenario: Scenario, rng: np.random.Generator,
                 policy: Policy | None = None) -> Setup:
    """The ``Setup`` of a segbot scenario (see the module docstring)."""
    hw, n = scenario.hardware, scenario.robots.count
    geometry = WheelGeometry(hw.nominal_diameter_mm, hw.ticks_per_rev, hw.wheel_base_mm)
    diameters = wheel_diameters(scenario)
    eps = diameters / hw.nominal_diameter_mm
    bodies = list(hw.rigid_bodies) if hw.rigid_bodies else list(range(1, n + 1))
    offset = math.radians(hw.heading_offset_deg)
    links = _open_links(scenario)
    fleet = None
    clock: ManualClock | WallClock
    mocap: MemoryMocap | UdpMocapReceiver
    if hw.emulate:
        manual, memory = ManualClock(), MemoryMocap()
        start = formation_points(scenario.start, n)
        theta = formation_headings(scenario.start, start, rng)
        poses = np.column_stack([start * hw.unit_m, theta])
        fleet = EmulatedFleet(
            diameters.tolist(), poses, _robot_ends(scenario, links), memory, bodies=bodies,
            geometry=geometry, slip=hw.slip, mocap_noise=hw.mocap_noise,
            heading_noise=hw.heading_noise, mocap_format=hw.mocap_format,
            heading_offset=offset, rng=rng,
        ).attach(manual)
        clock, mocap = manual, memory
    else:
        clock = WallClock()
        try:
            mocap = UdpMocapReceiver(hw.mocap_port, hw.mocap_host)
        except OSError as err:
            raise ScenarioError(f"{scenario.name}: hardware.mocap_port = {hw.mocap_port}: "
                                f"cannot listen on {hw.mocap_host}: {err}") from None
    began = clock.now()
    plant = SegbotPlant(
        links, mocap, bodies, clock, unit_m=hw.unit_m, mocap_format=hw.mocap_format,
        heading_offset=offset, up_axis=hw.mocap_up_axis, timeout=hw.mocap_timeout,
        wait=wait_of(scenario, geometry), workspace=workspace_of(scenario),
        stale_after=hw.stale_after, on_stale=hw.on_stale, stale_limit=hw.stale_limit,
    )

    def report() -> dict[str, Any]:
        out: dict[str, Any] = {
            "emulated": hw.emulate,
            "timing": hw.timing,
            "links": list(hw.links),
            "wheel_diameters_mm": diameters.tolist(),
            "packets_sent": plant.packets_sent,
            "clipped_commands": plant.clipped,
            "mocap_frames": plant.frames_read,
            "stale_pauses": plant.pauses,
            "paused_seconds": plant.paused_seconds,
            "run_seconds": clock.now() - began,
        }
        if fleet is not None:
            out["firmware_rejected"] = [r.parser.rejected for r in fleet.robots]
            out["true_final"] = fleet.true_poses().tolist()
        return {"hardware": out}

    belief = initial_belief(scenario.calibration, eps)
    chosen = policy or EnsemblePolicy.from_control(scenario.control, belief)
    if policy is None and hw.timing == "matlab":
        chosen = StraightFirst(chosen)
    setup = extend(scenario, Setup(plant=plant, policy=chosen, goals=goals_for(scenario),
                                   eps=eps, belief=belief, report=report))
    shortest = hw.calibration_min_distance
    if shortest is None:
        shortest = MATLAB_MIN_CALIBRATION_FT * FOOT_M / hw.unit_m
    if shortest > 0:
        guarded = tuple(_Guarded(o, shortest) if isinstance(o, OnlineCalibration) else o
                        for o in setup.observers)
        setup = dataclasses.replace(setup, observers=guarded)
    return setup


#: the MATLAB updates eps only after translations longer than this [ft]
MATLAB_MIN_CALIBRATION_FT = 0.084


class _Guarded:
    """Pass a calibration observer only translations of at least ``shortest`` length units.

    On Segbots a drive ends up to 0.025 ft short (the firmware's stop tolerance) and
    shorter commands do not move at all, so short translations would bias the estimate
    low; the thesis' MATLAB skips them the same way.
    """

    def __init__(self, learner: OnlineCalibration, shortest: float) -> None:
        self.learner, self.shortest = learner, float(shortest)

    def __call__(self, command: Command, before: Poses, after: Poses) -> None:
        if isinstance(command, Translate) and abs(float(command.distance)) < self.shortest:
            return
        self.learner(command, before, after)
