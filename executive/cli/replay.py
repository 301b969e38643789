"""`executive replay OP --at SEQ`: a run exactly as it was after a seq, as a tree."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from executive.cli._audit import add_source

if TYPE_CHECKING:
    from executive_pb.executive.v1 import audit_pb2
    from rich.console import Group


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("replay", help="a run as it was right after a seq (node states as a tree)")
    p.add_argument("operation", help="operation name or a unique prefix (deleted ones too)")
    p.add_argument("--at", type=int, default=0, metavar="SEQ", help="global seq (default: head)")
    add_source(p)
    p.set_defaults(handler=cmd_replay)


def render(at: audit_pb2.RunAt) -> Group:
    from executive_pb.intrinsic.executive import run_metadata_pb2
    from rich.console import Group
    from rich.table import Table
    from rich.text import Text

    from executive.cli.timeline import value_text
    from executive.cli.tree_view import state_text, tree_of

    md = at.metadata
    state = run_metadata_pb2.RunMetadata.State.Name(md.operation_state)
    header = Text.assemble(
        f"operation {at.name} after seq {at.seq}: ",
        state_text(state),
        " (deleted)" if at.deleted else "",
    )
    parts: list[Table | Text | object] = [tree_of(md.behavior_tree, header)]
    if at.blackboard:
        board = Table("scope", "key", "value", title="blackboard", title_justify="left")
        for value in at.blackboard:
            board.add_row(Text(value.scope), Text(value.key), Text(value_text(value.value)))
        parts.append(board)
    return Group(*parts)  # type: ignore[arg-type]


def cmd_replay(args: argparse.Namespace) -> int:
    from executive.cli._audit import open_log, run_named, show

    with open_log(args) as log:
        at = log.run_at(run_named(log, args.operation), args.at)
    show(render(at))
    return 0
