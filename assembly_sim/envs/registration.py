"""The environment ids and their registration with Gymnasium (idempotent)."""

from __future__ import annotations

import gymnasium as gym

__all__ = ["ENV_IDS", "register_envs"]

#: id -> (entry point, vector entry point or None)
ENV_IDS: dict[str, tuple[str, str | None]] = {
    "assembly_sim/Ensemble-v0": ("assembly_sim.envs.kinematic:EnsembleEnv",
                                 "assembly_sim.envs.vector:EnsembleVectorEnv"),
    "assembly_sim/Hexagon-v0": ("assembly_sim.envs.physics:HexagonEnv", None),
}


def register_envs() -> None:
    """Register every id in :data:`ENV_IDS` that is not registered yet.

    Episodes end through the environments' own truncation (the scenario's ``steps``),
    so no ``TimeLimit`` wrapper is added.
    """
    for env_id, (entry, vector_entry) in ENV_IDS.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry, vector_entry_point=vector_entry,
                         max_episode_steps=None, disable_env_checker=False)
