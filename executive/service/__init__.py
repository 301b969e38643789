"""The gRPC side of the executive: one servicer per service, and the server that hosts them."""

__all__ = [
    "actor",
    "audit_servicer",
    "auth",
    "blackboard_servicer",
    "catalog_servicer",
    "decoding",
    "errors",
    "executive_servicer",
    "guard",
    "health",
    "limits",
    "roles",
    "server",
    "tls",
    "world_servicer",
]
