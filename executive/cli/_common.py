"""What every CLI command shares: consoles, defaults, picking an operation."""

from __future__ import annotations

from rich.console import Console

from executive.client import ExecutiveClient

DEFAULT_DB = "executive.db"
DEFAULT_LISTEN = "127.0.0.1:50051"

console = Console()
errors = Console(stderr=True)


def only_operation(client: ExecutiveClient) -> str:
    """The name of the one operation that exists; exits with a message if there are several."""
    ops = client.list()
    if len(ops) != 1:
        raise SystemExit(f"{len(ops)} operations exist; name one")
    return ops[0].name
