"""`executive recording OP -o run.html`: a past sim run as a self-contained 3D page."""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.markup import escape

from executive.cli._common import DEFAULT_DB, console


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("recording", help="write a past sim run as a self-contained HTML page")
    p.add_argument("operation", help="operation name or a unique prefix (deleted ones too)")
    p.add_argument("-o", "--output", default="run.html", help="file to write (default %(default)s)")
    p.add_argument("--db", default=DEFAULT_DB)
    p.set_defaults(handler=cmd_recording)


def cmd_recording(args: argparse.Namespace) -> int:
    from executive.cli._audit import run_in_file
    from executive.history import read_operation_events
    from executive.recording import record_run

    name = run_in_file(Path(args.db), args.operation)
    events = read_operation_events(args.db, name)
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
