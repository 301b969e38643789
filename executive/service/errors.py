"""Domain errors → gRPC status, in one place.

    ExecutiveError (executive.errors)   → its `grpc_code`, message, ExtendedStatus in details
    an event-log error                  → UNAVAILABLE, ABORTED or DATA_LOSS (`log_error`)
    anything else                       → INTERNAL (a bug), logged with its traceback

Every servicer method is wrapped by `translate_errors`, so codes are the same across RPCs.
It also runs the method to its end when the client goes away mid-call (see `_run_to_end`).
"""

from __future__ import annotations

import asyncio
import functools
import logging
from collections.abc import Awaitable, Callable
from typing import Any, TypeVar, overload

import grpc
from google.protobuf import any_pb2
from google.rpc import code_pb2, status_pb2
from grpc_status import rpc_status

from executive.errors import CODE_INTERNAL, COMPONENT, ExecutiveError, ExtendedStatus, log_error

log = logging.getLogger("executive.service")

T = TypeVar("T")


# A message quotes what the client sent (a name, a key); the status travels in trailers, which
# clients refuse beyond 8 KiB (RESOURCE_EXHAUSTED), so a long echo is cut.
MAX_MESSAGE_CHARS = 1000


def shortened(text: str) -> str:
    if len(text) <= MAX_MESSAGE_CHARS:
        return text
    return f"{text[:MAX_MESSAGE_CHARS]}... ({len(text)} characters)"


def to_status(exc: ExecutiveError) -> status_pb2.Status:
    extended = ExtendedStatus()
    extended.CopyFrom(exc.extended_status())
    extended.title = shortened(extended.title)
    if extended.HasField("user_report"):
        extended.user_report.message = shortened(extended.user_report.message)
    detail = any_pb2.Any()
    detail.Pack(extended)
    return status_pb2.Status(code=exc.grpc_code, message=shortened(exc.message), details=[detail])


def internal_status(exc: BaseException) -> status_pb2.Status:
    extended = ExtendedStatus(
        title=f"internal error: {type(exc).__name__}", severity=ExtendedStatus.ERROR
    )
    extended.status_code.component = COMPONENT
    extended.status_code.code = CODE_INTERNAL
    detail = any_pb2.Any()
    detail.Pack(extended)
    return status_pb2.Status(code=code_pb2.INTERNAL, message=extended.title, details=[detail])


Method = TypeVar("Method", bound=Callable[..., Awaitable[Any]])


@overload
def translate_errors(method: Method) -> Method: ...
@overload
def translate_errors(*, run_to_end: bool) -> Callable[[Method], Method]: ...
def translate_errors(
    method: Callable[..., Awaitable[T]] | None = None, *, run_to_end: bool = True
) -> Any:
    """Wrap a servicer method so that errors reach the client as rich statuses.

    Used bare, the method also runs to its end when its client goes away (see
    `_run_to_end`); `@translate_errors(run_to_end=False)` is for a query that may wait
    long (WaitOperation), which has nothing to finish once nobody listens.
    """
    if method is None:
        return functools.partial(translate_errors, run_to_end=run_to_end)
    name = method.__name__

    @functools.wraps(method)
    async def wrapper(self: Any, request: Any, context: grpc.aio.ServicerContext) -> T:
        try:
            call = method(self, request, context)
            return await (_run_to_end(call, name) if run_to_end else call)
        except ExecutiveError as exc:
            await context.abort_with_status(rpc_status.to_status(to_status(exc)))
        except (grpc.aio.AbortError, grpc.RpcError):
            raise
        except Exception as exc:
            store_error = log_error(exc)
            if store_error is not None:
                log.warning("%s: %s", name, store_error.message)
                await context.abort_with_status(rpc_status.to_status(to_status(store_error)))
            log.exception("unexpected error in %s", name)
            await context.abort_with_status(rpc_status.to_status(internal_status(exc)))
        raise AssertionError("unreachable")

    return wrapper


# Methods whose client went away before they ended, kept referenced until they do.
_unfinished: set[asyncio.Task[Any]] = set()


async def _run_to_end(call: Awaitable[T], name: str) -> T:
    """Await `call` in a task of its own that a cancelled caller does not cancel.

    gRPC cancels a handler when its client hangs up or its deadline passes. A command
    stopped there could be between its append and folding it (the log would have events
    its operation's state has not) or between committing a skill call and starting it:
    so the command runs to its end, and only the answer is lost, as the client chose.
    """
    task = asyncio.ensure_future(call)
    try:
        return await asyncio.shield(task)
    except asyncio.CancelledError:
        if not task.done():
            _unfinished.add(task)
            task.add_done_callback(functools.partial(_finished, name))
        raise


def _finished(name: str, task: asyncio.Task[Any]) -> None:
    _unfinished.discard(task)
    if not task.cancelled() and isinstance(task.exception(), Exception):
        exc = task.exception()
        if not isinstance(exc, ExecutiveError):
            log.error("%s failed after its client went away", name, exc_info=exc)


async def wait_for_unfinished() -> None:
    """Let commands whose clients went away end (before the log closes)."""
    if _unfinished:
        await asyncio.wait(set(_unfinished))
