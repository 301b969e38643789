"""The gRPC side of the executive: one servicer per service, and the server that hosts them."""

__all__ = [
    "actor",
    "audit_servicer",
    "blackboard_servicer",
    "catalog_servicer",
    "decoding",
    "errors",
    "executive_servicer",
    "health",
    "server",
    "world_servicer",
]
