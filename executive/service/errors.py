"""Domain errors → gRPC status, in one place.

    ExecutiveError (executive.errors)   → its `grpc_code`, message, ExtendedStatus in details
    anything else                       → INTERNAL (a bug), logged with its traceback

Every servicer method is wrapped by `translate_errors`, so codes are the same across RPCs.
"""

from __future__ import annotations

import functools
import logging
from collections.abc import Awaitable, Callable
from typing import Any, TypeVar

import grpc
from google.protobuf import any_pb2
from google.rpc import code_pb2, status_pb2
from grpc_status import rpc_status

from executive.errors import CODE_INTERNAL, COMPONENT, ExecutiveError, ExtendedStatus

log = logging.getLogger("executive.service")

T = TypeVar("T")


def to_status(exc: ExecutiveError) -> status_pb2.Status:
    detail = any_pb2.Any()
    detail.Pack(exc.extended_status())
    return status_pb2.Status(code=exc.grpc_code, message=exc.message, details=[detail])


def internal_status(exc: BaseException) -> status_pb2.Status:
    extended = ExtendedStatus(
        title=f"internal error: {type(exc).__name__}", severity=ExtendedStatus.ERROR
    )
    extended.status_code.component = COMPONENT
    extended.status_code.code = CODE_INTERNAL
    detail = any_pb2.Any()
    detail.Pack(extended)
    return status_pb2.Status(code=code_pb2.INTERNAL, message=extended.title, details=[detail])


def translate_errors(
    method: Callable[..., Awaitable[T]],
) -> Callable[..., Awaitable[T]]:
    """Wrap a servicer method so that errors reach the client as rich statuses."""

    @functools.wraps(method)
    async def wrapper(self: Any, request: Any, context: grpc.aio.ServicerContext) -> T:
        try:
            return await method(self, request, context)
        except ExecutiveError as exc:
            await context.abort_with_status(rpc_status.to_status(to_status(exc)))
        except (grpc.aio.AbortError, grpc.RpcError):
            raise
        except Exception as exc:
            log.exception("unexpected error in %s", method.__name__)
            await context.abort_with_status(rpc_status.to_status(internal_status(exc)))
        raise AssertionError("unreachable")

    return wrapper
