"""Scenarios and goldens that ship with the package, found by name.

The repository's top-level ``scenarios/`` and ``tests/goldens/`` folders are installed as
package data (``assembly_sim/data/...``, mapped in ``pyproject.toml``) and read through
``importlib.resources``, so bundled names work from any folder, with an editable install
or a wheel.
"""

from __future__ import annotations

import difflib
import stat
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path

from ..core.errors import ScenarioError

__all__ = [
    "MAX_SCENARIO_BYTES", "bundled_golden", "bundled_names", "bundled_scenario",
    "read_scenario_text",
]

#: A scenario file larger than this is not a scenario (and would be read whole).
MAX_SCENARIO_BYTES = 4 * 1024 * 1024
#: Folders of the scenarios tree that hold other files than runnable scenarios.
_NOT_SCENARIOS = ("sweeps",)


def _root(kind: str) -> Traversable:
    return resources.files(f"assembly_sim.data.{kind}")


def _walk(node: Traversable, prefix: str = "") -> list[tuple[str, Traversable]]:
    found = []
    for child in sorted(node.iterdir(), key=lambda c: c.name):
        if child.is_dir():
            if not prefix and child.name in _NOT_SCENARIOS:
                continue
            found += _walk(child, f"{prefix}{child.name}/")
        elif child.name.endswith(".toml"):
            found.append((prefix + child.name[: -len(".toml")], child))
    return found


def bundled_names() -> list[tuple[str, Traversable]]:
    """Every bundled scenario as ``(name, resource)``, sorted by name."""
    try:
        return _walk(_root("scenarios"))
    except (FileNotFoundError, ModuleNotFoundError, NotADirectoryError):
        return []


def bundled_scenario(name: str) -> Traversable | None:
    """The bundled scenario called ``name`` (``thesis/least_squares``), or None."""
    name = name.removesuffix(".toml")
    for candidate, resource in bundled_names():
        if candidate == name:
            return resource
    return None


def bundled_golden(name: str) -> Traversable | None:
    """The bundled golden of scenario ``name``, or None."""
    resource = _root("goldens").joinpath(f"{name}.json")
    try:
        return resource if resource.is_file() else None
    except (FileNotFoundError, ModuleNotFoundError):
        return None


def _read_file(path: Path) -> str:
    try:
        info = path.stat()
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such scenario file") from None
    except OSError as err:
        raise ScenarioError(f"{path}: cannot read: {err.strerror}") from None
    if stat.S_ISDIR(info.st_mode):
        raise ScenarioError(f"{path}: is a directory, expected a .toml scenario file")
    if not stat.S_ISREG(info.st_mode):
        raise ScenarioError(f"{path}: not a regular file (a pipe or device would block); "
                            "expected a .toml scenario file")
    if info.st_size > MAX_SCENARIO_BYTES:
        raise ScenarioError(f"{path}: {info.st_size} bytes is larger than a scenario can be "
                            f"({MAX_SCENARIO_BYTES} bytes)")
    try:
        data = path.read_bytes()
    except OSError as err:
        raise ScenarioError(f"{path}: cannot read: {err.strerror}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ScenarioError(f"{path}: not UTF-8 text (byte {err.start})") from None


def read_scenario_text(source: str | Path) -> tuple[str, str]:
    """The TOML text of a scenario file or bundled name, and how to name it in errors."""
    path = Path(source)
    if path.exists() or path.is_symlink():
        return _read_file(path), str(path)
    resource = bundled_scenario(str(source))
    if resource is not None:
        return resource.read_text(encoding="utf-8"), f"{source} (bundled)"
    names = [name for name, _ in bundled_names()]
    close = difflib.get_close_matches(str(source).removesuffix(".toml"), names, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else " (see `assembly-sim list`)"
    raise ScenarioError(f"{source}: no such scenario file or bundled scenario{hint}")
