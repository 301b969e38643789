"""`executive fork OP --at SEQ`: a new operation from a run as it was after a seq."""

from __future__ import annotations

import argparse

import grpc
from executive_pb.executive.v1 import audit_pb2 as pb
from executive_pb.executive.v1 import audit_pb2_grpc
from executive_pb.intrinsic.executive import run_metadata_pb2

from executive.cli._common import DEFAULT_LISTEN, console
from executive.client import state_of

S = run_metadata_pb2.RunMetadata.State


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fork", help="a new operation from a run as it was after a seq")
    p.add_argument("operation", help="the run to fork (deleted ones too)")
    p.add_argument("--at", type=int, required=True, metavar="SEQ", help="global seq")
    p.add_argument("--server", default=DEFAULT_LISTEN)
    p.set_defaults(handler=cmd_fork)


def cmd_fork(args: argparse.Namespace) -> int:
    with grpc.insecure_channel(args.server) as channel:
        fork = audit_pb2_grpc.AuditStub(channel).ForkRun(
            pb.ForkRunRequest(name=args.operation, seq=args.at)
        )
    state = S.Name(state_of(fork))
    console.print(f"{fork.name}: {state}, forked from {args.operation} at seq {args.at}")
    verb = "start" if state == "ACCEPTED" else "resume"
    console.print(f"continue it with: executive ops {verb} {fork.name} --server {args.server}")
    return 0
