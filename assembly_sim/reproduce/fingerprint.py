"""What a reproduction report was made from, so a stale committed report can be told.

The report's numbers follow from the package (its version), the scenarios the experiments
load and the experiments themselves (keys, overrides, seeds). :func:`fingerprint` records
all three: every scenario resolved as the package reads it (every key, defaults included,
so a changed default counts as much as a changed file), hashed per scenario, and the
experiment list hashed as a whole. Resolving each scenario once, without the overrides,
keeps this cheap (a dozen loads); the overrides are in the experiment hash, and a
scenario plus its overrides determine the scenario a row runs. Code changes that leave
version and scenarios alone are not seen here: the goldens (``assembly-sim check``) are
what catch those.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any

from ..core.version import __version__
from .experiments import Experiment

__all__ = ["fingerprint", "fingerprint_changes"]


def _digest(value: Any) -> str:
    text = json.dumps(value, sort_keys=True, separators=(",", ":"), default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def fingerprint(exps: list[Experiment]) -> dict[str, Any]:
    """The package version, a hash of each scenario ``exps`` load, and of ``exps`` itself.

    A scenario that cannot be read gets the one-line reason instead of a hash (its rows
    fail the same way in the report).
    """
    from ..config.bundled import read_scenario_text
    from ..config.scenario import scenario_table
    from ..sweep.execute import load_scenario

    scenarios: dict[str, str] = {}
    for name in sorted({e.scenario for e in exps}):
        try:
            text, source = read_scenario_text(name)
            table = scenario_table(load_scenario(text, source, ()), json_safe=True)
        except Exception as err:  # recorded, not raised: the report shows the failed rows
            scenarios[name] = f"unreadable: {type(err).__name__}"
            continue
        scenarios[name] = _digest(table)
    listed = [[e.key, e.scenario, dict(e.overrides), e.seed, e.keep] for e in exps]
    return {"assembly_sim": __version__, "scenarios": scenarios,
            "experiments": _digest(listed)}


def fingerprint_changes(recorded: dict[str, Any] | None, current: dict[str, Any]) -> list[str]:
    """What differs between a report's ``recorded`` fingerprint and ``current``, in words.

    Empty when they agree. A report without a fingerprint (older than this check) differs.
    """
    if not recorded:
        return ["the report records no fingerprint (made before reproduce wrote one)"]
    changes = []
    if recorded.get("assembly_sim") != current["assembly_sim"]:
        changes.append(f"assembly_sim {recorded.get('assembly_sim')} -> "
                       f"{current['assembly_sim']}")
    old, new = recorded.get("scenarios", {}), current["scenarios"]
    for name in sorted(set(old) | set(new)):
        if name not in old:
            changes.append(f"scenario {name} is new")
        elif name not in new:
            changes.append(f"scenario {name} is no longer run")
        elif old[name] != new[name]:
            changes.append(f"scenario {name} changed")
    if recorded.get("experiments") != current["experiments"]:
        changes.append("the experiment list (keys, overrides, seeds) changed")
    return changes
