"""The `executive` command line: serve, run a tree, manage operations, export the log."""

from __future__ import annotations

import argparse
import asyncio
import json
import sys
from collections import Counter
from pathlib import Path

import grpc
from executive_pb.intrinsic.executive import behavior_tree_pb2, run_metadata_pb2
from executive_pb.intrinsic.status import extended_status_pb2
from google.longrunning import operations_pb2
from google.protobuf import text_format
from rich.console import Console
from rich.live import Live
from rich.table import Table

from executive.client import STOPPED, ExecutiveClient, metadata_of, read_tree, state_of
from executive.runtime import EmbeddedExecutive, ServeConfig, serve

S = run_metadata_pb2.RunMetadata.State
NodeState = behavior_tree_pb2.BehaviorTree.Node.State
DEFAULT_DB = "executive.db"
DEFAULT_LISTEN = "127.0.0.1:50051"

console = Console()
errors = Console(stderr=True)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="executive", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("serve", help="serve the gRPC API")
    p.add_argument("--db", default=DEFAULT_DB, help="SQLite event log (default %(default)s)")
    p.add_argument("--listen", default=DEFAULT_LISTEN, help="HOST:PORT (default %(default)s)")
    p.add_argument(
        "--max-operations",
        type=int,
        default=1,
        help="operations that may exist at once (default %(default)s)",
    )

    p = sub.add_parser("run", help="load a tree, run it to the end, print the outcome")
    p.add_argument("tree", help="behavior tree as .textproto or .json")
    p.add_argument("--server", help="HOST:PORT of a running executive (default: embedded)")
    p.add_argument("--db", default=DEFAULT_DB, help="log of the embedded executive")
    p.add_argument("--timeout", type=float, default=600.0, help="seconds to wait")

    p = sub.add_parser("ops", help="list, inspect and control operations")
    p.add_argument(
        "action", choices=["list", "get", "suspend", "resume", "cancel", "reset", "delete"]
    )
    p.add_argument("name", nargs="?", help="operation name (default: the only one)")
    p.add_argument("--server", default=DEFAULT_LISTEN)
    p.add_argument("--keep-blackboard", action="store_true", help="reset: keep the blackboard")

    p = sub.add_parser("log", help="read the event log")
    log_sub = p.add_subparsers(dest="log_command", required=True)
    e = log_sub.add_parser("export", help="write every event as a JSON line")
    e.add_argument("--db", default=DEFAULT_DB)
    e.add_argument("--stream", help="only this stream (e.g. operation-NAME)")
    e.add_argument("-o", "--output", help="file to write (default: standard output)")
    return parser


# -- run ------------------------------------------------------------------------------------


def _progress(op: operations_pb2.Operation) -> Table:
    md = metadata_of(op)
    counts: Counter[str] = Counter()
    running: list[str] = []
    _walk_nodes(md.behavior_tree, counts, running)
    table = Table(show_header=False, box=None)
    table.add_row("operation", op.name)
    table.add_row("state", S.Name(md.operation_state))
    table.add_row("nodes", ", ".join(f"{k.lower()} {v}" for k, v in sorted(counts.items())))
    table.add_row("running", ", ".join(running[:6]) or "-")
    return table


def _walk_nodes(
    tree: behavior_tree_pb2.BehaviorTree, counts: Counter[str], running: list[str]
) -> None:
    from bt.model import TreeIndex

    for (_tree_id, node_id), info in TreeIndex(tree).nodes.items():
        state = NodeState.Name(info.node.state) if info.node.HasField("state") else "ACCEPTED"
        counts[state] += 1
        if info.node.state == NodeState.RUNNING and info.kind == "task":
            running.append(info.node.name or f"{info.node.task.call_behavior.skill_id}#{node_id}")


def _outcome(op: operations_pb2.Operation) -> int:
    state = state_of(op)
    md = metadata_of(op)
    seconds = md.execution_time.ToTimedelta().total_seconds()
    if state == S.SUCCEEDED:
        console.print(f"[green]SUCCEEDED[/] {op.name} in {seconds:.3f} s")
        return 0
    if state == S.FAILED:
        title = op.error.message
        for detail in op.error.details:
            status = extended_status_pb2.ExtendedStatus()
            if detail.Unpack(status):
                node = status.related_to.behavior_tree_node
                title = f"{status.title} (tree {node.tree_id}, node {node.node_id})"
        console.print(f"[red]FAILED[/] {op.name}: {title}")
        return 1
    console.print(f"[yellow]{S.Name(state)}[/] {op.name}")
    return 1 if state != S.SUSPENDED else 0


def _run_on(address: str, tree: behavior_tree_pb2.BehaviorTree, timeout: float) -> int:
    with ExecutiveClient(address) as client:
        for existing in client.list():
            if state_of(existing) in STOPPED or state_of(existing) == S.ACCEPTED:
                console.print(f"deleting the previous operation {existing.name}")
                client.delete(existing.name)
        op = client.create(tree)
        client.start(op.name)
        with Live(_progress(op), console=console, transient=True, refresh_per_second=8) as live:
            op = client.wait_stopped(
                op.name, timeout=timeout, on_poll=lambda o: live.update(_progress(o))
            )
        return _outcome(op)


def cmd_run(args: argparse.Namespace) -> int:
    tree = read_tree(args.tree)
    if args.server:
        return _run_on(args.server, tree, args.timeout)
    config = ServeConfig(db=Path(args.db), listen="127.0.0.1:0")
    with EmbeddedExecutive(config) as embedded:
        console.print(f"embedded executive on {embedded.address}, log {args.db}")
        return _run_on(embedded.address, tree, args.timeout)


# -- ops ------------------------------------------------------------------------------------


def cmd_ops(args: argparse.Namespace) -> int:
    with ExecutiveClient(args.server) as client:
        if args.action == "list":
            table = Table("name", "state", "tree")
            for op in client.list():
                md = metadata_of(op)
                table.add_row(op.name, S.Name(md.operation_state), md.behavior_tree.name)
            console.print(table)
            return 0
        name = args.name or _only_operation(client)
        if args.action == "get":
            console.print(text_format.MessageToString(metadata_of(client.get(name))))
            return 0
        action = {
            "suspend": lambda: client.suspend(name),
            "resume": lambda: client.resume(name),
            "cancel": lambda: client.cancel(name),
            "reset": lambda: client.reset(name, keep_blackboard=args.keep_blackboard),
            "delete": lambda: client.delete(name),
        }[args.action]
        action()
        if args.action != "delete":
            console.print(f"{name}: {S.Name(state_of(client.get(name)))}")
        return 0


def _only_operation(client: ExecutiveClient) -> str:
    ops = client.list()
    if len(ops) != 1:
        raise SystemExit(f"{len(ops)} operations exist; name one")
    return ops[0].name


# -- log ------------------------------------------------------------------------------------


async def _export(db: str, stream: str | None, out: object) -> int:
    from eventstore import open_sqlite
    from executive.codec import to_json_line

    async with await open_sqlite(db) as store:
        records = await store.read_stream(stream) if stream else await store.read_all()
    for record in records:
        print(json.dumps(to_json_line(record)), file=out)  # type: ignore[arg-type]
    return 0


def cmd_log(args: argparse.Namespace) -> int:
    if not Path(args.db).exists():
        raise SystemExit(f"no event log at {args.db}")
    if args.output:
        with open(args.output, "w") as out:
            return asyncio.run(_export(args.db, args.stream, out))
    return asyncio.run(_export(args.db, args.stream, sys.stdout))


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "serve":
            asyncio.run(
                serve(
                    ServeConfig(
                        db=Path(args.db), listen=args.listen, max_operations=args.max_operations
                    )
                )
            )
            return 0
        handler = {"run": cmd_run, "ops": cmd_ops, "log": cmd_log}[args.command]
        return handler(args)
    except grpc.RpcError as exc:
        errors.print(f"[red]{exc.code().name}[/]: {exc.details()}")  # type: ignore[attr-defined]
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # e.g. `executive log export | head`
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
