"""`executive log ...`: read the event log."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from executive.cli import log_view
from executive.cli._common import DEFAULT_DB


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("log", help="read the event log")
    log_sub = p.add_subparsers(dest="log_command", required=True)
    e = log_sub.add_parser("export", help="write every event as a JSON line")
    e.add_argument("--db", default=DEFAULT_DB)
    e.add_argument("--stream", help="only this stream (e.g. operation-NAME)")
    e.add_argument("-o", "--output", help="file to write (default: standard output)")
    e.set_defaults(handler=cmd_log_export)
    log_view.register_log(log_sub)  # show, tail


async def _export(db: str, stream: str | None, out: object) -> int:
    from executive.codec import to_json_line
    from migrations import open_sqlite

    async with await open_sqlite(db) as store:
        records = await store.read_stream(stream) if stream else await store.read_all()
    for record in records:
        print(json.dumps(to_json_line(record)), file=out)  # type: ignore[arg-type]
    return 0


def cmd_log_export(args: argparse.Namespace) -> int:
    import asyncio

    if not Path(args.db).exists():
        raise SystemExit(f"no event log at {args.db}")
    if args.output:
        with open(args.output, "w") as out:
            return asyncio.run(_export(args.db, args.stream, out))
    return asyncio.run(_export(args.db, args.stream, sys.stdout))
