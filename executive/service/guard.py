"""The one gate every RPC passes (health and reflection excepted): who is calling, may they,
and is what they ask within the limits.

    no, unknown or expired credentials      → UNAUTHENTICATED (not logged: anyone can send them)
    a role below the table's (roles.py)     → PERMISSION_DENIED, logged as a rejected command
    too many requests or open streams       → RESOURCE_EXHAUSTED
    a tree or blackboard value too big      → INVALID_ARGUMENT, logged as a rejected command

The caller's principal is put in `CALLER` for the servicer, whose `actor_of` records it with
every command.
"""

from __future__ import annotations

import contextlib
import inspect
import logging
from collections import Counter
from collections.abc import AsyncIterator, Awaitable, Callable
from typing import Any

import grpc
from google.protobuf.message import Message
from google.rpc import code_pb2

from executive.application import Executive
from executive.errors import ExecutiveError
from executive.service.actor import CALLER, actor_of
from executive.service.auth import Authenticator, Principal, Unauthenticated
from executive.service.limits import Limits, TokenBucket, tree_size
from executive.service.roles import Role, is_open, required_role

log = logging.getLogger("executive.guard")

# Calls that stay open while the caller waits: counted against max_streams_per_principal.
_STREAMS = frozenset(
    {
        "/executive.v1.Audit/StreamEvents",
        "/intrinsic_proto.executive.ExecutiveService/WaitOperation",
    }
)


class PermissionDeniedError(ExecutiveError):
    grpc_code = code_pb2.PERMISSION_DENIED


class LimitExceededError(ExecutiveError):
    grpc_code = code_pb2.INVALID_ARGUMENT


class Guard(grpc.aio.ServerInterceptor):
    def __init__(self, app: Executive, authenticator: Authenticator, limits: Limits) -> None:
        self.app = app
        self.authenticator = authenticator
        self.limits = limits
        self._buckets: dict[str, TokenBucket] = {}
        self._open_streams: Counter[str] = Counter()

    async def intercept_service(
        self,
        continuation: Callable[[grpc.HandlerCallDetails], Awaitable[grpc.RpcMethodHandler]],
        handler_call_details: grpc.HandlerCallDetails,
    ) -> grpc.RpcMethodHandler:
        handler = await continuation(handler_call_details)
        method = handler_call_details.method
        if handler is None or is_open(method):
            return handler
        kinds = {
            "unary_unary": grpc.unary_unary_rpc_method_handler,
            "unary_stream": grpc.unary_stream_rpc_method_handler,
            "stream_unary": grpc.stream_unary_rpc_method_handler,
            "stream_stream": grpc.stream_stream_rpc_method_handler,
        }
        for kind, make in kinds.items():
            behavior = getattr(handler, kind)
            if behavior is not None:
                return make(
                    self._guarded(behavior, method, streamed_request=kind.startswith("stream")),
                    request_deserializer=handler.request_deserializer,
                    response_serializer=handler.response_serializer,
                )
        return handler

    def _guarded(
        self, behavior: Callable[..., Any], method: str, *, streamed_request: bool
    ) -> Callable[..., Any]:
        """`behavior` behind the checks, of the same kind (gRPC tells generators from
        coroutines)."""
        counted = method in _STREAMS

        if inspect.isasyncgenfunction(behavior):

            async def stream(request: Any, context: grpc.aio.ServicerContext) -> AsyncIterator[Any]:
                principal = await self._admit(
                    method, None if streamed_request else request, context
                )
                with self._stream_slot(principal, method, counted) as refused:
                    if refused:
                        await context.abort(grpc.StatusCode.RESOURCE_EXHAUSTED, refused)
                    async for response in behavior(request, context):
                        yield response

            return stream

        async def call(request: Any, context: grpc.aio.ServicerContext) -> Any:
            principal = await self._admit(method, None if streamed_request else request, context)
            with self._stream_slot(principal, method, counted) as refused:
                if refused:
                    await context.abort(grpc.StatusCode.RESOURCE_EXHAUSTED, refused)
                result = behavior(request, context)
                return await result if inspect.isawaitable(result) else result

        return call

    async def _admit(
        self, method: str, request: Message | None, context: grpc.aio.ServicerContext
    ) -> Principal:
        command = method.rsplit("/", 1)[-1]
        try:
            principal = self.authenticator.principal(_authorization(context), _common_name(context))
        except Unauthenticated as exc:
            await context.abort(grpc.StatusCode.UNAUTHENTICATED, f"{command}: {exc}")
            raise  # abort raised already; this line tells type checkers so
        CALLER.set(principal)
        # Before the role check: refused calls count too (each is written to the log).
        bucket = self._buckets.setdefault(
            principal.name,
            TokenBucket(self.limits.requests_per_second, self.limits.request_burst),
        )
        if not bucket.take():
            await context.abort(
                grpc.StatusCode.RESOURCE_EXHAUSTED,
                f"{command}: {principal.name} exceeds the request rate limit "
                f"({self.limits.requests_per_second:g}/s, bursts of {self.limits.request_burst})",
            )
        needed = required_role(method)
        if principal.role < needed:
            has = principal.role.label if principal.role is not Role.NONE else "no role"
            await self._refuse(
                context,
                command,
                request,
                PermissionDeniedError(
                    f"{command} needs the {needed.label} role; {principal.name} has {has}"
                ),
            )
        problem = self._too_big(command, request)
        if problem is not None:
            await self._refuse(context, command, request, LimitExceededError(problem))
        return principal

    def _too_big(self, command: str, request: Message | None) -> str | None:
        limits = self.limits
        if command == "CreateOperation" and request is not None:
            nodes, depth = tree_size(request)
            if nodes > limits.max_tree_nodes:
                return (
                    f"behavior_tree: {nodes} nodes exceed the limit of {limits.max_tree_nodes} "
                    "(max_tree_nodes)"
                )
            if depth > limits.max_tree_depth:
                return (
                    f"behavior_tree: nested {depth} nodes deep, beyond the limit of "
                    f"{limits.max_tree_depth} (max_tree_depth)"
                )
        if command == "UpdateBlackboardValue" and request is not None:
            size = request.value.value.ByteSize()  # type: ignore[attr-defined]
            if size > limits.max_blackboard_value_bytes:
                return (
                    f"value: {size} bytes exceed the limit of {limits.max_blackboard_value_bytes} "
                    "(max_blackboard_value_bytes)"
                )
        return None

    async def _refuse(
        self,
        context: grpc.aio.ServicerContext,
        command: str,
        request: Message | None,
        error: ExecutiveError,
    ) -> None:
        """Log the refused command with its principal, then answer it."""
        try:
            await self.app.record_rejection(actor_of(context).record(command, request), error)
        except Exception:  # the answer must not wait on a log that cannot be written
            log.exception("could not record the refused %s", command)
        await context.abort(grpc.StatusCode(_status_code(error.grpc_code)), error.message)

    @contextlib.contextmanager
    def _stream_slot(self, principal: Principal, method: str, counted: bool) -> Any:
        """Yields None when the call may go on, else why not; counts the open streams."""
        if not counted:
            yield None
            return
        limit = self.limits.max_streams_per_principal
        if self._open_streams[principal.name] >= limit:
            yield (
                f"{method.rsplit('/', 1)[-1]}: {principal.name} has {limit} streams open, the "
                "limit (max_streams_per_principal); close one first"
            )
            return
        self._open_streams[principal.name] += 1
        try:
            yield None
        finally:
            self._open_streams[principal.name] -= 1


def _status_code(code: int) -> tuple[int, str]:
    for status in grpc.StatusCode:
        if status.value[0] == code:
            return status.value
    return grpc.StatusCode.UNKNOWN.value


def _authorization(context: grpc.aio.ServicerContext) -> str | None:
    for key, value in context.invocation_metadata() or ():
        if key == "authorization":
            return value if isinstance(value, str) else value.decode(errors="replace")
    return None


def _common_name(context: grpc.aio.ServicerContext) -> str | None:
    names = context.auth_context().get("x509_common_name") or []
    return names[0].decode(errors="replace") if names else None
