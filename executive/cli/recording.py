"""`executive recording OP -o run.html`: a past sim run as a self-contained 3D page."""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.markup import escape

from executive.cli._common import DB_HELP, DEFAULT_DB, console, existing_log


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("recording", help="write a past sim run as a self-contained HTML page")
    p.add_argument("operation", help="operation name or a unique prefix (deleted ones too)")
    p.add_argument("-o", "--output", default="run.html", help="file to write (default %(default)s)")
    p.add_argument("--db", default=DEFAULT_DB, help=DB_HELP)
    p.set_defaults(handler=cmd_recording)


def cmd_recording(args: argparse.Namespace) -> int:
    from executive.cli._audit import run_in_file
    from executive.history import read_operation_events
    from executive.recording import record_run

    db = existing_log(args.db)
    name = run_in_file(db, args.operation)
    events = read_operation_events(db, name)
    if not events:
        raise SystemExit(f"no operation {name!r} in {args.db}")
    with console.status("re-playing the run into Meshcat"):
        recording = record_run(events, operation=name)
    Path(args.output).write_text(recording.html)
    size = Path(args.output).stat().st_size
    console.print(
        escape(
            f"{args.output}: {recording.calls} skill calls, {recording.ticks} ticks, "
            f"{size / 1e6:.1f} MB (plays offline)"
        )
    )
    return 0
