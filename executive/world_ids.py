"""The SDK's world ids for `StartOperationRequest.scene_id` (wire contract §5.8).

Belief and simulation are one world in the simulated cell, so `INIT_WORLD` reloads the scene
the world was loaded from and `WORLD` keeps the world exactly as it is. No scene may take either
name. Kept apart from `executive.world` so that checking them loads no Drake.
"""

from __future__ import annotations

from typing import Final

INIT_WORLD: Final = "init_world"
WORLD: Final = "world"
WORLD_IDS: Final = frozenset({INIT_WORLD, WORLD})
