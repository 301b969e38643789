"""The `executive` command line.

Each command lives in its own module with a `register(subparsers)` that adds its parser and sets
`handler`; `COMMANDS` lists them in help order.
"""

from __future__ import annotations

import argparse
import sys
from types import ModuleType

import grpc

from eventstore import EventStoreError
from executive.cli import (
    controls,
    export,
    fork,
    log,
    ops,
    recording,
    replay,
    rerun,
    run,
    runs,
    serve,
    skill_server,
    verify,
    world,
)
from executive.cli._common import errors

COMMANDS: list[ModuleType] = [
    serve,
    skill_server,
    run,
    ops,
    controls,
    world,
    recording,
    log,
    runs,
    replay,
    rerun,
    fork,
    export,
    verify,
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="executive", description="An event-sourced behavior-tree executive."
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.handler(args))
    except EventStoreError as exc:
        errors.print(f"[red]event log[/]: {exc}")
        return 3
    except grpc.RpcError as exc:
        errors.print(f"[red]{exc.code().name}[/]: {exc.details()}")  # type: ignore[attr-defined]
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # e.g. `executive log export | head`
        sys.stderr.close()
        return 0
