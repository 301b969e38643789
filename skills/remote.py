"""A skill that lives in a skill server (wire contract §8), called like every other Skill.

`connect(address)` asks the server's GetSkillInfo and builds the skill's parameter and return
types from the descriptors it sends. `RemoteSkill.execute` is StartExecute with the call's
name (`SkillContext.call_name`, derived from the log), then WaitOperation until the operation is
done; a cancel request becomes CancelOperation. Every RPC has a deadline; an RPC that fails fails
the call with a SkillError naming the server and the gRPC code, so retry and fallback nodes can
handle it.

Re-attaching (§8.6): StartExecute answering ALREADY_EXISTS (or a C++ server's INVALID_ARGUMENT
for a name it keeps) means the server has this very call: it is followed, never started again.
`reattach(name)` is what recovery asks first about a call the log shows in flight.
"""

from __future__ import annotations

import asyncio
import enum
import logging
from collections.abc import Iterable
from dataclasses import dataclass

import grpc
from executive_pb.intrinsic.skills import (
    error_pb2,
    skill_service_pb2,
    skill_service_pb2_grpc,
    skills_pb2,
)
from executive_pb.intrinsic.status import extended_status_pb2
from google.longrunning import operations_pb2
from google.protobuf import duration_pb2, empty_pb2
from google.protobuf.message import Message
from grpc_status import rpc_status

from skills.base import Skill, SkillCanceled, SkillContext, SkillError, skill_status
from skills.protocol import build_message_type, skill_id_of
from skills.registry import SkillRegistry

log = logging.getLogger("executive.skills.remote")

ExtendedStatus = extended_status_pb2.ExtendedStatus
COMPONENT = "executive.skills.remote"
WORLD_ID = "world"  # the SDK's id of the belief world; the simulated cell has one (§8.3)
WAIT_TIMED_OUT = 11010  # the SDK's ExtendedStatus code of a WaitOperation that timed out
MAX_WAITS = 4  # outstanding WaitOperations per server: the SDK's server has 8 threads (§8.5)
# A cell's skill server comes back within seconds; do not back off reconnecting for minutes.
CHANNEL_OPTIONS = (
    ("grpc.initial_reconnect_backoff_ms", 100),
    ("grpc.min_reconnect_backoff_ms", 100),
    ("grpc.max_reconnect_backoff_ms", 1000),
)


@dataclass(frozen=True)
class Deadlines:
    """Seconds each RPC may take (§8.2, §8.4, §8.5)."""

    info: float = 10.0
    start: float = 10.0
    get: float = 10.0
    wait: float = 1.0  # WaitOperationRequest.timeout; repeated until done
    wait_slack: float = 5.0  # the WaitOperation RPC's deadline is wait + wait_slack
    cancel: float = 40.0  # above the SDK's default cancellation-ready timeout of 30 s


class SkillServerError(Exception):
    """A skill server that cannot be used (at start-up); the message names it."""


class CallState(enum.Enum):
    RUNNING = "running"  # the server runs it: follow it, start nothing
    FINISHED = "finished"  # its outcome is in `operation`
    UNKNOWN = "unknown"  # never arrived, or the server lost it: start it again (same name)


@dataclass(frozen=True)
class Reattachment:
    """What the server knows of one call, asked by its name after a restart."""

    call_name: str
    state: CallState
    operation: operations_pb2.Operation | None = None  # the server's answer (not UNKNOWN)


async def connect(address: str, deadlines: Deadlines | None = None) -> RemoteSkill:
    """The skill the server at `address` offers; SkillServerError naming it if it cannot be
    used (unreachable, no SkillInformation, a description without a valid id, types that do
    not build)."""
    deadlines = deadlines or Deadlines()
    channel = grpc.aio.insecure_channel(address, options=CHANNEL_OPTIONS)
    try:
        stub = skill_service_pb2_grpc.SkillInformationStub(channel)
        try:
            reply = await stub.GetSkillInfo(empty_pb2.Empty(), timeout=deadlines.info)
        except grpc.aio.AioRpcError as exc:
            raise SkillServerError(
                f"skill server {address}: GetSkillInfo failed: {exc.code().name}: {exc.details()}"
            ) from None
        info = reply.skill
        parameter_type, return_type = _types(address, info)
        return RemoteSkill(address, channel, info, parameter_type, return_type, deadlines)
    except BaseException:
        await channel.close()
        raise


async def register_skill_servers(
    registry: SkillRegistry, addresses: Iterable[str], deadlines: Deadlines | None = None
) -> list[RemoteSkill]:
    """Connect to each server and register its skill; all or nothing."""
    connected: list[RemoteSkill] = []
    try:
        for address in addresses:
            skill = await connect(address, deadlines)
            connected.append(skill)
            if skill.id in registry:
                raise SkillServerError(
                    f"skill server {address}: skill id {skill.id!r} is already registered"
                )
            registry.register(skill)
    except BaseException:
        for skill in connected:
            await skill.close()
        raise
    return connected


def _types(
    address: str, info: skills_pb2.Skill
) -> tuple[type[Message] | None, type[Message] | None]:
    try:
        if skill_id_of(info.id) != info.id:
            raise ValueError(f"{info.id!r} is an id_version, not an id")
        if info.id_version and skill_id_of(info.id_version) != info.id:
            raise ValueError(f"id_version {info.id_version!r} is not a version of {info.id}")
    except ValueError as exc:
        raise SkillServerError(f"skill server {address}: bad skill description: {exc}") from None
    parameter_type = return_type = None
    try:
        params = info.parameter_description
        if params.parameter_message_full_name:
            parameter_type = build_message_type(
                params.parameter_descriptor_fileset, params.parameter_message_full_name
            )
        returns = info.return_value_description
        if info.HasField("return_value_description") and returns.return_value_message_full_name:
            return_type = build_message_type(
                returns.descriptor_fileset, returns.return_value_message_full_name
            )
    except ValueError as exc:
        raise SkillServerError(f"skill server {address} ({info.id}): {exc}") from None
    return parameter_type, return_type


class RemoteSkill(Skill):
    """The skill of one skill server. One instance per server, its calls told apart by name."""

    def __init__(
        self,
        address: str,
        channel: grpc.aio.Channel,
        info: skills_pb2.Skill,
        parameter_type: type[Message] | None,
        return_type: type[Message] | None,
        deadlines: Deadlines,
    ) -> None:
        # A remote skill's identity comes from its server, so these are set per instance.
        self.id = info.id  # type: ignore[misc]
        self.description = info.description  # type: ignore[misc]
        self.display_name = info.display_name  # type: ignore[misc]
        self.parameter_type = parameter_type  # type: ignore[misc]
        self.return_type = return_type  # type: ignore[misc]
        self.supports_cancellation = info.execution_options.supports_cancellation  # type: ignore[misc]
        # Running a call again re-attaches to it by its name (§8.6): never a second execution
        # while the server keeps it.
        self.safely_repeatable = True  # type: ignore[misc]
        self.address = address
        self.info = info  # as received
        self.id_version = info.id_version or info.id
        self.deadlines = deadlines
        self._channel = channel
        self._executor = skill_service_pb2_grpc.ExecutorStub(channel)
        self._waits = asyncio.Semaphore(MAX_WAITS)

    async def close(self) -> None:
        await self._channel.close()

    # -- the Skill interface ---------------------------------------------------------------

    async def execute(self, parameters: Message | None, context: SkillContext) -> Message | None:
        name = self.name_of(context)
        operation = await self.start(name, parameters, context)
        return await self.follow(name, context, operation)

    async def preview(self, parameters: Message | None, context: SkillContext) -> Message | None:
        name = self.name_of(context)
        operation = await self.start(name, parameters, context, preview=True)
        return await self.follow(name, context, operation)

    # -- the steps, for recovery too -------------------------------------------------------

    @staticmethod
    def name_of(context: SkillContext) -> str:
        """The call's operation name: `context.call_name`; else from the task that runs the
        call, which the executive names `<operation>/<call id>`."""
        if context.call_name:
            return context.call_name
        task = asyncio.current_task()
        task_name = task.get_name() if task is not None else ""
        if "/" not in task_name:
            raise ValueError(f"call {context.call_id} of {context.skill_id} has no call name")
        return f"executive/{task_name}"

    async def start(
        self,
        name: str,
        parameters: Message | None,
        context: SkillContext,
        *,
        preview: bool = False,
    ) -> operations_pb2.Operation:
        """StartExecute (StartPreview) of the call `name`; a call the server has already is
        re-attached: its operation is returned, nothing starts again."""
        request = (
            skill_service_pb2.PreviewRequest if preview else skill_service_pb2.ExecuteRequest
        )(world_id=WORLD_ID)
        request.instance.instance_name = name
        request.instance.id_version = self.id_version
        request.instance.execute_handle.grpc_target = self.address
        if parameters is not None:
            request.parameters.Pack(parameters)
        number = "".join(c for c in context.call_id if c.isdigit())
        if number:
            request.context.skill_id = int(number)
        rpc = self._executor.StartPreview if preview else self._executor.StartExecute
        try:
            return await rpc(request, timeout=self.deadlines.start)
        except grpc.aio.AioRpcError as exc:
            code = exc.code()
            if code not in (grpc.StatusCode.ALREADY_EXISTS, grpc.StatusCode.INVALID_ARGUMENT):
                raise self._failed("StartExecute", exc) from None
            kept = await self.reattach(name)
            if kept.operation is not None:
                log.info("%s: %s is on %s already: re-attached", self.id, name, self.address)
                return kept.operation
            raise self._failed("StartExecute", exc) from None  # a genuine invalid argument

    async def reattach(self, name: str) -> Reattachment:
        """What the server knows of the call `name` (GetOperation): running, finished, or
        unknown to it. An RPC failure raises SkillError as for any call."""
        try:
            operation = await self._executor.GetOperation(
                operations_pb2.GetOperationRequest(name=name), timeout=self.deadlines.get
            )
        except grpc.aio.AioRpcError as exc:
            if exc.code() == grpc.StatusCode.NOT_FOUND:
                return Reattachment(name, CallState.UNKNOWN)
            raise self._failed("GetOperation", exc) from None
        state = CallState.FINISHED if operation.done else CallState.RUNNING
        return Reattachment(name, state, operation)

    async def complete(
        self, found: Reattachment, parameters: Message | None, context: SkillContext
    ) -> Message | None:
        """Carry on from what `reattach` found, as §8.6 says: finished → its result or error;
        running → follow it; unknown → StartExecute again under the same name (at least once:
        a first StartExecute still on its way shows up as ALREADY_EXISTS and is followed)."""
        if found.state is CallState.FINISHED:
            assert found.operation is not None
            return self.result_of(found.operation)
        if found.state is CallState.RUNNING:
            return await self.follow(found.call_name, context, found.operation)
        operation = await self.start(found.call_name, parameters, context)
        return await self.follow(found.call_name, context, operation)

    async def follow(
        self,
        name: str,
        context: SkillContext,
        operation: operations_pb2.Operation | None = None,
    ) -> Message | None:
        """Wait for the call `name` to finish (passing on a cancel request once) and return its
        result, or raise as `result_of` does."""
        cancel_sent = False
        while operation is None or not operation.done:
            wait = asyncio.ensure_future(self._wait(name))
            try:
                while not wait.done():
                    if not cancel_sent and context.cancel_requested.is_set():
                        cancel_sent = True
                        await self._cancel(name)
                        continue
                    watch = {wait}
                    watcher = None
                    if not cancel_sent:
                        watcher = asyncio.ensure_future(context.cancel_requested.wait())
                        watch.add(watcher)
                    try:
                        await asyncio.wait(watch, return_when=asyncio.FIRST_COMPLETED)
                    finally:
                        if watcher is not None:
                            watcher.cancel()
                operation = wait.result()
            finally:
                wait.cancel()  # abandoned or shut down: stop waiting, leave the call running
        return self.result_of(operation)

    def result_of(self, operation: operations_pb2.Operation) -> Message | None:
        """A finished operation's result message (None if it has none). Raises SkillCanceled
        when it ended CANCELLED, SkillError with its ExtendedStatus when it failed."""
        if operation.HasField("error"):
            error = operation.error
            if error.code == grpc.StatusCode.CANCELLED.value[0]:
                raise SkillCanceled(f"{self.id} ({operation.name}) canceled: {error.message}")
            for detail in error.details:
                if detail.Is(ExtendedStatus.DESCRIPTOR):
                    status = ExtendedStatus()
                    detail.Unpack(status)
                    raise SkillError(status)
            title = error.message.splitlines()[0] if error.message else f"{self.id} failed"
            raise SkillError(skill_status(title, code=error.code, component=self.id))
        response = operation.response
        result_type = response.type_url.rpartition("/")[2]
        outer = (
            skill_service_pb2.PreviewResult()
            if result_type == skill_service_pb2.PreviewResult.DESCRIPTOR.full_name
            else skill_service_pb2.ExecuteResult()
        )
        if result_type != outer.DESCRIPTOR.full_name:
            raise self._bad_answer(f"a response of type {result_type or 'nothing'}")
        outer.ParseFromString(response.value)
        if not outer.HasField("result"):
            return None
        got = outer.result.type_url.rpartition("/")[2]
        if self.return_type is None or got != self.return_type.DESCRIPTOR.full_name:
            wanted = self.return_type.DESCRIPTOR.full_name if self.return_type else "nothing"
            raise self._bad_answer(f"a result of type {got} (declared: {wanted})")
        result = self.return_type()
        result.ParseFromString(outer.result.value)
        return result

    # -- RPCs ------------------------------------------------------------------------------

    async def _wait(self, name: str) -> operations_pb2.Operation | None:
        """One WaitOperation: the operation if done, None if still running."""
        timeout = duration_pb2.Duration()
        timeout.FromNanoseconds(int(self.deadlines.wait * 1e9))
        request = operations_pb2.WaitOperationRequest(name=name, timeout=timeout)
        async with self._waits:
            try:
                operation = await self._executor.WaitOperation(
                    request, timeout=self.deadlines.wait + self.deadlines.wait_slack
                )
            except grpc.aio.AioRpcError as exc:
                if exc.code() == grpc.StatusCode.DEADLINE_EXCEEDED and _server_wait_timed_out(exc):
                    return None  # the server's answer "still running" (§8.2)
                raise self._failed("WaitOperation", exc) from None
        return operation if operation.done else None

    async def _cancel(self, name: str) -> None:
        """CancelOperation, once; whatever it answers, the outcome is still waited for."""
        try:
            await self._executor.CancelOperation(
                operations_pb2.CancelOperationRequest(name=name), timeout=self.deadlines.cancel
            )
        except grpc.aio.AioRpcError as exc:
            if exc.code() == grpc.StatusCode.UNIMPLEMENTED:
                log.warning(
                    "%s cannot be cancelled (%s): waiting for it; ForceAbandon ends the wait",
                    self.id,
                    name,
                )
            elif exc.code() != grpc.StatusCode.FAILED_PRECONDITION:  # not cancelled before
                log.warning(
                    "%s: CancelOperation of %s failed: %s: %s; waiting for it",
                    self.id,
                    name,
                    exc.code().name,
                    exc.details(),
                )

    def _failed(self, rpc: str, exc: grpc.aio.AioRpcError) -> SkillError:
        code = exc.code()
        status = skill_status(
            f"skill server {self.address} ({self.id}): {rpc} failed: {code.name}",
            code=code.value[0],
            message=exc.details() or "",
            component=COMPONENT,
        )
        return SkillError(status)

    def _bad_answer(self, what: str) -> SkillError:
        return SkillError(
            skill_status(
                f"skill server {self.address} ({self.id}) answered {what}",
                code=grpc.StatusCode.INTERNAL.value[0],
                component=COMPONENT,
            )
        )


def _server_wait_timed_out(exc: grpc.aio.AioRpcError) -> bool:
    """Whether a DEADLINE_EXCEEDED is the server's "waited, still running" (it sends the SDK's
    ExtendedStatus or a SkillErrorInfo) rather than our own RPC deadline passing."""
    status = rpc_status.from_call(exc)
    if status is None:
        return False
    for detail in status.details:
        if detail.Is(error_pb2.SkillErrorInfo.DESCRIPTOR):
            return True
        if detail.Is(ExtendedStatus.DESCRIPTOR):
            extended = ExtendedStatus()
            detail.Unpack(extended)
            if extended.status_code.code == WAIT_TIMED_OUT:
                return True
    return False
