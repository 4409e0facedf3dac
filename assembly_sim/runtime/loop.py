"""The run loop: observe, let the policy pick one command at a time, let the plant execute.

:class:`Run` is the one steppable object every front end drives: ``run()`` and the CLI,
the Gymnasium environment, the live view and the hardware modes. It builds the engine's
:class:`core.contracts.Setup` through the registry, makes the run's only random generator
from the scenario's seed, records what was actually sent, and closes the plant however
the run ends. It knows nothing of turn/translate order: a control step is whatever
commands the policy returns before it returns None.

:func:`run` drives a whole run. For scenarios an engine's fast path serves (the
registry's ``fast``; for ``discrete``, the fused kernel of ``kinematic.fast`` as
``kinematic.path`` says) it hands the run to that path and records the same history;
stepping a run with :class:`Run` always takes the plain path.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Sequence
from functools import partial
from typing import Any, Literal

import numpy as np

from ..config.scenario import Record, Scenario
from ..control.ensemble import EnsemblePolicy
from ..control.laws import lyapunov, mean_distance, mean_squared
from ..core import registry
from ..core.commands import Command, Translate, Turn
from ..core.contracts import Observation, Policy, Setup
from ..core.errors import RunError
from ..core.results import Result, Trace
from .summary import finish

__all__ = ["MAX_COMMANDS_PER_STEP", "MAX_POSITION", "Progress", "Run", "build", "check_finite",
           "check_fast_trace", "record_plan", "run", "run_commands", "run_many", "sample_steps"]

#: |x|, |y| beyond which a run has diverged: 1000 x the largest coordinate a scenario may
#: give (config.limits.MAX_ABS), far beyond any distance a valid run covers.
MAX_POSITION = 1e15

Progress = Callable[[int], None]

#: A policy that has not ended its control step after this many commands never will.
MAX_COMMANDS_PER_STEP = 1000


def sample_steps(steps: int, samples: int) -> np.ndarray:
    """At most ``samples`` control steps in 0..steps, first and last always included."""
    picked = np.linspace(0, steps, min(samples, steps + 1)).round().astype(int)
    # sorted already: drop repeats without np.unique, whose numpy.ma import costs 8 ms
    return picked[np.r_[True, np.diff(picked) != 0]]


def record_plan(scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """The steps a run records: error samples (E,) and pose samples (S,), as the recorder.

    Poses at step 0, the last step and every ``record.poses_every`` steps.
    """
    steps, every = scenario.steps, scenario.record.poses_every
    poses = {0, steps} | (set(range(every, steps + 1, every)) if every else set())
    return sample_steps(steps, scenario.record.error_samples), np.array(sorted(poses))


def build(scenario: Scenario, rng: np.random.Generator, policy: Policy | None = None) -> Setup:
    """The engine's ``Setup`` for ``scenario`` (its package is imported only now).

    ``policy``, if given, replaces the engine's own; the plant-agnostic features (obstacle
    avoidance, calibration) still apply around it.
    """
    spec = registry.engine(scenario.engine)
    if spec.kind != "commands":
        raise ValueError(f"engine {spec.name!r} runs its own loop; use run(scenario)")
    builder = spec.load()
    setup: Setup = builder(scenario, rng, policy=policy)
    return setup


def _number(value: np.ndarray) -> Any:
    """A float for one ensemble; the ``(batch,)`` array for a batch of them."""
    if type(value) is np.float64:  # one ensemble's error, at every error sample
        return float(value)
    return float(value) if np.ndim(value) == 0 else np.array(value)


def check_finite(k: int, x: np.ndarray, y: np.ndarray, theta: np.ndarray) -> None:
    """Raise :class:`RunError` naming the first robot whose pose at step ``k`` diverged.

    Diverged: a coordinate or heading not finite, or a coordinate beyond ``MAX_POSITION``.

    ``x``, ``y``, ``theta``: (n,) or (batch, n). Three ``isfinite`` passes over the poses,
    done at every error sample (a few thousand per run), so the hot path does not pay.
    """
    ok = (np.abs(x) <= MAX_POSITION) & (np.abs(y) <= MAX_POSITION) & np.isfinite(theta)
    if ok.all():
        return
    where = np.unravel_index(int(np.argmin(ok)), np.shape(ok))
    robot = f"robot {where[-1]}" + (f" of ensemble {where[0]}" if len(where) > 1 else "")
    values = ", ".join(f"{name} = {float(np.asarray(v)[where]):g}"
                       for name, v in (("x", x), ("y", y), ("theta", theta)))
    finite = all(np.isfinite(np.asarray(v)[where]) for v in (x, y, theta))
    problem = f"is beyond |x|, |y| <= {MAX_POSITION:g}" if finite else "is not finite"
    raise RunError(f"step {k}: {robot} pose {problem} ({values}); the run diverged")


class _Recorder:
    """The history of a run: error curves at sampled steps, pose samples, commands sent."""

    def __init__(self, setup: Setup, steps: int, error_samples: int, poses_every: int) -> None:
        self.setup, self.steps, self.poses_every = setup, steps, poses_every
        self.error_at = set(sample_steps(steps, error_samples).tolist())
        self.errors: dict[str, list[float]] = {"step": [], "md": [], "msd": [], "v": []}
        self.poses: dict[str, list[Any]] = {k: [] for k in
                                            ("pose_step", "x", "y", "theta", "goal_x", "goal_y")}
        self.extras: dict[str, list[np.ndarray]] = {}
        self.sent: dict[str, list[Any]] = {"step": [], "kind": [], "value": []}
        self.u: list[Any] = []

    def sample(self, k: int, goal: np.ndarray) -> None:
        setup = self.setup
        x, y, theta = setup.plant.poses()
        if k in self.error_at:
            check_finite(k, x, y, theta)
            dx, dy = x - goal[..., 0], y - goal[..., 1]
            self.errors["step"].append(k)
            self.errors["md"].append(_number(mean_distance(dx, dy)))
            self.errors["msd"].append(_number(mean_squared(dx, dy)))
            self.errors["v"].append(_number(lyapunov(dx, dy, setup.eps)))
        if k == 0 or k == self.steps or (self.poses_every and k % self.poses_every == 0):
            for key, value in (("x", x), ("y", y), ("theta", theta)):
                self.poses[key].append(np.array(value))
            self.poses["goal_x"].append(np.array(goal[..., 0]))
            self.poses["goal_y"].append(np.array(goal[..., 1]))
            self.poses["pose_step"].append(k)
            if setup.snapshot is not None:
                for key, value in setup.snapshot(k).items():
                    self.extras.setdefault(key, []).append(np.array(value))

    def command(self, k: int, command: Command) -> None:
        self.sent["step"].append(k)
        if isinstance(command, Turn):
            self.sent["kind"].append(0)
            self.sent["value"].append(command.angle)
        else:
            self.sent["kind"].append(1)
            self.sent["value"].append(command.distance)

    def end_step(self, translation: Any) -> None:
        self.u.append(translation)

    def history(self) -> dict[str, np.ndarray]:
        history = {
            "error_step": np.array(self.errors["step"], dtype=int),
            "mean_distance": np.array(self.errors["md"]),
            "mean_squared_distance": np.array(self.errors["msd"]),
            "lyapunov": np.array(self.errors["v"]),
            "u": np.array(self.u, dtype=float),
            "command_step": np.array(self.sent["step"], dtype=int),
            "command_kind": np.array(self.sent["kind"], dtype=np.int8),
            "command_value": np.array(self.sent["value"], dtype=float),
        }
        history.update({key: np.array(value) for key, value in self.poses.items()})
        history.update({key: np.array(value) for key, value in self.extras.items()})
        return history


def _detached(obs: Observation) -> Observation:
    """A copy of ``obs`` that later steps cannot change (plants update arrays in place)."""
    parts = None if obs.parts is None else np.array(obs.parts)
    return Observation(np.array(obs.x), np.array(obs.y), np.array(obs.theta),
                       np.array(obs.goal_x), np.array(obs.goal_y), obs.step, obs.stage, parts)


class Run:
    """A run of ``scenario`` that advances one control step at a time.

    ``reset()`` builds the plant (a fresh generator from the scenario's seed) and returns
    the first observation; ``step()`` runs one control step and returns the observation
    after it (both are copies, safe to keep); ``close()`` releases the plant. Iterating
    runs the remaining steps, so the whole loop is ``for _ in run: pass``. Use it as a
    context manager to close on error. It always takes the engine's plain path: a fast
    path (``kinematic.path``) runs whole runs only, through :func:`run`.

    Parameters
    ----------
    scenario : a validated scenario of an engine that executes commands.
    policy : a policy of your own (``reset()`` and ``act(observation)``), replacing the
        engine's; obstacle avoidance and calibration still apply around it.
    progress : called with the control step after each step.
    setup : a prebuilt setup to drive instead of building one from ``scenario``.
    """

    def __init__(self, scenario: Scenario, *, policy: Policy | None = None,
                 progress: Progress | None = None, setup: Setup | None = None) -> None:
        self.scenario = scenario
        self.policy_override = policy
        self.progress = progress
        self.setup: Setup | None = setup
        self._prebuilt = setup is not None
        self.steps = scenario.steps
        self.k = 0
        self._recorder: _Recorder | None = None
        self._closed = False
        self.began = time.perf_counter()

    # -- the steppable interface -------------------------------------------------------
    def reset(self) -> Observation:
        """Build the plant and policy and record step 0; returns the first observation."""
        if self._recorder is not None and not self._prebuilt:
            self.close()
            self.setup = None
        if self.setup is None:
            rng = np.random.default_rng(self.scenario.seed)
            self.setup = build(self.scenario, rng, self.policy_override)
        self._closed = False
        record = self.scenario.record
        self._recorder = _Recorder(self.setup, self.steps, record.error_samples,
                                   record.poses_every)
        self.k = 0
        self.began = time.perf_counter()
        self.setup.policy.reset()
        goal = self.goals()
        self._recorder.sample(0, goal)
        return _detached(self.observe(goal))

    @property
    def done(self) -> bool:
        """True once all ``scenario.steps`` control steps have run."""
        return self.k >= self.steps

    def goals(self) -> np.ndarray:
        """The goals ``(n, 2)`` of the current control step."""
        setup = self._setup()
        return setup.goals.at(self.k, setup.plant.poses())

    def observe(self, goal: np.ndarray | None = None, stage: int = 0) -> Observation:
        """What the policy sees now."""
        goal = self.goals() if goal is None else goal
        return self._observation(goal[..., 0], goal[..., 1], stage)

    def _observation(self, goal_x: np.ndarray, goal_y: np.ndarray, stage: int) -> Observation:
        setup = self._setup()
        x, y, theta = setup.plant.poses()
        parts = setup.parts() if setup.parts is not None else None
        return Observation(x, y, theta, goal_x, goal_y, self.k, stage, parts)

    def step(self, policy: Policy | None = None) -> Observation:
        """Run one control step (the commands ``policy`` or the run's policy returns)."""
        # A diverging run overflows to inf and NaN: that is detected at the next error
        # sample (check_finite, exit 3), so numpy's warnings about it are not shown.
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            obs = self._step(policy)
        assert obs is not None
        return obs

    def _step(self, policy: Policy | None, detach: bool = True) -> Observation | None:
        setup, recorder = self._setup(), self._recorder
        if recorder is None:
            raise RuntimeError("call reset() before step()")
        if self.done:
            raise RuntimeError(f"the run is over: all {self.steps} steps have run")
        chosen = policy or setup.policy
        self.k += 1
        k = self.k
        goal = setup.goals.at(k, setup.plant.poses())
        goal_x, goal_y = goal[..., 0], goal[..., 1]
        if type(chosen) is EnsemblePolicy and "act" not in vars(chosen) and not setup.observers:
            translation = self._ensemble_step(chosen, goal_x, goal_y)
        else:
            translation = self._policy_step(chosen, goal_x, goal_y)
        recorder.end_step(translation)
        recorder.sample(k, goal)
        if self.progress is not None:
            self.progress(k)
        return _detached(self.observe(goal, 0)) if detach else None

    def _policy_step(self, policy: Policy, goal_x: np.ndarray, goal_y: np.ndarray) -> Any:
        """Ask ``policy`` for commands until it returns None; the step's summed translation."""
        k, act, observation = self.k, policy.act, self._observation
        translation: Any = 0.0
        for stage in range(MAX_COMMANDS_PER_STEP + 1):
            command = act(observation(goal_x, goal_y, stage))
            if command is None:
                break
            if stage == MAX_COMMANDS_PER_STEP:
                raise RunError(f"step {k}: the policy sent {MAX_COMMANDS_PER_STEP} commands "
                               "without ending the control step (act must return None)")
            self.execute(command)
            if isinstance(command, Translate):
                translation = translation + command.distance
        return translation

    def _ensemble_step(self, policy: EnsemblePolicy, goal_x: np.ndarray,
                       goal_y: np.ndarray) -> Any:
        """:meth:`_policy_step` for the stock ``EnsemblePolicy`` with no step observers: the
        commands its ``act`` returns (``Turn(turn)``, then ``Translate`` of its translation
        for the observation after the turn, then None), sent without asking for them.

        The same commands from the same observations in the same order, so the same bits
        (tests/physics/test_hexagon.py compares whole histories); it skips the two
        observations whose answer is known and ``act``'s dispatch, about a sixth of the
        Python per control step of the hexagon.
        """
        setup, recorder, k = self._setup(), self._recorder, self.k
        assert recorder is not None
        plant = setup.plant
        turn = Turn(policy.turn)
        plant.execute(turn)
        recorder.command(k, turn)
        drive = policy.drive(self._observation(goal_x, goal_y, 1))
        plant.execute(drive)
        recorder.command(k, drive)
        return 0.0 + drive.distance

    def run_to_end(self) -> None:
        """Run the remaining steps (what iterating does, without an observation per step)."""
        if self._recorder is None:
            self.reset()
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            while not self.done:
                self._step(None, detach=False)

    def execute(self, command: Command) -> None:
        """Send one command to the plant (and to the step observers), and record it."""
        setup, recorder = self._setup(), self._recorder
        if not isinstance(command, (Turn, Translate)):
            raise RunError(f"step {self.k}: the policy returned {command!r}, not a Turn, a "
                           "Translate or None")
        before = None
        if setup.observers:  # plants may update their pose arrays in place: copy first
            x, y, theta = setup.plant.poses()
            before = (np.array(x), np.array(y), np.array(theta))
        setup.plant.execute(command)
        if recorder is not None:
            recorder.command(self.k, command)
        if before is not None:
            after = setup.plant.poses()
            for observer in setup.observers:
                observer(command, before, after)

    def close(self) -> None:
        """Release the plant (ports, sockets); safe to call more than once."""
        if self.setup is not None and not self._closed:
            self._closed = True
            self.setup.plant.close()

    def __enter__(self) -> Run:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __iter__(self) -> Iterator[Observation]:
        if self._recorder is None:
            self.reset()
        while not self.done:
            yield self.step()

    # -- what the run leaves behind ----------------------------------------------------
    def history(self) -> dict[str, np.ndarray]:
        if self._recorder is None:
            raise RuntimeError("call reset() first")
        return self._recorder.history()

    def trace(self) -> Trace:
        """The final poses, goals, history and the engine's report."""
        setup = self._setup()
        x, y, theta = setup.plant.poses()
        goal = self.goals()
        return Trace(self.history(), np.array(x), np.array(y), np.array(theta), goal,
                     setup.eps, self.k, setup.report())

    def result(self) -> Result:
        """The run as a :class:`Result` (summary and history), at whatever step it is."""
        return finish(self.scenario, self.trace(), self.began)

    def _setup(self) -> Setup:
        if self.setup is None:
            raise RuntimeError("call reset() first")
        return self.setup

    def __repr__(self) -> str:
        return (f"Run({self.scenario.name!r}, engine={self.scenario.engine!r}, "
                f"step={self.k}/{self.steps})")


def run_commands(setup: Setup, steps: int, *, error_samples: int = 2000, poses_every: int = 0,
                 progress: Progress | None = None) -> dict[str, np.ndarray]:
    """Drive a prebuilt ``setup`` for ``steps`` control steps; returns the history.

    The history holds ``error_step``, ``mean_distance``, ``mean_squared_distance`` and
    ``lyapunov`` at the sampled steps; ``pose_step``, ``x``, ``y``, ``theta``,
    ``goal_x``, ``goal_y`` (pose samples x robots) every ``poses_every`` steps (plus the
    first and last); ``u``, the translation of every step; and the commands sent
    (``command_step``, ``command_kind`` 0 = turn / 1 = translate, ``command_value``).
    """
    scenario = Scenario(name="setup", steps=steps,
                        record=Record(error_samples=max(2, error_samples),
                                      poses_every=poses_every))
    driver = Run(scenario, setup=setup, progress=progress)
    driver.steps = steps
    driver.reset()
    for _ in driver:
        pass
    return driver.history()


def run(scenario: Scenario, *, policy: Policy | None = None,
        progress: Progress | Literal["auto"] | None = None) -> Result:
    """Run ``scenario`` to the end; deterministic for a given scenario and seed.

    ``policy`` replaces the engine's own (see :class:`Run`); engines that integrate in
    their own loop (continuous time) take none. ``progress`` is called with the control
    step after each step (after each chunk of steps on a fast path); ``"auto"`` shows a
    tqdm bar (a widget in a notebook). A scenario the engine's fast path serves runs on
    it (``core.registry.fast_path``; ``kinematic.path``), with the same history keys and
    summary; a policy of your own always takes the plain path.
    """
    spec = registry.engine(scenario.engine)
    if progress == "auto":
        if spec.kind == "trace":  # one solver call: no steps to count
            return run(scenario, policy=policy)
        from .progress import step_bar

        with step_bar(scenario.steps, scenario.name) as bar:
            return run(scenario, policy=policy, progress=bar)
    if isinstance(progress, str):
        raise ValueError(f"progress={progress!r}: expected a callable, 'auto' or None")
    if spec.kind == "trace":
        if policy is not None:
            raise ValueError(f"engine {spec.name!r} integrates its own control law; it takes "
                             "no policy")
        began = time.perf_counter()
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            trace = spec.load()(scenario, np.random.default_rng(scenario.seed))
        check_finite(trace.steps, trace.x, trace.y, trace.theta)
        return finish(scenario, trace, began)
    fast = registry.fast_path(scenario, policy)
    if fast is not None:
        return _run_fast(scenario, fast, progress)
    with Run(scenario, policy=policy, progress=progress) as loop:
        loop.run_to_end()
        return loop.result()



def _run_fast(scenario: Scenario, fast: registry.FastPath, progress: Progress | None) -> Result:
    """The whole run on the engine's fast path, checked for divergence as the loop checks."""
    began = time.perf_counter()
    errors, poses = record_plan(scenario)
    trace: Trace = registry.resolve(fast.run)(scenario, error_steps=errors, pose_steps=poses,
                                              progress=progress)
    check_fast_trace(trace)
    return finish(scenario, trace, began)


def check_fast_trace(trace: Trace) -> None:
    """Raise :class:`RunError` if a fast run diverged: at the first error sample whose mean
    distance is not finite or beyond ``MAX_POSITION`` (the loop checks the poses at each
    sample; the kernel leaves only the curves), else at the final poses."""
    md = np.asarray(trace.history["mean_distance"])
    bad = ~(np.abs(md) <= MAX_POSITION)
    if bad.any():
        i = int(np.argmax(bad))
        step = int(trace.history["error_step"][i])
        raise RunError(f"step {step}: the mean distance to the goals is {float(md[i]):g}; "
                       "the run diverged")
    check_finite(trace.steps, trace.x, trace.y, trace.theta)


#: Most robots x runs in one batched kernel call of :func:`run_many` (its arrays, ~200 B
#: per robot and pose sample, stay ~0.5 GB at most).
MAX_BATCH_ROBOTS = 2_000_000


def run_many(scenarios: Sequence[Scenario], *, threads: int | None = None,
             return_exceptions: bool = False) -> list[Result | BaseException]:
    """Run several scenarios; those a fast path can batch share kernel calls.

    Scenarios its engine's fast path serves and whose ``batch_key`` is equal (for the
    kinematic kernel: the same robots.count, steps, control and record keys; seeds, noise,
    formations and eps may differ) run as rows of one batched call, each row on its own
    random stream: every result is bit for bit ``run(scenario)``'s, except
    ``wall_seconds`` (the batch's time shared equally). The others run one by one.
    ``threads`` is the kernel's thread count (None: numba's default); it never changes
    results. With ``return_exceptions`` a run that fails leaves its exception in the list
    instead of raising.
    """
    results: list[Result | BaseException | None] = [None] * len(scenarios)
    groups: dict[Any, list[int]] = {}
    for i, s in enumerate(scenarios):
        fast = registry.fast_path(s)
        if fast is not None and fast.batch is not None and fast.batch_key is not None:
            key = (s.engine, registry.resolve(fast.batch_key)(s))
            groups.setdefault(key, []).append(i)
            continue
        results[i] = _attempt(partial(run, s), return_exceptions)
    for rows in groups.values():
        spec = registry.engine(scenarios[rows[0]].engine).fast
        assert spec is not None and spec.batch is not None
        per = max(1, MAX_BATCH_ROBOTS // scenarios[rows[0]].robots.count)
        for start in range(0, len(rows), per):
            chunk = rows[start:start + per]
            for i, result in zip(chunk, _run_batch(spec, [scenarios[i] for i in chunk],
                                                   threads, return_exceptions), strict=True):
                results[i] = result
    return [r for r in results if r is not None]


def _attempt(call: Callable[[], Result], keep: bool) -> Result | BaseException:
    try:
        return call()
    except Exception as err:  # noqa: BLE001 - handed back to the caller who asked for it
        if not keep:
            raise
        return err


def _run_batch(fast: registry.FastPath, scenarios: list[Scenario], threads: int | None,
               keep: bool) -> list[Result | BaseException]:
    assert fast.batch is not None
    began = time.perf_counter()
    errors, poses = record_plan(scenarios[0])
    try:
        traces: list[Trace] = registry.resolve(fast.batch)(scenarios, error_steps=errors,
                                                           pose_steps=poses, threads=threads)
    except Exception:
        if not keep:
            raise
        # which row failed, and why: each alone (a failure names its own scenario)
        return [_attempt(partial(run, s), keep) for s in scenarios]
    share = (time.perf_counter() - began) / len(scenarios)
    out: list[Result | BaseException] = []
    for s, trace in zip(scenarios, traces, strict=True):
        def one(s: Scenario = s, trace: Trace = trace) -> Result:
            check_fast_trace(trace)
            return finish(s, trace, time.perf_counter() - share)
        out.append(_attempt(one, keep))
    return out
