"""``assembly_sim/Ensemble-v0``: the kinematic ensemble, one control step per env step.

Observation (a ``Dict`` of float64 ``Box`` es, n robots):

- ``robots`` (n, 3): each robot's ``x``, ``y`` [length units] and heading ``theta``
  [rad, not wrapped], measured after the step;
- ``goals`` (n, 2): the goals the next control step steers to.

Action: ``Box(-b, b, (1,))``, the signed translation of the step [length units] after
the scenario's turn (``control.turn``); ``b`` is ``control.saturation`` (20 for the
default scenario), or 20 when that is infinite, or ``max_translation``. With
``control.unidirectional`` the box is ``[0, b]``. Out-of-range actions are clipped.

Reward: the decrease of the mean squared robot-to-goal distance over the step,
``msd(k-1) - msd(k)`` [length units^2], with ``msd(k)`` the history's
``mean_squared_distance`` (the goals of step k). An episode's rewards sum to
``msd(0) - msd(end)``.

Termination: the mean distance is at most ``success_distance`` [length units] (default:
1 % of its value at reset). Truncation: after the scenario's ``steps`` control steps.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ..config.scenario import Scenario
from ..control.laws import mean_distance, mean_squared
from ..core.contracts import Observation
from ..core.errors import ScenarioError
from .base import ObsDict, RunEnv

__all__ = ["DEFAULT_SCENARIO", "EnsembleEnv"]

#: The default scenario: 120 unicycles from ROBOTICS to ILLINOIS (thesis Fig. 3.5).
DEFAULT_SCENARIO = "thesis/robotics_to_illinois"
#: The default success threshold, as a fraction of the mean distance at reset.
SUCCESS_FRACTION = 0.01


class EnsembleEnv(RunEnv):
    """The kinematic ensemble of ``scenario`` as a Gymnasium environment.

    Parameters
    ----------
    scenario, overrides, render_mode, max_translation, render_size : see ``RunEnv``;
        the scenario's plant must have no parts (use ``Hexagon-v0`` for the physics
        world).
    success_distance : the mean distance [length units] that ends an episode as a
        success; default 1 % of the mean distance at reset.
    """

    def __init__(self, scenario: str | Path | Scenario = DEFAULT_SCENARIO,
                 overrides: Mapping[str, Any] | Sequence[str] | None = None, *,
                 render_mode: str | None = None, max_translation: float | None = None,
                 success_distance: float | None = None,
                 render_size: tuple[int, int] = (640, 640)) -> None:
        if success_distance is not None and not success_distance >= 0:
            raise ScenarioError(f"success_distance = {success_distance}: expected >= 0")
        self.success_distance = success_distance
        self._threshold = 0.0
        super().__init__(scenario, overrides, render_mode=render_mode,
                         max_translation=max_translation, render_size=render_size)

    def _check_plant(self, first: Observation) -> None:
        if first.parts is not None:
            raise ScenarioError(f"{self.scenario.name}: this plant pushes parts; use "
                                "assembly_sim/Hexagon-v0")

    @staticmethod
    def _errors(obs: Observation) -> tuple[float, float]:
        dx, dy = obs.x - obs.goal_x, obs.y - obs.goal_y
        return float(mean_distance(dx, dy)), float(mean_squared(dx, dy))

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[ObsDict, dict[str, Any]]:
        observation, info = super().reset(seed=seed, options=options)
        self._threshold = (self.success_distance if self.success_distance is not None
                           else SUCCESS_FRACTION * info["mean_distance"])
        return observation, info

    def _progress(self, obs: Observation) -> float:
        return self._errors(obs)[1]

    def _success(self, obs: Observation) -> bool:
        return self._errors(obs)[0] <= self._threshold

    def _info(self, obs: Observation) -> dict[str, Any]:
        md, msd = self._errors(obs)
        return {"step": self._run().k, "mean_distance": md, "mean_squared_distance": msd}
