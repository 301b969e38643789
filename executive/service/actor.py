"""Who is calling: the authenticated principal, the gRPC peer and the caller's metadata, for
the audit trail."""

from __future__ import annotations

from contextvars import ContextVar
from typing import TYPE_CHECKING

import grpc

from executive.application import Actor

if TYPE_CHECKING:
    from executive.service.auth import Principal

# Metadata that must never be written to the log.
_SECRET_KEYS = frozenset({"authorization", "cookie", "x-api-key"})

# The principal the guard (executive.service.guard) authenticated for the call being served.
CALLER: ContextVar[Principal | None] = ContextVar("CALLER", default=None)


def actor_of(context: grpc.aio.ServicerContext) -> Actor:
    metadata: dict[str, str] = {}
    for key, value in context.invocation_metadata() or ():
        if key in _SECRET_KEYS or key.endswith("-bin"):
            continue
        metadata[key] = value if isinstance(value, str) else value.decode(errors="replace")
    caller = CALLER.get()
    principal = caller.name if caller is not None else ""
    return Actor(peer=context.peer() or "", metadata=metadata, principal=principal)
