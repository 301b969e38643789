"""What every `sim.*` skill shares: finding the world, driving motions, reporting failures."""

from __future__ import annotations

import asyncio
from collections.abc import Callable

import numpy as np
from executive_pb.executive.v1 import sim_pb2
from google.protobuf.message import Message
from pydrake.math import RigidTransform

from sim.driver import MotionStopped, run_motion
from sim.errors import SimError
from sim.planning import ArmPlan
from sim.snapshot import pose_to_proto
from sim.world import Motion, World
from skills.base import Skill, SkillContext, SkillError, skill_status

COMPONENT = "executive.sim"
NO_WORLD = 100


def failure(error: SimError) -> SkillError:
    """The SkillError for a world failure: its title, stable code and detail."""
    return SkillError(
        skill_status(error.title, code=error.code, message=error.detail, component=COMPONENT)
    )


WorldSource = World | Callable[[], World]


class SimSkill(Skill):
    """A skill acting on the operation's World: `context.world`, else the bound world (or the
    one the bound callable returns)."""

    uses_world = True

    def __init__(self, world: WorldSource | None = None) -> None:
        self._bound_world = world

    def world(self, context: SkillContext) -> World:
        world = context.world if context.world is not None else self._bound_world
        if callable(world) and not isinstance(world, World):
            world = world()
        if not isinstance(world, World):
            raise SkillError(
                skill_status(
                    f"{self.id} needs a simulated world",
                    code=NO_WORLD,
                    component=COMPONENT,
                    message="the operation has no sim.World (SkillContext.world is not set)",
                )
            )
        return world

    async def execute(self, parameters: Message | None, context: SkillContext) -> Message | None:
        world = self.world(context)
        try:
            return await self.run(world, parameters, Driver(world, context))
        except SimError as error:
            raise failure(error) from None

    async def run(self, world: World, parameters: Message | None, drive: Driver) -> Message | None:
        raise NotImplementedError


class Driver:
    """Runs motions for one skill call: a tick per step, cancellation checked every tick."""

    def __init__(self, world: World, context: SkillContext) -> None:
        self._world = world
        self._context = context

    async def __call__(self, motion: Motion, *, watch_grasp: bool = False) -> None:
        try:
            await run_motion(
                self._world,
                motion,
                should_stop=self._context.cancel_requested.is_set,
                watch_grasp=watch_grasp,
            )
        except MotionStopped:
            self._context.raise_if_canceled()
            raise

    async def plan(
        self, X_WG: RigidTransform, alternatives: list[RigidTransform] | None = None
    ) -> ArmPlan:
        """`world.plan_to_pose`, in the worker thread when the world steps there (a plan is
        the longest synchronous stretch of a skill: tens of milliseconds of IK)."""
        if self._world.run_in_thread:
            return await asyncio.to_thread(self._world.plan_to_pose, X_WG, alternatives)
        return self._world.plan_to_pose(X_WG, alternatives)


def move_result(world: World, start_tick: int) -> sim_pb2.MoveResult:
    return sim_pb2.MoveResult(
        joint_positions=world.arm_positions().tolist(),
        gripper_pose=pose_to_proto(world.gripper_pose()),
        duration=(world.tick - start_tick) * world.tick_seconds,
    )


def gripper_result(world: World) -> sim_pb2.GripperResult:
    return sim_pb2.GripperResult(opening=world.opening(), holding=world.holding or "")


def above(X: RigidTransform, height: float) -> RigidTransform:
    """`X` raised by `height` along world z."""
    return RigidTransform(X.rotation(), X.translation() + np.array([0.0, 0.0, height]))
