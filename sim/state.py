"""A world's whole state as plain data: what `World.state()` gives and `World.set_state()` takes,
and what `sim.snapshot` turns into an `executive.v1.WorldSnapshot` and back.

Every number is kept as it is in the plant (free-body quaternions raw, not renormalised), so
setting a state reproduces the world bit for bit.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from sim.grasping import Grasp
from sim.station import Mode
from sim.trajectory import JointPath


@dataclasses.dataclass(frozen=True)
class ObjectState:
    """A free body: position, orientation (w x y z as the plant holds it) and velocities."""

    name: str
    position: np.ndarray  # (3,)
    orientation: np.ndarray  # (4,) w x y z
    angular_velocity: np.ndarray  # (3,)
    linear_velocity: np.ndarray  # (3,)


@dataclasses.dataclass(frozen=True)
class CellState:
    """The cell at one tick: the clock, the robot's joints, the objects, the commands in force
    and the grasp."""

    scene: str
    mode: Mode
    tick: int
    tick_seconds: float
    arm_positions: np.ndarray
    arm_velocities: np.ndarray
    finger_positions: np.ndarray
    finger_velocities: np.ndarray
    objects: tuple[ObjectState, ...]
    arm_command: JointPath
    gripper_command: JointPath
    grasp: Grasp | None
