"""What every CLI command shares: consoles, defaults, naming an operation, one-line stops.

This module is imported to build the parser (`executive --help`), so it imports only what is
light; protobuf, gRPC and the project's packages are imported by the functions that need them.

Everything a user or a tree supplies (operation, tree and node names, messages, values) is
printed through rich as `Text` or passed through `rich.markup.escape`: a node named `[/]` is
text, not markup.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from typing import TYPE_CHECKING

from rich.console import Console
from rich.markup import escape

if TYPE_CHECKING:
    from executive_pb.intrinsic.executive import behavior_tree_pb2
    from google.longrunning import operations_pb2
    from rich.table import Column

    from bt.model import NodeInfo
    from executive.client import ExecutiveClient

__all__ = [
    "DEFAULT_DB",
    "DEFAULT_LISTEN",
    "console",
    "describe_stop",
    "errors",
    "escape",
    "find_node",
    "is_whole_name",
    "name_column",
    "node_label",
    "only_operation",
    "operation_named",
    "pick_name",
    "stop_line",
]

DEFAULT_DB = "executive.db"
DEFAULT_LISTEN = "127.0.0.1:50051"

console = Console()
errors = Console(stderr=True)

# The executive names operations with UUIDs: a whole one needs no look-up.
_WHOLE_NAME = re.compile(r"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}")
_SHOWN_CANDIDATES = 10


def pick_name(given: str, names: Iterable[str], what: str = "operation") -> str:
    """The one name that is `given` or starts with it (as git takes a short hash).

    Exits with status 2 and a message listing the candidates when none or several match.
    """
    known = list(dict.fromkeys(names))
    if given in known:
        return given
    found = [name for name in known if name.startswith(given)]
    if len(found) == 1:
        return found[0]
    if found:
        problem = f"{given!r} is ambiguous: {len(found)} {what}s start with it"
        shown = found
    else:
        problem = f"no {what} is named or starts with {given!r}"
        shown = known
    listing = ", ".join(shown[:_SHOWN_CANDIDATES])
    if len(shown) > _SHOWN_CANDIDATES:
        listing += f", … ({len(shown) - _SHOWN_CANDIDATES} more)"
    candidates = f" ({listing})" if found else f"; {what}s: {listing}" if shown else ""
    errors.print(f"[red]NOT_FOUND[/]: {escape(problem + candidates)}")
    raise SystemExit(2)


def is_whole_name(given: str) -> bool:
    return _WHOLE_NAME.fullmatch(given) is not None


def operation_named(client: ExecutiveClient, given: str | None) -> str:
    """The live operation `given` names (whole or a unique prefix), or the only one."""
    if given is None:
        return only_operation(client)
    if is_whole_name(given):
        return given
    return pick_name(given, (op.name for op in client.list()))


def only_operation(client: ExecutiveClient) -> str:
    """The name of the one operation that exists; exits with a message if there are several."""
    ops = client.list()
    if len(ops) != 1:
        raise SystemExit(f"{len(ops)} operations exist; name one (a unique prefix will do)")
    return ops[0].name


def node_label(info: NodeInfo) -> str:
    node = info.node
    return f"{node.name or '#' + str(info.key[1])} ({info.key[0]}:{info.key[1]})"


def find_node(tree: behavior_tree_pb2.BehaviorTree, ref: str) -> NodeInfo:
    """A node by name, or by TREE_ID:NODE_ID; exits with a message naming what is wrong."""
    from bt.model import TreeIndex

    index = TreeIndex(tree)
    if ":" in ref:
        tree_id, _, node_id = ref.rpartition(":")
        if node_id.isdigit() and (tree_id, int(node_id)) in index.nodes:
            return index.info((tree_id, int(node_id)))
    found = [info for info in index.nodes.values() if info.node.name == ref]
    if len(found) == 1:
        return found[0]
    if not found:
        raise SystemExit(f"no node named {ref!r} (give a node name or TREE_ID:NODE_ID)")
    places = ", ".join(f"{i.key[0]}:{i.key[1]}" for i in found)
    raise SystemExit(f"{len(found)} nodes are named {ref!r} ({places}); give TREE_ID:NODE_ID")


def stop_line(op: operations_pb2.Operation) -> str:
    """Where an operation stopped, as plain text: its state and, if suspended, why and where."""
    from executive_pb.intrinsic.executive import run_metadata_pb2

    from bt.model import TreeIndex
    from executive.client import metadata_of

    state = run_metadata_pb2.RunMetadata.State
    md = metadata_of(op)
    line = f"{op.name}: {state.Name(md.operation_state)}"
    if md.operation_state == state.SUSPENDED and md.HasField("diagnostics"):
        notice = md.diagnostics
        ref = notice.related_to.behavior_tree_node
        if ref.tree_id:
            where = TreeIndex(md.behavior_tree).info((ref.tree_id, ref.node_id))
            line += f" at {node_label(where)}"
        line += f" ({notice.title})"
    return line


def describe_stop(op: operations_pb2.Operation) -> None:
    """Prints `stop_line`."""
    console.print(escape(stop_line(op)))


def name_column(names: Iterable[str], header: str = "name") -> Column:
    """A table column that shows every name whole, however narrow the terminal: other columns
    wrap instead (a cut name is one no command accepts)."""
    from rich.table import Column

    return Column(header, no_wrap=True, min_width=max((len(n) for n in names), default=0))
