"""The executive application: operations, blackboards and snapshots over one event log.

Every method here is what one RPC does, minus the wire: the gRPC servicers decode a request,
call one method and encode the answer. Commands are recorded in the log with their outcome and
the caller (`Actor`), accepted or not; queries read committed state only.
"""

from __future__ import annotations

import asyncio
import logging
import uuid
from collections.abc import Callable, Collection
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from executive_pb.executive.v1 import audit_pb2
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import (
    behavior_tree_pb2,
    executive_service_pb2,
    run_metadata_pb2,
)
from google.protobuf import timestamp_pb2
from google.protobuf.message import Message

from bt.load import TreeValidationError, load_tree
from eventstore import ANY_VERSION, NO_STREAM, NewEvent, Recorder
from executive import aggregate, codec, log_context, timetravel
from executive.aggregate import OperationState, fold
from executive.at_rest import at_rest_summary, record_at_rest
from executive.errors import (
    ExecutiveError,
    InvalidRequestError,
    InvalidTreeError,
    OperationNotFoundError,
    PreconditionError,
)
from executive.lifecycle import TERMINAL
from executive.operation import Decide, Operation
from executive.recovery import RecoveryPolicy
from executive.resources import cell_handles
from executive.snapshots import SnapshotBook
from executive.store_health import StoreHealth, cannot_write
from executive.streams import (
    AT_REST_STREAM,
    CLOSED_STREAM,
    EXECUTIVE_STREAM,
    OPERATION_PREFIX,
    stream_name,
)
from executive.world_ids import WORLD_IDS
from skills import SkillRegistry

if TYPE_CHECKING:
    from executive.world import WorldHost  # imports pydrake

S = run_metadata_pb2.RunMetadata.State
Clock = Callable[[], timestamp_pb2.Timestamp]

SCAN_THRESHOLD = 64  # more streams to read than this: one scan of the log instead of reads
SCAN_PAGE = 10_000

log = logging.getLogger("executive.application")


def system_clock() -> timestamp_pb2.Timestamp:
    now = timestamp_pb2.Timestamp()
    now.GetCurrentTime()
    return now


@dataclass(frozen=True)
class Actor:
    """Who gave a command."""

    peer: str = ""
    metadata: dict[str, str] = field(default_factory=dict)
    principal: str = ""  # who the server authenticated (executive.service.guard)

    def record(self, command: str, request: Message | None) -> ev.CommandRecorded:
        record = ev.CommandRecorded(command=command)
        record.actor.peer = self.peer
        record.actor.metadata.update(self.metadata)
        record.actor.principal = self.principal
        if request is not None:
            record.request.Pack(request)
        return record


@dataclass(frozen=True)
class ExecutiveConfig:
    max_operations: int = 1
    on_recovery: RecoveryPolicy = RecoveryPolicy.SUSPEND


# Commands the executive gives itself (the recovery policy) are recorded with this actor.
SYSTEM = Actor(peer="executive", metadata={"reason": "recovery policy"})


class Executive:
    """All operations of one executive process."""

    def __init__(
        self,
        store: Recorder,
        skills: SkillRegistry,
        *,
        config: ExecutiveConfig = ExecutiveConfig(),
        clock: Clock = system_clock,
        new_name: Callable[[], str] = lambda: str(uuid.uuid4()),
        world: WorldHost | None = None,
    ) -> None:
        self.store = store
        self.world = world  # the simulated cell, when this executive has one
        self.skills = skills
        self.config = config
        self._clock = clock
        self._new_name = new_name
        self._operations: dict[str, Operation] = {}
        self.new_trace_id: Callable[[], str] | None = None  # set when runs are traced
        self._create_lock = asyncio.Lock()
        self._view_lock = asyncio.Lock()
        self.snapshots = SnapshotBook(store, clock)
        # Whether the log can be written; commands are refused at once while it cannot.
        self.health = StoreHealth(store, clock)

    # -- start-up ------------------------------------------------------------------------------

    async def start(self) -> None:
        """Rebuild every operation from the log.

        Only operations that are not finished are folded and recovered: a finished one is
        taken at rest, from its summary if one is of the stream's version, else from its
        lifecycle events alone (`aggregate.fold_lifecycle`, exact in what operations are
        listed by), and folded on first need. Operations are in the order of their names.
        """
        log_context.begin_session()  # §5.24: a new session id at each start
        closed = {
            event.stream
            for event in map(codec.decode, await self.store.read_stream(CLOSED_STREAM))
            if isinstance(event, ev.OperationStreamClosed)
        }
        at_rest: dict[str, ev.OperationAtRest] = {}
        for event in map(codec.decode, await self.store.read_stream(AT_REST_STREAM)):
            if isinstance(event, ev.OperationAtRest):
                at_rest[stream_name(event.name)] = event
        restored: dict[str, Operation] = {}  # by stream
        versions: dict[str, int] = {}  # streams without a summary of their version
        for stream, version in await self.store.list_streams():
            if not stream.startswith(OPERATION_PREFIX) or stream in closed:
                continue
            summary = at_rest.get(stream)
            if summary is not None and summary.version == version:
                # Finished and unchanged since: no fold now (start-up follows live operations).
                restored[stream] = Operation.at_rest(summary, **self._parts())
            else:
                versions[stream] = version
        lifecycles = await self._histories(versions, types=aggregate.LIFECYCLE_EVENT_TYPES)
        live: list[str] = []
        for stream, events in lifecycles.items():
            lifecycle = aggregate.fold_lifecycle(events)
            if not lifecycle.exists:
                continue  # deleted (the crash came before its stream was closed)
            if lifecycle.state in TERMINAL:
                lifecycle.version = versions[stream]
                restored[stream] = Operation.finished(lifecycle, **self._parts())
            else:
                live.append(stream)
        folded: list[Operation] = []
        for stream, state in (await self._fold_streams(live)).items():
            if state.exists:
                restored[stream] = op = self._operation(state)
                folded.append(op)
        for stream in sorted(restored):
            op = restored[stream]
            self._operations[op.name] = op
        for op in folded:
            interrupted = await op.recover(self.config.on_recovery)
            if interrupted and self.config.on_recovery == RecoveryPolicy.RESUME:
                await self._resume_recovered(op)
        await self.snapshots.load()

    async def _histories(
        self, streams: Collection[str], *, types: Collection[str]
    ) -> dict[str, list[Message]]:
        """The decoded events of `types` of each of `streams`: one read each when they are
        few, else one scan of the log in large pages (a read per stream costs a round trip
        each)."""
        if len(streams) <= SCAN_THRESHOLD:
            return {
                stream: [
                    codec.decode(r) for r in await self.store.read_stream(stream) if r.type in types
                ]
                for stream in streams
            }
        wanted: dict[str, list[Message]] = {stream: [] for stream in streams}
        decode = codec.decode_scanned
        async for page in self.store.scan(types=types, page_size=SCAN_PAGE):
            for event in page:
                bucket = wanted.get(event[1])  # its stream
                if bucket is not None:
                    bucket.append(decode(event))
        return wanted

    async def _fold_streams(self, streams: Collection[str]) -> dict[str, OperationState]:
        """The fold of each of `streams`: read one by one when they are few, else folded
        event by event from one scan of the log (no stream's events kept in memory)."""
        if len(streams) <= SCAN_THRESHOLD:
            return {stream: fold(await self._decoded(stream)) for stream in streams}
        states = {stream: OperationState() for stream in streams}
        decode, evolve = codec.decode_scanned, aggregate.evolve
        async for page in self.store.scan(page_size=SCAN_PAGE):
            for event in page:
                state = states.get(event[1])  # its stream
                if state is not None:
                    evolve(state, decode(event))
                    state.version += 1  # the scan is in seq order: versions 1, 2, ... in turn
        return states

    async def _decoded(self, stream: str) -> list[Message]:
        return [codec.decode(r) for r in await self.store.read_stream(stream)]

    async def _resume_recovered(self, op: Operation) -> None:
        request = executive_service_pb2.ResumeOperationRequest(name=op.name)
        await op.execute(
            lambda s, now: aggregate.decide_resume(s, request, now),
            SYSTEM.record("ResumeOperation", request),
        )

    async def close(self) -> None:
        await self.health.close()
        await asyncio.gather(*(op.close() for op in self._operations.values()))

    def _operation(self, state: OperationState) -> Operation:
        return Operation(state, **self._parts())

    def _parts(self) -> dict[str, Any]:
        return {
            "store": self.store,
            "skills": self.skills,
            "clock": self._clock,
            "world": self.world,
            "health": self.health,
        }

    # -- queries -------------------------------------------------------------------------------

    def list(self) -> list[Operation]:
        return list(self._operations.values())

    async def viewable(self, name: str) -> Operation:
        """`get`, ready to show (see `Operation.viewable`)."""
        return await self.get(name).viewable()

    async def viewable_all(self) -> list[Operation]:
        """Every operation, ready to show: those start-up took at rest without a summary are
        folded first (from one scan of the log when they are many), and their summaries
        recorded."""
        async with self._view_lock:  # one scan at a time; a listing behind it finds it done
            pending = [op for op in self._operations.values() if op.needs_view]
            if len(pending) > SCAN_THRESHOLD:
                states = await self._fold_streams([stream_name(op.name) for op in pending])
                summaries: list[ev.OperationAtRest] = []
                for op in pending:
                    taken = op.take_fold(states[stream_name(op.name)])
                    if taken and op.state.state in TERMINAL:
                        summaries.append(at_rest_summary(op.state, op.metadata()))
                await record_at_rest(self.store, summaries)
            for op in pending:
                await op.viewable()  # those not taken above (a command folded it meanwhile)
        return self.list()

    async def loaded(self, name: str) -> Operation:
        """`get`, with the operation's whole state folded (blackboard, breakpoints)."""
        return await self.get(name).loaded()

    def get(self, name: str) -> Operation:
        op = self._operations.get(name)
        if op is None:
            raise OperationNotFoundError(name)
        return op

    # -- commands ------------------------------------------------------------------------------

    async def create_operation(
        self, request: executive_service_pb2.CreateOperationRequest, actor: Actor
    ) -> Operation:
        """CreateOperation: a behavior tree, loaded and validated, as a new operation; a
        request without one (a process asset) is refused, and recorded so."""
        kind = request.WhichOneof("runnable_type")
        if kind != "behavior_tree":
            error = (
                PreconditionError(
                    "process_id: process assets are not supported by this "
                    "executive; upload the behavior_tree instead"
                )
                if kind == "process_id"
                else InvalidRequestError("runnable_type: set behavior_tree")
            )
            await self.record_rejection(actor.record("CreateOperation", request), error)
            raise error
        return await self.create(request.behavior_tree, actor, request)

    async def fork(self, request: audit_pb2.ForkRunRequest, actor: Actor) -> Operation:
        """ForkRun: a new SUSPENDED operation from a past run as it was after `request.seq`
        (its history copied), refused and recorded so if that moment cannot be forked."""
        record = actor.record("ForkRun", request)
        try:
            moment = await timetravel.moment(self.store, request.name, request.seq)
            timetravel.check_forkable(moment)  # before the room check: say what is wrong first
        except ExecutiveError as exc:
            await self.record_rejection(record, exc)
            raise
        return await self.create_from(
            lambda name, now: timetravel.fork_events(moment, name, now), record
        )

    async def create(
        self, tree: behavior_tree_pb2.BehaviorTree, actor: Actor, request: Message
    ) -> Operation:
        record = actor.record("CreateOperation", request)
        self.health.check()
        async with self._create_lock:
            try:
                if len(self._operations) >= self.config.max_operations:
                    existing = ", ".join(
                        f"{op.name} ({S.Name(op.state.state)})" for op in self._operations.values()
                    )
                    raise PreconditionError(
                        f"at most {self.config.max_operations} operation(s) may exist; delete "
                        f"one first: {existing}"
                    )
                loaded = self._load(tree, await self._parameterised_trees())
            except (PreconditionError, InvalidRequestError) as exc:
                await self.record_rejection(record, exc)
                raise
            name = self._new_name()
            now = self._clock()
            record.at.CopyFrom(now)
            record.accepted = True
            record.operation_name = name
            events = [record, *aggregate.decide_create(name, loaded, None, now)]
            return await self._create_stream(name, events)

    def _load(
        self,
        tree: behavior_tree_pb2.BehaviorTree,
        trees: dict[str, behavior_tree_pb2.BehaviorTree],
    ) -> behavior_tree_pb2.BehaviorTree:
        try:
            return load_tree(
                tree,
                skills=self.skills,
                new_tree_id=lambda: str(uuid.uuid4()),
                handles=cell_handles(self.world is not None),
                trees=trees.get,
            )
        except TreeValidationError as exc:
            raise InvalidTreeError(str(exc), tree_id=exc.tree_id, node_id=exc.node_id) from exc

    async def _parameterised_trees(self) -> dict[str, behavior_tree_pb2.BehaviorTree]:
        """The loaded trees of the existing operations that have a description (what
        SkillCatalog lists as parameterised trees), by description id, for task nodes to call
        (§5.23); an operation start-up took at rest is folded first to know its tree."""
        found: dict[str, behavior_tree_pb2.BehaviorTree] = {}
        for op in list(self._operations.values()):
            tree = (await op.loaded()).state.tree
            if tree.HasField("description") and tree.description.id:
                found.setdefault(tree.description.id, tree)
        return found

    async def command(
        self, name: str, command: str, request: Message, actor: Actor, decide: Decide
    ) -> Operation:
        """Run a command on the named operation (recording it either way)."""
        record = actor.record(command, request)
        self.health.check()
        op = self._operations.get(name)
        if op is None:
            missing = OperationNotFoundError(name)
            await self.record_rejection(record, missing)
            raise missing
        await op.execute(decide, record)
        if op.state.deleted:
            self._operations.pop(name, None)
            closed = ev.OperationStreamClosed(
                name=name, stream=stream_name(name), version=op.state.version
            )
            await self._append(CLOSED_STREAM, codec.encode_all([closed]), ANY_VERSION)
        return op

    async def _append(self, stream: str, events: list[NewEvent], expected_version: int) -> None:
        """An append of the executive's own (not an operation's): a store that cannot write
        is marked down, as an operation's failed append marks it."""
        try:
            await self.store.append(stream, events, expected_version)
        except Exception as exc:
            if cannot_write(exc):
                self.health.failed(exc)
            raise

    async def record_rejection(self, record: ev.CommandRecorded, exc: ExecutiveError) -> None:
        """Log a command that concerns no existing operation, with why it was refused."""
        record.at.CopyFrom(self._clock())
        record.accepted = False
        record.code = exc.grpc_code
        record.reason = exc.message
        await self._append(EXECUTIVE_STREAM, codec.encode_all([record]), ANY_VERSION)

    async def start_operation(
        self, name: str, request: executive_service_pb2.StartOperationRequest, actor: Actor
    ) -> Operation:
        def decide(s: OperationState, now: timestamp_pb2.Timestamp) -> list[Message]:
            handles = cell_handles(self.world is not None)
            events = aggregate.decide_start(s, request, now, handles=handles)  # state, options
            self._check_scene(request.scene_id)
            if self.new_trace_id is not None:  # executive.tracing: the run's trace, in the log
                events[0].tracing_info.trace_id = self.new_trace_id()  # type: ignore[attr-defined]
            return events

        return await self.command(name, "StartOperation", request, actor, decide)

    def _check_scene(self, scene_id: str) -> None:
        if scene_id in WORLD_IDS:  # without a simulated cell they change nothing
            return
        if scene_id and (self.world is None or not self.world.has_scene(scene_id)):
            known = ", ".join(self.world.scene_names()) if self.world else "none: no simulation"
            raise InvalidRequestError(f"scene_id: no scene {scene_id!r} (known: {known})")

    async def create_from(
        self,
        build: Callable[[str, timestamp_pb2.Timestamp], list[Message]],
        record: ev.CommandRecorded,
    ) -> Operation:
        """Create an operation whose first events (after `record`) are `build(name, now)`
        (ForkRun); refused, and recorded so, like CreateOperation when no more may exist."""
        async with self._create_lock:
            try:
                if len(self._operations) >= self.config.max_operations:
                    raise PreconditionError(
                        f"at most {self.config.max_operations} operation(s) may exist; delete "
                        f"one first: {', '.join(self._operations)}"
                    )
                name, now = self._new_name(), self._clock()
                events = [record, *build(name, now)]
            except ExecutiveError as exc:
                await self.record_rejection(record, exc)
                raise
            record.at.CopyFrom(now)
            record.accepted = True
            record.operation_name = name
            return await self._create_stream(name, events)

    async def _create_stream(self, name: str, events: list[Message]) -> Operation:
        """Append a new operation's first events and take it on. An append that failed may
        have committed all the same (the connection died during COMMIT): the log says, and
        an operation it has is taken on, as if the append had answered."""
        try:
            await self._append(stream_name(name), codec.encode_all(events), NO_STREAM)
            state = fold(events)
        except Exception:
            try:
                state = fold(await self._decoded(stream_name(name)))
            except Exception:
                log.exception("operation %s: cannot read its stream after a failed create", name)
                raise
            if not state.exists:
                raise
            log.warning("operation %s: its creation reported an error but committed", name)
        op = self._operation(state)
        self._operations[name] = op
        return op
