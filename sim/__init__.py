"""The simulated cell (Drake): scenes, the world, motions, grasps, snapshots (no trees)."""

__all__ = [
    "driver",
    "errors",
    "grasping",
    "models",
    "planning",
    "scene",
    "snapshot",
    "state",
    "station",
    "trajectory",
    "view",
    "world",
]
