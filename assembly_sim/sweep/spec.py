"""What a sweep runs: a scenario, fixed overrides, grid axes and seeds; the sweep file.

A sweep file (``--sweep FILE.toml``) holds the same as the command line, so a study can
be committed and re-run::

    scenario = "thesis/robotics_to_illinois"   # a bundled name, or a path (relative
                                               # to this file, else to the working dir)
    description = "Fig. 3.6: noise on all four alphas"
    seeds = 5            # or "10-19"; default: the scenario's own seed
    keep_runs = true     # optional: each run's summary.json/history.npz under DIR/runs/

    [set]                # fixed overrides, dotted names as --set
    steps = 10000

    [grid]               # one axis per key: a TOML array of values, or a --grid spec
    "noise.alpha1,noise.alpha2,noise.alpha3,noise.alpha4" = [1.0, 0.1, 0.01, 0.0]
    "physics.impulse_noise" = "linspace(0, 0.3, 7)"

The rows are the Cartesian product of the axes (the first axis varies slowest) times
the seeds (fastest). The seed is the scenario's own ``seed`` key, so every grid point
sees the same random streams. A row's run is exactly ``assembly-sim run SCENARIO
--seed S --set K=V ...`` with the row's values (:meth:`Sweep.command_for`).
"""

from __future__ import annotations

import dataclasses
import difflib
import itertools
import math
import shlex
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import Scenario, ScenarioError
from ..config.bundled import read_scenario_text
from ..config.limits import MAX_SWEEP_RUNS
from ..config.scenario import key_type, toml_loads
from ..config.schema import value_type_of
from .grid import (
    Axis,
    axis_from_list,
    axis_from_spec,
    cell_text,
    parse_assignment,
    parse_axis,
    parse_seeds,
    toml_text,
    typed_value,
)

__all__ = ["Row", "Sweep", "build_sweep", "read_sweep_file"]

Pairs = tuple[tuple[str, Any], ...]
_FILE_KEYS = {"scenario", "description", "seeds", "keep_runs", "set", "grid"}


@dataclass(frozen=True)
class Row:
    """One run of the sweep: its position ``index``, the grid ``point`` and the ``seed``."""

    index: int
    point: Pairs
    seed: int


@dataclass(frozen=True)
class Sweep:
    """A sweep's definition: everything that decides its rows' results.

    ``text`` is the scenario file's TOML text: runs are built from it, not from the path,
    so workers on other machines need no shared files and a resumed sweep can tell
    whether the scenario changed.
    """

    scenario: str
    source: str
    text: str
    sets: Pairs
    axes: tuple[Axis, ...]
    seeds: tuple[int, ...]
    description: str = ""

    @property
    def keys(self) -> tuple[str, ...]:
        """Every grid key, in axis order (tied keys side by side)."""
        return tuple(k for axis in self.axes for k in axis.keys)

    def points(self) -> list[Pairs]:
        """Every grid point as (key, value) pairs; one point (no pairs) without a grid."""
        combos = itertools.product(*(range(len(a.values)) for a in self.axes))
        return [tuple((k, axis.values[i]) for axis, i in zip(self.axes, combo, strict=True)
                      for k in axis.keys) for combo in combos]

    def rows(self) -> list[Row]:
        """All rows: points x seeds, seeds innermost; ``index`` is the position."""
        return [Row(i, point, seed) for i, (point, seed) in
                enumerate(itertools.product(self.points(), self.seeds))]

    def overrides(self, row: Row) -> Pairs:
        """The typed overrides of ``row``'s run: fixed sets, grid values, then the seed."""
        return self.sets + row.point + (("seed", row.seed),)

    def command_for(self, row: Row) -> str:
        """The ``assembly-sim run`` command that reproduces ``row`` bit for bit."""
        parts = ["assembly-sim", "run", self.scenario, "--seed", str(row.seed)]
        for key, value in self.sets + row.point:
            parts += ["--set", f"{key}={cell_text(value)}"]
        return shlex.join(parts) + " --out DIR"

    def identity(self) -> dict[str, Any]:
        """The part of the definition a resumed sweep must match."""
        d = self.definition()
        return {k: d[k] for k in ("scenario_text", "set", "grid", "seeds")}

    def definition(self) -> dict[str, Any]:
        """JSON-ready: what sweep.json records and ``--resume`` reads back."""
        return {
            "scenario": self.scenario,
            "source": self.source,
            "description": self.description,
            "set": {k: toml_text(v) for k, v in self.sets},
            "grid": [a.as_dict() for a in self.axes],
            "seeds": list(self.seeds),
            "runs": len(self.points()) * len(self.seeds),
            "scenario_text": self.text,
        }

    @classmethod
    def from_definition(cls, d: dict[str, Any]) -> Sweep:
        """The sweep a sweep.json ``definition`` describes."""
        try:
            sets = tuple((k, typed_value(k, key_type(k, "set"), v, f"set {k}"))
                         for k, v in d["set"].items())
            for axis in d["grid"]:
                for key in axis["keys"]:
                    key_type(key, "sweep.json: grid")  # a schema key (a string)
            sweep = cls(d["scenario"], d["source"], d["scenario_text"], sets,
                        tuple(Axis.from_dict(a) for a in d["grid"]),
                        tuple(int(s) for s in d["seeds"]), d.get("description", ""))
        except (KeyError, TypeError, AttributeError, ValueError, OverflowError) as err:
            raise ScenarioError(f"sweep.json: the definition is incomplete ({err})") from None
        check_size(sweep.axes, len(sweep.seeds), "sweep.json")
        return sweep


def check_size(axes: Sequence[Axis], seeds: int, where: str) -> None:
    """Refuse more than :data:`MAX_SWEEP_RUNS` runs, before any row is planned."""
    points = math.prod(len(a.values) for a in axes)
    if points * seeds > MAX_SWEEP_RUNS:
        raise ScenarioError(f"{where}: {points * seeds} runs ({points} grid points x {seeds} "
                            f"seeds), more than the limit of {MAX_SWEEP_RUNS} runs of one sweep")


def _is_section(key: str) -> bool:
    try:
        hint = value_type_of(Scenario, key)
    except KeyError:
        return False
    return dataclasses.is_dataclass(hint)


def _flatten(table: dict[str, Any], prefix: str = "", grid: bool = False) -> dict[str, Any]:
    """TOML's nested tables (``noise.alpha1 = ...`` under ``[set]``) as dotted keys."""
    flat: dict[str, Any] = {}
    for key, value in table.items():
        full = f"{prefix}.{key}" if prefix else key
        if isinstance(value, dict) and (grid or _is_section(full)):
            flat.update(_flatten(value, full, grid))
        else:
            flat[full] = value
    return flat


@dataclass(frozen=True)
class SweepFile:
    """A parsed sweep file, before the command line's additions."""

    path: Path
    folder: Path | None  # where a relative scenario path is looked up (None: bundled)
    scenario: str | None
    description: str
    seeds: tuple[int, ...] | None
    keep_runs: bool
    sets: Pairs
    axes: tuple[Axis, ...]


def _bundled_sweep(name: str):
    """The bundled sweep file ``fig3_6`` / ``sweeps/fig3_6`` (package data), or None."""
    from importlib import resources

    stem = name.removesuffix(".toml").removeprefix("sweeps/")
    try:
        node = resources.files("assembly_sim.data.scenarios").joinpath("sweeps", stem + ".toml")
        return node if node.is_file() else None
    except (FileNotFoundError, ModuleNotFoundError, NotADirectoryError):
        return None


def read_sweep_file(source: str | Path) -> SweepFile:
    """Parse a sweep file, by path or bundled name (``fig3_6``); one-line errors name it."""
    path = Path(source)
    folder: Path | None = path.parent
    try:
        if not path.is_file() and (bundled := _bundled_sweep(str(source))) is not None:
            text, path, folder = bundled.read_text(encoding="utf-8"), Path(str(source)), None
        else:
            text = path.read_text(encoding="utf-8")
        table = toml_loads(text)
    except FileNotFoundError:
        raise ScenarioError(f"--sweep {path}: no such sweep file or bundled sweep (see "
                            "scenarios/sweeps/)") from None
    except (OSError, UnicodeDecodeError) as err:
        raise ScenarioError(f"--sweep {path}: cannot read it ({err})") from None
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(f"{path}: not valid TOML: {err}") from None
    except RecursionError:  # tomllib recurses once per level of [ and {
        raise ScenarioError(f"{path}: not valid TOML: arrays or tables nested too deeply") \
            from None
    unknown = sorted(set(table) - _FILE_KEYS)
    if unknown:
        close = difflib.get_close_matches(unknown[0], sorted(_FILE_KEYS), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ScenarioError(f"{path}: unknown key {unknown[0]!r}{hint} (allowed: "
                            f"{', '.join(sorted(_FILE_KEYS))})")
    scenario = table.get("scenario")
    if scenario is not None and not isinstance(scenario, str):
        raise ScenarioError(f"{path}: scenario must be a string (a bundled name or a path)")
    seeds = table.get("seeds")
    if seeds is not None and (isinstance(seeds, bool) or not isinstance(seeds, (int, str))):
        raise ScenarioError(f'{path}: seeds must be N or "A-B"')
    keep = table.get("keep_runs", False)
    if not isinstance(keep, bool):
        raise ScenarioError(f"{path}: keep_runs must be true or false")
    for section in ("set", "grid"):
        if not isinstance(table.get(section, {}), dict):
            raise ScenarioError(f"{path}: [{section}] must be a table")
    sets = []
    for key, value in _flatten(table.get("set", {})).items():
        where = f"{path}: [set] {key}"
        hint = key_type(key, where)
        sets.append((key, typed_value(key, hint, toml_text(value), where)))
    axes = []
    for label, value in _flatten(table.get("grid", {}), grid=True).items():
        keys, _ = parse_assignment(f"{label}=x", f"{path}: [grid]")
        if isinstance(value, str):
            axes.append(axis_from_spec(keys, value))
        elif isinstance(value, list):
            axes.append(axis_from_list(keys, value, f"{path}: [grid] {label}"))
        else:
            raise ScenarioError(f"{path}: [grid] {label} must be a list of values or a spec "
                                'string such as "linspace(0, 1, 5)"')
    return SweepFile(path, folder, scenario, str(table.get("description", "")),
                     None if seeds is None else parse_seeds(seeds), keep, tuple(sets),
                     tuple(axes))


def _scenario_text(name: str, folder: Path | None) -> tuple[str, str]:
    """The scenario's TOML text and source: next to the sweep file, else as given (a path
    or a bundled name)."""
    if folder is not None:
        beside = folder / name
        if beside.is_file():
            return read_scenario_text(beside)
    return read_scenario_text(name)


def parse_sets(assignments: Sequence[str]) -> Pairs:
    """``--set KEY=VALUE`` strings as typed (key, value) pairs."""
    pairs = []
    for text in assignments:
        (key, *more), value_text = parse_assignment(text, "--set")
        if more:
            raise ScenarioError(f"--set {text!r}: one key per --set")
        pairs.append((key, typed_value(key, key_type(key, "--set"), value_text,
                                       f"--set {text}")))
    return tuple(pairs)


def _merge(first: Pairs, later: Pairs) -> Pairs:
    merged = dict(first)
    merged.update(later)  # the command line wins over the file
    return tuple(merged.items())


def build_sweep(
    scenario: str | None = None,
    grid: Sequence[str] = (),
    seeds: str | None = None,
    sets: Sequence[str] = (),
    sweep_file: str | Path | None = None,
) -> tuple[Sweep, bool]:
    """The sweep the command line asks for, checked; and whether the file says keep_runs.

    Every axis value is applied to the scenario once here, so a value of the wrong type
    or out of range fails now with one line, not as a failed row later.
    """
    from .execute import load_scenario

    file = read_sweep_file(sweep_file) if sweep_file is not None else None
    name = scenario or (file.scenario if file else None)
    if not name:
        raise ScenarioError("sweep: give a SCENARIO, or a --sweep file with scenario = ...")
    text, source = _scenario_text(name, file.folder if file else None)
    fixed = _merge(file.sets if file else (), parse_sets(sets))
    axes = (file.axes if file else ()) + tuple(parse_axis(g) for g in grid)
    grid_keys = [k for a in axes for k in a.keys]
    for key in grid_keys + [k for k, _ in fixed]:
        if key == "seed":
            raise ScenarioError("sweep: the seed is set by --seeds (N or A-B), not by "
                                "--grid or --set")
    repeated = {k for k in grid_keys if grid_keys.count(k) > 1}
    if repeated:
        raise ScenarioError(f"--grid: {sorted(repeated)[0]} is on more than one axis")
    both = sorted(set(grid_keys) & {k for k, _ in fixed})
    if both:
        raise ScenarioError(f"sweep: {both[0]} is both fixed (--set) and on a --grid axis")
    chosen = parse_seeds(seeds) if seeds is not None else (file.seeds if file else None)
    check_size(axes, len(chosen) if chosen else 1, "sweep")  # before each value is loaded
    if file is not None and file.sets:  # a [set] value that fails names the sweep file
        load_scenario(text, f"{file.path}: [set] on {source}", file.sets)
    base = load_scenario(text, source, fixed)
    for axis in axes:
        for value in axis.values:
            where = f"--grid {axis.label}={cell_text(value)}"
            load_scenario(text, where, fixed + tuple((k, value) for k in axis.keys))
    sweep = Sweep(name, source, text, fixed, axes, chosen or (base.seed,),
                  file.description if file else "")
    return sweep, bool(file and file.keep_runs)

