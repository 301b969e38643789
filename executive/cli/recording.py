"""`executive recording OP -o run.html`: a past sim run as a self-contained 3D page."""

from __future__ import annotations

import argparse
from pathlib import Path

from executive.cli._common import DB_HELP, DEFAULT_DB, console, existing_log
from executive.history import read_operation_events


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("recording", help="write a past sim run as a self-contained HTML page")
    p.add_argument("operation", help="operation name (deleted ones too)")
    p.add_argument("-o", "--output", default="run.html", help="file to write (default %(default)s)")
    p.add_argument("--db", default=DEFAULT_DB, help=DB_HELP)
    p.set_defaults(handler=cmd_recording)


def cmd_recording(args: argparse.Namespace) -> int:
    from executive.recording import record_run

    db = existing_log(args.db)
    events = read_operation_events(db, args.operation)
    if not events:
        raise SystemExit(f"no operation {args.operation!r} in {args.db}")
    with console.status("re-playing the run into Meshcat"):
        recording = record_run(events, operation=args.operation)
    Path(args.output).write_text(recording.html)
    size = Path(args.output).stat().st_size
    console.print(
        f"{args.output}: {recording.calls} skill calls, {recording.ticks} ticks, "
        f"{size / 1e6:.1f} MB (plays offline)"
    )
    return 0
