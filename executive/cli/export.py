"""`executive export OP --format jsonl|json`: one run's events, for other tools."""

from __future__ import annotations

import argparse
import contextlib
import json
import sys

from executive.cli._audit import add_source
from executive.cli.log_view import OPERATION_STREAM


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export", help="one run's events as JSON lines or one JSON document")
    p.add_argument("operation", help="operation name or a unique prefix (deleted ones too)")
    p.add_argument("--format", choices=["jsonl", "json"], default="jsonl")
    p.add_argument("-o", "--output", help="file to write (default: standard output)")
    add_source(p)
    p.set_defaults(handler=cmd_export)


def cmd_export(args: argparse.Namespace) -> int:
    from executive.cli._audit import open_log, read_with_progress, run_named
    from executive.codec import to_json_line

    with open_log(args) as log:
        name = run_named(log, args.operation)
        records = read_with_progress(
            log.events(streams=(OPERATION_STREAM.format(name),)), f"run {name}"
        )
    if not records:
        raise SystemExit(f"the log has no events of operation {name}")
    lines = [to_json_line(r) for r in records]
    with contextlib.ExitStack() as stack:
        out = stack.enter_context(open(args.output, "w")) if args.output else sys.stdout
        if args.format == "json":
            document = {"operation": name, "stream": records[0].stream, "events": lines}
            json.dump(document, out, indent=2)
            out.write("\n")
        else:
            for line in lines:
                out.write(json.dumps(line) + "\n")
    return 0
