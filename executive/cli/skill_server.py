"""`executive skill-server`: serve one Skill class over Intrinsic's skill protocol."""

from __future__ import annotations

import argparse

from executive.cli._common import errors


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "skill-server", help="serve one skill over the Intrinsic skill protocol (Executor)"
    )
    p.add_argument(
        "--skill",
        required=True,
        metavar="MODULE:ATTRIBUTE",
        help="the skill: a Skill class, an instance, or a factory returning one",
    )
    p.add_argument(
        "--listen", default="127.0.0.1:0", help="HOST:PORT (default %(default)s: any free port)"
    )
    p.set_defaults(handler=cmd_skill_server)


def cmd_skill_server(args: argparse.Namespace) -> int:
    import asyncio

    from executive.skill_server import serve_skill  # grpc servers load only for this command
    from skills.plugins import PluginError

    try:
        asyncio.run(serve_skill(args.skill, args.listen))
    except PluginError as exc:
        errors.print(f"[red]skills[/]: {exc}")
        return 4
    return 0
