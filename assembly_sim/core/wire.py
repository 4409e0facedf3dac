"""Limits of the Segbot radio packet (thesis Appendix A.2.1), in one place.

The scenario check (what a command may ask for) and the packet codec (what a byte can
carry) both read these numbers, so they cannot disagree.
"""

from __future__ import annotations

__all__ = ["FOOT_M", "MAX_MAGNITUDE", "SCALE", "max_distance"]

#: the largest magnitude byte a packet carries
MAX_MAGNITUDE = 252
#: metres per foot
FOOT_M = 0.3048
#: packet magnitude steps per foot (F/B) or per radian (L/R)
SCALE = 100


def max_distance(unit_m: float = 1.0) -> float:
    """The largest translation a packet carries (2.52 ft), in scenario length units.

    >>> round(max_distance(), 6)
    0.768096
    """
    return MAX_MAGNITUDE / SCALE * FOOT_M / unit_m
