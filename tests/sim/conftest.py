"""Helpers for the simulation tests: worlds, calling sim skills directly, the demo sequence."""

from __future__ import annotations

import asyncio
import hashlib

import numpy as np
from executive_pb.executive.v1 import sim_pb2
from google.protobuf.message import Message

from sim.station import Mode
from sim.world import World
from skills import SkillContext
from skills.sim import sim_skills

SKILLS = {skill.id: skill for skill in sim_skills()}
TARGET = np.array([0.45, 0.30, 0.0])  # the place "target" of sim/scenes/pick_and_place.yaml


def world(mode: Mode, scene: str = "pick_and_place", **options: object) -> World:
    return World.from_scene(scene, mode, **options)


def context(w: World, skill_id: str = "test") -> SkillContext:
    return SkillContext(call_id="test", skill_id=skill_id, world=w)


async def call(w: World, skill_id: str, params: Message, ctx: SkillContext | None = None):
    return await SKILLS[skill_id].execute(params, ctx or context(w, skill_id))


async def pick_and_place(w: World) -> sim_pb2.PlaceResult:
    await call(w, "sim.pick", sim_pb2.PickParams(object="box"))
    return await call(w, "sim.place", sim_pb2.PlaceParams(object="box", place="target"))


def run(coro):
    return asyncio.run(coro)


def digest(w: World) -> str:
    """Every position and velocity plus the tick, as one hash (equal means bit-identical)."""
    h = hashlib.sha256(w.state_vector().tobytes())
    h.update(str(w.tick).encode())
    return h.hexdigest()
