"""Collection for the whole repository: ``python -m pytest`` runs tests/ and the doctests
of every module in assembly_sim/ (``testpaths`` and ``--doctest-modules`` in pyproject).

A module that needs an optional dependency which is not installed (e.g. the Gymnasium
environments without the ``gym`` extra) is left out of doctest collection, so a minimal
install still collects everything else; its tests skip on their own.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

#: package folders (relative to this file) -> the optional module they import at the top
OPTIONAL = {
    "assembly_sim/envs": "gymnasium",
}


def _missing(module: str) -> bool:
    return importlib.util.find_spec(module) is None


collect_ignore = [
    str(Path(__file__).parent / folder) for folder, module in OPTIONAL.items() if _missing(module)
]
