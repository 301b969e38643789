"""Running the executive: open the log, rebuild operations, serve gRPC; in the foreground or
embedded in a background thread (for the CLI and tests)."""

from __future__ import annotations

import asyncio
import contextlib
import logging
import signal
import threading
from collections.abc import Callable, Coroutine
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

import grpc
from grpc_health.v1 import health

from eventstore import EventStoreError, StorageError, verify
from executive.application import Executive, ExecutiveConfig
from executive.recovery import RecoveryPolicy
from executive.service.errors import wait_for_unfinished
from executive.service.server import build_server
from migrations import open_sqlite
from skills import SkillRegistry, builtin_skills
from skills.plugins import register_plugins
from skills.remote import RemoteSkill, register_skill_servers

if TYPE_CHECKING:
    from executive.world import WorldHost

log = logging.getLogger("executive")
T = TypeVar("T")


@dataclass(frozen=True)
class ServeConfig:
    db: Path = Path("executive.db")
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
    scenes_dir: Path | None = None  # where scenes are read and saved (default: sim/scenes)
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
        await self.app.store.close()
        for skill in self.remote:
            await skill.close()


async def start_executive(
    config: ServeConfig, skills: SkillRegistry | None = None
) -> RunningExecutive:
    """Open (and upgrade) the log, rebuild every operation, start serving.

    A log that cannot be opened, is newer than this executive or is corrupt is refused with an
    `EventStoreError` naming the file: better not to serve than to serve a wrong state.
    """
    try:
        store = await open_sqlite(config.db, head_file=config.head_file)
    except EventStoreError as exc:
        raise StorageError(f"cannot open the event log {config.db}: {exc}") from exc
    if config.verify_on_start:
        try:
            report = await verify(store, page_size=5000)  # fewer round trips at start-up
        except EventStoreError as exc:
            await store.close()
            raise StorageError(f"cannot read the event log {config.db}: {exc}") from exc
        if not report.ok:
            await store.close()
            raise StorageError(
                f"the event log {config.db} fails verification at seq {report.first_bad_seq} "
                f"({report.problem}): {report.detail}; refusing to serve from it"
            )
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
                f"cannot rebuild from the event log {config.db}: {type(exc).__name__}: {exc}"
            ) from exc
        server, port, health_servicer = await build_server(app, config.listen)
        await server.start()
    except BaseException:
        await store.close()
        for skill in remote:
            await skill.close()
        raise
    host = config.listen.rsplit(":", 1)[0]
    return RunningExecutive(app, server, port, f"{host}:{port}", health_servicer, remote)


async def serve(config: ServeConfig) -> None:
    """Serve until SIGINT or SIGTERM, then stop gracefully."""
    running = await start_executive(config)
    log.info("executive serving on %s (log %s)", running.address, config.db)
    print(f"executive serving on {running.address} (log {config.db})", flush=True)
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        with contextlib.suppress(NotImplementedError):
            loop.add_signal_handler(sig, stop.set)
    await stop.wait()
    await running.stop()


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
