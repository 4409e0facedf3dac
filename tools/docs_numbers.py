"""Measure the numbers the README and docs/ quote, and write the docs from templates.

Every number a reader sees in ``README.md`` and ``docs/*.md`` comes from here: the pages
are rendered from ``docs/src/*.md`` templates, whose ``{{ key }}`` or ``{{ key | fmt }}``
placeholders are filled from ``docs/numbers.json``; that file records, per section, when
and on what machine it was measured. Nothing is typed in by hand. ``{{ schema.reference }}``
and ``{{ schema.<section> }}`` are the scenario key reference, generated from the schema
(``tools/_scenario_keys.py``).

    python tools/docs_numbers.py measure [SECTION ...]   # re-measure (all by default)
    python tools/docs_numbers.py render                  # write README.md and docs/*.md
    python tools/docs_numbers.py check                   # exit 1 if a page is stale

Sections: ``runs`` (the bundled scenarios' results, ~1 min), ``hexagon_seeds`` (20 noisy
seeds, ~40 s), ``hardware`` (the emulated Segbot fleet, ~20 s), ``bench`` (the
benchmarks under tools/, ~5 min on 2 cores), ``reproduce`` and ``sweeps`` (read from the
committed ``docs/reproduction/report.json`` and a sweep folder, ``--sweep-dir``).
"""

from __future__ import annotations

import argparse
import datetime
import fcntl
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))  # also when imported from a file (tests/test_docs.py)

import _scenario_keys  # noqa: E402
from _sweeps import noise_levels, success  # noqa: E402
from _timing import checkout_env  # noqa: E402

NUMBERS = ROOT / "docs" / "numbers.json"
TEMPLATES = ROOT / "docs" / "src"
#: template name -> page it renders to
PAGES = {"README.md": ROOT / "README.md"}
PLACEHOLDER = re.compile(r"\{\{\s*([\w.\-/]+)\s*(?:\|\s*([^}]+?)\s*)?\}\}")


def machine() -> str:
    """What the numbers were measured on, in one line."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numpy

    return (f"{os.cpu_count()} cores ({cpu}), Python {platform.python_version()}, "
            f"numpy {numpy.__version__}, {platform.system()}")


def _run(name: str, overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    import assembly_sim as asim

    return asim.run(asim.load(name, overrides or {})).summary


def _process_seconds(*argv: str) -> float:
    """Best of three wall times of ``python -m assembly_sim ARGV`` as a whole process,
    after one untimed run that fills the bytecode cache (``tools/_timing.py``)."""
    best = float("inf")
    with tempfile.TemporaryDirectory() as tmp:
        env = checkout_env(f"{tmp}/pycache")
        for i in range(4):
            began = time.perf_counter()
            subprocess.run([sys.executable, "-m", "assembly_sim", *argv, "--out",
                            f"{tmp}/r{i}", "--quiet"], check=True, cwd=tmp, env=env)
            if i:
                best = min(best, time.perf_counter() - began)
    return best


def measure_runs() -> dict[str, Any]:
    """The bundled scenarios' headline results (the engines' docs quote them)."""
    out: dict[str, Any] = {}
    s = _run("assembly_hexagon")
    a = s["assembly"]
    out["hexagon"] = {
        "control_steps": s["steps"], "physics_steps": s["physics_steps"],
        "sim_time": s["sim_time"], "wall_seconds": s["wall_seconds"],
        "corner_spread": a["corner_spread"], "orientation_error_deg": a["orientation_error_deg"],
        "success": a["success"], "initial_error": s["initial_error"],
        "final_error": s["final_error"],
        "process_seconds": _process_seconds("run", "assembly_hexagon"),
    }
    for name in ("robotics_to_illinois", "identical_robots", "gathering", "dispersion",
                 "three_trajectories", "turning_radius", "calibration", "rmslab"):
        s = _run(f"thesis/{name}")
        row = {"initial_error": s["initial_error"], "final_error": s["final_error"],
               "steps": s["steps"], "robots": s["robots"], "wall_seconds": s["wall_seconds"],
               "ratio": s["final_error"] / s["initial_error"] if s["initial_error"] else None,
               "max_error": max(s["error"]["mean_distance"])}
        if "calibration" in s:
            c = s["calibration"]
            row.update(estimate_error_initial=c["initial_error"]["mean"],
                       estimate_error_final=c["final_error"]["mean"],
                       estimate_max_initial=c["initial_error"]["max"],
                       estimate_max_final=c["final_error"]["max"])
        out[name] = row
    for k, horizon in (("k5n", 600), ("k2n", 240)):
        s = _run("thesis/least_squares", {"control.horizon": horizon, "steps": horizon})
        out[f"least_squares_{k}"] = {
            "initial_error": s["initial_error"], "final_error": s["final_error"],
            "condition_number": s["condition_number"], "control_effort": s["control_effort"]}
    clearances, finals = [], []
    for seed in range(1, 9):
        s = _run("thesis/obstacles", {"seed": seed})
        clearances.append(s["min_obstacle_clearance"])
        finals.append(s["final_error"])
    out["obstacles"] = {"seeds": "1-8", "min_clearance": min(clearances),
                        "final_error_min": min(finals), "final_error_max": max(finals)}
    return out


def measure_hexagon_seeds() -> dict[str, Any]:
    """The hexagon over 20 seeds at 5 % impulse noise (the fidelity bar of the physics)."""
    spreads, angles, ok = [], [], 0
    for seed in range(20):
        a = _run("assembly_hexagon", {"seed": seed, "physics.impulse_noise": 0.05})["assembly"]
        spreads.append(a["corner_spread"])
        angles.append(a["orientation_error_deg"])
        ok += bool(a["success"])
    return {"noise": 0.05, "seeds": 20, "assembled": ok, "max_spread": max(spreads),
            "median_spread": statistics.median(spreads), "max_angle_deg": max(angles)}


def measure_hardware() -> dict[str, Any]:
    """The emulated four-robot line-to-box run, both timings, seeds 0-4."""
    out: dict[str, Any] = {}
    for timing in ("firmware", "matlab"):
        sums, packets = [], set()
        for seed in range(5):
            s = _run("segbot_box", {"seed": seed, "hardware.timing": timing,
                                    "calibration.enabled": False,
                                    "calibration.initial": "ones"})
            sums.append(s["final_error"] * s["robots"])
            packets.add(s["hardware"]["packets_sent"])
        out[timing] = {"summed_error_min_m": min(sums), "summed_error_max_m": max(sums),
                       "summed_error_min_ft": min(sums) / 0.3048,
                       "summed_error_max_ft": max(sums) / 0.3048,
                       "packets": sorted(packets)[0]}
    return out


def _bench_json(script: str, *args: str) -> dict[str, Any] | None:
    proc = subprocess.run([sys.executable, str(ROOT / "tools" / script), *args, "--json"],
                          capture_output=True, text=True, cwd=ROOT)
    if proc.returncode != 0:
        print(f"{script}: exit {proc.returncode}: {proc.stderr.strip()[-300:]}", file=sys.stderr)
        return None
    return json.loads(proc.stdout.strip().splitlines()[-1])


BENCH_ONLY: set[str] = set()


def measure_bench() -> dict[str, Any]:
    """The benchmarks' JSON outputs, each timed against its baseline in the same run.

    ``measure bench:physics_vs_box2d`` re-runs one benchmark and keeps the others' values.
    """
    out: dict[str, Any] = dict(load_numbers().get("bench", {}).get("values", {}))
    for key, script, args in (
        ("physics_vs_box2d", "bench_physics_vs_box2d.py", ("--repeat", "5")),
        ("physics_scale", "bench_physics_scale.py", ("--repeat", "3")),
        ("kinematic_fast", "bench_kinematic_fast.py", ()),
        ("kinematic_large", "bench_kinematic_large.py", ()),
        ("sweep_batching", "bench_sweep_batching.py", ()),
        ("chipmunk_scaling", "probe_chipmunk_scaling.py",
         ("--bodies", "100", "1000", "3000", "--steps", "600")),
    ):
        if BENCH_ONLY and key not in BENCH_ONLY:
            continue
        result = _bench_json(script, *args)
        if result is None:  # nothing written: an old value must not get today's date
            raise SystemExit(f"measure bench: {script} failed; numbers.json unchanged")
        out[key] = result
    return out


def measure_reproduce() -> dict[str, Any]:
    report = json.loads((ROOT / "docs" / "reproduction" / "report.json").read_text())
    claims = report["claims"]
    return {"runs": report["runs"], "wall_seconds": report["wall_seconds"],
            "jobs": report["jobs"], "claims": len(claims),
            "reproduced": sum(c["reproduced"] is True for c in claims),
            "not_reproduced": sum(c["reproduced"] is False for c in claims),
            "failed_runs": len(report["failed_runs"])}


SWEEP_DIR: Path | None = None


def measure_sweeps() -> dict[str, Any]:
    """Success rate per impulse-noise level of a finished ``hexagon_noise`` sweep folder."""
    if SWEEP_DIR is None:
        raise SystemExit("measure sweeps needs --sweep-dir DIR (a finished hexagon_noise sweep)")
    data = json.loads((SWEEP_DIR / "sweep.json").read_text())
    return {"hexagon_noise": {key: success(p) for key, p in noise_levels(data).items()}}


PLANNED_ONLY: set[str] = set()


def measure_planned(mode: str = "auto") -> dict[str, Any]:
    """The planner's bundled scenarios: success over 30 seeds at impulse noise 0.1 and 0.2,
    with ``goal.plan = mode``; closed loop also the mean and most re-plans per run.

    ``measure planned:square`` (or ``planned_closed:square``) re-runs one scenario and keeps
    the others' values.
    """
    section = "planned" if mode == "auto" else "planned_closed"
    out: dict[str, Any] = dict(load_numbers().get(section, {}).get("values", {})) \
        if PLANNED_ONLY else {}
    for name in ("hexagon", "hexagon_moved", "two_hexagons", "square"):
        if PLANNED_ONLY and name not in PLANNED_ONLY:
            continue
        with tempfile.TemporaryDirectory() as tmp:
            subprocess.run([sys.executable, "-m", "assembly_sim", "sweep", f"planned/{name}",
                            "--set", f"goal.plan={mode}",
                            "--grid", "physics.impulse_noise=0.1,0.2", "--seeds", "30",
                            "--workers", "2", "--out", f"{tmp}/s", "--quiet"], check=True)
            data = json.loads((Path(tmp) / "s" / "sweep.json").read_text())
            rows = [json.loads(f.read_text()) for f in sorted((Path(tmp) / "s" / "rows").glob(
                "*.json"))]
        levels = {}
        for key, point in noise_levels(data).items():
            rate = success(point)
            failed = sorted(r["seed"] for r in rows if r["point"] == point["point"]
                            and not r["metrics"].get("assembly.success"))
            level = {"runs": rate["runs"], "successes": rate["successes"], "rate": rate["rate"],
                     "failed_seeds": ", ".join(map(str, failed)) or "none"}
            replans = point["metrics"].get("supervisor.replans")
            if replans is not None:
                level["replans_mean"] = replans["mean"]
                level["replans_max"] = replans["max"]
            levels[key] = level
        out[name] = levels
    return out


def measure_planned_closed() -> dict[str, Any]:
    """The same, run closed loop (``goal.plan = "closed"``: checked and re-planned)."""
    return measure_planned("closed")


def measure_robustness() -> dict[str, Any]:
    """The hexagon, open loop against closed loop, 30 seeds at impulse noise 0.1 / 0.2 / 0.3."""
    result = _bench_json("bench_assembly_robustness.py", "--seeds", "30", "--workers", "2")
    if result is None:
        raise SystemExit("bench_assembly_robustness.py failed")
    return result


SECTIONS: dict[str, Callable[[], dict[str, Any]]] = {
    "runs": measure_runs,
    "hexagon_seeds": measure_hexagon_seeds,
    "hardware": measure_hardware,
    "bench": measure_bench,
    "reproduce": measure_reproduce,
    "sweeps": measure_sweeps,
    "robustness": measure_robustness,
    "planned": measure_planned,
    "planned_closed": measure_planned_closed,
}


def load_numbers() -> dict[str, Any]:
    return json.loads(NUMBERS.read_text()) if NUMBERS.exists() else {}


def store(name: str, entry: dict[str, Any]) -> None:
    """Write one section into ``numbers.json``, re-read under a lock: measurements of other
    sections that finished meanwhile (another ``measure`` running) are kept."""
    with open(NUMBERS.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        numbers = load_numbers()
        numbers[name] = entry
        staged = NUMBERS.with_suffix(".tmp")
        staged.write_text(json.dumps(numbers, indent=1, sort_keys=True) + "\n")
        os.replace(staged, NUMBERS)


#: Sections read from a finished run's output (``reproduce`` reads report.json): what
#: measuring them cost is that run's wall time, not the fraction of a second of the read.
RUN_SECONDS: dict[str, Callable[[dict[str, Any]], float]] = {
    "reproduce": lambda values: values["wall_seconds"],
}


def measure(sections: list[str]) -> None:
    where = machine()
    for name in sections:
        began = time.perf_counter()
        values = SECTIONS[name]()
        seconds = RUN_SECONDS[name](values) if name in RUN_SECONDS \
            else round(time.perf_counter() - began, 1)
        entry = {"measured": datetime.date.today().isoformat(), "machine": where,
                 "seconds": seconds, "values": values}
        store(name, entry)
        print(f"{name}: measured in {entry['seconds']} s")


def lookup(numbers: dict[str, Any], key: str) -> Any:
    """``section.a.b`` -> numbers[section]["values"][a][b]."""
    section, _, rest = key.partition(".")
    node: Any = numbers[section]["values"]
    for part in rest.split(".") if rest else ():
        node = node[part] if isinstance(node, dict) else node[int(part)]
    return node


def fill(template: str, numbers: dict[str, Any], name: str) -> tuple[str, set[str]]:
    """The template with every placeholder filled; also the sections it used."""
    used: set[str] = set()

    def one(match: re.Match[str]) -> str:
        key, fmt = match.group(1), match.group(2)
        if key.startswith("schema."):  # the key reference, from the schema (no number)
            return _scenario_keys.render(key.partition(".")[2]).rstrip("\n")
        try:
            value = lookup(numbers, key)
        except (KeyError, IndexError, ValueError, TypeError):
            raise SystemExit(f"{name}: no number {key!r} in {NUMBERS.name} (measure it)") \
                from None
        used.add(key.partition(".")[0])
        if fmt == "pct":
            return f"{100 * value:.0f} %"
        if fmt == ",":
            return f"{value:,}"
        if fmt == "yesno":
            return "yes" if value else "**no**"
        return format(value, fmt) if fmt else str(value)

    return PLACEHOLDER.sub(one, template), used


def footer(numbers: dict[str, Any], used: set[str]) -> str:
    groups: dict[tuple[str, str], list[str]] = {}
    for section in sorted(used):
        entry = numbers[section]
        groups.setdefault((entry["measured"], entry["machine"]), []).append(section)
    where = "; ".join(f"{', '.join(names)} on {day}, {machine}"
                      for (day, machine), names in sorted(groups.items()))
    return ("\n---\n\n<sub>Numbers on this page were measured by `python tools/docs_numbers.py "
            f"measure` and filled in by `python tools/docs_numbers.py render` ({where}).</sub>\n")


def pages() -> dict[Path, str]:
    numbers = load_numbers()
    out = {}
    for template in sorted(TEMPLATES.glob("*.md")):
        target = PAGES.get(template.name, ROOT / "docs" / template.name)
        text, used = fill(template.read_text(encoding="utf-8"), numbers, template.name)
        out[target] = text + (footer(numbers, used) if used else "")
    return out


def main() -> int:
    global SWEEP_DIR
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("action", choices=("measure", "render", "check"))
    ap.add_argument("sections", nargs="*", help=f"for measure: {', '.join(SECTIONS)}")
    ap.add_argument("--sweep-dir", type=Path, help="a finished hexagon_noise sweep folder")
    args = ap.parse_args()
    SWEEP_DIR = args.sweep_dir
    if args.action == "measure":
        BENCH_ONLY.update(s.partition(":")[2] for s in args.sections if s.startswith("bench:"))
        PLANNED_ONLY.update(s.partition(":")[2] for s in args.sections
                            if s.startswith(("planned:", "planned_closed:")))
        # bench:a bench:b is one bench section restricted to a and b, measured once
        args.sections = list(dict.fromkeys(s.partition(":")[0] for s in args.sections))
        unknown = set(args.sections) - set(SECTIONS)
        if unknown:
            ap.error(f"unknown sections: {', '.join(sorted(unknown))}")
        measure(args.sections or [s for s in SECTIONS if s != "sweeps"])
        return 0
    stale = []
    for path, text in pages().items():
        if args.action == "render":
            path.write_text(text, encoding="utf-8")
        elif not path.exists() or path.read_text(encoding="utf-8") != text:
            stale.append(str(path.relative_to(ROOT)))
    if stale:
        print("stale (run python tools/docs_numbers.py render): " + ", ".join(stale))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
