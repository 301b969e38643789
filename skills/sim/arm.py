"""Arm skills: move the gripper to a pose, move the joints."""

from __future__ import annotations

import numpy as np
from executive_pb.executive.v1 import sim_pb2
from google.protobuf.message import Message
from pydrake.math import RigidTransform

from sim.planning import top_down
from sim.snapshot import pose_from_proto
from sim.world import DEFAULT_JOINT_SPEED, DEFAULT_SPEED, World
from skills.sim.common import Driver, SimSkill, move_result


def target_pose(pose: sim_pb2.Pose) -> RigidTransform:
    """The gripper pose a parameter asks for; no orientation means pointing straight down."""
    o = pose.orientation
    if (o.w, o.x, o.y, o.z) == (0.0, 0.0, 0.0, 0.0):
        p = pose.position
        return RigidTransform(top_down(0.0), [p.x, p.y, p.z])
    return pose_from_proto(pose)


class MoveToPoseSkill(SimSkill):
    id = "sim.move_to_pose"
    description = (
        "Moves the gripper on a straight line to a pose in the world frame, optionally through "
        "an approach point `approach_offset` back along its approach axis."
    )
    parameter_type = sim_pb2.MoveToPoseParams
    return_type = sim_pb2.MoveResult

    async def run(self, world: World, parameters: Message | None, drive: Driver) -> Message:
        assert isinstance(parameters, sim_pb2.MoveToPoseParams)
        start = world.tick
        goal = target_pose(parameters.target)
        speed = parameters.speed or DEFAULT_SPEED
        if parameters.approach_offset > 0:
            approach_axis = goal.rotation().matrix()[:, 2]
            approach = RigidTransform(
                goal.rotation(), goal.translation() - parameters.approach_offset * approach_axis
            )
            await drive(world.begin_plan(await drive.plan(approach), speed), watch_grasp=True)
        await drive(world.begin_plan(await drive.plan(goal), speed), watch_grasp=True)
        return move_result(world, start)


class MoveJointsSkill(SimSkill):
    id = "sim.move_joints"
    description = "Moves the 7 arm joints to the given positions (a joint-space spline)."
    parameter_type = sim_pb2.MoveJointsParams
    return_type = sim_pb2.MoveResult

    async def run(self, world: World, parameters: Message | None, drive: Driver) -> Message:
        assert isinstance(parameters, sim_pb2.MoveJointsParams)
        start = world.tick
        speed = parameters.speed or DEFAULT_JOINT_SPEED
        motion = world.begin_joints(np.array(parameters.positions, dtype=float), speed)
        await drive(motion, watch_grasp=True)
        return move_result(world, start)
