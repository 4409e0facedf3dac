"""What a plant is: something that executes global commands and can be observed.

Three plants implement this protocol: the kinematic ensemble (``engine.discrete``), the
pymunk world (``physics``) and the Segbot fleet. The run loop in ``runner`` only talks to
this interface.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from .commands import Command

__all__ = ["Plant"]


@runtime_checkable
class Plant(Protocol):
    """A plant of n robots.

    ``poses`` returns the measured ``(x, y, theta)``, each of shape ``(..., n)`` (length
    units, radians). ``execute`` carries out one global command on every robot.
    """

    def poses(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...

    def execute(self, command: Command) -> None: ...
