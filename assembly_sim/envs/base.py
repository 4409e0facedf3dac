"""What both environments share: the action policy, seeding, spaces and rendering.

An environment is a :class:`~assembly_sim.runtime.loop.Run` driven one control step per
``step(action)``: the run's policy is an :class:`ActionPolicy` that answers the
scenario's turn, then a translation by the action, then ends the step. Everything the
scenario adds around a policy (obstacle avoidance, online calibration) still applies,
and the run records its history as any run does (``env.unwrapped.result()``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, SupportsFloat, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..config.scenario import Control, Scenario, apply_overrides, load, scenario_table
from ..config.schema import parse
from ..core import registry
from ..core.commands import Command, Translate, Turn
from ..core.contracts import Observation
from ..core.errors import ScenarioError
from ..core.results import Result
from ..runtime.loop import Run

if TYPE_CHECKING:
    from ..render.live import LiveScene

__all__ = ["DEFAULT_BOUND", "ActionPolicy", "RunEnv", "resolve_scenario", "translation_bound"]

#: The action bound [length units] when ``control.saturation`` is infinite: 20, the
#: MATLAB's saturation and the ``[control]`` default. It is 3x the largest translation
#: the ensemble controller sends in the bundled hexagon run (6.6).
DEFAULT_BOUND = 20.0

ObsDict = dict[str, np.ndarray]


def resolve_scenario(scenario: str | Path | Scenario,
                     overrides: Mapping[str, Any] | Sequence[str] | None) -> Scenario:
    """A scenario object from a bundled name, a path or a Scenario, with overrides."""
    if not isinstance(scenario, Scenario):
        return load(scenario, overrides or ())
    if not overrides:
        return scenario
    table = scenario_table(scenario)
    apply_overrides(table, overrides)  # a mapping of typed values or "KEY=VALUE" strings
    return parse(Scenario, table, f"{scenario.name} (changed)")


def translation_bound(control: Control, max_translation: float | None = None) -> float:
    """The largest |action|: ``max_translation``, else a finite saturation, else 20."""
    if max_translation is not None:
        if not (math.isfinite(max_translation) and max_translation > 0):
            raise ScenarioError(f"max_translation = {max_translation}: expected a finite "
                                "number > 0 [length units]")
        return float(max_translation)
    return control.saturation if math.isfinite(control.saturation) else DEFAULT_BOUND


class ActionPolicy:
    """The environment's policy: ``Turn(turn)``, then ``Translate(distance)``, then None.

    ``distance`` is set by the environment before each control step (a float, or a
    ``(batch,)`` array for the vectorised environment).
    """

    def __init__(self, turn: float) -> None:
        self.turn = float(turn)
        self.distance: float | np.ndarray = 0.0

    def reset(self) -> None:
        """Nothing to forget: the action of each step is set from outside."""

    def act(self, observation: Observation) -> Command | None:
        if observation.stage == 0:
            return Turn(self.turn)
        if observation.stage == 1:
            return Translate(self.distance)
        return None


def finite_action(action: Any, low: float, high: float) -> float:
    """The action as one float in [low, high] (clipped); NaN or a wrong size is an error."""
    values = np.asarray(action, dtype=float).reshape(-1)
    if values.size != 1 or not np.isfinite(values[0]):
        raise ValueError(f"action {action!r}: expected one finite number (a Box of shape (1,))")
    return float(np.clip(values[0], low, high))


class RunEnv(gym.Env[ObsDict, np.ndarray]):
    """A scenario's run as a Gymnasium environment; see the subclasses for rewards.

    Parameters
    ----------
    scenario : a bundled name, a scenario file or a :class:`Scenario`.
    overrides : dotted keys to change (``{"steps": 200, "robots.count": 30}``).
    render_mode : None or ``"rgb_array"`` (the project's scene renderer).
    max_translation : the action bound [length units]; default ``control.saturation``,
        or 20 when that is infinite.
    render_size : (width, height) of a rendered frame [pixels], even numbers.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, scenario: str | Path | Scenario,
                 overrides: Mapping[str, Any] | Sequence[str] | None = None, *,
                 render_mode: str | None = None, max_translation: float | None = None,
                 render_size: tuple[int, int] = (640, 640)) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r}: expected None or 'rgb_array'")
        self.scenario = resolve_scenario(scenario, overrides)
        spec = registry.engine(self.scenario.engine)
        if spec.kind != "commands":
            raise ScenarioError(f"{self.scenario.name}: engine {spec.name!r} integrates in its "
                                "own loop; an environment needs an engine that executes "
                                "commands")
        c = self.scenario.control
        self.bound = translation_bound(c, max_translation)
        self._low = 0.0 if c.unidirectional else -self.bound
        self.action_space = spaces.Box(self._low, self.bound, shape=(1,), dtype=np.float64)
        self.render_mode = render_mode
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self.policy = ActionPolicy(c.turn)
        # One throw-away build checks the plant and gives the observation's shapes.
        probe = Run(self.scenario, policy=self.policy)
        try:
            first = probe.reset()
            self._check_plant(first)
        finally:
            probe.close()
        self.n = int(np.shape(first.x)[-1])
        self.observation_space = cast("spaces.Space[ObsDict]", spaces.Dict(self._spaces(first)))
        self.run: Run | None = None
        self._scene: LiveScene | None = None
        self._last = 0.0

    # -- what subclasses define ------------------------------------------------------

    def _check_plant(self, first: Observation) -> None:
        """Raise ScenarioError if this environment cannot drive the scenario's plant."""

    def _progress(self, obs: Observation) -> float:
        """The quantity whose decrease is the reward."""
        raise NotImplementedError

    def _success(self, obs: Observation) -> bool:
        raise NotImplementedError

    def _info(self, obs: Observation) -> dict[str, Any]:
        return {"step": self._run().k}

    def _spaces(self, first: Observation) -> dict[str, spaces.Space[Any]]:
        n = int(np.shape(first.x)[-1])
        return {"robots": spaces.Box(-np.inf, np.inf, (n, 3), np.float64),
                "goals": spaces.Box(-np.inf, np.inf, (n, 2), np.float64)}

    def _observation(self, obs: Observation) -> ObsDict:
        run = self._run()
        setup = run.setup
        assert setup is not None
        # The goals the next control step steers to (for fixed goals: the goals).
        goals = np.asarray(setup.goals.at(min(run.k + 1, run.steps), setup.plant.poses()),
                           dtype=np.float64)
        return {"robots": np.stack([obs.x, obs.y, obs.theta], axis=-1).astype(np.float64),
                "goals": np.array(goals, dtype=np.float64)}

    # -- the Gymnasium API -----------------------------------------------------------

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[ObsDict, dict[str, Any]]:
        """Start an episode: a new run of the scenario with the episode's seed.

        ``reset(seed=s)`` runs the scenario with ``seed = s`` (so ``reset(seed=
        scenario.seed)`` is the same run as ``assembly_sim.run(scenario)``); the first
        reset without a seed uses the scenario's seed; later ones draw a seed from the
        environment's generator.
        """
        if seed is None and self._np_random is None:
            seed = self.scenario.seed
        super().reset(seed=seed)
        episode_seed = seed if seed is not None else int(self.np_random.integers(2**31))
        self.close()
        self.run = Run(dataclasses.replace(self.scenario, seed=episode_seed),
                       policy=self.policy)
        obs = self.run.reset()
        self._last = self._progress(obs)
        return self._observation(obs), self._info(obs)

    def step(self, action: np.ndarray) -> tuple[ObsDict, SupportsFloat, bool, bool,
                                                dict[str, Any]]:
        """One control step: the scenario's turn, then ``Translate(action)``.

        The action is clipped to the action space. ``terminated`` on success,
        ``truncated`` after the scenario's ``steps``.
        """
        run = self._run()
        self.policy.distance = finite_action(action, self._low, self.bound)
        obs = run.step()
        value = self._progress(obs)
        reward, self._last = self._last - value, value
        terminated = self._success(obs)
        truncated = run.done and not terminated
        if self._scene is not None:
            from ..render.live import read_state

            self._scene.note(read_state(run))
        return self._observation(obs), float(reward), terminated, truncated, self._info(obs)

    def render(self) -> np.ndarray | None:
        """The current state as an (height, width, 3) uint8 image (``rgb_array``)."""
        if self.render_mode is None:
            gym.logger.warn("render() without a render_mode; make the env with "
                            "render_mode='rgb_array'")
            return None
        from ..render.live import LiveScene, read_state

        run = self._run()
        if self._scene is None:
            self._scene = LiveScene(run, size=self.render_size)
        return self._scene.draw(read_state(run))[..., :3].copy()

    def close(self) -> None:
        """Release the current run's plant; safe to call more than once."""
        if self.run is not None:
            self.run.close()
        self._scene = None

    # -- beyond Gymnasium ------------------------------------------------------------

    def result(self) -> Result:
        """The current episode as a :class:`Result` (summary and history so far)."""
        return self._run().result()

    def _run(self) -> Run:
        if self.run is None:
            raise RuntimeError("call reset() before step() or render()")
        return self.run
