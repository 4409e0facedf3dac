"""What the tools that time ``python -m assembly_sim`` processes share.

``tools/bench_physics_vs_box2d.py`` and ``tools/docs_numbers.py`` (``process_seconds``)
import it with ``tools/`` on ``sys.path``.
"""

from __future__ import annotations

import os
from pathlib import Path

#: the checkout these tools belong to
ROOT = Path(__file__).resolve().parent.parent


def checkout_env(pycache: str | None = None) -> dict[str, str]:
    """The environment for a timed subprocess: it imports this checkout's assembly_sim,
    whatever is installed and whatever its working directory.

    With ``pycache`` (a temporary prefix, so the work tree gets no ``__pycache__``) it
    caches its bytecode there, as an installed package has its ``.pyc`` (pip compiles
    them at install time). Without it an environment with ``PYTHONDONTWRITEBYTECODE``
    recompiles every project module whose ``.pyc`` is missing or stale in every timed run
    (~50 ms of a 0.7 s process, depending on which files changed last), while numpy,
    pymunk and Box2D load from their installed caches: a cost of the checkout, not of the
    code. The first run fills the cache; time the ones after it.
    """
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    if pycache is not None:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = pycache
    return env
