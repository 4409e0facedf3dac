"""Soak benchmark (issue 11): no NaN, no crash, no hang, under big and random inputs.

Not part of the default tests. Three parts, each sized by flags:

1. ``--robots`` robots (default 10^6) for ``--robot-steps`` (1000) control steps of the
   noisy discrete engine;
2. the hexagon (``assembly_hexagon``, ``physics.impulse_noise = 0.05``) for
   ``--hexagon-seeds`` seeds (200);
3. ``--random`` (10^4) random scenarios drawn from the schema with hypothesis: every leaf
   key of ``config.scenario.Scenario`` gets a strategy from its type hint and bounds,
   capped in size (robots, steps, samples, horizon, iterations) so each runs in seconds;
   each draw overrides a few keys of a bundled scenario of a random engine (discrete,
   continuous, physics; the hardware engine is left out). A drawn key that the scenario
   would refuse as having no effect (another engine's, another shape's) is dropped from
   the draw, so that the rest of it still runs.

With ``--extremes`` the random scenarios also take values at the edges of the schema:
each float key sometimes gets its bound (``min``, ``max``, just inside ``gt`` / ``lt``,
``+-MAX_ABS`` where unbounded, the smallest positive float), and the fixed-length float
tuples (``start.center``, ``physics.box``, ...) are drawn too; the size keys in ``CAPS``
stay capped. A hang there may be a legitimately long run: read its case.

Every case runs in a worker process with a time limit; the worker is replaced after a
hang. Outcomes: ``ok``; ``rejected`` (the draw was an invalid scenario: a one-line
ScenarioError, as a user would get, exit 2); ``run_error`` (a failure detected while
running, exit 3); ``nan`` (a result with a non-finite number: a bug); ``crash`` (any
other exception: a bug); ``hang`` (over the time limit: a bug); ``warnings`` counts
cases where a numpy RuntimeWarning escaped. Exit status 1 if any nan, crash, hang or
warning was seen.

    python tools/soak.py                                   # the full soak (hours)
    python tools/soak.py --robots 100000 --robot-steps 100 --hexagon-seeds 5 --random 200
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import multiprocessing as mp
import re
import sys
import time
import traceback
import types
import typing
import warnings
from collections import Counter
from typing import Any, Literal, get_args, get_origin, get_type_hints

BAD = ("nan", "crash", "hang")

#: base scenario per engine and the weight of drawing it
BASES = {"discrete": ("thesis/robotics_to_illinois", 7), "continuous": ("thesis/point_to_point", 1),
         "physics": ("assembly_hexagon", 2)}
#: soak caps: inclusive (low, high) for the keys that set a run's size
CAPS: dict[str, tuple[float, float]] = {
    "robots.count": (1, 30), "steps": (1, 100), "record.error_samples": (2, 50),
    "record.poses_every": (0, 10), "control.horizon": (0, 20), "continuous.samples": (2, 50),
    "continuous.t_end": (1e-3, 100.0), "physics.iterations": (1, 20),
    "physics.goal_steps_per_control_step": (1, 4), "seed": (0, 2**32),
}
#: physics runs wait hundreds of physics steps per command: fewer control steps
PHYSICS_STEPS = (1, 20)
#: keys never drawn: lists whose length must match robots.count, hardware, text-only keys
SKIP_PREFIXES = ("hardware.", "obstacles", "name", "description", "engine")


# -- the worker -------------------------------------------------------------------------

def _finite(value: Any) -> bool:
    """Whether every number in a JSON-like value (or array) is finite."""
    import numpy as np

    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, dict):
        return all(_finite(v) for v in value.values())
    if isinstance(value, (list, tuple)):
        return all(_finite(v) for v in value)
    if isinstance(value, np.ndarray) and value.dtype.kind in "fc":
        return bool(np.isfinite(value).all())
    return True


_NO_EFFECT = re.compile(r": ([\w.\[\]]+) = .* has no effect")


def _applicable(name: str, overrides: dict[str, Any]) -> dict[str, Any]:
    """``overrides`` without the keys the scenario would refuse as having no effect.

    A random draw mostly sets keys another engine or shape reads; refusing those is
    tested elsewhere (tests/config/test_effect.py), and dropping them keeps the draw's
    other values in play instead of rejecting the whole case.
    """
    import assembly_sim as a
    from assembly_sim.core.errors import ScenarioError

    kept = dict(overrides)
    while kept:
        try:
            a.load(name, kept)
        except ScenarioError as err:
            match = _NO_EFFECT.search(str(err))
            if match is None or match.group(1) not in kept:
                break
            del kept[match.group(1)]
        else:
            break
    return kept


def run_case(case: tuple[str, dict[str, Any]]) -> tuple[str, str, bool]:
    """Run one (scenario name, overrides) case; returns (outcome, detail, warned)."""
    import assembly_sim as a
    from assembly_sim.core.errors import RunError, ScenarioError

    name, overrides = case
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RuntimeWarning)
        try:
            scenario = a.load(name, _applicable(name, overrides))
        except ScenarioError as err:
            outcome, detail = "rejected", str(err)
        except Exception:  # noqa: BLE001 - a crash is what the soak counts
            outcome, detail = "crash", "load: " + traceback.format_exc(limit=-3)
        else:
            try:
                result = a.run(scenario)
            except ScenarioError as err:  # the build's checks (e.g. robot starts)
                outcome, detail = "rejected", str(err)
            except RunError as err:
                outcome, detail = "run_error", str(err)
            except Exception:  # noqa: BLE001
                outcome, detail = "crash", traceback.format_exc(limit=-3)
            else:
                finite = _finite(result.summary) and all(
                    _finite(v) for v in result.history.values())
                assembled = result.summary.get("assembly", {}).get("success")
                outcome, detail = ("ok", "assembled" if assembled else "") if finite else (
                    "nan", repr(overrides))
    warned = any(issubclass(w.category, RuntimeWarning) for w in caught)
    return outcome, detail, warned


def _worker(conn: Any) -> None:
    while True:
        case = conn.recv()
        if case is None:
            return
        conn.send(run_case(case))


class Pool:
    """One worker process; ``run(case, timeout)`` returns the outcome or ``hang``."""

    def __init__(self) -> None:
        self.ctx = mp.get_context("fork")
        self._start()

    def _start(self) -> None:
        self.conn, child = self.ctx.Pipe()
        self.proc = self.ctx.Process(target=_worker, args=(child,), daemon=True)
        self.proc.start()

    def run(self, case: tuple[str, dict[str, Any]], timeout: float) -> tuple[str, str, bool]:
        self.conn.send(case)
        if self.conn.poll(timeout):
            try:
                return self.conn.recv()
            except EOFError:
                pass
            self.proc.join()
            self._start()
            return "crash", f"worker died (exit code {self.proc.exitcode})", False
        self.proc.kill()
        self.proc.join()
        self._start()
        return "hang", f"over {timeout:g} s: {case!r}"[:300], False

    def close(self) -> None:
        self.conn.send(None)
        self.proc.join(5)
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join()


# -- strategies from the schema ---------------------------------------------------------

def leaf_fields(cls: type, prefix: str = "") -> list[tuple[str, Any, dict[str, Any]]]:
    """(dotted key, type hint, limits) of every leaf key of section class ``cls``."""
    out = []
    hints = get_type_hints(cls)
    for f in dataclasses.fields(cls):
        key = f"{prefix}.{f.name}" if prefix else f.name
        hint = hints[f.name]
        if dataclasses.is_dataclass(hint):
            out += leaf_fields(hint, key)  # type: ignore[arg-type]
        else:
            out.append((key, hint, dict(f.metadata)))
    return out


def edge_floats(key: str, meta: dict[str, Any]) -> list[float]:
    """The float values at the edges of a key's schema bounds (``--extremes``)."""
    from assembly_sim.config.limits import MAX_ABS

    low = meta.get("min", meta.get("gt", -MAX_ABS))
    high = meta.get("max", meta.get("lt", MAX_ABS))
    edges = [float(low), float(high)]
    if "gt" in meta:
        edges[0] = math.nextafter(float(meta["gt"]), math.inf)
        if meta["gt"] == 0:
            edges += [5e-324, 1e-300]
    if "lt" in meta:
        edges[1] = math.nextafter(float(meta["lt"]), -math.inf)
    return sorted(set(edges))


def value_strategy(key: str, hint: Any, meta: dict[str, Any], extremes: bool = False) -> Any:
    """A hypothesis strategy for one key, or None to leave the key alone."""
    from hypothesis import strategies as st

    origin = get_origin(hint)
    if extremes and origin is tuple and key not in CAPS:
        args = get_args(hint)
        if args and Ellipsis not in args and all(a is float for a in args):
            one = value_strategy(key, float, meta, extremes)
            return st.tuples(*[one] * len(args))
    if origin in (types.UnionType, typing.Union):
        options = [value_strategy(key, arg, meta, extremes) for arg in get_args(hint)
                   if arg is not type(None)]
        options = [o for o in options if o is not None]
        return st.one_of(*options) if options else None
    if origin is Literal:
        return st.sampled_from(get_args(hint))
    if hint is bool:
        return st.booleans()
    if hint is int:
        low, high = CAPS.get(key, (meta.get("min", 0), meta.get("max", 1000)))
        return st.integers(int(low), int(min(high, meta.get("max", high))))
    if hint is float:
        if key in CAPS:
            low, high = CAPS[key]
        else:
            low = meta.get("min", meta.get("gt", -1e3))
            high = min(meta.get("max", meta.get("lt", 1e3)), 1e3)
            if "gt" in meta or "lt" in meta:  # exclusive bounds: step inside them
                low = low + 1e-6 if "gt" in meta else low
                high = high - 1e-6 if "lt" in meta else high
        floats = st.floats(low, max(low, high), allow_nan=False, allow_infinity=False)
        if extremes and key not in CAPS:
            floats = st.one_of(floats, st.sampled_from(edge_floats(key, meta)))
        return st.one_of(floats, st.just(math.inf)) if meta.get("inf") else floats
    if hint is str and key.endswith(".text"):
        return st.text("ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789 ", min_size=1, max_size=8)
    return None  # lists and other strings: keep the base scenario's


def scenario_cases(extremes: bool = False) -> Any:
    """Strategy of (bundled name, overrides) with a few keys drawn from the schema."""
    from hypothesis import strategies as st

    from assembly_sim.config.scenario import Scenario

    drawable = {}
    for key, hint, meta in leaf_fields(Scenario):
        if key.startswith(SKIP_PREFIXES):
            continue
        strategy = value_strategy(key, hint, meta, extremes)
        if strategy is not None:
            drawable[key] = strategy
    keys = sorted(drawable)
    engines = [e for e, (_, w) in BASES.items() for _ in range(w)]

    @st.composite
    def case(draw: Any) -> tuple[str, dict[str, Any]]:
        engine = draw(st.sampled_from(engines))
        chosen = draw(st.lists(st.sampled_from(keys), max_size=6, unique=True))
        overrides = {key: draw(drawable[key]) for key in chosen}
        if engine == "physics":
            overrides["steps"] = draw(st.integers(*PHYSICS_STEPS))
        elif engine == "discrete":
            overrides.setdefault("steps", draw(st.integers(1, int(CAPS["steps"][1]))))
            overrides.setdefault("robots.count", draw(st.integers(1, 30)))
        else:
            overrides.setdefault("robots.count", draw(st.integers(1, 30)))
            overrides.setdefault("continuous.t_end", draw(st.floats(1e-3, 100.0)))
            overrides.setdefault("continuous.samples", draw(st.integers(2, 50)))
        overrides.pop("engine", None)
        return BASES[engine][0], overrides

    return case()


# -- the three parts --------------------------------------------------------------------

def report(title: str, counts: Counter[str], examples: dict[str, str], seconds: float) -> None:
    total = sum(v for k, v in counts.items() if k not in ("warnings", "assembled"))
    shown = ", ".join(f"{k} {counts.get(k, 0)}" for k in
                      ("ok", "rejected", "run_error", "nan", "crash", "hang", "warnings"))
    if counts["assembled"]:
        shown += f" (hexagon assembled in {counts['assembled']})"
    print(f"{title}: {total} cases in {seconds:.1f} s: {shown}", flush=True)
    for kind, text in examples.items():
        print(f"  first {kind}: {text[:600]}", flush=True)


def soak(cases: Any, pool: Pool, timeout: float, title: str) -> Counter[str]:
    counts: Counter[str] = Counter()
    examples: dict[str, str] = {}
    began = time.perf_counter()
    for case in cases:
        outcome, detail, warned = pool.run(case, timeout)
        counts[outcome] += 1
        counts["warnings"] += warned
        counts["assembled"] += detail == "assembled"
        if outcome != "ok" and outcome not in examples:
            last = detail.strip().splitlines()[-1] if detail.strip() else ""
            examples[outcome] = f"{last[:300]}  <- {case!r}"
        if warned and "warnings" not in examples:
            examples["warnings"] = repr(case)
    report(title, counts, examples, time.perf_counter() - began)
    return counts


def random_cases(n: int, seed: int, extremes: bool = False) -> list[tuple[str, dict[str, Any]]]:
    """``n`` draws of :func:`scenario_cases` (hypothesis, derandomized from ``seed``)."""
    from hypothesis import HealthCheck, Phase, given, settings
    from hypothesis import seed as hyp_seed

    drawn: list[tuple[str, dict[str, Any]]] = []

    @hyp_seed(seed)
    @settings(max_examples=n, deadline=None, database=None, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck))
    @given(scenario_cases(extremes))
    def collect(case: tuple[str, dict[str, Any]]) -> None:
        drawn.append(case)

    collect()
    return drawn[:n]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robots", type=int, default=10**6)
    parser.add_argument("--robot-steps", type=int, default=1000)
    parser.add_argument("--hexagon-seeds", type=int, default=200)
    parser.add_argument("--random", type=int, default=10**4)
    parser.add_argument("--timeout", type=float, default=60.0, help="per case [s]")
    parser.add_argument("--big-timeout", type=float, default=3600.0,
                        help="for the big ensemble [s]")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--extremes", action="store_true",
                        help="random scenarios also take values at the schema's bounds")
    args = parser.parse_args(argv)

    pool = Pool()
    totals: Counter[str] = Counter()
    try:
        if args.robots:
            big = ("thesis/robotics_to_illinois", {
                "robots.count": args.robots, "steps": args.robot_steps, "noise.alpha1": 0.01,
                "noise.alpha2": 0.01, "noise.alpha3": 0.01, "noise.alpha4": 0.01})
            totals += soak([big], pool, args.big_timeout,
                           f"{args.robots} noisy robots x {args.robot_steps} steps")
        if args.hexagon_seeds:
            hexagons = [("assembly_hexagon", {"seed": k, "physics.impulse_noise": 0.05})
                        for k in range(args.hexagon_seeds)]
            totals += soak(hexagons, pool, args.timeout,
                           f"hexagon x {args.hexagon_seeds} noisy seeds")
        if args.random:
            drawn = random_cases(args.random, args.seed, args.extremes)
            totals += soak(drawn, pool, args.timeout,
                           f"{len(drawn)} random scenarios from the schema"
                           + (" (with extremes)" if args.extremes else ""))
    finally:
        pool.close()
    bad = sum(totals[k] for k in BAD) + totals["warnings"]
    print(f"soak: nan {totals['nan']}, crash {totals['crash']}, hang {totals['hang']}, "
          f"warnings {totals['warnings']}", flush=True)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
