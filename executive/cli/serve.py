"""`executive serve`: the gRPC API in the foreground."""

from __future__ import annotations

import argparse
from pathlib import Path

from executive.cli._common import DB_HELP, DEFAULT_DB, DEFAULT_LISTEN

# RecoveryPolicy's values, here so that building the parser imports no executive (a test checks
# they are the same).
RECOVERY_POLICIES = ("suspend", "resume", "fail")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("serve", help="serve the gRPC API")
    p.add_argument("--db", default=DEFAULT_DB, help=DB_HELP + " (default %(default)s)")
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
        "--lease-ttl",
        type=float,
        metavar="SECONDS",
        help="on a PostgreSQL log shared by several executives: serve only while holding "
        "the log's lease (renewed every third of SECONDS), as a standby until then; an "
        "executive that loses it stops (exit 4)",
    )
    p.set_defaults(handler=cmd_serve)


def cmd_serve(args: argparse.Namespace) -> int:
    import asyncio

    from executive.cli._common import log_location
    from executive.recovery import RecoveryPolicy
    from executive.runtime import ServeConfig, serve

    config = ServeConfig(
        db=log_location(args.db),
        listen=args.listen,
        max_operations=args.max_operations,
        test_skills=args.test_skills,
        on_recovery=RecoveryPolicy(args.on_recovery),
        sim=not args.no_sim,
        scene=args.scene,
        meshcat=args.meshcat,
        verify_on_start=not args.no_verify,
        head_file=args.head_file,
        lease_ttl=args.lease_ttl,
    )
    if args.lease_ttl is not None and not isinstance(config.db, str):
        raise SystemExit("--lease-ttl needs a PostgreSQL log (--db postgresql+asyncpg://...)")
    return asyncio.run(serve(config))
