"""Behavior trees: the index over a tree, its loader, CEL, the event-sourced engine, rendering."""

__all__ = [
    "cel",
    "engine",
    "fast_forward",
    "load",
    "model",
    "paths",
    "render",
    "resources",
    "signature",
    "state",
    "status",
    "values",
]
