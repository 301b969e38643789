"""`executive verify [--db PATH] [--expect-head HASH]`: check the whole log's hash chains."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from rich.markup import escape

from executive.cli._audit import add_source
from executive.cli._common import DEFAULT_DB, console, errors

if TYPE_CHECKING:
    from executive_pb.executive.v1 import audit_pb2 as pb


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("verify", help="check the integrity of the whole log")
    p.add_argument(
        "--expect-head",
        metavar="[SEQ:]HASH",
        help="a head printed by an earlier verify: the log must still hold it",
    )
    add_source(p, db_default=DEFAULT_DB)
    p.set_defaults(handler=cmd_verify)


def _head(text: str) -> pb.VerifyLogRequest:
    from executive_pb.executive.v1 import audit_pb2 as pb

    seq, _, digest = text.rpartition(":")
    try:
        return pb.VerifyLogRequest(
            expect_head_seq=int(seq or 0), expect_head_hash=bytes.fromhex(digest)
        )
    except ValueError:
        raise SystemExit(f"--expect-head: {text!r} is not [SEQ:]HEX") from None


def cmd_verify(args: argparse.Namespace) -> int:
    from executive_pb.executive.v1 import audit_pb2 as pb

    from executive.cli._audit import open_log

    request = _head(args.expect_head) if args.expect_head else pb.VerifyLogRequest()
    with open_log(args) as log, errors.status("verifying the log…"):
        report = log.verify(request)
    if report.ok:
        console.print(
            f"[green]ok[/]: {report.events_checked} events verified; "
            f"head {report.head_seq}:{report.head_hash.hex()}"
        )
        return 0
    where = f"seq {report.first_bad_seq}" if report.first_bad_seq else "the head"
    errors.print(f"[red]BAD[/] at {where}: {escape(f'{report.problem}: {report.detail}')}")
    errors.print(f"{report.events_checked} events verified before it")
    return 1
