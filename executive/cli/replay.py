"""`executive replay OP --at SEQ`: a run exactly as it was after a seq, as a tree."""

from __future__ import annotations

import argparse

from executive_pb.executive.v1 import audit_pb2 as pb
from executive_pb.intrinsic.executive import behavior_tree_pb2, run_metadata_pb2
from rich.console import Group
from rich.table import Table
from rich.tree import Tree

from bt.model import NodeKey, TreeIndex
from executive.cli._audit import add_source, open_log, show
from executive.cli.timeline import STYLE, value_text

S = run_metadata_pb2.RunMetadata.State
Node = behavior_tree_pb2.BehaviorTree.Node


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("replay", help="a run as it was right after a seq (node states as a tree)")
    p.add_argument("operation", help="operation name (deleted ones too)")
    p.add_argument("--at", type=int, default=0, metavar="SEQ", help="global seq (default: head)")
    add_source(p)
    p.set_defaults(handler=cmd_replay)


def _label(index: TreeIndex, key: NodeKey) -> str:
    info = index.info(key)
    node = info.node
    state = Node.State.Name(node.state) if node.HasField("state") else "ACCEPTED"
    name = node.name or (node.task.call_behavior.skill_id if info.kind == "task" else "")
    extra = ""
    if info.kind == "loop":
        extra = f" (iterations {node.loop.num_times})"
    elif info.kind == "retry":
        extra = f" (tries {node.retry.num_tries})"
    style = STYLE.get(state, "dim" if state == "ACCEPTED" else "")
    return f"#{key[1]} [bold]{name}[/] {info.kind} [{style}]{state}[/]{extra}"


def render(at: pb.RunAt) -> Group:
    md = at.metadata
    index = TreeIndex(md.behavior_tree)
    state = S.Name(md.operation_state)
    top = Tree(
        f"operation {at.name} after seq {at.seq}: [{STYLE.get(state, '')}]{state}[/]"
        + (" (deleted)" if at.deleted else "")
    )

    def add(parent: Tree, key: NodeKey) -> None:
        branch = parent.add(_label(index, key))
        for child in index.info(key).children:
            add(branch, child)

    if index.process_tree_id in index.roots:
        add(top, index.root(index.process_tree_id))
    parts: list[object] = [top]
    if at.blackboard:
        board = Table("scope", "key", "value", title="blackboard", title_justify="left")
        for value in at.blackboard:
            board.add_row(value.scope, value.key, value_text(value.value))
        parts.append(board)
    return Group(*parts)  # type: ignore[arg-type]


def cmd_replay(args: argparse.Namespace) -> int:
    with open_log(args) as log:
        at = log.run_at(args.operation, args.at)
    show(render(at))
    return 0
