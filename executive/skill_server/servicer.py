"""Executor and SkillInformation for one `Skill` (wire contract §8): the server side.

Behaves like the SDK's Python skill server, except where §8 marks our choice: every check is made
before a name is registered, an empty name, a malformed id_version or missing parameters are
INVALID_ARGUMENT. Our skills have no `ready()` step: a skill that supports cancellation is ready
from its start, so CancelOperation sets `SkillContext.cancel_requested` and returns.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Awaitable, Callable

import grpc
from executive_pb.intrinsic.skills import error_pb2, skill_service_pb2, skill_service_pb2_grpc
from executive_pb.intrinsic.status import extended_status_pb2
from google.longrunning import operations_pb2
from google.protobuf import any_pb2, empty_pb2, timestamp_pb2
from google.protobuf.message import Message
from google.rpc import code_pb2, status_pb2
from grpc_status import rpc_status

from executive.skill_server.operations import (
    OperationExists,
    OperationTable,
    SkillOperation,
    TooManyOperations,
)
from skills import Skill, SkillCanceled, SkillContext, SkillError
from skills.protocol import describe, skill_id_of

log = logging.getLogger("executive.skill_server")

ExtendedStatus = extended_status_pb2.ExtendedStatus
SkillErrorInfo = error_pb2.SkillErrorInfo
WAIT_COMPONENT = "ai.intrinsic.skill"
WAIT_TIMED_OUT = 11010  # the SDK's code for "waiting for the skill timed out"

Request = skill_service_pb2.ExecuteRequest | skill_service_pb2.PreviewRequest


class _Abort(Exception):
    """An RPC failure with the SkillErrorInfo of §8.7 (and optionally an ExtendedStatus)."""

    def __init__(
        self,
        code: int,
        message: str,
        error_type: int = SkillErrorInfo.ERROR_TYPE_GRPC,
        extended: ExtendedStatus | None = None,
    ) -> None:
        super().__init__(message)
        self.status = status_pb2.Status(code=code, message=message)
        if extended is not None:
            self.status.details.add().Pack(extended)
        self.status.details.add().Pack(SkillErrorInfo(error_type=error_type))


def _rpc(method: Callable[..., Awaitable[Message]]) -> Callable[..., Awaitable[Message]]:
    async def wrapped(self: object, request: Message, context: grpc.aio.ServicerContext) -> Message:
        try:
            return await method(self, request, context)
        except _Abort as exc:
            await context.abort_with_status(rpc_status.to_status(exc.status))
            raise AssertionError("abort_with_status returned") from None

    wrapped.__name__ = method.__name__
    wrapped.__doc__ = method.__doc__
    return wrapped


class SkillService(
    skill_service_pb2_grpc.ExecutorServicer, skill_service_pb2_grpc.SkillInformationServicer
):
    """Serves `skill`: each StartExecute runs it as one asyncio task, named after the call."""

    def __init__(self, skill: Skill, table: OperationTable | None = None) -> None:
        self.skill = skill
        self.description = describe(skill)
        self.table = table or OperationTable()

    # -- SkillInformation ------------------------------------------------------------------

    async def GetSkillInfo(
        self, request: empty_pb2.Empty, context: grpc.aio.ServicerContext
    ) -> skill_service_pb2.SkillInformationResult:
        return skill_service_pb2.SkillInformationResult(skill=self.description)

    # -- Executor --------------------------------------------------------------------------

    @_rpc
    async def StartExecute(
        self, request: skill_service_pb2.ExecuteRequest, context: grpc.aio.ServicerContext
    ) -> operations_pb2.Operation:
        return self._start(request, "execute")

    @_rpc
    async def StartPreview(
        self, request: skill_service_pb2.PreviewRequest, context: grpc.aio.ServicerContext
    ) -> operations_pb2.Operation:
        return self._start(request, "preview")

    @_rpc
    async def GetOperation(
        self, request: operations_pb2.GetOperationRequest, context: grpc.aio.ServicerContext
    ) -> operations_pb2.Operation:
        return self._answer(self._find(request.name))

    @_rpc
    async def WaitOperation(
        self, request: operations_pb2.WaitOperationRequest, context: grpc.aio.ServicerContext
    ) -> operations_pb2.Operation:
        op = self._find(request.name)
        # Unset: the skill's execution timeout, and ours declare none: no limit (the caller's
        # own deadline still ends the call).
        timeout = (
            request.timeout.ToTimedelta().total_seconds() if request.HasField("timeout") else None
        )
        if not op.done:
            try:
                await asyncio.wait_for(op.finished.wait(), timeout)
            except TimeoutError:
                status = ExtendedStatus(
                    title=f"waiting for skill {self.skill.id} ({op.name}) timed out",
                    severity=ExtendedStatus.ERROR,
                )
                status.status_code.component = WAIT_COMPONENT
                status.status_code.code = WAIT_TIMED_OUT
                raise _Abort(
                    code_pb2.DEADLINE_EXCEEDED,
                    f"operation {op.name} did not finish within {timeout} s",
                    SkillErrorInfo.ERROR_TYPE_SKILL,
                    status,
                ) from None
        return self._answer(op)

    @_rpc
    async def CancelOperation(
        self, request: operations_pb2.CancelOperationRequest, context: grpc.aio.ServicerContext
    ) -> empty_pb2.Empty:
        op = self._find(request.name)
        if not self.skill.supports_cancellation:
            raise _Abort(
                code_pb2.UNIMPLEMENTED,
                f"skill {self.skill.id} does not support cancellation",
                SkillErrorInfo.ERROR_TYPE_SKILL,
            )
        if op.cancelled:
            raise _Abort(code_pb2.FAILED_PRECONDITION, f"operation {op.name} was cancelled before")
        if op.done:
            return empty_pb2.Empty()
        op.cancelled = True
        op.context.cancel_requested.set()  # our skills' cancellation callback
        log.info("cancel requested: %s", op.name)
        return empty_pb2.Empty()

    @_rpc
    async def ClearOperations(
        self, request: empty_pb2.Empty, context: grpc.aio.ServicerContext
    ) -> empty_pb2.Empty:
        unfinished = self.table.clear()
        if unfinished:
            raise _Abort(
                code_pb2.FAILED_PRECONDITION,
                f"cannot clear operations: {len(unfinished)} unfinished: {', '.join(unfinished)}",
            )
        return empty_pb2.Empty()

    # -- the calls -------------------------------------------------------------------------

    def _find(self, name: str) -> SkillOperation:
        op = self.table.get(name)
        if op is None:
            raise _Abort(code_pb2.NOT_FOUND, f"no operation named {name!r}")
        return op

    def _answer(self, op: SkillOperation) -> operations_pb2.Operation:
        self.table.fetched(op)
        return op.operation

    def _start(self, request: Request, step: str) -> operations_pb2.Operation:
        name = request.instance.instance_name
        if not name:
            raise _Abort(code_pb2.INVALID_ARGUMENT, "instance.instance_name is empty")
        try:
            skill_id = skill_id_of(request.instance.id_version)
        except ValueError as exc:
            raise _Abort(code_pb2.INVALID_ARGUMENT, f"instance.id_version: {exc}") from None
        if skill_id != self.skill.id:
            raise _Abort(
                code_pb2.NOT_FOUND, f"skill {skill_id} is not served here (only {self.skill.id})"
            )
        if self.table.get(name) is not None:
            raise _Abort(code_pb2.ALREADY_EXISTS, f"an operation named {name!r} exists")
        parameters = self._parameters(
            request.parameters if request.HasField("parameters") else None
        )
        context = SkillContext(call_id=name, skill_id=self.skill.id, call_name=name)
        op = SkillOperation(name, context, operations_pb2.Operation(name=name))
        try:
            self.table.add(op)
        except OperationExists:  # unreachable after the check above; kept for clarity
            raise _Abort(code_pb2.ALREADY_EXISTS, f"an operation named {name!r} exists") from None
        except TooManyOperations as exc:
            raise _Abort(code_pb2.FAILED_PRECONDITION, str(exc)) from None
        run = self.skill.execute if step == "execute" else self.skill.preview
        op.task = asyncio.create_task(
            self._run(op, run(parameters, context), step, request), name=f"skill/{name}"
        )
        return op.operation

    def _parameters(self, packed: any_pb2.Any | None) -> Message | None:
        declared = self.skill.parameter_type
        if declared is None:
            return None
        wanted = declared.DESCRIPTOR.full_name
        if packed is None or packed.type_url.rpartition("/")[2] != wanted:
            got = packed.type_url if packed is not None else "nothing"
            raise _Abort(
                code_pb2.INVALID_ARGUMENT,
                f"skill {self.skill.id} takes parameters of type {wanted}, got {got}",
                SkillErrorInfo.ERROR_TYPE_SKILL,
            )
        parameters = declared()
        try:
            parameters.ParseFromString(packed.value)
        except Exception as exc:  # protobuf's DecodeError, whatever the implementation
            raise _Abort(
                code_pb2.INVALID_ARGUMENT,
                f"parameters of skill {self.skill.id} do not parse as {wanted}: {exc}",
                SkillErrorInfo.ERROR_TYPE_SKILL,
            ) from None
        return parameters

    async def _run(
        self,
        op: SkillOperation,
        call: Awaitable[Message | None],
        step: str,
        request: Request,
    ) -> None:
        try:
            result = await call
            response = self._response(result, step)
        except SkillCanceled as exc:
            self._fail(op, code_pb2.CANCELLED, step, exc, request)
        except TimeoutError as exc:
            self._fail(op, code_pb2.DEADLINE_EXCEEDED, step, exc, request)
        except NotImplementedError as exc:
            self._fail(op, code_pb2.UNIMPLEMENTED, step, exc, request)
        except asyncio.CancelledError:
            self._fail(op, code_pb2.CANCELLED, step, SkillCanceled("the server stopped"), request)
            raise
        except Exception as exc:  # a SkillError, a wrong return type, or a bug of the skill
            self._fail(op, code_pb2.INTERNAL, step, exc, request)
        else:
            op.operation.response.Pack(response)
            op.operation.done = True
        finally:
            op.finished.set()

    def _response(self, result: Message | None, step: str) -> Message:
        declared = self.skill.return_type
        if result is not None and (
            declared is None or result.DESCRIPTOR.full_name != declared.DESCRIPTOR.full_name
        ):
            wanted = declared.DESCRIPTOR.full_name if declared is not None else "nothing"
            raise TypeError(
                f"unexpected return type {result.DESCRIPTOR.full_name} (declared: {wanted})"
            )
        out = (
            skill_service_pb2.ExecuteResult()
            if step == "execute"
            else skill_service_pb2.PreviewResult()
        )
        if result is not None:
            out.result.Pack(result)
        return out

    def _fail(
        self, op: SkillOperation, code: int, step: str, exc: BaseException, request: Request
    ) -> None:
        text = str(exc) or type(exc).__name__
        status = self._extended(exc, code, step, text, request)
        error = op.operation.error
        error.code = code
        error.message = f"Skill {self.skill.id} returned an error during {step}: {text}"
        error.details.add().Pack(status)
        error.details.add().Pack(SkillErrorInfo(error_type=SkillErrorInfo.ERROR_TYPE_SKILL))
        op.operation.done = True
        log.info("%s %s failed: %s", op.name, step, text)

    def _extended(
        self, exc: BaseException, code: int, step: str, text: str, request: Request
    ) -> ExtendedStatus:
        """The failure's ExtendedStatus, its component the skill's id (§8.2)."""
        if isinstance(exc, SkillError):
            raised = ExtendedStatus()
            raised.CopyFrom(exc.status)
            if not raised.status_code.component:
                raised.status_code.component = self.skill.id
                status = raised
            elif raised.status_code.component != self.skill.id:
                status = ExtendedStatus(title=raised.title, severity=ExtendedStatus.ERROR)
                status.status_code.component = self.skill.id
                status.status_code.code = raised.status_code.code
                status.context.append(raised)
            else:
                status = raised
            if not status.title:
                status.title = f"{status.status_code.component}:{status.status_code.code}"
        else:
            status = ExtendedStatus(
                title=f"skill {self.skill.id} raised an error during {step}",
                severity=ExtendedStatus.ERROR,
            )
            status.status_code.component = self.skill.id
            status.status_code.code = code
            status.user_report.message = text
        if not status.HasField("timestamp"):
            status.timestamp.CopyFrom(_now())
        if request.HasField("context") and not status.related_to.HasField("log_context"):
            status.related_to.log_context.CopyFrom(request.context)
        return status


def _now() -> timestamp_pb2.Timestamp:
    now = timestamp_pb2.Timestamp()
    now.GetCurrentTime()
    return now
