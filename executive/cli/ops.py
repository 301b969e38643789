"""`executive ops ...`: list, inspect and control operations on a running executive."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from rich.markup import escape

from executive.cli._common import DEFAULT_LISTEN, console, describe_stop, operation_named

if TYPE_CHECKING:
    from google.longrunning import operations_pb2

    from executive.client import ExecutiveClient

ACTIONS = [
    "list",
    "get",
    "suspend",
    "resume",
    "step",
    "next",
    "continue",
    "cancel",
    "abandon",
    "reset",
    "delete",
]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("ops", help="list, inspect and control operations")
    p.add_argument(
        "action",
        choices=ACTIONS,
        help="resume keeps the mode; step / next / continue resume a step-wise run; abandon "
        "force-abandons the skills of a canceling run",
    )
    p.add_argument(
        "name", nargs="?", help="operation name or a unique prefix (default: the only one)"
    )
    p.add_argument("--server", default=DEFAULT_LISTEN)
    p.add_argument("--keep-blackboard", action="store_true", help="reset: keep the blackboard")
    p.add_argument(
        "--timeout", type=float, default=600.0, help="resume/step/next: seconds to wait for a stop"
    )
    p.add_argument(
        "--format",
        choices=["summary", "textproto", "json"],
        default="summary",
        help="get: the state, why it stopped and the tree (default), or the whole RunMetadata",
    )
    p.set_defaults(handler=cmd_ops)


def cmd_ops(args: argparse.Namespace) -> int:
    from executive_pb.intrinsic.executive import executive_service_pb2 as pb
    from executive_pb.intrinsic.executive import run_metadata_pb2

    from executive.client import ExecutiveClient, state_of

    state_names = run_metadata_pb2.RunMetadata.State
    resume = pb.ResumeOperationRequest
    with ExecutiveClient(args.server) as client:
        if args.action == "list":
            _list(client)
            return 0
        name = operation_named(client, args.name)
        if args.action == "get":
            _get(client.get(name), args.format)
            return 0
        action = {
            "suspend": lambda: client.suspend(name),
            "resume": lambda: client.resume(name),
            "step": lambda: client.resume(name, resume.STEP),
            "next": lambda: client.resume(name, resume.NEXT),
            "continue": lambda: client.resume(name, resume.CONTINUE),
            "abandon": lambda: client.force_abandon(name),
            "cancel": lambda: client.cancel(name),
            "reset": lambda: client.reset(name, keep_blackboard=args.keep_blackboard),
            "delete": lambda: client.delete(name),
        }[args.action]
        action()
        if args.action in ("step", "next", "continue", "resume"):
            describe_stop(client.wait_stopped(name, timeout=args.timeout))
        elif args.action != "delete":
            console.print(escape(f"{name}: {state_names.Name(state_of(client.get(name)))}"))
        return 0


def _list(client: ExecutiveClient) -> None:
    from executive_pb.intrinsic.executive import run_metadata_pb2
    from rich.table import Table
    from rich.text import Text

    from executive.cli._common import name_column
    from executive.cli.tree_view import state_text
    from executive.client import metadata_of

    ops = client.list()
    table = Table(name_column(op.name for op in ops))
    table.add_column("state", no_wrap=True, min_width=9)
    table.add_column("tree")
    for op in ops:
        md = metadata_of(op)
        state = run_metadata_pb2.RunMetadata.State.Name(md.operation_state)
        table.add_row(Text(op.name), state_text(state), Text(md.behavior_tree.name))
    console.print(table)


def _get(op: operations_pb2.Operation, form: str) -> None:
    from google.protobuf import json_format, text_format

    from executive import any_types  # noqa: F401  (the tree's parameters are Anys)
    from executive.cli.summary import summary
    from executive.client import metadata_of

    md = metadata_of(op)
    if form == "textproto":
        console.out(text_format.MessageToString(md), end="", highlight=False)
    elif form == "json":
        console.out(json_format.MessageToJson(md), highlight=False)
    else:
        console.print(summary(op))
