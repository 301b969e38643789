"""`executive ops ...`: list, inspect and control operations on a running executive."""

from __future__ import annotations

import argparse

from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.executive import run_metadata_pb2
from google.protobuf import text_format
from rich.table import Table

from executive.cli._common import DEFAULT_LISTEN, console, describe_stop, only_operation
from executive.client import ExecutiveClient, metadata_of, state_of

S = run_metadata_pb2.RunMetadata.State
Resume = pb.ResumeOperationRequest


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("ops", help="list, inspect and control operations")
    p.add_argument(
        "action",
        choices=[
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
        ],
        help="resume keeps the mode; step / next / continue resume a step-wise run; abandon "
        "force-abandons the skills of a canceling run",
    )
    p.add_argument("name", nargs="?", help="operation name (default: the only one)")
    p.add_argument("--server", default=DEFAULT_LISTEN)
    p.add_argument("--keep-blackboard", action="store_true", help="reset: keep the blackboard")
    p.add_argument(
        "--timeout", type=float, default=600.0, help="resume/step/next: seconds to wait for a stop"
    )
    p.set_defaults(handler=cmd_ops)


def cmd_ops(args: argparse.Namespace) -> int:
    with ExecutiveClient(args.server) as client:
        if args.action == "list":
            table = Table("name", "state", "tree")
            for op in client.list():
                md = metadata_of(op)
                table.add_row(op.name, S.Name(md.operation_state), md.behavior_tree.name)
            console.print(table)
            return 0
        name = args.name or only_operation(client)
        if args.action == "get":
            console.print(text_format.MessageToString(metadata_of(client.get(name))))
            return 0
        action = {
            "suspend": lambda: client.suspend(name),
            "resume": lambda: client.resume(name),
            "step": lambda: client.resume(name, Resume.STEP),
            "next": lambda: client.resume(name, Resume.NEXT),
            "continue": lambda: client.resume(name, Resume.CONTINUE),
            "abandon": lambda: client.force_abandon(name),
            "cancel": lambda: client.cancel(name),
            "reset": lambda: client.reset(name, keep_blackboard=args.keep_blackboard),
            "delete": lambda: client.delete(name),
        }[args.action]
        action()
        if args.action in ("step", "next", "continue", "resume"):
            describe_stop(client.wait_stopped(name, timeout=args.timeout))
        elif args.action != "delete":
            console.print(f"{name}: {S.Name(state_of(client.get(name)))}")
        return 0
