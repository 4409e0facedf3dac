"""The package layout and its import boundaries (issue 9): what pyproject ships, which
engines a scenario may name, and what loading a scenario or the package imports."""

from __future__ import annotations

import ast
import dataclasses
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from assembly_sim import Scenario, ScenarioError, loads
from assembly_sim.core.registry import ENGINES, HARDWARE_ENGINE

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "assembly_sim"

#: Plant code and the heavy dependencies only a run may need (package prefixes).
PLANTS = ("assembly_sim.physics", "assembly_sim.hardware", "assembly_sim.kinematic.continuous",
          "pymunk", "scipy", "serial")
#: What ``import assembly_sim`` must leave alone.
HEAVY = ("matplotlib", "pymunk", "serial", "dask", "scipy", "tqdm")


def _imported(code: str, prefixes: tuple[str, ...]) -> dict:
    """Run ``code`` in a fresh interpreter; its JSON result plus the loaded ``prefixes``."""
    probe = (
        f"import json, sys\n{code}\n"
        f"prefixes = {prefixes!r}\n"
        "loaded = sorted(m for m in sys.modules\n"
        "                if any(m == p or m.startswith(p + '.') for p in prefixes))\n"
        "print(json.dumps({'result': result, 'loaded': loaded}))\n"
    )
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.splitlines()[-1])


def test_pyproject_lists_every_package_and_the_mapped_data():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]
    listed = config["setuptools"]["packages"]
    on_disk = {
        ".".join(init.parent.relative_to(ROOT).parts)
        for init in PACKAGE.rglob("__init__.py")
        if "__pycache__" not in init.parts
    }
    mapped = set(config["setuptools"]["package-dir"])
    assert mapped == {"assembly_sim.data.scenarios", "assembly_sim.data.goldens"}
    assert len(listed) == len(set(listed)), "a package is listed twice"
    assert set(listed) == on_disk | mapped


def test_scenario_engine_choices_are_the_registry():
    field = {f.name: f for f in dataclasses.fields(Scenario)}["engine"]
    assert set(field.metadata["choices"]) == set(ENGINES)
    with pytest.raises(ScenarioError) as info:
        loads('name = "x"\nengine = "no-such-engine"')
    message = str(info.value)
    assert "engine = 'no-such-engine' is not allowed" in message
    assert all(repr(name) in message for name in ENGINES)


def test_loading_every_bundled_scenario_imports_no_plant():
    got = _imported(
        "import assembly_sim\n"
        "from assembly_sim.config.bundled import bundled_names\n"
        "result = {name: assembly_sim.load(name).engine for name, _ in bundled_names()}",
        PLANTS,
    )
    engines = got["result"]
    assert "assembly_hexagon" in engines and "segbot_box" in engines
    # Every engine's own scenario check ran (one bundled scenario per engine at least).
    assert set(engines.values()) == set(ENGINES)
    assert got["loaded"] == []


def test_import_assembly_sim_stays_light():
    got = _imported("import assembly_sim\nresult = assembly_sim.__version__", HEAVY)
    assert got["result"]
    assert got["loaded"] == []


def test_type_ignores_stay_few():
    """mypy runs clean in CI; silencing it must stay the exception (fewer than 15)."""
    package = Path(__file__).resolve().parents[1] / "assembly_sim"
    count = sum(path.read_text(encoding="utf-8").count("type: ignore")
                for path in package.rglob("*.py"))
    assert count < 15, f"{count} 'type: ignore' comments in the package"


#: Modules that still compare ``.engine`` with an engine's name, each to move to the
#: registry by whoever owns it (the list may only shrink).
_ENGINE_NAMED_IN = {"assembly_sim/config/validation.py", "assembly_sim/plan_command.py",
                    "assembly_sim/kinematic/fast/eligibility.py"}


def _engine_name_comparisons(path: Path) -> list[int]:
    """Lines of ``path`` comparing an ``.engine`` attribute with a registered engine name."""
    lines = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Compare):
            sides = [node.left, *node.comparators]
            if (any(isinstance(s, ast.Attribute) and s.attr == "engine" for s in sides)
                    and any(isinstance(s, ast.Constant) and s.value in ENGINES for s in sides)):
                lines.append(node.lineno)
    return lines


def test_engines_are_named_by_the_registry_not_compared_with_literals():
    """Which engine a command or check is for comes from ``core.registry``
    (``hw_command`` reads ``HARDWARE_ENGINE``), so an engine's name is spelled once."""
    found = {}
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(ROOT).as_posix()
        if rel != "assembly_sim/core/registry.py" and (lines := _engine_name_comparisons(path)):
            found[rel] = lines
    assert set(found) <= _ENGINE_NAMED_IN, found
    assert ENGINES[HARDWARE_ENGINE].entry.startswith("assembly_sim.hardware.")
