"""The `executive` command line.

Each command lives in its own module with a `register(subparsers)` that adds its parser and sets
`handler`; `COMMANDS` lists them in help order.
"""

from __future__ import annotations

import argparse
import sys
from types import ModuleType

import grpc

from executive.cli import controls, log, ops, run, serve
from executive.cli._common import errors

COMMANDS: list[ModuleType] = [serve, run, ops, controls, log]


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
    except grpc.RpcError as exc:
        errors.print(f"[red]{exc.code().name}[/]: {exc.details()}")  # type: ignore[attr-defined]
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # e.g. `executive log export | head`
        sys.stderr.close()
        return 0
