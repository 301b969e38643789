"""`executive runs`: every run the log has seen (ListRuns), deleted ones included."""

from __future__ import annotations

import argparse
from datetime import datetime
from typing import TYPE_CHECKING

from executive.cli._audit import add_source

if TYPE_CHECKING:
    from google.protobuf import timestamp_pb2

# RunMetadata.State's names (but UNSPECIFIED), here so that building the parser imports no proto.
STATES = (
    "ACCEPTED",
    "PREPARING",
    "RUNNING",
    "SUSPENDING",
    "SUSPENDED",
    "CANCELING",
    "SUCCEEDED",
    "FAILED",
    "CANCELED",
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("runs", help="every run ever executed (deleted ones too)")
    p.add_argument(
        "--state",
        action="append",
        default=[],
        choices=STATES,
        help="only runs in this state (repeatable)",
    )
    p.add_argument("--since", type=_time, help="only runs alive at or after this ISO time")
    p.add_argument("--until", type=_time, help="only runs created before this ISO time")
    p.add_argument("--limit", type=int, default=0, help="at most this many runs (0: all)")
    add_source(p)
    p.set_defaults(handler=cmd_runs)


def _time(text: str) -> timestamp_pb2.Timestamp:
    from google.protobuf import timestamp_pb2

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


def _took(start: timestamp_pb2.Timestamp, end: timestamp_pb2.Timestamp) -> str:
    if not (start.ByteSize() and end.ByteSize()):
        return "-"
    seconds = (end.ToDatetime() - start.ToDatetime()).total_seconds()
    return f"{seconds:.1f} s" if seconds < 600 else f"{seconds / 60:.0f} min"


def cmd_runs(args: argparse.Namespace) -> int:
    from executive_pb.executive.v1 import audit_pb2 as pb
    from executive_pb.intrinsic.executive import run_metadata_pb2
    from rich import box
    from rich.table import Table
    from rich.text import Text

    from executive.cli._audit import list_all_runs, open_log, show
    from executive.cli._common import name_column
    from executive.cli.timeline import actor
    from executive.cli.tree_view import state_text

    state_names = run_metadata_pb2.RunMetadata.State
    request = pb.ListRunsRequest(states=[state_names.Value(s) for s in args.state], page_size=200)
    if args.since:
        request.since.CopyFrom(args.since)
    if args.until:
        request.until.CopyFrom(args.until)
    with open_log(args) as log:
        found = list_all_runs(log, request, args.limit)
    # On a narrow terminal the name and the state stay whole (a cut name is one no command
    # takes); the other cells are shortened or wrap.
    table = Table(name_column(run.name for run in found), box=box.SIMPLE_HEAD, pad_edge=False)
    table.add_column("state", no_wrap=True, min_width=9)
    trees = max((len(run.tree_name) for run in found), default=1)
    table.add_column("tree", no_wrap=True, min_width=min(trees, 16))
    table.add_column("started", no_wrap=True)
    table.add_column("took", no_wrap=True, justify="right")
    for header in ("started by", "notes"):
        table.add_column(header, overflow="fold")
    for run in found:
        notes = []
        if run.deleted:
            notes.append("deleted")
        if run.forked_from:
            notes.append(f"fork of {run.forked_from} at seq {run.forked_at_seq}")
        table.add_row(
            Text(run.name),
            state_text(state_names.Name(run.state)),
            Text(run.tree_name or "-"),
            _local(run.start_time),
            _took(run.start_time, run.end_time),
            Text(actor(run.started_by) if run.HasField("started_by") else "-"),
            Text(", ".join(notes)),
        )
    show(table)
    return 0
