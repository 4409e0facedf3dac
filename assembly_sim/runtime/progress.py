"""A progress bar for Python sessions: ``run(scenario, progress="auto")``.

tqdm's *auto* mode picks a notebook widget under Jupyter and a text bar elsewhere; tqdm
is imported only when a bar is made, so ``import assembly_sim`` stays light.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager

__all__ = ["step_bar"]


@contextmanager
def step_bar(total: int, desc: str, *, updates: int = 200) -> Iterator[Callable[[int], None]]:
    """A ``progress(k)`` callback that moves a ``tqdm.auto`` bar to control step k.

    The bar is redrawn at most ``updates`` times over the run (a fast run is not slowed
    by its bar) and is closed when the ``with`` block ends, however it ends.
    """
    from tqdm.auto import tqdm

    bar = tqdm(total=total, desc=desc, unit="step")
    every = max(1, total // updates)
    shown = 0

    def progress(k: int) -> None:
        nonlocal shown
        if k - shown >= every or k == total:
            bar.update(k - shown)
            shown = k

    try:
        yield progress
    finally:
        bar.close()
