"""`executive serve`: the gRPC API in the foreground."""

from __future__ import annotations

import argparse
from pathlib import Path

from executive.cli._common import DEFAULT_DB, DEFAULT_LISTEN, errors

# RecoveryPolicy's values, here so that building the parser imports no executive (a test checks
# they are the same).
RECOVERY_POLICIES = ("suspend", "resume", "fail")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("serve", help="serve the gRPC API")
    p.add_argument("--db", default=DEFAULT_DB, help="SQLite event log (default %(default)s)")
    p.add_argument("--listen", default=DEFAULT_LISTEN, help="HOST:PORT (default %(default)s)")
    p.add_argument(
        "--max-operations",
        type=int,
        default=1,
        help="operations that may exist at once (default %(default)s)",
    )
    p.add_argument(
        "--test-skills",
        action="store_true",
        help="also offer the misbehaving skills of skills.testing (for tests and demos)",
    )
    p.add_argument(
        "--on-recovery",
        choices=RECOVERY_POLICIES,
        default="suspend",
        help="what happens to a run the executive finds interrupted when it starts (default "
        "%(default)s: a robot never moves after a crash until an operator resumes it)",
    )
    p.add_argument("--scene", default="pick_and_place", help="the world before a run names one")
    p.add_argument("--no-sim", action="store_true", help="no simulated cell, no sim.* skills")
    p.add_argument(
        "--meshcat", action="store_true", help="serve a live 3D view of the cell on localhost"
    )
    p.add_argument(
        "--no-verify",
        action="store_true",
        help="skip checking the log's hash chain at start-up (faster on a huge trusted log)",
    )
    p.add_argument(
        "--head-file",
        type=Path,
        help="write the log's head (seq and hash) here after every commit; on start the log "
        "must still contain it (a cut-off tail is refused)",
    )
    p.add_argument(
        "--skills",
        action="append",
        default=[],
        metavar="MODULE:ATTRIBUTE",
        help="also offer these skills: a Skill class, an instance or a factory returning "
        "several (repeatable; installed packages' `executive.skills` entry points load anyway)",
    )
    p.add_argument(
        "--no-plugins",
        action="store_true",
        help="ignore the installed packages' `executive.skills` entry points",
    )
    p.add_argument(
        "--skill-server",
        action="append",
        default=[],
        metavar="HOST:PORT",
        help="also offer the skill this skill server serves (Intrinsic's skill protocol; "
        "repeatable)",
    )
    p.add_argument(
        "--skill-servers-file",
        type=Path,
        help="a file of skill servers, one HOST:PORT a line (# starts a comment)",
    )
    p.set_defaults(handler=cmd_serve)


def cmd_serve(args: argparse.Namespace) -> int:
    import asyncio

    from executive.recovery import RecoveryPolicy
    from executive.runtime import ServeConfig, serve
    from skills.plugins import PluginError
    from skills.remote import SkillServerError

    config = ServeConfig(
        db=Path(args.db),
        listen=args.listen,
        max_operations=args.max_operations,
        test_skills=args.test_skills,
        on_recovery=RecoveryPolicy(args.on_recovery),
        sim=not args.no_sim,
        scene=args.scene,
        meshcat=args.meshcat,
        verify_on_start=not args.no_verify,
        head_file=args.head_file,
        skills=tuple(args.skills),
        plugins=not args.no_plugins,
        skill_servers=tuple(args.skill_server) + _servers_in(args.skill_servers_file),
    )
    try:
        asyncio.run(serve(config))
    except (PluginError, SkillServerError) as exc:
        errors.print(f"[red]skills[/]: {exc}")
        return 4
    return 0


def _servers_in(path: Path | None) -> tuple[str, ...]:
    if path is None:
        return ()
    lines = (line.split("#", 1)[0].strip() for line in path.read_text().splitlines())
    return tuple(line for line in lines if line)
