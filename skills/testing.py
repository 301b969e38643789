"""Skills for tests and commissioning drills: misbehaving on purpose.

Registered only when the executive is started with test skills (`--test-skills`).
"""

from __future__ import annotations

import asyncio
from pathlib import Path

from google.protobuf import duration_pb2, wrappers_pb2
from google.protobuf.message import Message

from skills.base import Skill, SkillContext


class StubbornSkill(Skill):
    """Waits the given duration and ignores cancellation: the case ForceAbandon exists for."""

    id = "executive.test.stubborn"
    description = "Waits the given duration (default 1 h) and ignores cancel requests."
    parameter_type = duration_pb2.Duration
    safely_repeatable = False
    supports_cancellation = False

    async def execute(self, parameters: Message | None, context: SkillContext) -> None:
        assert isinstance(parameters, duration_pb2.Duration)
        seconds = parameters.ToTimedelta().total_seconds() or 3600.0
        await asyncio.sleep(seconds)  # deliberately not context.sleep: no cancel check


class ResourcesSkill(Skill):
    """Returns the resource handles bound for its call: what a skill that drives a resource
    would be told to use (tests check the binding with it)."""

    id = "executive.test.resources"
    description = "Returns its call's resource handles as 'slot=handle' pairs, sorted."
    return_type = wrappers_pb2.StringValue

    async def execute(self, parameters: Message | None, context: SkillContext) -> Message:
        pairs = ",".join(f"{slot}={handle}" for slot, handle in sorted(context.resources.items()))
        return wrappers_pb2.StringValue(value=pairs)


class CountingSkill(Skill):
    """Counts its invocations where a crash of the executive cannot undo them: it appends
    `call_id attempt` to the file its parameter names, then takes half a second."""

    id = "executive.test.count"
    description = "Appends 'call_id attempt' to the file named by its parameter, then waits 0.5 s."
    parameter_type = wrappers_pb2.StringValue

    async def execute(self, parameters: Message | None, context: SkillContext) -> None:
        assert isinstance(parameters, wrappers_pb2.StringValue)
        line = f"{context.call_id} {context.attempt}\n"
        await asyncio.to_thread(_append, Path(parameters.value), line)
        await context.sleep(0.5)


def _append(path: Path, line: str) -> None:
    with path.open("a") as out:
        out.write(line)


class DeafSkill(Skill):
    """Sleeps the given duration and cannot be stopped at all: it ignores cancel requests and
    the cancellation of its task alike, then returns its parameter (a late result)."""

    id = "executive.test.deaf"
    description = "Sleeps the given duration, stopped by nothing, and returns it."
    parameter_type = duration_pb2.Duration
    return_type = duration_pb2.Duration

    async def execute(self, parameters: Message | None, context: SkillContext) -> Message:
        assert isinstance(parameters, duration_pb2.Duration)
        end = asyncio.get_running_loop().time() + parameters.ToTimedelta().total_seconds()
        while (left := end - asyncio.get_running_loop().time()) > 0:
            try:
                await asyncio.sleep(left)
            except asyncio.CancelledError:
                continue  # deliberately deaf: the misbehaviour a stale result comes from
        return parameters


def test_skills() -> list[Skill]:
    return [StubbornSkill(), CountingSkill(), DeafSkill(), ResourcesSkill()]
