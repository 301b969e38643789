"""A behavior tree with its node states, drawn as a rich Tree (`replay`, `ops get`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from rich.text import Text
from rich.tree import Tree

if TYPE_CHECKING:
    from executive_pb.intrinsic.executive import behavior_tree_pb2

    from bt.model import NodeKey, TreeIndex

__all__ = ["STYLE", "node_line", "state_text", "tree_of"]

STYLE = {
    "SUCCEEDED": "green",
    "FAILED": "red",
    "CANCELED": "yellow",
    "SUSPENDED": "magenta",
    "RUNNING": "cyan",
    "refused": "red",
    "accepted": "green",
}


def state_text(state: str) -> Text:
    """A state name in its colour (no colour for a state without one)."""
    return Text(state, style=STYLE.get(state, ""))


def node_line(index: TreeIndex, key: NodeKey) -> Text:
    """`#ID name kind STATE (extra)`, the name as the tree gives it (never markup)."""
    from executive_pb.intrinsic.executive import behavior_tree_pb2

    info = index.info(key)
    node = info.node
    state_names = behavior_tree_pb2.BehaviorTree.Node.State
    state = state_names.Name(node.state) if node.HasField("state") else "ACCEPTED"
    name = node.name or (node.task.call_behavior.skill_id if info.kind == "task" else "")
    extra = ""
    if info.kind == "loop":
        extra = f" (iterations {node.loop.num_times})"
    elif info.kind == "retry":
        extra = f" (tries {node.retry.num_tries})"
    shown = Text(state, style="dim") if state == "ACCEPTED" else state_text(state)
    return Text.assemble(f"#{key[1]} ", (name, "bold"), f" {info.kind} ", shown, extra)


def tree_of(tree: behavior_tree_pb2.BehaviorTree, header: Text) -> Tree:
    """The process tree under `header`, one line per node (children indented)."""
    from bt.model import TreeIndex

    index = TreeIndex(tree)
    top = Tree(header)

    def add(parent: Tree, key: NodeKey) -> None:
        branch = parent.add(node_line(index, key))
        for child in index.info(key).children:
            add(branch, child)

    if index.process_tree_id in index.roots:
        add(top, index.root(index.process_tree_id))
    return top
