"""`executive serve`: the gRPC API in the foreground."""

from __future__ import annotations

import argparse
from pathlib import Path

from executive.cli._common import DB_HELP, DEFAULT_DB, DEFAULT_LISTEN, errors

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
    _add_security(p)
    p.set_defaults(handler=cmd_serve)


def _add_security(p: argparse.ArgumentParser) -> None:
    """TLS, authentication and metrics (issue 14): see the README's Security section."""
    group = p.add_argument_group("security and observability")
    group.add_argument("--tls-cert", type=Path, metavar="PEM", help="server certificate: TLS")
    group.add_argument("--tls-key", type=Path, metavar="PEM", help="the certificate's key")
    group.add_argument(
        "--client-ca", type=Path, metavar="PEM", help="require client certificates it signed (mTLS)"
    )
    group.add_argument(
        "--token-file",
        type=Path,
        metavar="PATH",
        help="owner-only JSON: token hashes and certificate subjects → principals and roles "
        "(reloaded on SIGHUP; `executive token add` writes it)",
    )
    group.add_argument(
        "--metrics", metavar="HOST:PORT", help="serve Prometheus metrics at /metrics there"
    )
    group.add_argument(
        "--traces",
        choices=("console", "otlp"),
        help="OpenTelemetry traces, a trace per run: printed, or sent by OTLP/gRPC to "
        "OTEL_EXPORTER_OTLP_ENDPOINT (needs opentelemetry-exporter-otlp-proto-grpc)",
    )
    group.add_argument(
        "--log-format",
        choices=("text", "json"),
        help="log to standard error at INFO, as text or one JSON object a line "
        "(default: warnings only, as text)",
    )
    group.add_argument(
        "--insecure",
        action="store_true",
        help="allow plaintext and no authentication on a non-loopback --listen",
    )


def _security(args: argparse.Namespace) -> dict[str, object]:
    from executive.service.tls import ServerSecurity

    security = ServerSecurity(
        tls_cert=args.tls_cert,
        tls_key=args.tls_key,
        client_ca=args.client_ca,
        token_file=args.token_file,
        insecure=args.insecure,
    )
    return {
        "security": security,
        "metrics": args.metrics,
        "tracer_provider": _tracer_provider(args.traces),
    }


def _tracer_provider(traces: str | None) -> object:
    if traces is None:
        return None
    from opentelemetry.sdk.trace import TracerProvider
    from opentelemetry.sdk.trace.export import BatchSpanProcessor, ConsoleSpanExporter

    if traces == "console":
        exporter: object = ConsoleSpanExporter()
    else:
        try:
            from opentelemetry.exporter.otlp.proto.grpc.trace_exporter import OTLPSpanExporter
        except ImportError:
            raise SystemExit(
                "--traces otlp needs the OTLP exporter: pip install "
                "opentelemetry-exporter-otlp-proto-grpc"
            ) from None
        exporter = OTLPSpanExporter()
    provider = TracerProvider()
    provider.add_span_processor(BatchSpanProcessor(exporter))  # type: ignore[arg-type]
    return provider


def cmd_serve(args: argparse.Namespace) -> int:
    import asyncio

    from executive.cli._common import log_location
    from executive.recovery import RecoveryPolicy
    from executive.runtime import ServeConfig, serve
    from skills.plugins import PluginError
    from skills.remote import SkillServerError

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
        skills=tuple(args.skills),
        plugins=not args.no_plugins,
        skill_servers=tuple(args.skill_server) + _servers_in(args.skill_servers_file),
        **_security(args),  # type: ignore[arg-type]
    )
    if args.lease_ttl is not None and not isinstance(config.db, str):
        raise SystemExit("--lease-ttl needs a PostgreSQL log (--db postgresql+asyncpg://...)")
    from executive.service.auth import TokenFileError
    from executive.service.tls import InsecureListenError

    if args.log_format is not None:
        from executive.log_format import configure

        configure(args.log_format)

    try:
        return asyncio.run(serve(config))
    except (InsecureListenError, TokenFileError) as exc:
        raise SystemExit(f"executive serve: {exc}") from None
    except (PluginError, SkillServerError) as exc:
        errors.print(f"[red]skills[/]: {exc}")
        return 4
    finally:
        if config.tracer_provider is not None:  # send the spans still batched
            config.tracer_provider.shutdown()


def _servers_in(path: Path | None) -> tuple[str, ...]:
    if path is None:
        return ()
    lines = (line.split("#", 1)[0].strip() for line in path.read_text().splitlines())
    return tuple(line for line in lines if line)
