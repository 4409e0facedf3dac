"""pytest plugin: golden final-pose checks in any test suite.

Installed with the package (entry point ``pytest11``), so a user's tests can write::

    def test_hexagon(assert_final_poses):
        assert_final_poses("scenarios/assembly_hexagon.toml", "tests/goldens/hexagon.json")

and refresh every golden with ``pytest --update-goldens``. A failure prints the same table
as ``assembly-sim check``.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("assembly_sim")
    group.addoption("--update-goldens", action="store_true", default=False,
                    help="rewrite assembly_sim golden final poses instead of comparing")


def _load(scenario: str | Path, seed: int | None, overrides: tuple[str, ...]):
    from assembly_sim.config.scenario import load, with_changes

    loaded = load(scenario, overrides)
    return loaded if seed is None else with_changes(loaded, seed=seed)


@pytest.fixture
def final_poses() -> Callable[..., dict[str, Any]]:
    """``final_poses(scenario, seed=None, overrides=())`` -> the run's final poses.

    Returns a dict with ``parts`` and ``robots`` ([[x, y, angle], ...]) and ``assembly``.
    """
    from assembly_sim.golden import golden_run_from_summary
    from assembly_sim.runtime.loop import run

    def poses(scenario: str | Path, seed: int | None = None,
              overrides: tuple[str, ...] = ()) -> dict[str, Any]:
        summary = run(_load(scenario, seed, tuple(overrides))).summary
        got = golden_run_from_summary(summary, tuple(overrides))
        return {"parts": got.parts, "robots": got.robots, "assembly": got.assembly}

    return poses


@pytest.fixture
def assert_final_poses(request: pytest.FixtureRequest) -> Callable[..., None]:
    """``assert_final_poses(scenario, golden, seed=None, overrides=())``.

    Fails the test with the table of moved quantities; with ``--update-goldens`` rewrites
    the golden entry instead (keeping its tolerances) and passes.
    """
    from assembly_sim.core.errors import ScenarioError
    from assembly_sim.golden import check

    update = bool(request.config.getoption("--update-goldens"))

    def assert_poses(scenario: str | Path, golden: str | Path, seed: int | None = None,
                     overrides: tuple[str, ...] = ()) -> None:
        try:
            outcome = check(_load(scenario, seed, tuple(overrides)), golden, tuple(overrides),
                            update=update)
        except ScenarioError as err:
            pytest.fail(str(err), pytrace=False)
        if not outcome.passed:
            pytest.fail(outcome.report(), pytrace=False)

    return assert_poses
