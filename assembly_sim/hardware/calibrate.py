"""Calibrate mode (Appendix A.2.1, ``S.manualMode == 3``): eps from ten +-1 ft moves.

The MATLAB's ``Calibrate`` state machine, in order: record every robot's position, send
``Translate((-1)^k ft)`` for k = 1..10 (so the first move is *backward*), wait
``CL.CAL.wait = 2.5`` s, record each robot's distance from where the move began; after the
tenth move ``Epsilon = median(CL.CAL.dists, 2)``, one value per robot. The commanded
distance is 1 ft, so each distance in feet is already the ratio travelled / commanded;
here the ratio is taken explicitly (``distance / |quantised command|``), so another move
length or length unit gives the same eps. It also counts the moves shorter than 0.25 ft,
as the MATLAB prints (``Num dists < 0.25``): a robot that did not move.

**The 2.5 s wait cuts the moves short.** Under the firmware's law (``vref = dist -
DISTpos`` ft/s, stop within 0.025 ft, :mod:`.firmware`) a 1 ft drive takes 3.7 s; after
2.5 s a robot has covered about 92 % of it, and the next packet zeroes its odometry and
sends it back. Every robot is cut at the same fraction (the firmware stops on its own
encoder count, whatever the wheel size), so the *relative* eps (the ``1/eps`` weighting of
the policy) is measured well while every estimate is about 8 % low. ``wait=None`` waits
as the plant does after any command (its wait model: the whole motion), which removes the
bias. Both are measured in ``tests/hardware/test_calibrate.py``.

Works on any plant that offers ``execute(command)``, ``poses()``, ``unit_m`` and a
replaceable ``wait`` (an object with ``seconds(packet)``): :class:`.plant.SegbotPlant`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from ..core.commands import Translate
from .packets import FOOT_M, quantize
from .plant import FixedWait

__all__ = [
    "MATLAB_MOVES", "MATLAB_WAIT", "CalibrationResult", "FixedWait", "calibrate",
]

#: the MATLAB's ``CL.CAL.wait`` [s]
MATLAB_WAIT = 2.5
#: the MATLAB's number of calibration moves (``CL.CAL.dists = zeros(nRobots, 10)``)
MATLAB_MOVES = 10
#: the MATLAB reports moves shorter than this as suspicious [ft]
SHORT_MOVE_FT = 0.25

Poses = tuple[np.ndarray, np.ndarray, np.ndarray]


class CalibratablePlant(Protocol):
    """What :func:`calibrate` needs of a plant (``SegbotPlant`` offers it)."""

    unit_m: float
    wait: Any

    def execute(self, command: Any) -> None: ...

    def poses(self) -> Poses: ...


@dataclass(frozen=True)
class CalibrationResult:
    """What a calibration measured.

    Attributes
    ----------
    commanded : (moves,) signed distance of each move as the robots received it
        (quantised to the packet) [length units].
    distances : (n, moves) distance each robot travelled in each move [length units].
    unit_m : metres per length unit.
    wait : seconds waited after each move, or ``None`` for the plant's own wait model.
    bodies : (n,) rigid-body id of each robot (for the fragment's comments), if known.
    """

    commanded: np.ndarray
    distances: np.ndarray
    unit_m: float = 1.0
    wait: float | None = MATLAB_WAIT
    bodies: tuple[int, ...] = ()

    @property
    def ratios(self) -> np.ndarray:
        """(n, moves) distance travelled / distance commanded."""
        return self.distances / np.abs(self.commanded)[None, :]

    @property
    def eps(self) -> np.ndarray:
        """(n,) the eps estimates: the median ratio of each robot (``median(dists, 2)``)."""
        return np.median(self.ratios, axis=1)

    @property
    def short_moves(self) -> np.ndarray:
        """(n,) how many moves of each robot were shorter than 0.25 ft (did not move)."""
        short = SHORT_MOVE_FT * FOOT_M / self.unit_m
        return np.sum(self.distances < short, axis=1)

    def problems(self) -> list[str]:
        """One line per robot whose estimate cannot be used (it did not move)."""
        out = []
        for i, (e, k) in enumerate(zip(self.eps, self.short_moves, strict=True)):
            if not (math.isfinite(e) and e * abs(self.commanded[0]) * self.unit_m
                    >= SHORT_MOVE_FT * FOOT_M):
                body = f" (rigid body {self.bodies[i]})" if self.bodies else ""
                out.append(f"robot {i}{body}: median ratio {e:.3g}, {k} of "
                           f"{self.distances.shape[1]} moves shorter than {SHORT_MOVE_FT} ft; "
                           "is it powered, on the radio's channel and tracked?")
        return out

    def toml(self) -> str:
        """A scenario fragment setting ``calibration.initial`` to :attr:`eps`.

        Raises ``ValueError`` (the :meth:`problems`) when a robot did not move: an eps
        near zero would make the policy's ``1/eps`` weighting blow up.
        """
        problems = self.problems()
        if problems:
            raise ValueError("calibration unusable: " + "; ".join(problems))
        moves = len(self.commanded)
        feet = abs(float(self.commanded[0])) * self.unit_m / FOOT_M
        wait = "the plant's wait model" if self.wait is None else f"{self.wait:g} s"
        lines = [
            "# assembly-sim hw calibrate (thesis Appendix A.2.1, Calibrate): eps = median of",
            f"# distance / command over {moves} moves of +-{feet:g} ft, the first backward, "
            f"waiting {wait} after each.",
            "# Use it with --set or merge it into the scenario.",
        ]
        for i, row in enumerate(self.ratios):
            body = f" body {self.bodies[i]}" if self.bodies else ""
            lines.append(f"# robot {i}{body}: ratios " + " ".join(f"{r:.4f}" for r in row))
        values = ", ".join(repr(round(float(e), 6)) for e in self.eps)
        lines.append(f"calibration.initial = [{values}]")
        return "\n".join(lines) + "\n"


def calibrate(
    plant: CalibratablePlant,
    *,
    moves: int = MATLAB_MOVES,
    distance: float | None = None,
    wait: float | None = MATLAB_WAIT,
    on_move: Callable[[int, Any, Poses, Poses], None] | None = None,
) -> CalibrationResult:
    """Run the calibrate mode on ``plant`` and return what it measured.

    Parameters
    ----------
    plant : a ``SegbotPlant`` (or anything with ``execute``, ``poses``, ``unit_m``, ``wait``).
    moves : number of moves (the MATLAB: 10); move k (1-based) goes ``(-1)^k * distance``.
    distance : length of each move [length units]; default 1 ft.
    wait : seconds to wait after each command (the MATLAB: 2.5), or ``None`` to keep the
        plant's own wait model (the whole motion, see the module docstring).
    on_move : called ``on_move(k, command, before, after)`` after each move (logging).
    """
    if moves < 1:
        raise ValueError(f"moves must be at least 1, got {moves}")
    unit_m = float(plant.unit_m)
    if distance is None:
        distance = FOOT_M / unit_m
    if not (math.isfinite(distance) and distance > 0):
        raise ValueError(f"distance must be a positive number of length units, got {distance}")
    quantized = quantize(Translate(distance), unit_m)
    assert isinstance(quantized, Translate)  # a translation quantizes to a translation
    sent = abs(float(quantized.distance))
    if sent == 0.0:
        raise ValueError(f"distance {distance:g} is below one packet step (0.01 ft)")
    bodies = tuple(int(b) for b in getattr(plant, "bodies", ()))
    saved = plant.wait
    if wait is not None:
        if not (math.isfinite(wait) and wait >= 0):
            raise ValueError(f"wait must be a non-negative number of seconds, got {wait}")
        plant.wait = FixedWait(float(wait))
    commanded, dists = [], []
    try:
        before = plant.poses()
        for k in range(1, moves + 1):
            command = Translate((-1.0) ** k * distance)
            plant.execute(command)
            after = plant.poses()
            dists.append(np.hypot(after[0] - before[0], after[1] - before[1]))
            commanded.append((-1.0) ** k * sent)
            if on_move is not None:
                on_move(k, command, before, after)
            before = after
    finally:
        plant.wait = saved
    return CalibrationResult(np.array(commanded), np.column_stack(dists), unit_m, wait, bodies)
