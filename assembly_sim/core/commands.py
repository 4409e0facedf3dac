"""The global commands every plant executes.

The policy emits one command per stage (thesis eq. 2.14): ``Turn`` (stage 2, u = [0, phi])
or ``Translate`` (stage 1, u = [u1, 0]). Every robot executes the same command scaled by
its own, unknown wheel scale epsilon. A plant (kinematic arrays, pymunk bodies, Segbot
radio) only decides *how* a command is carried out, never *what* the command is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Command", "Translate", "Turn"]


@dataclass(frozen=True)
class Turn:
    """Turn in place by ``angle`` radians (nominal; robot i turns ``eps_i * angle``)."""

    angle: float


@dataclass(frozen=True)
class Translate:
    """Drive straight by ``distance`` length units (nominal; robot i drives ``eps_i * distance``).

    ``distance`` is a float, or an array of shape ``(batch,)`` when a plant advances several
    independent ensembles together along a leading batch axis.
    """

    distance: float | np.ndarray


Command = Turn | Translate
