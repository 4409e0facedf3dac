"""``assembly_sim/Hexagon-v0``: six disc robots push three diamonds into a hexagon.

The bundled ``assembly_hexagon`` scenario (the thesis' Box2D demo on pymunk), one
control step per env step: the scenario's quarter turn, then a translation.

Observation (a ``Dict`` of float64 ``Box`` es): ``robots`` (6, 3) ``x``, ``y``,
``theta``; ``goals`` (6, 2), the goals of the next control step (the scenario's goal
plan, which an agent may ignore); ``parts`` (3, 3), each diamond's ``x``, ``y`` and
angle [length units, rad].

Action: ``Box(-20, 20, (1,))``, the translation [length units] (the scenario's
saturation is infinite, so the bound is 20, 3x the largest translation the ensemble
controller sends; ``max_translation`` changes it). Out-of-range actions are clipped.

Reward: assembly progress, the decrease of the *corner spread* over the step,
``spread(k-1) - spread(k)`` [length units]. The corner spread is the hexagon metric of
``summary["assembly"]`` (:func:`assembly_sim.physics.assembly.corner_spread`): the
largest distance between one 120-degree corner of each diamond, chosen to be closest.
It is ~30 at the start and 0 when the corners meet; three rigid 120-degree corners can
only meet as the hexagon, so it measures the whole task. Rewards sum to
``spread(0) - spread(end)``.

Termination: the hexagon is formed (``summary["assembly"]["success"]``: corner spread
<= ``physics.spread_tol`` and orientation error <= ``physics.angle_tol_deg``).
Truncation: after the scenario's ``steps`` (2600).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..config.scenario import Scenario
from ..core.contracts import Observation
from ..core.errors import ScenarioError
from .base import ObsDict, RunEnv, spaces

__all__ = ["DEFAULT_SCENARIO", "HexagonEnv"]

DEFAULT_SCENARIO = "assembly_hexagon"


class HexagonEnv(RunEnv):
    """The physics world of ``scenario`` (three diamonds) as a Gymnasium environment.

    Parameters are those of ``RunEnv``; the scenario's plant must have three parts.
    """

    def __init__(self, scenario: str | Path | Scenario = DEFAULT_SCENARIO,
                 overrides: Mapping[str, Any] | Sequence[str] | None = None, *,
                 render_mode: str | None = None, max_translation: float | None = None,
                 render_size: tuple[int, int] = (640, 640)) -> None:
        super().__init__(scenario, overrides, render_mode=render_mode,
                         max_translation=max_translation, render_size=render_size)

    def _check_plant(self, first: Observation) -> None:
        if first.parts is None or np.shape(first.parts) != (3, 3):
            raise ScenarioError(f"{self.scenario.name}: Hexagon-v0 needs a plant with three "
                                "diamonds (the physics engine); use assembly_sim/Ensemble-v0 "
                                "for kinematic scenarios")

    def _spaces(self, first: Observation) -> dict[str, spaces.Space[Any]]:
        box = dict(super()._spaces(first))
        k = int(np.shape(np.asarray(first.parts))[0])
        box["parts"] = spaces.Box(-np.inf, np.inf, shape=(k, 3), dtype=np.float64)
        return box

    def _observation(self, obs: Observation) -> ObsDict:
        out = super()._observation(obs)
        out["parts"] = np.array(obs.parts, dtype=np.float64)
        return out

    def _score(self, obs: Observation) -> Any:
        from ..physics.assembly import assembly_score

        p = self.scenario.physics
        return assembly_score(np.asarray(obs.parts), p.spread_tol, p.angle_tol_deg)

    def _progress(self, obs: Observation) -> float:
        return float(self._score(obs).corner_spread)

    def _success(self, obs: Observation) -> bool:
        return bool(self._score(obs).success)

    def _info(self, obs: Observation) -> dict[str, Any]:
        score = self._score(obs)
        return {"step": self._run().k, "corner_spread": score.corner_spread,
                "orientation_error_deg": score.orientation_error_deg,
                "success": score.success}
