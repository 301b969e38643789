"""Object skills: locate, pick (approach, descend, grasp, lift), place (transfer, lower,
release, retreat)."""

from __future__ import annotations

import numpy as np
from executive_pb.executive.v1 import sim_pb2
from google.protobuf.message import Message
from pydrake.math import RigidTransform, RollPitchYaw

from sim.errors import PlacementMissed, SimError
from sim.grasping import grasp_pose_for, place_poses_for
from sim.snapshot import pose_to_proto
from sim.world import World
from skills.sim.common import Driver, SimSkill, above

APPROACH_HEIGHT = 0.12
LIFT_HEIGHT = 0.15
TRANSFER_HEIGHT = 0.15
LOWER_CLEARANCE = 0.003  # the cube is released this far above its surface
RETREAT_HEIGHT = 0.12
PLACE_TOLERANCE = 0.02  # m: farther from the target than this, the place failed
ALREADY_PLACED = 0.01  # m: a repeated place of a cube this close to its target succeeds at once
LIFT_FIRST = 0.05  # m: a gripper lower than this under the transfer height lifts first


def locate(world: World, name: str) -> sim_pb2.LocateResult:
    X = world.object_pose(name)
    return sim_pb2.LocateResult(
        object=name,
        pose=pose_to_proto(X),
        yaw=RollPitchYaw(X.rotation()).yaw_angle(),
        size=world.object(name).size,
        held=world.holding == name,
    )


class LocateSkill(SimSkill):
    id = "sim.locate"
    description = "Returns an object's pose in the world frame (and its yaw, size, whether held)."
    parameter_type = sim_pb2.LocateParams
    return_type = sim_pb2.LocateResult

    async def run(self, world: World, parameters: Message | None, drive: Driver) -> Message:
        assert isinstance(parameters, sim_pb2.LocateParams)
        return locate(world, parameters.object)


class PickSkill(SimSkill):
    id = "sim.pick"
    description = (
        "Picks an object from above: opens, approaches, descends, grasps and lifts it. Fails "
        "when the object is unknown or out of reach, the grasp misses or the object drops."
    )
    parameter_type = sim_pb2.PickParams
    return_type = sim_pb2.PickResult

    async def run(self, world: World, parameters: Message | None, drive: Driver) -> Message:
        assert isinstance(parameters, sim_pb2.PickParams)
        name = parameters.object
        obj = world.object(name)
        lift = parameters.lift_height or LIFT_HEIGHT
        if world.holding != name:  # run again after an interruption: already holding it
            X_grasp = grasp_pose_for(world.object_pose(name), obj.size)
            approach = above(X_grasp, parameters.approach_height or APPROACH_HEIGHT)
            # An unreachable object fails before anything moves.
            world.check_reachable(X_grasp)
            await drive(world.begin_gripper(close=False))
            await drive(world.begin_plan(await drive.plan(approach)))
            await drive(world.begin_plan(await drive.plan(X_grasp)))
            await drive(world.begin_gripper(close=True))
            world.finish_close()
            lift_from = X_grasp
        else:
            lift_from = world.gripper_pose()
        await drive(world.begin_plan(await drive.plan(above(lift_from, lift))), watch_grasp=True)
        world.check_grasp()
        return sim_pb2.PickResult(
            object=name,
            object_pose=pose_to_proto(world.object_pose(name)),
            opening=world.opening(),
        )


class PlaceSkill(SimSkill):
    id = "sim.place"
    description = (
        "Places the held object at a position and yaw on the surface below it, or at a named "
        "place of the scene: transfers, lowers, releases and retreats."
    )
    parameter_type = sim_pb2.PlaceParams
    return_type = sim_pb2.PlaceResult

    async def run(self, world: World, parameters: Message | None, drive: Driver) -> Message:
        assert isinstance(parameters, sim_pb2.PlaceParams)
        name = parameters.object
        obj = world.object(name)
        position, yaw = self._target(world, parameters)
        if world.holding != name and _horizontal_error(world, name, position) < ALREADY_PLACED:
            return self._result(world, name, position)  # run again after an interruption
        grasp = world.require_holding(name)
        release_at = position + np.array([0.0, 0.0, LOWER_CLEARANCE])
        lowered = place_poses_for(grasp, release_at, yaw, obj.size)
        height = parameters.approach_height or TRANSFER_HEIGHT
        transfer = [above(X, height) for X in lowered]
        world.check_reachable(lowered[0], lowered[1:])  # fail before moving if out of reach
        X_now = world.gripper_pose()
        if X_now.translation()[2] < transfer[0].translation()[2] - LIFT_FIRST:
            # Still low (right after a grasp): go straight up first, not across the table.
            up = RigidTransform(X_now.rotation(), [*X_now.translation()[:2], height + obj.size])
            await drive(world.begin_plan(await drive.plan(up)), watch_grasp=True)
        await drive(world.begin_plan(await drive.plan(transfer[0], transfer[1:])), watch_grasp=True)
        await drive(world.begin_plan(await drive.plan(lowered[0], lowered[1:])), watch_grasp=True)
        await drive(world.begin_gripper(close=False))
        retreat = above(world.gripper_pose(), RETREAT_HEIGHT)
        await drive(world.begin_plan(await drive.plan(retreat)))
        error = _horizontal_error(world, name, position)
        if error > PLACE_TOLERANCE:
            raise PlacementMissed(
                f"placement missed: {name!r} came to rest {error * 100:.1f} cm from its target"
            )
        return self._result(world, name, position)

    @staticmethod
    def _target(world: World, parameters: sim_pb2.PlaceParams) -> tuple[np.ndarray, float]:
        which = parameters.WhichOneof("target")
        if which == "at":
            p = parameters.at.position
            return np.array([p.x, p.y, p.z]), parameters.at.yaw
        if which == "place":
            place = world.place(parameters.place)
            return np.array(place.position, dtype=float), place.yaw
        raise SimError("place needs a target: `at` (position and yaw) or a named `place`")

    @staticmethod
    def _result(world: World, name: str, position: np.ndarray) -> sim_pb2.PlaceResult:
        return sim_pb2.PlaceResult(
            object=name,
            object_pose=pose_to_proto(world.object_pose(name)),
            position_error=_horizontal_error(world, name, position),
        )


def _horizontal_error(world: World, name: str, position: np.ndarray) -> float:
    p = world.object_pose(name).translation()
    return float(np.linalg.norm(p[:2] - position[:2]))
