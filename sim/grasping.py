"""Grasp geometry of the parallel gripper and the cubes: what lies between the fingers, where
the grasp frame goes to pick a cube and to put a held one down."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from sim.models.generate import FINGER_LENGTH, FINGER_TRAVEL, GRASP_Z, PALM_HEIGHT
from sim.planning import top_down

FINGER_HALF_WIDTH = 0.01
FINGER_Z = (PALM_HEIGHT - GRASP_Z, PALM_HEIGHT + FINGER_LENGTH - GRASP_Z)  # in the grasp frame


@dataclasses.dataclass(frozen=True)
class Grasp:
    """What the gripper holds, and where the object sat in the grasp frame when grasped."""

    name: str
    X_GO: RigidTransform


def cube_between_fingers(X_GO: RigidTransform, size: float) -> tuple[float, float] | None:
    """For a cube of edge `size` at `X_GO` in the grasp frame: (its distance to the grasp frame,
    its half extent along the finger axis) if it lies between the open fingers, else None."""
    p = X_GO.translation()
    extent = size / 2 * np.abs(X_GO.rotation().matrix()).sum(axis=1)  # along the G axes
    overlaps_x = abs(p[0]) < extent[0] + FINGER_HALF_WIDTH - 0.005
    overlaps_z = p[2] - extent[2] < FINGER_Z[1] - 0.005 and p[2] + extent[2] > FINGER_Z[0]
    inside_y = abs(p[1]) + extent[1] < FINGER_TRAVEL
    if overlaps_x and overlaps_z and inside_y:
        return float(np.linalg.norm(p)), float(extent[1])
    return None


def grasp_pose_for(obj_pose: RigidTransform, size: float) -> RigidTransform:
    """Where the grasp frame goes to pick a cube lying at `obj_pose`: straight down over its
    centre, fingers square to its faces, high enough that the fingertips clear the table."""
    yaw = RollPitchYaw(obj_pose.rotation()).yaw_angle()
    yaw = math.remainder(yaw, math.pi / 2)  # a cube looks the same every quarter turn
    p = obj_pose.translation().copy()
    bottom = p[2] - size / 2
    p[2] = max(p[2], bottom + FINGER_Z[1] + 0.005)
    return RigidTransform(top_down(yaw), p)


def place_poses_for(
    grasp: Grasp, position: np.ndarray, yaw: float, size: float
) -> list[RigidTransform]:
    """Grasp-frame poses (pointing down; the second turned by pi) that put the held cube with
    its bottom centre at `position` and turned by `yaw`, given where it sits in the grasp."""
    R_GO = grasp.X_GO.rotation().matrix()
    turn_in_gripper = -math.atan2(R_GO[1, 0], R_GO[0, 0])  # R_GO = Rz(-turn) Rx(pi)
    p_WO = np.asarray(position, dtype=float) + np.array([0.0, 0.0, size / 2])
    poses = []
    for flip in (0.0, math.pi):
        R_WG = top_down(yaw - turn_in_gripper + flip)
        poses.append(RigidTransform(R_WG, p_WO - R_WG.multiply(grasp.X_GO.translation())))
    return poses


def squared(X_GO: RigidTransform) -> RigidTransform:
    """X_GO with the cube centred between the fingers and its faces square to them."""
    R = RotationMatrix(X_GO.rotation())
    # The cube's z axis is (anti)parallel to the grasp z axis; snap its turn about it.
    yaw = math.atan2(R.matrix()[1, 0], R.matrix()[0, 0])
    snapped = round(yaw / (math.pi / 2)) * (math.pi / 2)
    R_new = RotationMatrix.MakeZRotation(snapped) @ RotationMatrix.MakeXRotation(math.pi)
    p = X_GO.translation().copy()
    p[1] = 0.0
    return RigidTransform(R_new, p)
