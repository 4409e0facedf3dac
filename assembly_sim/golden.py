"""Golden final poses: a diff-friendly JSON file per scenario, and the comparison.

A golden file holds, per (seed, overrides) run of one scenario, the final part and robot
poses and the assembly metric, plus one set of tolerances for the whole file::

    {
      "format": "assembly_sim.golden/1",
      "scenario": "assembly_hexagon",
      "tolerance": {"part_position": 0.25, "part_angle_deg": 2.5,
                    "robot_position": 1.5, "robot_angle_deg": null},
      "runs": [{"seed": 0, "set": [], "steps": 2600, "part_symmetry": 2,
                "parts": [[x, y, angle_rad], ...], "robots": [[x, y, theta_rad], ...],
                "assembly": {"corner_spread": ..., "orientation_error_deg": ...,
                             "success": true}}]
    }

Positions are in scenario length units and compared per coordinate; angles are stored in
radians and compared in degrees, wrapped across +-180 and modulo the part's rotational
symmetry (a diamond looks the same after a half turn: ``part_symmetry = 2``).
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from .config.geometry import rotational_symmetry
from .config.schema import ScenarioError

__all__ = [
    "FORMAT",
    "CheckOutcome",
    "Deviation",
    "GoldenRun",
    "Tolerance",
    "check",
    "compare",
    "default_golden_path",
    "find_run",
    "format_table",
    "golden_run_from_summary",
    "read_golden",
    "rotational_symmetry",
    "safe_name",
    "update_golden",
]

FORMAT = "assembly_sim.golden/1"


@dataclass(frozen=True)
class Tolerance:
    """Largest accepted differences; ``None`` (JSON ``null``) leaves a quantity unchecked.

    The defaults come from ``tools/golden_spread.py`` on the hexagon assembly (README):
    contact physics is chaotic, so a last-bit change of one input moves the parts by up to
    0.09 units and 0.9 degrees, the robots by 0.6 units, and turns robot headings by up to
    110 degrees; the tolerances sit about 3x above that, and robot headings are unchecked.
    """

    part_position: float | None = 0.25
    part_angle_deg: float | None = 2.5
    robot_position: float | None = 1.5
    robot_angle_deg: float | None = None


@dataclass(frozen=True)
class GoldenRun:
    """The reference outcome of one run."""

    seed: int
    set: tuple[str, ...]
    parts: list[list[float]]
    robots: list[list[float]]
    part_symmetry: int = 1
    assembly: dict[str, Any] = field(default_factory=dict)
    #: control steps of the run (``None`` in files written before steps were recorded)
    steps: int | None = None


@dataclass(frozen=True)
class Deviation:
    """One compared quantity: a row of the table."""

    item: str
    quantity: str
    golden: float | bool
    got: float | bool
    difference: float
    tolerance: float

    @property
    def failed(self) -> bool:
        if isinstance(self.golden, bool) or isinstance(self.got, bool):
            return self.golden != self.got
        return not self.difference <= self.tolerance


def _angle_diff_deg(a: float, b: float, symmetry: int = 1) -> float:
    period = 360.0 / symmetry
    d = (math.degrees(a - b) + period / 2) % period - period / 2
    return abs(d)


def golden_run_from_summary(summary: dict[str, Any], overrides: tuple[str, ...]) -> GoldenRun:
    """The golden record of a finished run's summary."""
    world = summary.get("world") or {}
    vertices = world.get("part_vertices")
    assembly = summary.get("assembly") or {}
    keep = ("corner_spread", "orientation_error_deg", "success")
    return GoldenRun(
        seed=int(summary["seed"]),
        set=tuple(overrides),
        parts=[list(map(float, p)) for p in summary.get("parts_final", [])],
        robots=[list(map(float, r)) for r in summary["robots_final"]],
        part_symmetry=rotational_symmetry(vertices) if vertices else 1,
        assembly={k: assembly[k] for k in keep if k in assembly},
        steps=int(summary["steps"]),
    )


def compare(golden: GoldenRun, got: GoldenRun, tol: Tolerance) -> list[Deviation]:
    """Every compared quantity, failing or not (``Deviation.failed`` tells)."""
    if len(golden.parts) != len(got.parts):
        raise ScenarioError(
            f"golden has {len(golden.parts)} parts but the run has {len(got.parts)}; "
            "is it the golden of another scenario? (--update rewrites it)"
        )
    if len(golden.robots) != len(got.robots):
        raise ScenarioError(
            f"golden has {len(golden.robots)} robots but the run has {len(got.robots)}"
        )
    rows: list[Deviation] = []
    groups = (
        ("part", golden.parts, got.parts, tol.part_position, tol.part_angle_deg,
         golden.part_symmetry),
        ("robot", golden.robots, got.robots, tol.robot_position, tol.robot_angle_deg, 1),
    )
    for name, want, have, pos_tol, ang_tol, sym in groups:
        for i, (w, h) in enumerate(zip(want, have, strict=True)):
            if pos_tol is not None:
                for axis, q in ((0, "x"), (1, "y")):
                    rows.append(Deviation(f"{name} {i}", q, w[axis], h[axis],
                                          abs(h[axis] - w[axis]), pos_tol))
            if ang_tol is not None:
                rows.append(Deviation(f"{name} {i}", "angle [deg]", math.degrees(w[2]),
                                      math.degrees(h[2]), _angle_diff_deg(h[2], w[2], sym),
                                      ang_tol))
    metric_tol = {"corner_spread": tol.part_position, "orientation_error_deg": tol.part_angle_deg}
    for key, value in golden.assembly.items():
        if key not in got.assembly:
            continue
        if key == "success":
            rows.append(Deviation("assembly", key, bool(value), bool(got.assembly[key]), 0.0, 0.0))
            continue
        limit = metric_tol[key]
        if limit is not None:
            rows.append(Deviation("assembly", key, float(value), float(got.assembly[key]),
                                  abs(float(got.assembly[key]) - float(value)), limit))
    return rows


def format_table(rows: list[Deviation], only_failed: bool = True) -> str:
    """A readable table: item, quantity, golden, got, difference, tolerance."""
    shown = [r for r in rows if r.failed or not only_failed]
    header = ("item", "quantity", "golden", "got", "difference", "tolerance")

    def cell(v: float | bool) -> str:
        return str(v).lower() if isinstance(v, bool) else f"{v:.4f}"

    body = [(r.item, r.quantity, cell(r.golden), cell(r.got), f"{r.difference:.4f}",
             f"{r.tolerance:.4f}") for r in shown]
    widths = [max(len(x) for x in col) for col in zip(header, *body, strict=False)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip()
             for row in (header, *body)]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _fail(path: Path, what: str) -> ScenarioError:
    return ScenarioError(f"{path}: {what}")


#: what a scenario name may look like when a path is built from it
_SAFE_NAME = re.compile(r"[A-Za-z0-9_.-]+(/[A-Za-z0-9_.-]+)*")
#: largest rotational symmetry :func:`rotational_symmetry` finds
MAX_SYMMETRY = 12


def safe_name(name: str) -> str:
    """``name`` if it can name a file under a folder without leaving it, else an error.

    Letters, digits, ``-``, ``_``, ``.`` and ``/`` between parts; no part ``.`` or ``..``.

    >>> safe_name("thesis/least_squares")
    'thesis/least_squares'
    """
    if (not isinstance(name, str) or not _SAFE_NAME.fullmatch(name)
            or any(part in (".", "..") for part in name.split("/"))):
        raise ScenarioError(
            f"scenario name {name!r} cannot name a golden file: use letters, digits, '-', "
            "'_', '.' and '/' between parts, with no '..' part (or give --golden FILE)")
    return name


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and \
        math.isfinite(value)


def _whole(value: Any, what: str, low: int, high: int | None = None) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value < low or (
            high is not None and value > high):
        top = f"..{high}" if high is not None else " or more"
        raise ValueError(f"{what} = {json.dumps(value)[:40]}: expected a whole number "
                         f"{low}{top}")
    return value


def _poses(value: Any, what: str) -> list[list[float]]:
    if not isinstance(value, list):
        raise ValueError(f"{what}: expected a list of [x, y, angle]")
    for pose in value:
        if not (isinstance(pose, list) and len(pose) == 3 and all(map(_is_number, pose))):
            raise ValueError(f"{what}: a pose is not [x, y, angle] of finite numbers")
    return value


def _golden_run(entry: Any) -> GoldenRun:
    if not isinstance(entry, dict):
        raise ValueError("expected an object")
    overrides = entry.get("set", [])
    if not isinstance(overrides, list) or not all(isinstance(v, str) for v in overrides):
        raise ValueError("set: expected a list of 'KEY=VALUE' strings")
    assembly = entry.get("assembly", {})
    if not isinstance(assembly, dict) or not all(
            isinstance(v, bool) if k == "success" else _is_number(v)
            for k, v in assembly.items()):
        raise ValueError("assembly: expected an object of numbers and a true/false success")
    unknown = set(assembly) - {"corner_spread", "orientation_error_deg", "success"}
    if unknown:
        raise ValueError(f"assembly: unknown keys {sorted(unknown)}")
    steps = entry.get("steps")
    for key in ("seed", "parts", "robots"):
        if key not in entry:
            raise ValueError(f"no {key!r}")
    return GoldenRun(
        seed=_whole(entry["seed"], "seed", -(2**63), 2**64 - 1),
        set=tuple(overrides),
        parts=_poses(entry["parts"], "parts"),
        robots=_poses(entry["robots"], "robots"),
        part_symmetry=_whole(entry.get("part_symmetry", 1), "part_symmetry", 1,
                             MAX_SYMMETRY),
        assembly=dict(assembly),
        steps=None if steps is None else _whole(steps, "steps", 0),
    )


def read_golden(path: str | Path) -> tuple[str, Tolerance, list[GoldenRun]]:
    """Parse and validate a golden file: ``(scenario name, tolerance, runs)``.

    The file is untrusted input: anything malformed is a one-line :class:`ScenarioError`.
    """
    from .storage import read_json_file

    path = Path(path)
    data = read_json_file(path, " (create it with --update)")
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise _fail(path, f"format: expected {FORMAT!r}")
    if not isinstance(data.get("scenario"), str):
        raise _fail(path, "scenario: expected the scenario's name (a string)")
    allowed = ", ".join(Tolerance.__dataclass_fields__)
    given = data.get("tolerance", {})
    if not isinstance(given, dict) or not all(
            v is None or _is_number(v) for v in given.values()):
        raise _fail(path, f"tolerance: expected an object of numbers or null for {allowed}")
    try:
        tol = Tolerance(**{k: None if v is None else float(v) for k, v in given.items()})
    except TypeError:
        raise _fail(path, f"tolerance: unknown keys; expected {allowed}") from None
    if any(v is not None and not v >= 0 for v in asdict(tol).values()):
        raise _fail(path, "tolerance: values must be >= 0 (or null: not checked)")
    entries = data.get("runs", [])
    if not isinstance(entries, list):
        raise _fail(path, "runs: expected a list of runs")
    runs = []
    for i, entry in enumerate(entries):
        try:
            runs.append(_golden_run(entry))
        except ValueError as err:
            raise _fail(path, f"runs[{i}]: malformed entry ({err})") from None
    return data["scenario"], tol, runs


def find_run(runs: list[GoldenRun], seed: int) -> GoldenRun | None:
    """The entry for ``seed``; entries are keyed by seed alone, so that a run with changed
    ``--set`` overrides is compared against (and fails against) the unchanged reference."""
    return next((run for run in runs if run.seed == seed), None)


@dataclass(frozen=True)
class CheckOutcome:
    """What ``check`` found for one scenario and seed."""

    scenario: str
    seed: int
    golden_path: Path
    rows: list[Deviation]
    updated: bool = False

    @property
    def failures(self) -> list[Deviation]:
        return [r for r in self.rows if r.failed]

    @property
    def passed(self) -> bool:
        return not self.failures

    def report(self) -> str:
        """One line when it passes; the table of what moved when it does not."""
        where = f"{self.scenario} (seed {self.seed})"
        if self.updated:
            return f"{where}: updated {self.golden_path}"
        if self.passed:
            worst = max((r.difference / r.tolerance for r in self.rows if r.tolerance), default=0.0)
            return (f"{where}: final poses match {self.golden_path} ({len(self.rows)} "
                    f"quantities; largest deviation {worst:.0%} of its tolerance)")
        return (f"{where}: {len(self.failures)} of {len(self.rows)} quantities moved beyond "
                f"tolerance against {self.golden_path}\n{format_table(self.rows)}")


def default_golden_path(scenario_name: str) -> Path:
    """``tests/goldens/<scenario name>.json`` under the current directory.

    A name that would leave that folder (``../x``, ``/etc/x``) is a :class:`ScenarioError`.
    """
    return Path("tests") / "goldens" / f"{safe_name(scenario_name)}.json"


def find_golden(scenario_name: str) -> Path:
    """The golden of a scenario: ``tests/goldens/<name>.json`` under the current folder if
    it exists, else the one bundled with the package, else the local path (to report)."""
    local = default_golden_path(scenario_name)
    if local.exists():
        return local
    from .config.bundled import bundled_golden

    bundled = bundled_golden(scenario_name)
    if bundled is not None and isinstance(bundled, Path):
        return bundled
    return local


def check(
    scenario: Any,
    golden_path: str | Path | None = None,
    overrides: tuple[str, ...] = (),
    *,
    update: bool = False,
) -> CheckOutcome:
    """Run a loaded scenario and compare its final poses with the golden file.

    With ``update`` the golden entry for the scenario's seed is (re)written instead, keeping
    the file's tolerances. Raises :class:`ScenarioError` for a missing, corrupt or
    mismatched golden.
    """
    from .runtime.loop import run

    if golden_path:
        path = Path(golden_path)
    else:  # --update writes only the local file, never into the installed package
        path = default_golden_path(scenario.name) if update else find_golden(scenario.name)
    want: GoldenRun | None = None
    if not update:  # validate the golden before paying for the run
        name, tol, runs = read_golden(path)
        if name != scenario.name:
            raise _fail(path, f"is the golden of scenario {name!r}, not {scenario.name!r}")
        want = find_run(runs, scenario.seed)
        if want is None:
            seeds = ", ".join(str(r.seed) for r in runs) or "none"
            raise _fail(path, f"has no entry for seed {scenario.seed} (seeds: {seeds}); "
                              "add one with --update")
        if want.steps is not None and want.steps != scenario.steps:
            raise _fail(path, f"the entry for seed {scenario.seed} was recorded with steps = "
                              f"{want.steps}, this run has steps = {scenario.steps}")
    else:  # the file to rewrite must be writable and, if it exists, this scenario's
        from .storage import check_target

        check_target(path, "--golden")
        if path.exists():
            name, _, _ = read_golden(path)
            if name != scenario.name:
                raise _fail(path, f"is the golden of scenario {name!r}, not {scenario.name!r}")
    got = golden_run_from_summary(run(scenario).summary, overrides)
    if update or want is None:
        update_golden(path, scenario.name, got)
        return CheckOutcome(scenario.name, scenario.seed, path, [], updated=True)
    try:
        rows = compare(want, got, tol)
    except ScenarioError as err:  # a golden of another shape: name the file
        raise _fail(path, str(err)) from None
    return CheckOutcome(scenario.name, scenario.seed, path, rows)


def update_golden(path: str | Path, scenario: str, got: GoldenRun) -> None:
    """Add or replace the run's entry, keeping the file's tolerances and other runs."""
    from .storage import Outputs

    path = Path(path)
    tol = Tolerance()
    runs: list[GoldenRun] = []
    if path.exists():
        name, tol, runs = read_golden(path)
        if name != scenario:
            raise _fail(path, f"is the golden of scenario {name!r}, not {scenario!r}")
    runs = [r for r in runs if r.seed != got.seed]
    runs.append(got)
    runs.sort(key=lambda r: r.seed)
    data = {"format": FORMAT, "scenario": scenario, "tolerance": asdict(tol),
            "runs": [_run_dict(r) for r in runs]}
    text = _dumps(data) + "\n"
    with Outputs() as outputs:
        outputs.write_text(path, text)


def _run_dict(run: GoldenRun) -> dict[str, Any]:
    d = asdict(run)
    d["set"] = list(run.set)
    return d


def _dumps(data: dict[str, Any]) -> str:
    """JSON with one pose per line: readable, and a moved pose is a one-line diff."""
    from .storage import dumps_strict

    text = dumps_strict(data, "golden", indent=2)
    # Collapse innermost [x, y, angle] lists onto one line.
    return re.sub(r"\[\s+([-\d.eE+]+),\s+([-\d.eE+]+),\s+([-\d.eE+]+)\s+\]",
                  r"[\1, \2, \3]", text)
