"""`executive recording OP -o run.html`: a past sim run as a self-contained 3D page."""

from __future__ import annotations

import argparse
from pathlib import Path

from executive.cli._common import DEFAULT_DB, console
from executive.history import read_operation_events


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("recording", help="write a past sim run as a self-contained HTML page")
    p.add_argument("operation", help="operation name (deleted ones too)")
    p.add_argument("-o", "--output", default="run.html", help="file to write (default %(default)s)")
    p.add_argument("--db", default=DEFAULT_DB)
    p.set_defaults(handler=cmd_recording)


def cmd_recording(args: argparse.Namespace) -> int:
    from executive.recording import record_run

    if not Path(args.db).exists():
        raise SystemExit(f"no event log at {args.db}")
    events = read_operation_events(args.db, args.operation)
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
