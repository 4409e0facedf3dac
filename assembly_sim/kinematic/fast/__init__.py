"""The kinematic engine's fast path: a fused numba kernel for the core policy (issue 10).

Many control steps of Turn/Translate with fixed goals, feedback, saturation, 1/eps,
unidirectional and dispersion drives and the odometry noise of eq. 3.2, in one call.
``runner`` maps a scenario onto it; ``eligibility`` decides which scenarios it serves
(everything else keeps the plain path, which observes every command).

Importing this package does not import numba: ``run_steps`` imports the kernel when it
is first called (the JIT compile is cached on disk, next to the package).
"""

from .api import FastRun, run_steps, seed_key

__all__ = ["FastRun", "run_steps", "seed_key"]
