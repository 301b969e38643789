"""Gripper skills: open, close (force limited; fails when it closes on nothing)."""

from __future__ import annotations

from executive_pb.executive.v1 import sim_pb2
from google.protobuf.message import Message

from sim.world import World
from skills.sim.common import Driver, SimSkill, gripper_result


class OpenGripperSkill(SimSkill):
    id = "sim.open_gripper"
    description = "Opens the fingers fully, releasing whatever they hold."
    parameter_type = sim_pb2.OpenGripperParams
    return_type = sim_pb2.GripperResult

    async def run(self, world: World, parameters: Message | None, drive: Driver) -> Message:
        await drive(world.begin_gripper(close=False))
        return gripper_result(world)


class CloseGripperSkill(SimSkill):
    id = "sim.close_gripper"
    description = "Closes the fingers with a limited force; fails if they close on nothing."
    parameter_type = sim_pb2.CloseGripperParams
    return_type = sim_pb2.GripperResult

    async def run(self, world: World, parameters: Message | None, drive: Driver) -> Message:
        await drive(world.begin_gripper(close=True))
        world.finish_close()
        return gripper_result(world)
