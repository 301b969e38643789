"""`executive token add`: a new bearer token for a principal, in an owner-only token file."""

from __future__ import annotations

import argparse
from pathlib import Path

ROLES = ("viewer", "operator", "admin")  # executive.service.roles.Role (a test checks)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("token", help="add a bearer token to a token file")
    p.add_argument("action", choices=("add",))
    p.add_argument("--token-file", type=Path, required=True, help="created owner-only if new")
    p.add_argument("--principal", required=True, help="who the token names, e.g. alice")
    p.add_argument("--role", choices=ROLES, required=True)
    p.add_argument("--expires", help="ISO 8601 time with a zone, e.g. 2027-01-01T00:00:00Z")
    p.set_defaults(handler=cmd_token)


def cmd_token(args: argparse.Namespace) -> int:
    import datetime as dt

    from executive.cli._common import console
    from executive.service.auth import TokenFileError, add_token
    from executive.service.roles import Role

    expires = dt.datetime.fromisoformat(args.expires) if args.expires else None
    if expires is not None and expires.tzinfo is None:
        raise SystemExit("--expires needs a time zone (e.g. 2027-01-01T00:00:00Z)")
    try:
        token = add_token(args.token_file, args.principal, Role.named(args.role), expires)
    except TokenFileError as exc:
        raise SystemExit(str(exc)) from None
    # The only copy: the file keeps its hash. Printed alone, for `export EXECUTIVE_TOKEN=$(...)`.
    console.print(token, soft_wrap=True, highlight=False)
    return 0
