"""Skills that need no simulator, with well-known-type parameters."""

from __future__ import annotations

from google.protobuf import duration_pb2, wrappers_pb2
from google.protobuf.message import Message

from bt.values import duration_problem
from skills.base import Skill, SkillContext, SkillError, skill_status

FAIL_REQUESTED = 1
BAD_DURATION = 2


class NoopSkill(Skill):
    id = "executive.noop"
    description = "Does nothing and succeeds."

    async def execute(self, parameters: Message | None, context: SkillContext) -> None:
        context.raise_if_canceled()


class WaitSkill(Skill):
    id = "executive.wait"
    description = "Waits for the given duration; stops at once when canceled."
    parameter_type = duration_pb2.Duration

    async def execute(self, parameters: Message | None, context: SkillContext) -> None:
        assert isinstance(parameters, duration_pb2.Duration)
        if problem := duration_problem(parameters):  # set by an assignment at run time
            raise SkillError(skill_status(f"not a valid Duration: {problem}", code=BAD_DURATION))
        await context.sleep(parameters.ToTimedelta().total_seconds())


class FailSkill(Skill):
    id = "executive.fail"
    description = "Fails with the given title."
    parameter_type = wrappers_pb2.StringValue

    async def execute(self, parameters: Message | None, context: SkillContext) -> None:
        assert isinstance(parameters, wrappers_pb2.StringValue)
        raise SkillError(skill_status(parameters.value or "executive.fail", code=FAIL_REQUESTED))


class LogSkill(Skill):
    id = "executive.log"
    description = "Writes the given text to the executive's log and returns it."
    parameter_type = wrappers_pb2.StringValue
    return_type = wrappers_pb2.StringValue

    async def execute(self, parameters: Message | None, context: SkillContext) -> Message:
        assert isinstance(parameters, wrappers_pb2.StringValue)
        context.logger.info("%s: %s", context.call_id, parameters.value)
        return wrappers_pb2.StringValue(value=parameters.value)


def builtin_skills() -> list[Skill]:
    return [NoopSkill(), WaitSkill(), FailSkill(), LogSkill()]
