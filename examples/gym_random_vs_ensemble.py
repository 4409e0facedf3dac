"""The Gymnasium environment with two simple agents: random actions vs the controller.

Run:  python examples/gym_random_vs_ensemble.py [--out DIR]     (needs the gym extra)

``assembly_sim/Ensemble-v0``: one step is one control step (the scenario's turn, then a
translation of ``action`` length units); the reward is the decrease of the mean squared
distance to the goals, so an episode's return is how much of it the agent removed. The
random agent samples the action box; the ensemble agent answers what the thesis'
controller (eq. 3.3) would send. The batch at the end runs 8 copies as one array.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from _size import out_dir, size

import assembly_sim.envs  # noqa: F401  (registers the ids)
from assembly_sim.envs import EnsembleAgent, RandomAgent


def episode(env: gym.Env, agent, seed: int) -> tuple[float, dict]:
    """One episode; returns its return and the last info."""
    obs, info = env.reset(seed=seed)
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(agent(obs))
        total += float(reward)
        done = terminated or truncated
    return total, info


def main() -> None:
    out = out_dir(__doc__.splitlines()[0])
    steps, episodes = size(400, 10), size(3, 2)
    # 60 robots from ROBOTICS to ILLINOIS, random start headings (the seed draws them)
    overrides = {"steps": steps, "robots.count": 60, "start.headings": "random"}
    env = gym.make("assembly_sim/Ensemble-v0", overrides=overrides,
                   render_mode="rgb_array" if out is not None else None)
    agents = {"random": RandomAgent(env.action_space, seed=0), "ensemble": EnsembleAgent(env)}
    for name, agent in agents.items():
        returns, finals = [], []
        for seed in range(episodes):
            ret, info = episode(env, agent, seed)
            returns.append(ret)
            finals.append(info["mean_distance"])
        print(f"{name:>8}: return {np.mean(returns):9.1f} +- {np.std(returns):6.1f} "
              f"[length^2], final mean distance {np.mean(finals):6.2f} (from "
              f"{env.unwrapped.result().summary['initial_error']:.2f}) over {episodes} "
              f"episodes of {steps} steps")
        if out is not None:
            from matplotlib.image import imsave

            imsave(out / f"ensemble_v0_{name}.png", env.render())
    env.close()

    envs = gym.make_vec("assembly_sim/Ensemble-v0", num_envs=8, overrides=overrides)
    agent = EnsembleAgent(envs)
    obs, _ = envs.reset(seed=0)
    total = np.zeros(8)
    for _ in range(steps):
        obs, reward, terminated, truncated, info = envs.step(agent(obs))
        total += reward
    print(f"batch of 8 (one plant, shape {obs['robots'].shape}): returns "
          f"{np.round(total, 1).tolist()}")
    envs.close()


if __name__ == "__main__":
    main()
