"""Skills for tests and commissioning drills: misbehaving on purpose.

Registered only when the executive is started with test skills (`--test-skills`).
"""

from __future__ import annotations

import asyncio

from google.protobuf import duration_pb2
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


def test_skills() -> list[Skill]:
    return [StubbornSkill()]
