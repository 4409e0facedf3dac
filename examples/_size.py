"""Shared by the examples: how big to run them.

``ASSEMBLY_SIM_EXAMPLES_SMALL=1`` (the test suite sets it) shrinks every example to a
few seconds; ``--out DIR`` makes an example write its figures and tables there.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

SMALL = os.environ.get("ASSEMBLY_SIM_EXAMPLES_SMALL", "") not in ("", "0")


def size(full: int, small: int) -> int:
    """``full`` normally, ``small`` under the test suite."""
    return small if SMALL else full


def out_dir(description: str) -> Path | None:
    """Parse ``--out DIR`` (optional): where the example writes; None writes nothing."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--out", type=Path, help="write figures and tables into this folder")
    args = parser.parse_args()
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
    return args.out
