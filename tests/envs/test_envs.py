"""The Gymnasium environments: the checker, the Run they drive, rewards, seeds, batches."""

from __future__ import annotations

import math
import subprocess
import sys
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import assembly_sim.envs as envs  # noqa: E402
from assembly_sim import ScenarioError, load, run, with_changes  # noqa: E402
from assembly_sim.envs import EnsembleAgent, EnsembleEnv, HexagonEnv, RandomAgent  # noqa: E402
from assembly_sim.physics.assembly import H  # noqa: E402

SMALL = {
    "assembly_sim/Ensemble-v0": {"overrides": {"steps": 10, "robots.count": 30}},
    "assembly_sim/Hexagon-v0": {"overrides": {"steps": 4}},
}
#: What the checker may say about these spaces: physical units, not [-1, 1] (documented).
KNOWN = ("infinity", "normalized space")


def test_every_registered_id_is_tested():
    assert set(SMALL) == set(envs.ENV_IDS)
    assert all(env_id in gym.registry for env_id in envs.ENV_IDS)


@pytest.mark.parametrize("env_id", sorted(SMALL))
def test_check_env_passes(env_id):
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id, render_mode="rgb_array", **SMALL[env_id])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    unexpected = [str(w.message) for w in caught if not any(k in str(w.message) for k in KNOWN)]
    assert unexpected == []
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (640, 640, 3) and frame.dtype == np.uint8
    env.close()


def test_import_assembly_sim_does_not_import_gymnasium():
    code = "import sys, assembly_sim; print('gymnasium' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_missing_gymnasium_is_one_line():
    code = ("import sys; sys.modules['gymnasium'] = None\n"
            "try:\n    import assembly_sim.envs\nexcept ImportError as e:\n    print(e)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.count("\n") == 1 and "pip install -e '.[gym]'" in out.stdout


def test_the_ensemble_agent_reproduces_run_step_for_step():
    """The env drives the project's Run: the controller through the action == run()."""
    scenario = load("thesis/robotics_to_illinois", {"steps": 60, "robots.count": 40})
    env = gym.make("assembly_sim/Ensemble-v0", overrides={"steps": 60, "robots.count": 40})
    agent = EnsembleAgent(env)
    obs, _ = env.reset(seed=scenario.seed)
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(agent(obs))
        total += reward
        done = terminated or truncated
    assert truncated and not terminated and info["step"] == 60
    # the env steps a Run, on the plain path; run() would take the fast one (1e-15 apart)
    ours, ref = env.unwrapped.result(), run(with_changes(scenario, {"kinematic.path": "plain"}))
    np.testing.assert_array_equal(ours.history["u"], ref.history["u"])
    assert ours.summary["final_error"] == ref.summary["final_error"]
    msd = ref.history["mean_squared_distance"]
    assert math.isclose(total, msd[0] - msd[-1], rel_tol=1e-9)  # rewards telescope
    np.testing.assert_array_equal(obs["robots"], np.array(ref.summary["robots_final"]))


def test_actions_are_translations_bounded_by_the_saturation():
    env = EnsembleEnv(overrides={"steps": 3, "robots.count": 5})
    assert (env.action_space.low[0], env.action_space.high[0]) == (-20.0, 20.0)
    env.reset(seed=1)
    env.step(np.array([1e6]))  # clipped to 20
    history = env.result().history
    assert history["command_kind"].tolist() == [0, 1]
    assert history["command_value"].tolist() == [pytest.approx(math.pi / 2), 20.0]
    with pytest.raises(ValueError, match="one finite number"):
        env.step(np.array([np.nan]))
    one_way = EnsembleEnv(overrides={"control.unidirectional": True, "robots.count": 5})
    assert one_way.action_space.low[0] == 0.0
    hexagon = HexagonEnv(overrides={"steps": 2})  # saturation = inf: the documented bound
    assert hexagon.action_space.high[0] == envs.base.DEFAULT_BOUND == 20.0


def test_truncation_at_the_scenario_steps_and_termination_on_success():
    env = EnsembleEnv(overrides={"steps": 3, "robots.count": 5})
    env.reset(seed=0)
    flags = [env.step(np.zeros(1))[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]
    near = EnsembleEnv(overrides={"steps": 3, "robots.count": 5}, success_distance=1e9)
    near.reset(seed=0)
    assert near.step(np.zeros(1))[2:4] == (True, False)


def test_reset_seed_is_the_scenario_seed():
    scenario = load("thesis/robotics_to_illinois", {"robots.count": 12, "start.headings": "random"})
    env = EnsembleEnv(scenario)
    first, _ = env.reset()  # unseeded first reset: the scenario's own seed
    seeded, _ = env.reset(seed=scenario.seed)
    np.testing.assert_array_equal(first["robots"], seeded["robots"])
    other, _ = env.reset(seed=7)
    ref = run(with_changes(scenario, {"steps": 1}, seed=7)).history
    np.testing.assert_array_equal(other["robots"][:, 2], ref["theta"][0])
    assert not np.array_equal(other["robots"][:, 2], first["robots"][:, 2])
    a, _ = env.reset()
    b, _ = env.reset()
    assert not np.array_equal(a["robots"], b["robots"])  # later resets draw new seeds


def _hexagon_parts(centre=(0.0, 50.0), gap=0.05):
    """Three diamond poses that form the hexagon (physics.assembly's docstring), each
    moved ``gap`` out from the centre so that no contact pushes them apart."""
    c = 0.8660254037844386
    poses = [[0.0, -H, 0.0], [H * c, H / 2, 2 * math.pi / 3], [-H * c, H / 2, -2 * math.pi / 3]]
    return [[x * (1 + gap / H) + centre[0], y * (1 + gap / H) + centre[1], a]
            for x, y, a in poses]


def test_hexagon_reward_is_the_corner_spread_decrease_and_success_terminates():
    env = HexagonEnv(overrides={"steps": 3})
    obs, info = env.reset(seed=0)
    assert set(obs) == {"robots", "goals", "parts"} and obs["parts"].shape == (3, 3)
    assert info["corner_spread"] == pytest.approx(30.0) and not info["success"]
    obs, reward, terminated, _, info = env.step(np.array([5.0]))
    assert reward == pytest.approx(30.0 - info["corner_spread"])
    assert not terminated
    done = HexagonEnv(overrides={"steps": 3, "physics.parts": _hexagon_parts()})
    done.reset(seed=0)
    assert done.step(np.zeros(1))[2] is True


def test_envs_refuse_plants_they_cannot_drive():
    with pytest.raises(ScenarioError, match="Hexagon-v0"):
        EnsembleEnv("assembly_hexagon")
    with pytest.raises(ScenarioError, match="three diamonds"):
        HexagonEnv("thesis/robotics_to_illinois")
    with pytest.raises(ScenarioError, match="own loop"):
        EnsembleEnv("thesis/point_to_point")


def test_render_draws_the_current_state():
    env = EnsembleEnv(overrides={"steps": 5, "robots.count": 8}, render_mode="rgb_array",
                      render_size=(320, 320))
    env.reset(seed=0)
    before = env.render()
    for _ in range(3):
        env.step(np.array([15.0]))
    after = env.render()
    assert before.shape == after.shape == (320, 320, 3)
    red = [(f[..., 0] > 150) & (f[..., 1] < 120) for f in (before, after)]
    assert red[0].sum() > 0 and red[1].sum() > 0 and (red[0] != red[1]).any()


def test_vector_env_is_the_single_env_on_a_batch_axis():
    kw = {"overrides": {"steps": 3, "robots.count": 10, "start.headings": "random"}}
    vec = gym.make_vec("assembly_sim/Ensemble-v0", num_envs=3, **kw)
    assert vec.action_space.shape == (3, 1) and vec.observation_space["robots"].shape[0] == 3
    single = EnsembleEnv(**kw)
    obs, _ = vec.reset(seed=10)
    actions = RandomAgent(vec.action_space, seed=2)
    firsts = []
    for i in range(3):
        o, _ = single.reset(seed=10 + i)
        firsts.append(o["robots"])
        np.testing.assert_array_equal(obs["robots"][i], o["robots"])
    act = actions(obs)
    obs, reward, terminated, truncated, info = vec.step(act)
    for i in range(3):
        single.reset(seed=10 + i)
        o, r, *_ = single.step(act[i])
        np.testing.assert_allclose(obs["robots"][i], o["robots"], rtol=0, atol=1e-12)
        assert reward[i] == pytest.approx(r)
    for _ in range(2):
        obs, reward, terminated, truncated, info = vec.step(act)
    assert truncated.all() and not terminated.any()
    # Gymnasium's default autoreset (next step): reset copies, reward 0, flags cleared
    obs, reward, terminated, truncated, info = vec.step(act)
    assert (reward == 0).all() and not (terminated | truncated).any()
    assert (info["step"] == 0).all()
    np.testing.assert_array_equal(obs["robots"][:, :, :2], np.stack(firsts)[:, :, :2])
    vec.close()


def test_vector_env_refuses_what_a_batch_cannot_share():
    with pytest.raises(ScenarioError, match="fixed goals"):
        envs.EnsembleVectorEnv(2, "thesis/three_trajectories")
    with pytest.raises(ScenarioError, match="obstacles"):
        envs.EnsembleVectorEnv(2, "thesis/obstacles")
