"""``Ensemble-v0`` vectorised on the kinematic engine's batch axis.

``gymnasium.make_vec("assembly_sim/Ensemble-v0", num_envs=B)`` gives one
:class:`~assembly_sim.kinematic.ensemble.KinematicEnsemble` of shape (B, n): B copies of
the scenario's ensemble advanced by one array operation per command, driven by one
:class:`~assembly_sim.runtime.loop.Run` whose policy sends a ``(B,)`` translation.
Observations, rewards and termination are those of :mod:`.kinematic`, per copy.

Autoreset is Gymnasium's default (``AutoresetMode.NEXT_STEP``): the step after a copy
terminated or was truncated resets that copy (its start poses, new headings from its
own generator) and returns its first observation with reward 0; its action is ignored.

The batch needs fixed goals and no plant-wrapping features: ``goal.shape`` is not
``trajectory`` or ``mean``, and ``obstacles``, ``calibration.enabled``,
``robots.turning_radius`` and ``control.horizon`` are off. With odometry noise the B
copies draw from one generator (seeded by all B seeds).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..config.scenario import Scenario
from ..control.laws import mean_distance, mean_squared
from ..core import registry
from ..core.contracts import Setup
from ..core.errors import ScenarioError
from ..goals.fixed import Goals
from ..goals.formations import formation_headings
from ..kinematic.ensemble import KinematicEnsemble
from ..runtime.loop import Run, build
from .base import ActionPolicy, ObsDict, resolve_scenario, spaces, translation_bound
from .kinematic import DEFAULT_SCENARIO, SUCCESS_FRACTION

__all__ = ["EnsembleVectorEnv"]


def _unsupported(scenario: Scenario) -> str | None:
    """Why the batch cannot run ``scenario``, or None."""
    if scenario.goal.shape in ("trajectory", "mean"):
        return f"goal.shape = {scenario.goal.shape!r} (the batch needs fixed goals)"
    if scenario.obstacles:
        return "obstacles"
    if scenario.calibration.enabled:
        return "calibration.enabled"
    if scenario.robots.turning_radius:
        return "robots.turning_radius"
    if scenario.control.horizon:
        return "control.horizon"
    return None


class EnsembleVectorEnv(VectorEnv[ObsDict, np.ndarray, np.ndarray]):
    """B copies of a kinematic scenario on one batched plant (see the module docstring).

    Parameters
    ----------
    num_envs : B, the number of copies.
    scenario, overrides, max_translation, success_distance : as for ``Ensemble-v0``.
    render_mode : must be None (render single environments).
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 4, scenario: str | Path | Scenario = DEFAULT_SCENARIO,
                 overrides: Mapping[str, Any] | Sequence[str] | None = None, *,
                 max_translation: float | None = None, success_distance: float | None = None,
                 render_mode: str | None = None) -> None:
        if render_mode is not None:
            raise ValueError("the vectorised Ensemble-v0 does not render; make single envs "
                             "with render_mode='rgb_array'")
        if int(num_envs) < 1:
            raise ValueError(f"num_envs = {num_envs}: expected >= 1")
        self.scenario = resolve_scenario(scenario, overrides)
        s = self.scenario
        if registry.engine(s.engine).kind != "commands":
            raise ScenarioError(f"{s.name}: engine {s.engine!r} integrates in its own loop; "
                                "an environment needs an engine that executes commands")
        why = _unsupported(s)
        if why:
            raise ScenarioError(f"{s.name}: the vectorised Ensemble-v0 does not support {why}")
        self.num_envs = int(num_envs)
        self.render_mode = None
        self.policy = ActionPolicy(s.control.turn)
        probe = build(s, np.random.default_rng(s.seed), self.policy)
        if not isinstance(probe.plant, KinematicEnsemble) or not isinstance(probe.goals, Goals) \
                or probe.goals.moving or probe.parts is not None:
            raise ScenarioError(f"{s.name}: the vectorised Ensemble-v0 needs the kinematic "
                                "ensemble with fixed goals")
        self._probe = probe
        x, y, _ = probe.plant.poses()
        self._start = (np.array(x), np.array(y))
        self.n = n = int(x.shape[-1])
        bound = translation_bound(s.control, max_translation)
        self._low, self._high = (0.0 if s.control.unidirectional else -bound), bound
        self.single_action_space = spaces.Box(self._low, bound, shape=(1,), dtype=np.float64)
        self.single_observation_space = spaces.Dict({
            "robots": spaces.Box(-np.inf, np.inf, (n, 3), np.float64),
            "goals": spaces.Box(-np.inf, np.inf, (n, 2), np.float64)})
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.success_distance = success_distance
        self.run: Run | None = None
        self._rngs: list[np.random.Generator] = []
        self._elapsed = np.zeros(self.num_envs, dtype=int)
        self._last = np.zeros(self.num_envs)
        self._threshold = np.zeros(self.num_envs)
        self._autoreset = np.zeros(self.num_envs, dtype=bool)

    # -- per-copy state ----------------------------------------------------------------

    def _plant(self) -> KinematicEnsemble:
        if self.run is None or self.run.setup is None:
            raise RuntimeError("call reset() before step()")
        plant = self.run.setup.plant
        assert isinstance(plant, KinematicEnsemble)
        return plant

    def _headings(self, i: int) -> np.ndarray:
        start = np.column_stack(self._start)
        return np.asarray(formation_headings(self.scenario.start, start, self._rngs[i]), float)

    def _errors(self) -> tuple[np.ndarray, np.ndarray]:
        x, y, _ = self._plant().poses()
        goal = self._probe.goals.at(0)
        dx, dy = x - goal[:, 0], y - goal[:, 1]
        return np.asarray(mean_distance(dx, dy)), np.asarray(mean_squared(dx, dy))

    def _observation(self) -> ObsDict:
        x, y, theta = self._plant().poses()
        goal = np.asarray(self._probe.goals.at(0), dtype=np.float64)
        return {"robots": np.stack([x, y, theta], axis=-1).astype(np.float64),
                "goals": np.broadcast_to(goal, (self.num_envs, self.n, 2)).copy()}

    def _infos(self, md: np.ndarray, msd: np.ndarray) -> dict[str, Any]:
        mask = np.ones(self.num_envs, dtype=bool)
        return {"step": self._elapsed.copy(), "_step": mask,
                "mean_distance": md.copy(), "_mean_distance": mask.copy(),
                "mean_squared_distance": msd.copy(), "_mean_squared_distance": mask.copy()}

    def _begin(self, rows: np.ndarray) -> None:
        """(Re)start the episodes of copies ``rows``: start poses, new headings."""
        plant = self._plant()
        for i in rows:
            plant.x[i], plant.y[i] = self._start
            plant.theta[i] = self._headings(int(i))
        self._elapsed[rows] = 0
        md, msd = self._errors()
        self._last[rows] = msd[rows]
        self._threshold[rows] = (self.success_distance if self.success_distance is not None
                                 else SUCCESS_FRACTION * md[rows])

    # -- the Gymnasium API -------------------------------------------------------------

    def reset(self, *, seed: int | Sequence[int] | None = None,
              options: dict[str, Any] | None = None) -> tuple[ObsDict, dict[str, Any]]:
        """Start every copy. ``seed=s`` seeds copy i with ``s + i`` (a list: one each).

        Copy i with seed ``s + i`` starts as ``Ensemble-v0`` reset with that seed. The
        first reset without a seed uses the scenario's seed.
        """
        if seed is None and self._np_random is None:
            seed = self.scenario.seed
        if seed is None:
            seeds = [int(v) for v in self.np_random.integers(2**31, size=self.num_envs)]
        elif isinstance(seed, int | np.integer):
            seeds = [int(seed) + i for i in range(self.num_envs)]
            super().reset(seed=int(seed))
        else:
            seeds = [int(v) for v in seed]
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed has {len(seeds)} entries; expected {self.num_envs}")
            super().reset(seed=seeds[0])
        self._rngs = [np.random.default_rng(v) for v in seeds]
        s, probe = self.scenario, self._probe
        x, y = (np.tile(a, (self.num_envs, 1)) for a in self._start)
        plant = KinematicEnsemble(x, y, np.zeros_like(x), probe.eps, s.noise,
                                  np.random.default_rng(seeds))
        setup = Setup(plant=plant, policy=self.policy, goals=probe.goals, eps=probe.eps,
                      belief=probe.belief)
        self.close_extras()
        # The run keeps the history of the last scenario.steps steps; it is restarted
        # (the plant carries on) so a long-lived batch does not grow without bound.
        self.run = Run(s, setup=setup)
        self._begin(np.arange(self.num_envs))  # the start poses and each copy's headings
        self.run.reset()
        self._autoreset[:] = False
        md, msd = self._errors()
        return self._observation(), self._infos(md, msd)

    def step(self, actions: np.ndarray) -> tuple[ObsDict, np.ndarray, np.ndarray, np.ndarray,
                                                 dict[str, Any]]:
        """One control step of every copy; actions of shape (num_envs, 1)."""
        run = self.run
        if run is None:
            raise RuntimeError("call reset() before step()")
        values = np.asarray(actions, dtype=float).reshape(-1)
        if values.shape != (self.num_envs,) or not np.isfinite(values).all():
            raise ValueError(f"actions of shape {np.shape(actions)}: expected "
                             f"{self.num_envs} finite numbers, shape ({self.num_envs}, 1)")
        self.policy.distance = np.clip(values, self._low, self._high)
        if run.done:
            run.reset()
        run.step()
        self._elapsed += 1
        md, msd = self._errors()
        reward = self._last - msd
        self._last = msd
        terminated = md <= self._threshold
        truncated = (self._elapsed >= self.scenario.steps) & ~terminated
        restart = np.flatnonzero(self._autoreset)
        if len(restart):
            self._begin(restart)
            md, msd = self._errors()
            reward[restart] = 0.0
            terminated[restart] = truncated[restart] = False
        self._autoreset = terminated | truncated
        return (self._observation(), reward, terminated, truncated, self._infos(md, msd))

    def close_extras(self, **kwargs: Any) -> None:
        if self.run is not None:
            self.run.close()
