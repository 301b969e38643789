"""Running the executive: open the log, rebuild operations, serve gRPC; in the foreground or
embedded in a background thread (for the CLI and tests)."""

from __future__ import annotations

import asyncio
import contextlib
import dataclasses
import logging
import os
import signal
import threading
from collections.abc import Callable, Coroutine
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import grpc
from grpc_health.v1 import health

from eventstore import EventStoreError, StorageError, describe_location, is_database_url, verify
from executive.application import Executive, ExecutiveConfig
from executive.ownership import LeaseKeeper, default_owner, take_log_lease
from executive.recovery import RecoveryPolicy
from executive.service.auth import Authenticator
from executive.service.errors import wait_for_unfinished
from executive.service.limits import Limits
from executive.service.server import build_server
from executive.service.tls import ServerSecurity, check_listen
from migrations import open_store
from skills import SkillRegistry, builtin_skills
from skills.plugins import register_plugins
from skills.remote import RemoteSkill, register_skill_servers

if TYPE_CHECKING:
    from executive.world import WorldHost

log = logging.getLogger("executive")
T = TypeVar("T")


@dataclass(frozen=True)
class ServeConfig:
    db: Path | str = Path("executive.db")  # a SQLite file, or a postgresql+asyncpg:// URL
    listen: str = "127.0.0.1:50051"
    max_operations: int = 1
    test_skills: bool = False  # also register the misbehaving skills of skills.testing
    on_recovery: RecoveryPolicy = RecoveryPolicy.SUSPEND
    sim: bool = True  # offer the simulated cell and its sim.* skills
    scene: str = "pick_and_place"  # the world before any run names a scene
    meshcat: bool = False  # serve a live 3D view on localhost (paced at real time)
    verify_on_start: bool = True  # check the log's hash chain before serving from it
    # Keep the log's head (seq, hash) in this file after every commit; on start the log must
    # still contain it, which detects a truncated tail. Best kept out of reach of the db's editors.
    head_file: Path | None = None
    # On a shared PostgreSQL log: serve only while holding the log's lease (this long, in
    # seconds, renewed), waiting as a standby until then; see executive.ownership.
    lease_ttl: float | None = None
    scenes_dir: Path | None = None  # where scenes are read and saved (default: sim/scenes)
    # -- security (issue 14): TLS, authentication, limits --
    security: ServerSecurity = field(default_factory=ServerSecurity)
    limits: Limits = field(default_factory=Limits)
    metrics: str | None = None  # HOST:PORT to serve Prometheus metrics on (executive.metrics)
    # An opentelemetry TracerProvider: a trace per run, a span per node and skill call.
    tracer_provider: Any = None
    # Skill plug-ins: `module:attribute` references (`--skills`), and whether the installed
    # packages' entry points (group `executive.skills`) are loaded too.
    skills: tuple[str, ...] = ()
    plugins: bool = True
    # Skill servers (HOST:PORT) whose skills are offered too, asked once at start (§8.8).
    skill_servers: tuple[str, ...] = ()


def default_skills(*, test_skills: bool = False, world: WorldHost | None = None) -> SkillRegistry:
    registry = SkillRegistry(builtin_skills())
    if world is not None:
        from skills.sim import sim_skills

        for skill in sim_skills(world.current):
            registry.register(skill)
    if test_skills:
        from skills.testing import test_skills as extra

        for skill in extra():
            registry.register(skill)
    return registry


def _world_host(config: ServeConfig) -> WorldHost | None:
    if not config.sim:
        return None
    from executive.world import WorldHost  # pydrake loads only for an executive with a cell

    where = {"scenes_dir": config.scenes_dir} if config.scenes_dir is not None else {}
    if config.meshcat:
        from sim.view import start_meshcat

        # A live view is stepped on the event loop's thread (Meshcat's), paced at real time.
        meshcat = start_meshcat()
        print(f"meshcat: {meshcat.web_url()}", flush=True)
        return WorldHost(config.scene, meshcat=meshcat, realtime_rate=1.0, **where)
    # Stepping in a worker thread keeps the gRPC server answering while the arm moves.
    return WorldHost(config.scene, run_in_thread=True, **where)


@dataclass
class RunningExecutive:
    app: Executive
    server: grpc.aio.Server
    port: int
    address: str
    health: health.aio.HealthServicer
    lease: LeaseKeeper | None = None
    lost_lease: asyncio.Event = dataclasses.field(default_factory=asyncio.Event)
    authenticator: Authenticator | None = None  # reloads the token file on SIGHUP
    metrics_address: str | None = None  # where /metrics is served, if it is
    metrics_server: Any = None
    remote: list[RemoteSkill] = field(default_factory=list)  # their channels close last

    async def begin_stop(self) -> None:
        """Report NOT_SERVING and end every followed event stream, new ones at once.

        A followed StreamEvents runs until its client leaves; gRPC's `Server.stop(grace)`
        would wait out the grace and then cancel it, which the client reads as CANCELLED,
        a code clients do not retry. Its subscription ended, the stream ends itself with
        UNAVAILABLE (which they do) and names the seq to resume from.
        """
        self.app.store.end_subscriptions()
        await self.health.enter_graceful_shutdown()

    async def stop(self, grace: float = 1.0) -> None:
        await self.begin_stop()
        await self.server.stop(grace)
        with contextlib.suppress(TimeoutError):  # a command stuck that long is given up on
            async with asyncio.timeout(max(grace, 1.0)):
                await wait_for_unfinished()
        await self.app.close()
        if self.lease is not None:
            await self.lease.release()
        await self.app.store.close()
        if self.metrics_server is not None:
            self.metrics_server.shutdown()
            self.metrics_server.server_close()
        for skill in self.remote:
            await skill.close()


async def start_executive(
    config: ServeConfig, skills: SkillRegistry | None = None
) -> RunningExecutive:
    """Open (and upgrade) the log, rebuild every operation, start serving.

    A log that cannot be opened, is newer than this executive or is corrupt is refused with an
    `EventStoreError` naming the file: better not to serve than to serve a wrong state.
    An insecure listen address is refused first (`InsecureListenError`).
    """
    where = describe_location(config.db)
    authenticator = config.security.authenticator()
    check_listen(config.listen, config.security, authenticator)
    if not is_database_url(str(config.db)):
        _create_owner_only(Path(config.db))
    try:
        store = await open_store(config.db, head_file=config.head_file)
    except EventStoreError as exc:
        raise StorageError(f"cannot open the event log {where}: {exc}") from exc
    lost_lease = asyncio.Event()
    keeper = None
    if config.lease_ttl is not None:
        try:  # as a standby until the lease is ours; the log is read only after that
            keeper = await take_log_lease(
                store, config.lease_ttl, default_owner(), lambda _: lost_lease.set()
            )
        except BaseException:
            await store.close()
            raise
    if config.verify_on_start:
        try:
            report = await verify(store, page_size=5000)  # fewer round trips at start-up
        except EventStoreError as exc:
            await store.close()
            raise StorageError(f"cannot read the event log {where}: {exc}") from exc
        if not report.ok:
            await store.close()
            raise StorageError(
                f"the event log {where} fails verification at seq {report.first_bad_seq} "
                f"({report.problem}): {report.detail}; refusing to serve from it"
            )
    metrics, observers = None, []
    if config.metrics is not None:
        from executive.metrics import ExecutiveMetrics

        metrics = ExecutiveMetrics()
        observers.append(metrics.observe_append)
    tracer = None
    if config.tracer_provider is not None:
        from executive.tracing import RunTracer

        tracer = RunTracer(config.tracer_provider)
        observers.append(tracer.observe_append)
    if observers:
        from executive.observed import ObservedRecorder

        store = ObservedRecorder(store, observers)  # type: ignore[assignment]
    remote: list[RemoteSkill] = []
    try:
        world = _world_host(config)
        if skills is None:
            skills = default_skills(test_skills=config.test_skills, world=world)
            register_plugins(skills, config.skills, installed=config.plugins)
        remote = await register_skill_servers(skills, config.skill_servers)
        app = Executive(
            store,
            skills,
            world=world,
            config=ExecutiveConfig(
                max_operations=config.max_operations, on_recovery=config.on_recovery
            ),
        )
        try:
            await app.start()
        except Exception as exc:  # an undecodable or inconsistent log: refuse, do not guess
            raise StorageError(
                f"cannot rebuild from the event log {where}: {type(exc).__name__}: {exc}"
            ) from exc
        if tracer is not None:  # runs started from now on get a trace id (RunMetadata)
            app.new_trace_id = tracer.new_trace_id
        server, port, health_servicer = await build_server(
            app,
            config.listen,
            security=config.security,
            authenticator=authenticator,
            limits=config.limits,
        )
        await server.start()
        metrics_server, metrics_address = None, None
        if metrics is not None and config.metrics is not None:
            log_file = None if is_database_url(str(config.db)) else Path(config.db)
            metrics.watch(lambda: [op.state.state for op in app.list()], log_file)
            metrics_server, metrics_port = metrics.serve(config.metrics)
            metrics_address = f"{config.metrics.rpartition(':')[0]}:{metrics_port}"
    except BaseException:
        await store.close()
        for skill in remote:
            await skill.close()
        raise
    host = config.listen.rsplit(":", 1)[0]
    return RunningExecutive(
        app,
        server,
        port,
        f"{host}:{port}",
        health_servicer,
        keeper,
        lost_lease,
        authenticator,
        metrics_address,
        metrics_server,
        remote,
    )


def _create_owner_only(db: Path) -> None:
    """A new log file is readable by its owner only (SQLite gives its -wal and -shm files
    the same mode); an existing one is left as its owner set it."""
    if str(db) == ":memory:" or db.exists():
        return
    os.close(os.open(db, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))


async def serve(config: ServeConfig) -> int:
    """Serve until SIGINT or SIGTERM (then stop gracefully: 0) or until another executive
    took the log's lease over (then stop: 4, its appends are refused anyway)."""
    running = await start_executive(config)
    where = describe_location(config.db)
    log.info("executive serving on %s (log %s)", running.address, where)
    print(f"executive serving on {running.address} (log {where})", flush=True)
    if running.metrics_address is not None:
        print(f"metrics: http://{running.metrics_address}/metrics", flush=True)
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        with contextlib.suppress(NotImplementedError):
            loop.add_signal_handler(sig, stop.set)
    if running.authenticator is not None:
        with contextlib.suppress(NotImplementedError):
            loop.add_signal_handler(signal.SIGHUP, running.authenticator.reload)
    waits = [asyncio.ensure_future(stop.wait()), asyncio.ensure_future(running.lost_lease.wait())]
    await asyncio.wait(waits, return_when=asyncio.FIRST_COMPLETED)
    for waiting in waits:
        waiting.cancel()
    await running.stop()
    return 4 if running.lost_lease.is_set() else 0


class EmbeddedExecutive:
    """An executive on its own event loop in a daemon thread; `address` once started."""

    def __init__(self, config: ServeConfig, skills: SkillRegistry | None = None) -> None:
        self._config = config
        self._skills = skills
        self._loop = asyncio.new_event_loop()
        self._thread = threading.Thread(
            target=self._loop.run_forever, daemon=True, name="embedded-executive"
        )
        self._running: RunningExecutive | None = None

    @property
    def address(self) -> str:
        assert self._running is not None
        return self._running.address

    @property
    def metrics_address(self) -> str | None:
        """HOST:PORT of /metrics, when the config asks for metrics."""
        assert self._running is not None
        return self._running.metrics_address

    @property
    def app(self) -> Executive:
        """The application inside (for in-process tools such as `executive rerun`)."""
        assert self._running is not None
        return self._running.app

    def submit(self, coroutine: Coroutine[object, object, T]) -> T:
        """Run `coroutine` on the executive's event loop and wait for its result."""
        return asyncio.run_coroutine_threadsafe(coroutine, self._loop).result(60)

    def call(self, function: Callable[[], T]) -> T:
        """Run `function` on the executive's event-loop thread (where its world lives)."""

        async def run() -> T:
            return function()

        return asyncio.run_coroutine_threadsafe(run(), self._loop).result(60)

    def start(self) -> EmbeddedExecutive:
        self._thread.start()
        future = asyncio.run_coroutine_threadsafe(
            start_executive(self._config, self._skills), self._loop
        )
        self._running = future.result(timeout=60)
        return self

    def stop(self) -> None:
        if self._running is not None:
            asyncio.run_coroutine_threadsafe(self._running.stop(), self._loop).result(30)
            self._running = None
        self._loop.call_soon_threadsafe(self._loop.stop)
        self._thread.join(timeout=10)
        self._loop.close()

    def __enter__(self) -> EmbeddedExecutive:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
