"""What every CLI command shares: consoles, defaults, picking an operation."""

from __future__ import annotations

from pathlib import Path

from executive_pb.intrinsic.executive import behavior_tree_pb2, run_metadata_pb2
from google.longrunning import operations_pb2
from rich.console import Console

from bt.model import NodeInfo, TreeIndex
from eventstore import is_database_url
from executive.client import ExecutiveClient, metadata_of

S = run_metadata_pb2.RunMetadata.State

DEFAULT_DB = "executive.db"
DEFAULT_LISTEN = "127.0.0.1:50051"
DB_HELP = "the event log: a SQLite file, or a postgresql+asyncpg://USER@HOST:PORT/DB URL"

console = Console()
errors = Console(stderr=True)


def log_location(db: str) -> Path | str:
    """What `--db` names: a PostgreSQL URL as it is, else a SQLite file's path."""
    return db if is_database_url(db) else Path(db)


def existing_log(db: str) -> Path | str:
    """`log_location(db)`, exiting with a message if it is a file that does not exist (opening
    would create an empty log)."""
    location = log_location(db)
    if isinstance(location, Path) and not location.exists():
        raise SystemExit(f"no event log at {db}")
    return location


def only_operation(client: ExecutiveClient) -> str:
    """The name of the one operation that exists; exits with a message if there are several."""
    ops = client.list()
    if len(ops) != 1:
        raise SystemExit(f"{len(ops)} operations exist; name one")
    return ops[0].name


def node_label(info: NodeInfo) -> str:
    node = info.node
    return f"{node.name or '#' + str(info.key[1])} ({info.key[0]}:{info.key[1]})"


def find_node(tree: behavior_tree_pb2.BehaviorTree, ref: str) -> NodeInfo:
    """A node by name, or by TREE_ID:NODE_ID; exits with a message naming what is wrong."""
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


def describe_stop(op: operations_pb2.Operation) -> None:
    """One line on where an operation stopped: its state and, if suspended, why and where."""
    md = metadata_of(op)
    line = f"{op.name}: {S.Name(md.operation_state)}"
    if md.operation_state == S.SUSPENDED and md.HasField("diagnostics"):
        notice = md.diagnostics
        ref = notice.related_to.behavior_tree_node
        if ref.tree_id:
            line += (
                f" at {node_label(TreeIndex(md.behavior_tree).info((ref.tree_id, ref.node_id)))}"
            )
        line += f" ({notice.title})"
    console.print(line)
