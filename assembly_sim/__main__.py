"""``python -m assembly_sim`` is ``assembly-sim``."""

import sys

from .cli import main

sys.exit(main())
