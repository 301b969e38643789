"""`executive breakpoints ...` and `executive nodes ...`: debugging controls of an operation.

Nodes are named by their `name` or as TREE_ID:NODE_ID (sub-trees and condition trees have their
own tree ids).
"""

from __future__ import annotations

import argparse

from rich.markup import escape

from executive.cli._common import DEFAULT_LISTEN, console, find_node, node_label, operation_named


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("breakpoints", help="list, add and remove breakpoints of an operation")
    p.add_argument("action", choices=["ls", "add", "rm"])
    p.add_argument("node", nargs="?", help="add/rm: node name or TREE_ID:NODE_ID (rm: or 'all')")
    p.add_argument("--op", help="operation name or a unique prefix (default: the only one)")
    p.add_argument("--after", action="store_true", help="add: suspend after the node finishes")
    p.add_argument("--server", default=DEFAULT_LISTEN)
    p.set_defaults(handler=cmd_breakpoints)

    p = sub.add_parser("nodes", help="list nodes; disable or enable one (skipped when disabled)")
    p.add_argument("action", choices=["ls", "disable", "enable"])
    p.add_argument("node", nargs="?", help="node name or TREE_ID:NODE_ID")
    p.add_argument("--op", help="operation name or a unique prefix (default: the only one)")
    p.add_argument(
        "--result",
        choices=["succeeded", "failed"],
        help="disable: the state the skipped node reports (default: succeeded, failed in a "
        "fallback)",
    )
    p.add_argument("--server", default=DEFAULT_LISTEN)
    p.set_defaults(handler=cmd_nodes)


def cmd_breakpoints(args: argparse.Namespace) -> int:
    from executive_pb.intrinsic.executive import behavior_tree_pb2
    from rich.table import Table
    from rich.text import Text

    from bt.model import TreeIndex
    from executive.client import ExecutiveClient, metadata_of

    Breakpoint = behavior_tree_pb2.BehaviorTree.Breakpoint
    with ExecutiveClient(args.server) as client:
        name = operation_named(client, args.op)
        tree = metadata_of(client.get(name)).behavior_tree
        if args.action == "ls":
            index = TreeIndex(tree)
            table = Table("node", "type")
            for bp in client.breakpoints(name):
                label = node_label(index.info((bp.tree_id, bp.node_id)))
                table.add_row(Text(label), Breakpoint.Type.Name(bp.type))
            console.print(table)
            return 0
        if not args.node:
            raise SystemExit(f"breakpoints {args.action}: name a node")
        if args.action == "rm" and args.node == "all":
            client.remove_all_breakpoints(name)
            console.print(escape(f"{name}: every breakpoint removed"))
            return 0
        info = find_node(tree, args.node)
        if args.action == "add":
            kind = Breakpoint.AFTER if args.after else Breakpoint.BEFORE
            client.add_breakpoint(name, info.key[0], info.key[1], kind)
            kind_name = Breakpoint.Type.Name(kind)
            console.print(escape(f"{name}: breakpoint {kind_name} {node_label(info)}"))
        else:
            client.remove_breakpoint(name, info.key[0], info.key[1])
            console.print(escape(f"{name}: breakpoint at {node_label(info)} removed"))
        return 0


def cmd_nodes(args: argparse.Namespace) -> int:
    from executive_pb.intrinsic.executive import behavior_tree_pb2
    from rich.table import Table
    from rich.text import Text

    from bt.model import TreeIndex
    from executive.client import ExecutiveClient, metadata_of

    Breakpoint = behavior_tree_pb2.BehaviorTree.Breakpoint
    Settings = behavior_tree_pb2.BehaviorTree.Node.ExecutionSettings
    with ExecutiveClient(args.server) as client:
        name = operation_named(client, args.op)
        tree = metadata_of(client.get(name)).behavior_tree
        if args.action == "ls":
            table = Table("node", "kind", "state", "mode", "breakpoint")
            Node = behavior_tree_pb2.BehaviorTree.Node
            for info in TreeIndex(tree).nodes.values():
                decorators = info.node.decorators
                table.add_row(
                    Text(node_label(info)),
                    info.kind,
                    Node.State.Name(info.node.state) if info.node.HasField("state") else "",
                    Settings.Mode.Name(decorators.execution_settings.mode)
                    if decorators.HasField("execution_settings")
                    else "",
                    Breakpoint.Type.Name(decorators.breakpoint)
                    if decorators.HasField("breakpoint")
                    else "",
                )
            console.print(table)
            return 0
        if not args.node:
            raise SystemExit(f"nodes {args.action}: name a node")
        info = find_node(tree, args.node)
        settings = Settings(mode=Settings.DISABLED if args.action == "disable" else Settings.NORMAL)
        if args.action == "disable" and args.result:
            settings.disabled_result_state = (
                Settings.SUCCEEDED if args.result == "succeeded" else Settings.FAILED
            )
        client.set_execution_settings(name, info.key[0], info.key[1], settings)
        console.print(escape(f"{name}: {node_label(info)} {args.action}d"))
        return 0
