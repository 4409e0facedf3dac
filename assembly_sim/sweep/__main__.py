"""``python -m assembly_sim.sweep ...``: the same as ``assembly-sim sweep ...``."""

import sys

from .command import main

sys.exit(main())
