"""`executive migrate --from LOG --to LOG`: copy a whole log to another database, verified.

A log moves between a SQLite file and PostgreSQL (either way) as it is: every event with
its seq, time and hash, so the copy verifies as the original did (see `eventstore.copy`).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from rich.markup import escape

from executive.cli._common import DB_HELP, console, errors, existing_log, log_location

if TYPE_CHECKING:
    from eventstore import CopyReport


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "migrate", help="copy a whole log to another database (SQLite ⇄ PostgreSQL), verified"
    )
    p.add_argument("--from", dest="source", required=True, help=f"the log to copy ({DB_HELP})")
    p.add_argument("--to", dest="target", required=True, help="where to copy it: an empty log")
    p.set_defaults(handler=cmd_migrate)


async def _copy(source: Path | str, target: Path | str) -> CopyReport:
    from eventstore import copy_log
    from migrations import open_store

    async with await open_store(source) as original, await open_store(target) as copy:
        return await copy_log(original, copy)


def cmd_migrate(args: argparse.Namespace) -> int:
    import asyncio

    from eventstore import describe_location

    source, target = existing_log(args.source), log_location(args.target)
    if (
        isinstance(source, Path)
        and isinstance(target, Path)
        and source.resolve() == target.resolve()
    ):
        raise SystemExit("--from and --to name the same log")
    with errors.status("copying the log…"):
        try:
            report = asyncio.run(_copy(source, target))
        except ValueError as exc:  # the target is not empty (also: the source itself)
            raise SystemExit(f"{describe_location(target)}: {exc}; nothing was copied") from None
    head = report.copy.head
    if not report.ok:
        bad = report.copy if not report.copy.ok else report.source
        errors.print(f"[red]BAD[/]: the copy does not verify: {escape(str(bad.detail or bad))}")
        return 1
    console.print(
        f"[green]copied[/] {report.events} events from {escape(describe_location(source))} to "
        f"{escape(describe_location(target))}; both verify to head {head.seq}:{head.hash.hex()}"
    )
    return 0
