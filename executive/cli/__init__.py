"""The `executive` command line.

Each command lives in its own module with a `register(subparsers)` that adds its parser and sets
`handler`; `COMMANDS` lists them in help order. Building the parser imports only argparse and
rich: each handler imports what it needs (gRPC, protobuf, the log, Drake), so that `--help` and
the commands that talk to a server start fast (`python -m bench.cli_startup`).
"""

from __future__ import annotations

import argparse
import sys
from types import ModuleType

from rich.markup import escape

from executive.cli import (
    controls,
    export,
    fork,
    log,
    migrate,
    ops,
    recording,
    replay,
    rerun,
    run,
    runs,
    serve,
    skill_server,
    token,
    verify,
    world,
)
from executive.cli._common import errors

__all__ = ["COMMANDS", "build_parser", "main"]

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
    migrate,
    token,
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="executive", description="An event-sourced behavior-tree executive."
    )
    _add_client_security(parser)
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.register(sub)
    return parser


def _add_client_security(parser: argparse.ArgumentParser) -> None:
    """How commands reach a server: TLS, mutual TLS and a bearer token (before the command:
    `executive --tls-ca ca.pem --token … ops list --server host:port`)."""
    group = parser.add_argument_group("connecting to a server (TLS, authentication)")
    group.add_argument("--tls-ca", metavar="PEM", help="CA of the server's certificate: use TLS")
    group.add_argument("--tls-cert", metavar="PEM", help="client certificate (mutual TLS)")
    group.add_argument("--tls-key", metavar="PEM", help="the client certificate's key")
    group.add_argument(
        "--token", help="bearer token (default: the EXECUTIVE_TOKEN environment variable)"
    )


def _use_client_security(args: argparse.Namespace) -> None:
    if not (args.tls_ca or args.tls_cert or args.tls_key or args.token):
        return  # imports nothing: commands without a server start fast
    from pathlib import Path

    from executive.channel import ClientSecurity, use

    def path(given: str | None) -> Path | None:
        return Path(given) if given else None

    use(ClientSecurity(path(args.tls_ca), path(args.tls_cert), path(args.tls_key), args.token))


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    _use_client_security(args)
    try:
        return int(args.handler(args))
    except Exception as exc:
        said = _said(exc)
        if said is None:
            raise
        errors.print(said[1])
        return said[0]
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # e.g. `executive log export | head`
        sys.stderr.close()
        return 0


def _said(exc: Exception) -> tuple[int, str] | None:
    """The exit status and message for an error a user can act on (None: a bug, let it raise).
    The modules are imported here, not at start-up: a handler that raised one has loaded it."""
    import grpc
    from google.rpc import code_pb2

    from eventstore import EventStoreError
    from executive.errors import ExecutiveError

    if isinstance(exc, ExecutiveError):  # an in-process command refused, as a server would
        return 2, f"[red]{code_pb2.Code.Name(exc.grpc_code)}[/]: {escape(exc.message)}"
    if isinstance(exc, EventStoreError):
        return 3, f"[red]event log[/]: {escape(str(exc))}"
    if isinstance(exc, TimeoutError):  # ExecutiveClient.wait_for: the operation goes on
        return 1, f"[yellow]timed out[/]: {escape(str(exc))}"
    if isinstance(exc, grpc.RpcError):
        code = exc.code().name  # type: ignore[attr-defined]
        return 2, f"[red]{code}[/]: {escape(exc.details() or '')}"  # type: ignore[attr-defined]
    return None
