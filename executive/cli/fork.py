"""`executive fork OP --at SEQ`: a new operation from a run as it was after a seq."""

from __future__ import annotations

import argparse

from rich.markup import escape

from executive.cli._common import DEFAULT_LISTEN, console


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fork", help="a new operation from a run as it was after a seq")
    p.add_argument("operation", help="the run to fork, or a unique prefix (deleted ones too)")
    p.add_argument("--at", type=int, required=True, metavar="SEQ", help="global seq")
    p.add_argument("--server", default=DEFAULT_LISTEN)
    p.set_defaults(handler=cmd_fork)


def cmd_fork(args: argparse.Namespace) -> int:
    from executive_pb.executive.v1 import audit_pb2 as pb
    from executive_pb.intrinsic.executive import run_metadata_pb2

    from executive.cli._audit import ServerLog, run_named
    from executive.client import state_of

    log = ServerLog(args.server)
    try:
        source = run_named(log, args.operation)
        fork = log.stub.ForkRun(pb.ForkRunRequest(name=source, seq=args.at))
    finally:
        log.close()
    state = run_metadata_pb2.RunMetadata.State.Name(state_of(fork))
    console.print(escape(f"{fork.name}: {state}, forked from {source} at seq {args.at}"))
    verb = "start" if state == "ACCEPTED" else "resume"
    console.print(
        escape(f"continue it with: executive ops {verb} {fork.name} --server {args.server}")
    )
    return 0
