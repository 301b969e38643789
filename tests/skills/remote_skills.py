"""Skills that tests serve with `executive skill-server` in a process of their own.

Their parameter and result types are built here at import, in a descriptor pool of their own, so
that the executive can know them only from the descriptors GetSkillInfo sends. Each call of
CountingSkill appends a line to the file named by $EXECUTIVE_TEST_COUNT_FILE (the server's own
count); a cancellation it notices appends to $EXECUTIVE_TEST_CANCEL_FILE.
"""

from __future__ import annotations

import asyncio
import os
from pathlib import Path

from google.protobuf import (
    descriptor_pb2,
    descriptor_pool,
    duration_pb2,
    message_factory,
    wrappers_pb2,
)
from google.protobuf.message import Message

from skills import Skill, SkillCanceled, SkillContext, SkillError, skill_status

COUNT_FILE = "EXECUTIVE_TEST_COUNT_FILE"
CANCEL_FILE = "EXECUTIVE_TEST_CANCEL_FILE"
FAILED_ON_REQUEST = 7


def _types() -> tuple[type[Message], type[Message]]:
    file = descriptor_pb2.FileDescriptorProto(
        name="tests/remote/counting.proto", package="tests.remote", syntax="proto3"
    )
    F = descriptor_pb2.FieldDescriptorProto
    params = file.message_type.add(name="CountParams")
    params.field.add(name="tag", number=1, type=F.TYPE_STRING, label=F.LABEL_OPTIONAL)
    params.field.add(name="sleep_ms", number=2, type=F.TYPE_INT32, label=F.LABEL_OPTIONAL)
    params.field.add(name="fail_title", number=3, type=F.TYPE_STRING, label=F.LABEL_OPTIONAL)
    result = file.message_type.add(name="CountResult")
    result.field.add(name="count", number=1, type=F.TYPE_INT32, label=F.LABEL_OPTIONAL)
    result.field.add(name="tag", number=2, type=F.TYPE_STRING, label=F.LABEL_OPTIONAL)
    pool = descriptor_pool.DescriptorPool()
    for known in (duration_pb2.DESCRIPTOR, wrappers_pb2.DESCRIPTOR):  # for trees' other tasks
        proto = descriptor_pb2.FileDescriptorProto()
        known.CopyToProto(proto)
        pool.Add(proto)
    pool.Add(file)
    return (
        message_factory.GetMessageClass(pool.FindMessageTypeByName("tests.remote.CountParams")),
        message_factory.GetMessageClass(pool.FindMessageTypeByName("tests.remote.CountResult")),
    )


CountParams, CountResult = _types()
POOL = CountParams.DESCRIPTOR.file.pool  # for text_format's Any expansion in tests


def _append(variable: str, line: str) -> int:
    """Append `line` to the file $variable names; the number of lines it now has."""
    path = Path(os.environ[variable])
    with path.open("a") as out:
        out.write(line + "\n")
    return len(path.read_text().splitlines())


class CountingSkill(Skill):
    id = "tests.remote.counting"
    version = "1.2.3"
    description = "Counts its calls in a file; sleeps sleep_ms (cancellable); fails on request."
    parameter_type = CountParams
    return_type = CountResult

    async def execute(self, parameters: Message | None, context: SkillContext) -> Message:
        assert isinstance(parameters, CountParams)
        count = _append(COUNT_FILE, f"{context.call_name} {parameters.tag}")
        try:
            await context.sleep(parameters.sleep_ms / 1000)
        except SkillCanceled:
            _append(CANCEL_FILE, context.call_name)
            raise
        if parameters.fail_title:
            raise SkillError(skill_status(parameters.fail_title, code=FAILED_ON_REQUEST))
        return CountResult(count=count, tag=parameters.tag)


class UncancellableSkill(Skill):
    """Sleeps its parameter's milliseconds and cannot be cancelled (CancelOperation is
    UNIMPLEMENTED): the case ForceAbandon is for."""

    id = "tests.remote.uncancellable"
    parameter_type = CountParams
    supports_cancellation = False

    async def execute(self, parameters: Message | None, context: SkillContext) -> None:
        assert isinstance(parameters, CountParams)
        _append(COUNT_FILE, f"{context.call_name} {parameters.tag}")
        await asyncio.sleep(parameters.sleep_ms / 1000)
