"""`executive rerun OP`: execute a past run again in simulation and report how faithful it is."""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.markup import escape

from executive.cli._common import DEFAULT_DB, console


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("rerun", help="run a past run again (same tree, options, world) and diff")
    p.add_argument("operation", help="the recorded run or a unique prefix (deleted ones too)")
    p.add_argument("--db", default=DEFAULT_DB, help="the log; the re-run is stored there too")
    p.add_argument("--timeout", type=float, default=600.0)
    p.set_defaults(handler=cmd_rerun)


def cmd_rerun(args: argparse.Namespace) -> int:
    from executive.cli._audit import run_in_file
    from executive.history import read_operation_events
    from executive.rerun import rerun
    from executive.runtime import EmbeddedExecutive, ServeConfig

    name = run_in_file(Path(args.db), args.operation)
    events = read_operation_events(args.db, name)
    if not events:
        raise SystemExit(f"no run {name!r} in {args.db}")
    # Room for the re-run beside whatever exists in the log.
    config = ServeConfig(db=Path(args.db), listen="127.0.0.1:0", max_operations=1_000_000)
    with EmbeddedExecutive(config) as embedded, console.status("re-running"):
        report = rerun(embedded, name, events, timeout=args.timeout)
    console.print(
        escape(f"re-run {report.rerun} of {report.source}: {report.steps} steps compared")
    )
    if report.first_difference is None:
        console.print("[green]identical[/] node transitions and skill results")
    else:
        console.print(f"[red]differs at step {report.first_difference}[/]")
        console.print(escape(f"  recorded: {report.expected or '(run ended)'}"))
        console.print(escape(f"  re-run:   {report.got or '(run ended)'}"))
    if report.world_identical is not None:
        verdict = "[green]identical[/]" if report.world_identical else "[red]differs[/]"
        console.print(f"final world state: {verdict}")
    return 0 if report.identical else 1
