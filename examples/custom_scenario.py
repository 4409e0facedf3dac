"""A scenario written in Python: 50 unicycles from a circle to a line, with noise.

Run:  python examples/custom_scenario.py [--out DIR]

A scenario is TOML text or a file (``assembly_sim.loads`` / ``load``); ``with_changes``
makes validated variants (here: two noise levels). Results plot into a Figure of your
own and export as CSV.
"""

from __future__ import annotations

from _size import out_dir, size
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import assembly_sim as sim

SCENARIO = """
name = "circle_to_line"
description = "50 unicycles on a circle drive onto a line"
engine = "discrete"
seed = 7
steps = 3000

[robots]
count = 50
delta = 0.5            # wheel scales eps spread over [0.5, 1.5]

[start]
shape = "circle"
center = [0.0, 0.0]
radius = 40.0
headings = "random"

[goal]
shape = "line"
center = [0.0, 0.0]
width = 60.0
angle = 0.5            # rad

[control]
saturation = 10.0

[record]
poses_every = 25       # pose samples for the trajectory plot
"""


def main() -> None:
    out = out_dir(__doc__.splitlines()[0])
    base = sim.loads(SCENARIO, overrides={"steps": size(3000, 50)})
    runs = {}
    for alpha in (0.0, 0.01):
        scenario = base.with_changes({"noise.alpha1": alpha, "noise.alpha3": alpha})
        runs[alpha] = sim.run(scenario, progress="auto")
        print(f"alpha = {alpha:<5g} {runs[alpha]!r}")
    fig = Figure(figsize=(11, 4.5), layout="constrained")
    FigureCanvasAgg(fig)
    left, right = fig.subplots(1, 2)
    for alpha, result in runs.items():
        x, err = result.arrays()["error_step"], result.arrays()["mean_distance"]
        left.semilogy(x, err, label=f"alpha1 = alpha3 = {alpha:g}")
    left.set_xlabel("control step")
    left.set_ylabel("mean distance to goal [length]")
    left.legend()
    runs[0.01].plot("trajectories", ax=right, robots=range(0, 50, 5))
    if out is not None:
        fig.savefig(out / "circle_to_line.png")
        written = runs[0.01].to_csv(out / "circle_to_line")
        print(f"wrote {out / 'circle_to_line.png'} and {', '.join(p.name for p in written)}")


if __name__ == "__main__":
    main()
