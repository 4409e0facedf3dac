"""The pymunk assembly world (engine ``"physics"``): disc robots push diamonds into a hexagon.

Importing this package imports pymunk and numpy only (never matplotlib).
"""

from .assembly import AssemblyScore, assembly_score
from .plant import PhysicsPlant, translate_impulse, turn_impulse
from .world import AssemblyLayout, AssemblyWorld, PhysicsParams, thesis_eps

__all__ = [
    "AssemblyLayout",
    "AssemblyScore",
    "AssemblyWorld",
    "PhysicsParams",
    "PhysicsPlant",
    "assembly_score",
    "thesis_eps",
    "translate_impulse",
    "turn_impulse",
]
