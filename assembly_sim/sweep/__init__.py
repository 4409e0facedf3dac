"""Sweeps and Monte Carlo studies: one scenario over a grid of values and seeds.

``assembly-sim sweep SCENARIO --grid KEY=V1,V2 --seeds N --out DIR`` (or ``--sweep
FILE.toml``) runs every row locally (processes) or on a Dask cluster and writes
``DIR/results.csv`` and ``DIR/sweep.json`` (:mod:`.results`). Modules: :mod:`.grid`
(spec parsing), :mod:`.spec` (the definition and sweep files), :mod:`.execute`
(executors), :mod:`.driver` (resumable running), :mod:`.plot` (figures; matplotlib
only when called), :mod:`.command` (the CLI).
"""

from .driver import SweepReport, run_sweep
from .execute import make_executor
from .results import FORMAT
from .spec import Row, Sweep, build_sweep

__all__ = ["FORMAT", "Row", "Sweep", "SweepReport", "build_sweep", "make_executor",
           "plot_sweep", "run_sweep"]


def plot_sweep(sweep_dir, out_path, metric=None):
    """Draw a finished sweep (see :func:`assembly_sim.sweep.plot.plot_sweep`)."""
    from .plot import plot_sweep as draw

    return draw(sweep_dir, out_path, metric)
