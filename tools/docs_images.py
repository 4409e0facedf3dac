"""Regenerate the images of docs/view.md, docs/python.md and docs/gym.md (Agg, no window).

    .venv/bin/python tools/docs_images.py [--out docs/img]

- ``view_kinematic.png``, ``view_hexagon.png``: the live view's window, drawn by the same
  frame loop ``assembly-sim view`` runs (:class:`assembly_sim.render.view.ViewLoop`) on an
  Agg figure, stopped part-way (kinematic: step 600 of ROBOTICS -> ILLINOIS with two
  trails; hexagon: step 1500, phase 3, the diamonds being pushed);
- ``result_plots.png``: ``Result.plot`` of the three kinds, drawn into one figure's axes;
- ``gym_hexagon.png``: ``Hexagon-v0``'s ``render()`` after 1000 steps of the ensemble
  agent.

Everything is deterministic (seeded runs), so the images change only when the code does.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.image import imsave

import assembly_sim as sim
from assembly_sim.render.view import STATUS, ViewLoop


def view_shot(name: str, overrides: dict, stop: int, path: Path, **options) -> None:
    run = sim.Run(sim.load(name, overrides))
    size = (640, 640)
    fig = Figure(figsize=(size[0] / 100, (size[1] + STATUS) / 100), dpi=100)
    FigureCanvasAgg(fig)
    loop = ViewLoop(run, fig, size=size, speed=10, **options)
    while run.k < stop and loop.tick():
        pass
    loop.on_key(" ")  # paused, as a reader would stop it to look
    fig.savefig(path)
    run.close()


def result_plots(path: Path) -> None:
    result = sim.run(sim.load("thesis/robotics_to_illinois",
                              {"steps": 3000, "robots.count": 60, "record.poses_every": 20,
                               "start.headings": "random"}))
    fig = Figure(figsize=(15, 4.6), layout="constrained")
    FigureCanvasAgg(fig)
    for ax, kind in zip(fig.subplots(1, 3), ("error", "trajectories", "final"), strict=True):
        options = {"robots": range(0, 60, 6)} if kind == "trajectories" else {}
        result.plot(kind, ax=ax, **options)
    fig.savefig(path, dpi=90)


def gym_frame(path: Path) -> None:
    import gymnasium as gym

    import assembly_sim.envs  # noqa: F401
    from assembly_sim.envs import EnsembleAgent

    env = gym.make("assembly_sim/Hexagon-v0", render_mode="rgb_array")
    agent = EnsembleAgent(env)
    obs, _ = env.reset(seed=0)
    for _ in range(1000):
        obs, *_ = env.step(agent(obs))
    imsave(path, env.render())
    env.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs/img"))
    out = parser.parse_args().out
    out.mkdir(parents=True, exist_ok=True)
    view_shot("thesis/robotics_to_illinois", {"steps": 2000}, 600,
              out / "view_kinematic.png", trails=(0, 60))
    view_shot("assembly_hexagon", {}, 1500, out / "view_hexagon.png")
    result_plots(out / "result_plots.png")
    gym_frame(out / "gym_hexagon.png")
    for name in ("view_kinematic", "view_hexagon", "result_plots", "gym_hexagon"):
        print(f"wrote {out / name}.png")


if __name__ == "__main__":
    main()
