"""`executive runs`: every run the log has seen (ListRuns), deleted ones included."""

from __future__ import annotations

import argparse
from datetime import datetime

from executive_pb.executive.v1 import audit_pb2 as pb
from executive_pb.intrinsic.executive import run_metadata_pb2
from google.protobuf import timestamp_pb2
from rich.table import Table

from executive.cli._audit import add_source, open_log, show
from executive.cli._common import errors
from executive.cli.timeline import STYLE, actor

S = run_metadata_pb2.RunMetadata.State


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("runs", help="every run ever executed (deleted ones too)")
    p.add_argument(
        "--state",
        action="append",
        default=[],
        choices=S.keys()[1:],
        help="only runs in this state (repeatable)",
    )
    p.add_argument("--since", type=_time, help="only runs alive at or after this ISO time")
    p.add_argument("--until", type=_time, help="only runs created before this ISO time")
    p.add_argument("--limit", type=int, default=0, help="at most this many runs (0: all)")
    add_source(p)
    p.set_defaults(handler=cmd_runs)


def _time(text: str) -> timestamp_pb2.Timestamp:
    when = datetime.fromisoformat(text)
    if when.tzinfo is None:
        when = when.astimezone()  # a time without a zone is local time
    out = timestamp_pb2.Timestamp()
    out.FromDatetime(when)
    return out


def _local(t: timestamp_pb2.Timestamp) -> str:
    if not t.ByteSize():
        return "-"
    return t.ToDatetime().replace(tzinfo=None).astimezone().strftime("%Y-%m-%d %H:%M:%S")


def fetch(log, request: pb.ListRunsRequest, limit: int) -> list[pb.Run]:  # type: ignore[no-untyped-def]
    """Every page (or the first `limit` runs)."""
    found: list[pb.Run] = []
    with errors.status("listing runs…") as status:
        while True:
            page = log.list_runs(request)
            found += page.runs
            status.update(f"listing runs… {len(found)}")
            if not page.next_page_token or (limit and len(found) >= limit):
                return found[:limit] if limit else found
            request.page_token = page.next_page_token


def cmd_runs(args: argparse.Namespace) -> int:
    request = pb.ListRunsRequest(states=[S.Value(s) for s in args.state], page_size=200)
    if args.since:
        request.since.CopyFrom(args.since)
    if args.until:
        request.until.CopyFrom(args.until)
    with open_log(args) as log:
        found = fetch(log, request, args.limit)
    table = Table("name", "tree", "state", "started", "ended", "started by", "notes")
    for run in found:
        notes = []
        if run.deleted:
            notes.append("deleted")
        if run.forked_from:
            notes.append(f"fork of {run.forked_from} at seq {run.forked_at_seq}")
        state = S.Name(run.state)
        table.add_row(
            run.name,
            run.tree_name or "-",
            f"[{STYLE.get(state, '')}]{state}[/]",
            _local(run.start_time),
            _local(run.end_time),
            actor(run.started_by) if run.HasField("started_by") else "-",
            ", ".join(notes),
        )
    show(table)
    return 0
