"""`executive log show OP` and `executive log tail [-f]`: the log as a timeline."""

from __future__ import annotations

import argparse
import collections
from typing import TYPE_CHECKING

from rich.markup import escape
from rich.text import Text

from executive.cli._audit import add_source
from executive.cli._common import console

if TYPE_CHECKING:
    from executive.cli import timeline

# The stream of an operation's events (executive.streams.stream_name; a test checks they agree).
OPERATION_STREAM = "operation-{}"


def register_log(log_sub: argparse._SubParsersAction) -> None:
    """Adds `show` and `tail` to the `log` command's subcommands."""
    s = log_sub.add_parser("show", help="one run's events as a timeline")
    s.add_argument("operation", help="operation name or a unique prefix (deleted ones too)")
    add_source(s)
    s.set_defaults(handler=cmd_show)
    t = log_sub.add_parser("tail", help="the latest events (-f: and new ones as they commit)")
    t.add_argument("-f", "--follow", action="store_true", help="keep printing new events")
    t.add_argument("-n", "--lines", type=int, default=20, help="events before following")
    t.add_argument("--operation", help="only this operation's events (name or unique prefix)")
    t.add_argument("--from-seq", type=int, default=0, help="start at this seq (resume a tail)")
    add_source(t)
    t.set_defaults(handler=cmd_tail)


def cmd_show(args: argparse.Namespace) -> int:
    from executive.cli import timeline
    from executive.cli._audit import open_log, read_with_progress, run_named, show

    with open_log(args) as log:
        name = run_named(log, args.operation)
        records = read_with_progress(
            log.events(streams=(OPERATION_STREAM.format(name),)), f"run {name}"
        )
    if not records:
        raise SystemExit(f"the log has no events of operation {name}")
    rows = timeline.Timeline()
    show(timeline.table([rows.row(r) for r in records], title=escape(f"operation {name}")))
    return 0


def _line(row: timeline.Row) -> Text:
    widths = (6, 12, 22, 44, 18)
    parts = [c.copy() for c in row.cells()]
    for part, width in zip(parts, widths, strict=False):
        part.truncate(width, overflow="ellipsis", pad=True)
    return Text(" ").join(parts)


def cmd_tail(args: argparse.Namespace) -> int:
    from executive.cli import timeline
    from executive.cli._audit import open_log, run_named

    rows = timeline.Timeline(show_stream=not args.operation)
    with open_log(args) as log:
        streams = (
            (OPERATION_STREAM.format(run_named(log, args.operation)),) if args.operation else ()
        )
        start = args.from_seq
        if not start:
            # The last N first; every row is still made, so later rows know the node names.
            recent: collections.deque[timeline.Row] = collections.deque(maxlen=args.lines)
            for record in log.events(streams=streams):
                recent.append(rows.row(record))
            for row in recent:
                console.print(_line(row), soft_wrap=True)
            if not args.follow:
                return 0
            start = recent[-1].seq + 1 if recent else 0
        for record in log.events(from_seq=start, streams=streams, follow=args.follow):
            console.print(_line(rows.row(record)), soft_wrap=True)
            console.file.flush()  # a live tail: each event as it commits, also into a pipe
    return 0
