"""Who is calling: the gRPC peer and the caller's metadata, for the audit trail."""

from __future__ import annotations

import grpc

from executive.application import Actor

# Metadata that must never be written to the log.
_SECRET_KEYS = frozenset({"authorization", "cookie", "x-api-key"})


def actor_of(context: grpc.aio.ServicerContext) -> Actor:
    metadata: dict[str, str] = {}
    for key, value in context.invocation_metadata() or ():
        if key in _SECRET_KEYS or key.endswith("-bin"):
            continue
        metadata[key] = value if isinstance(value, str) else value.decode(errors="replace")
    return Actor(peer=context.peer() or "", metadata=metadata)
