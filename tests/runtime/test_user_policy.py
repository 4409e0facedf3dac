"""A policy written by a user (a class with reset and act) runs on every plant.

The run loop assumes no turn/translate order: this policy turns three times, then drives,
and the loop must send exactly that, on the kinematic, physics and emulated Segbot plants.
"""

from __future__ import annotations

import numpy as np
import pytest

from assembly_sim import Observation, Policy, Run, Translate, Turn, load, run


class TurnThriceThenDrive:
    """Each control step: three small turns, then a drive straight at the goals' mean."""

    def __init__(self, distance: float) -> None:
        self.distance = distance
        self.resets = 0

    def reset(self) -> None:
        self.resets += 1

    def act(self, obs: Observation) -> Turn | Translate | None:
        if obs.stage < 3:
            return Turn(0.1)
        if obs.stage == 3:
            return Translate(self.distance)
        return None


SCENARIOS = {
    "discrete": ("thesis/point_to_point", {"engine": "discrete", "steps": 6,
                                           "robots.count": 20}),
    "physics": ("assembly_hexagon", {"steps": 4}),
    "segbot": ("segbot_box", {"steps": 3, "hardware.emulate": True}),
}


@pytest.mark.parametrize("engine", sorted(SCENARIOS))
def test_user_policy_runs_with_the_usual_summary_and_history(engine):
    name, overrides = SCENARIOS[engine]
    scenario = load(name, overrides)
    policy = TurnThriceThenDrive(0.2)
    assert isinstance(policy, Policy)
    result = run(scenario, policy=policy)
    s, h = result.summary, result.history
    assert s["engine"] == engine and s["steps"] == scenario.steps
    assert policy.resets == 1
    # exactly what the policy decided, in its order: 3 turns then a drive, every step
    kinds = h["command_kind"].reshape(scenario.steps, 4)
    assert (kinds == [0, 0, 0, 1]).all()
    np.testing.assert_array_equal(h["command_step"], np.repeat(np.arange(1, scenario.steps + 1), 4))
    values = h["command_value"].reshape(scenario.steps, 4)
    np.testing.assert_allclose(values, [[0.1, 0.1, 0.1, 0.2]] * scenario.steps)
    np.testing.assert_allclose(h["u"], 0.2)
    assert np.isfinite(s["final_error"]) and len(s["robots_final"]) == s["robots"]
    assert s["format"] == "assembly_sim.run/3"


def test_robots_really_turned_three_times_per_step():
    """On the kinematic plant, robot i turns 3 * 0.1 * eps_i per step: the plant got the
    commands, not just the record."""
    scenario = load("thesis/point_to_point", {"engine": "discrete", "steps": 2,
                                             "robots.count": 5})
    with Run(scenario, policy=TurnThriceThenDrive(0.0)) as loop:
        first = loop.reset()
        for _ in loop:
            pass
        last = loop.observe()
    eps = scenario.robots.epsilons()
    np.testing.assert_allclose(last.theta - first.theta, 2 * 3 * 0.1 * eps)


def test_a_policy_that_never_ends_its_step_is_a_run_error():
    class Forever:
        def reset(self) -> None: ...

        def act(self, obs: Observation) -> Turn:
            return Turn(0.0)

    from assembly_sim import RunError

    scenario = load("thesis/point_to_point", {"engine": "discrete", "steps": 2,
                                             "robots.count": 3})
    with pytest.raises(RunError, match="step 1"):
        run(scenario, policy=Forever())


def test_run_is_steppable_and_closes_the_plant():
    closed = []
    scenario = load("thesis/point_to_point", {"engine": "discrete", "steps": 3,
                                             "robots.count": 4})
    loop = Run(scenario)
    obs = loop.reset()
    assert obs.step == 0 and not loop.done
    plant = loop.setup.plant
    plant.close = lambda: closed.append(True)  # type: ignore[method-assign]
    for k in (1, 2, 3):
        assert loop.step().step == k
    assert loop.done
    with pytest.raises(RuntimeError, match="over"):
        loop.step()
    result = loop.result()
    loop.close()
    loop.close()
    assert closed == [True]
    assert result.summary["steps"] == 3
    # Run steps on the plain path; run() would take the fast one (1e-15 apart)
    plain = scenario.with_changes({"kinematic.path": "plain"})
    assert result.summary == run(plain).summary | {"wall_seconds": result.summary[
        "wall_seconds"], "provenance": result.summary["provenance"]}
