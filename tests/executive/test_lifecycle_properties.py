"""Property-based tests of the operation lifecycle (shared/spec/lifecycle.md).

Three layers, all checked against the same table (`executive.lifecycle`):

1. `TestLifecycle`: a hypothesis state machine drives a real executive (gRPC server on
   127.0.0.1, SQLite log in a fresh directory) with random command sequences on random small
   trees, and after every step checks the wire answers, the recorded streams and the rebuild.
2. `test_every_prefix_rebuilds_to_a_legal_state`: a recorded run with suspend/resume, a failure
   and cancels; every prefix of every operation stream folds to a legal, renderable state.
3. `test_decider_follows_the_lifecycle_table`: the pure deciders (no server, no I/O).
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import re
import shutil
import tempfile
import time
import uuid
from collections.abc import Callable, Iterable
from pathlib import Path

import grpc
import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import (
    behavior_tree_pb2,
    executive_execution_mode_pb2,
    run_metadata_pb2,
)
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.status import extended_status_pb2
from google.longrunning import operations_pb2
from google.protobuf import text_format, timestamp_pb2
from google.protobuf.message import Message
from hypothesis import HealthCheck, event, given, note, settings
from hypothesis import strategies as st
from hypothesis.stateful import (
    RuleBasedStateMachine,
    initialize,
    invariant,
    precondition,
    rule,
)

from bt.load import load_tree
from eventstore import StoredEvent
from executive import aggregate, codec, lifecycle, log_context, views
from executive.aggregate import OperationState, evolve, fold
from executive.application import EXECUTIVE_STREAM
from executive.client import metadata_of, state_of
from executive.errors import PreconditionError, WrongStateError
from executive.runtime import default_skills
from executive.streams import stream_name
from migrations import open_store
from tests import pg
from tests.conftest import NOOP, Cell, fail, log, tree, wait
from tests.trees import sessionless, sessionless_metadata

S = run_metadata_pb2.RunMetadata.State
RunMetadata = run_metadata_pb2.RunMetadata
NodeState = behavior_tree_pb2.BehaviorTree.Node
ResumeMode = pb.ResumeOperationRequest.ResumeMode
ExecutionMode = executive_execution_mode_pb2.ExecutionMode
Code = grpc.StatusCode

LEGAL_STATES = frozenset(
    {
        S.ACCEPTED,
        S.PREPARING,
        S.RUNNING,
        S.SUSPENDING,
        S.SUSPENDED,
        S.CANCELING,
        S.SUCCEEDED,
        S.FAILED,
        S.CANCELED,
    }
)
NODE_STATES = frozenset(NodeState.State.values())

# Edges the executive takes by itself (no command): what a state may become between two reads.
# The recovery edges are left out: the state machine restarts only quiescent operations.
SPONTANEOUS: frozenset[tuple[int, int]] = frozenset(
    {
        (S.PREPARING, S.RUNNING),
        (S.PREPARING, S.FAILED),
        (S.RUNNING, S.SUSPENDING),  # a Debug suspend node
        (S.RUNNING, S.SUCCEEDED),
        (S.RUNNING, S.FAILED),
        (S.SUSPENDING, S.SUSPENDED),
        (S.SUSPENDING, S.SUCCEEDED),
        (S.SUSPENDING, S.FAILED),
        (S.CANCELING, S.CANCELED),
        (S.CANCELING, S.SUCCEEDED),
        (S.CANCELING, S.FAILED),
    }
)
assert lifecycle.TRANSITIONS >= SPONTANEOUS

# The state an accepted command moves the operation to (before the engine moves it on).
EFFECT = {
    "StartOperation": S.PREPARING,
    "SuspendOperation": S.SUSPENDING,
    "ResumeOperation": S.RUNNING,
    "CancelOperation": S.CANCELING,
    "ResetOperation": S.ACCEPTED,
}
COMMANDS = (*EFFECT, "DeleteOperation")

WRONG_STATE = re.compile(r"^operation \S+ is ([A-Z_]+); (\w+) requires ")


def closure(state: int) -> frozenset[int]:
    """Every state reachable from `state` by spontaneous moves (including `state`)."""
    seen = {state}
    todo = [state]
    while todo:
        here = todo.pop()
        for a, b in SPONTANEOUS:
            if a == here and b not in seen:
                seen.add(b)
                todo.append(b)
    return frozenset(seen)


def names(states: Iterable[int]) -> list[str]:
    return sorted(S.Name(s) for s in states)


def serialised(message: Message) -> bytes:
    return message.SerializeToString(deterministic=True)


def decode_all(records: list[StoredEvent]) -> list[Message]:
    return [codec.decode(r) for r in records]


def state_changes(events: Iterable[Message]) -> list[ev.OperationStateChanged]:
    return [e for e in events if isinstance(e, ev.OperationStateChanged)]


def assert_walk(stream: str, events: list[Message]) -> None:
    """The stream's recorded states are a walk of the lifecycle graph, and nothing follows a
    delete."""
    changes = state_changes(events)
    walk = [c.to_state for c in changes]
    bad = lifecycle.first_illegal_step(walk)
    assert bad is None, (
        f"{stream} records the illegal edge {S.Name(bad[0])} -> {S.Name(bad[1])} "
        f"in the walk {names_in_order(walk)}"
    )
    previous = S.UNSPECIFIED
    for change in changes:
        assert change.from_state == previous, (
            f"{stream}: event {S.Name(change.from_state)} -> {S.Name(change.to_state)} "
            f"follows {S.Name(previous)}"
        )
        previous = change.to_state
    deleted = [i for i, e in enumerate(events) if isinstance(e, ev.OperationDeleted)]
    if deleted:
        assert deleted == [len(events) - 1], (
            f"{stream}: events after OperationDeleted: "
            f"{[type(e).__name__ for e in events[deleted[0] + 1 :]]}"
        )


def names_in_order(states: Iterable[int]) -> list[str]:
    return [S.Name(s) for s in states]


def rpc_code(exc: grpc.RpcError) -> grpc.StatusCode:
    return exc.code()  # type: ignore[attr-defined,no-any-return]


def rpc_details(exc: grpc.RpcError) -> str:
    return exc.details() or ""  # type: ignore[attr-defined,no-any-return]


def check_operation(op: operations_pb2.Operation) -> None:
    """Invariant (a): the long-running Operation agrees with its own RunMetadata."""
    assert op.HasField("metadata"), f"operation {op.name} has no metadata"
    md = metadata_of(op)
    state = md.operation_state
    assert state in LEGAL_STATES, f"operation {op.name} is in state {state}"
    assert md.behavior_tree_state == views.TREE_STATE[state]
    assert op.done == (state in lifecycle.TERMINAL), (
        f"operation {op.name}: done={op.done} but metadata says {S.Name(state)}"
    )
    result = op.WhichOneof("result")
    expected = {S.SUCCEEDED: "response", S.FAILED: "error", S.CANCELED: "error"}.get(state)
    assert result == expected, (
        f"operation {op.name}: result {result} but metadata says {S.Name(state)}"
    )
    if state == S.CANCELED:
        assert op.error.code == 1, op.error
    if state == S.FAILED:
        assert op.error.code != 0, op.error
        details = [
            d for d in op.error.details if d.Is(extended_status_pb2.ExtendedStatus.DESCRIPTOR)
        ]
        assert details, f"FAILED operation without an ExtendedStatus detail: {op.error}"


# -- trees --------------------------------------------------------------------------------------

DEBUG_SUSPEND = "{ debug { suspend { } } }"
DEBUG_SUSPEND_FAIL = "{ debug { suspend { fail_on_resume: true } } }"

waits = st.integers(1, 20).map(lambda centis: wait(centis / 100))
leaves = st.one_of(
    st.just(NOOP),
    waits,
    waits,  # twice: runs that last long enough to be suspended or cancelled
    st.sampled_from(["boom", "bad luck"]).map(fail),
    st.sampled_from(["hello", "world"]).map(log),
    st.sampled_from([DEBUG_SUSPEND, DEBUG_SUSPEND_FAIL]),
)


def _composites(children: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
    def many(kind: str) -> st.SearchStrategy[str]:
        return st.lists(children, min_size=1, max_size=3).map(
            lambda cs: f"{{ {kind} {{ {' '.join(f'children {c}' for c in cs)} }} }}"
        )

    return st.one_of(
        many("sequence"),
        many("parallel"),
        many("fallback"),
        st.tuples(children, st.integers(1, 2)).map(
            lambda a: f"{{ retry {{ child {a[0]} max_tries: {a[1]} }} }}"
        ),
        st.tuples(children, st.integers(1, 2)).map(
            lambda a: f"{{ loop {{ do {a[0]} max_times: {a[1]} }} }}"
        ),
    )


trees = st.recursive(leaves, _composites, max_leaves=5).map(
    lambda root: f'name: "prop" root {root}'
)


# -- the log, read through a connection of our own --------------------------------------------


class LogReader:
    """A second connection to the executive's log (a SQLite file in WAL mode, or a
    PostgreSQL database: it reads while the server writes), on an event loop of its own."""

    def __init__(self, db: Path | str) -> None:
        self._loop = asyncio.new_event_loop()
        self._store = self._loop.run_until_complete(open_store(db))

    def stream(self, name: str) -> list[StoredEvent]:
        return self._loop.run_until_complete(self._store.read_stream(name))

    def operation_streams(self) -> dict[str, list[StoredEvent]]:
        async def read() -> dict[str, list[StoredEvent]]:
            out: dict[str, list[StoredEvent]] = {}
            for stream, _version in await self._store.list_streams():
                if stream.startswith("operation-"):
                    out[stream] = await self._store.read_stream(stream)
            return out

        return self._loop.run_until_complete(read())

    def close(self) -> None:
        try:
            self._loop.run_until_complete(self._store.close())
        finally:
            self._loop.close()


def live_metadata(cell: Cell, name: str) -> RunMetadata:
    return cell.client.stub.GetOperationMetadata(pb.GetOperationMetadataRequest(name=name))


def rebuilt_metadata(records: list[StoredEvent]) -> RunMetadata:
    """The fold's view as the service returns it (with this session's log context)."""
    state = fold(decode_all(records))
    return views.served_metadata(state, views.run_metadata(state), log_context.session_id())


def assert_rebuild_equals_live(cell: Cell, reader: LogReader, name: str) -> RunMetadata:
    """Invariant (c) for a quiescent operation: fold(log) renders exactly the live metadata.

    A late event (a skill finishing after the tree ended) may land between the reads, so a
    mismatch counts only if it persists while the live answer stays the same.
    """
    mismatch = ""
    for _attempt in range(20):
        before = live_metadata(cell, name)
        rebuilt = rebuilt_metadata(reader.stream(stream_name(name)))
        after = live_metadata(cell, name)
        if serialised(before) != serialised(after):
            time.sleep(0.05)
            continue
        if serialised(rebuilt) == serialised(before):
            return before
        mismatch = (
            f"live:\n{text_format.MessageToString(before)}\n"
            f"rebuilt from the log:\n{text_format.MessageToString(rebuilt)}"
        )
        time.sleep(0.05)
    raise AssertionError(f"operation {name}: rebuild differs from the live state\n{mismatch}")


# -- 1. the state machine over a real server ---------------------------------------------------


class LifecycleMachine(RuleBasedStateMachine):
    """Random commands against a real executive; the model is the lifecycle table."""

    postgres = False  # the log in a PostgreSQL database of its own, not a SQLite file

    def __init__(self) -> None:
        super().__init__()
        self.dir = Path(tempfile.mkdtemp(prefix="lifecycle-props-"))
        self.databases = contextlib.ExitStack()
        self.cell: Cell | None = None
        self.reader: LogReader | None = None
        db = (
            self.databases.enter_context(pg.temporary_database())
            if self.postgres
            else self.dir / "executive.db"
        )
        self.cell = Cell(db)
        self.reader = LogReader(self.cell.db)
        self.name: str | None = None  # the operation that exists, if any
        self.gone: list[str] = []  # operations deleted (their names are NOT_FOUND now)

    def teardown(self) -> None:
        try:
            if self.reader is not None:
                self.reader.close()
        finally:
            try:
                if self.cell is not None:
                    self.cell.close()
            finally:
                shutil.rmtree(self.dir, ignore_errors=True)
                self.databases.close()

    # -- helpers --------------------------------------------------------------------------------

    @property
    def _cell(self) -> Cell:
        assert self.cell is not None
        return self.cell

    @property
    def _log(self) -> LogReader:
        assert self.reader is not None
        return self.reader

    def _get(self, name: str) -> operations_pb2.Operation:
        op = self._cell.client.get(name)
        check_operation(op)
        return op

    def _state(self, name: str) -> int | None:
        """The operation's state, None if it does not exist (GetOperation is NOT_FOUND)."""
        try:
            return state_of(self._get(name))
        except grpc.RpcError as exc:
            assert rpc_code(exc) == Code.NOT_FOUND, exc
            return None

    def _quiesce(self, name: str) -> int:
        """Poll until the operation is in a state it does not leave by itself."""
        op = self._cell.client.wait_for(
            name,
            lambda op: state_of(op) in lifecycle.WAITING,
            timeout=30,
            poll=0.02,
            on_poll=check_operation,
        )
        return state_of(op)

    def _calls(self) -> dict[str, Callable[[str], object]]:
        client = self._cell.client
        return {
            "StartOperation": client.start,
            "SuspendOperation": client.suspend,
            "ResumeOperation": client.resume,
            "CancelOperation": client.cancel,
            "ResetOperation": client.reset,
            "DeleteOperation": client.delete,
            "GetOperation": client.get,
        }

    def _executive_records(self) -> list[StoredEvent]:
        return self._log.stream(EXECUTIVE_STREAM)

    def _command(self, command: str, call: Callable[[str], object]) -> None:
        """Run one lifecycle command on the existing operation and judge the answer."""
        name = self.name
        assert name is not None
        stream = stream_name(name)
        before = self._state(name)
        assert before is not None, f"operation {name} vanished"
        version = len(self._log.stream(stream))
        error: grpc.RpcError | None = None
        try:
            call(name)
        except grpc.RpcError as exc:
            error = exc
        after = self._state(name)
        possible = closure(before)
        allowed = lifecycle.ALLOWED[command]
        note(
            f"{command}: before {S.Name(before)}, after {after and S.Name(after)}, "
            f"error {error and (rpc_code(error), rpc_details(error))}"
        )

        event(f"{command} in {S.Name(before)}: {'rejected' if error else 'accepted'}")

        # The command is recorded (acknowledged only once durable), accepted or not, and the
        # log says which state it was decided in.
        records = self._log.stream(stream)
        events = decode_all(records)
        mine = [
            i
            for i in range(version, len(events))
            if isinstance(events[i], ev.CommandRecorded) and events[i].command == command
        ]
        assert len(mine) == 1, f"{command} recorded {len(mine)} times in {stream}"
        record = events[mine[0]]
        assert isinstance(record, ev.CommandRecorded)
        decided_in = fold(events[: mine[0]]).state
        assert decided_in in possible, (
            f"{command} was decided in {S.Name(decided_in)}, which {S.Name(before)} cannot "
            f"reach by itself"
        )

        if error is None:
            # Accepted ⇒ the state before was allowed, or it moved there concurrently.
            assert possible & allowed, (
                f"{command} accepted in {S.Name(before)}; it requires {names(allowed)}"
            )
            assert record.accepted, f"{command} answered OK but was recorded as rejected"
            assert decided_in in allowed, (
                f"{command} accepted in {S.Name(decided_in)}; it requires {names(allowed)}"
            )
            if command == "DeleteOperation":
                assert after is None, f"deleted operation {name} is still {S.Name(after)}"
                assert isinstance(events[-1], ev.OperationDeleted), type(events[-1]).__name__
                assert name not in [op.name for op in self._cell.client.list()]
                self.gone.append(name)
                self.name = None
            else:
                assert after in closure(EFFECT[command]), (
                    f"{command} accepted, then the operation is "
                    f"{after and S.Name(after)}, not reachable from {S.Name(EFFECT[command])}"
                )
            return

        # Rejected ⇒ FAILED_PRECONDITION naming the current state, which the table forbids.
        code, details = rpc_code(error), rpc_details(error)
        assert code == Code.FAILED_PRECONDITION, f"{command} in {S.Name(before)}: {code} {details}"
        match = WRONG_STATE.match(details)
        assert match, f"{command} rejection does not name the state: {details!r}"
        named = S.Value(match.group(1))
        assert match.group(2) == command, details
        assert named in possible, f"{details!r}, but the operation was {S.Name(before)}"
        assert named not in allowed, f"{command} rejected in {S.Name(named)}: {details!r}"
        assert named == decided_in, f"{details!r}, but the log says {S.Name(decided_in)}"
        assert not record.accepted, f"{command} rejected but recorded as accepted"
        assert record.code == Code.FAILED_PRECONDITION.value[0], record
        assert record.reason == details, (record.reason, details)
        assert after in possible, (
            f"rejected {command} moved the operation from {S.Name(before)} to "
            f"{after and S.Name(after)}"
        )

    # -- rules ----------------------------------------------------------------------------------

    @initialize(text=trees)
    def first_operation(self, text: str) -> None:
        self.create(text)

    @rule(text=trees)
    def create(self, text: str) -> None:
        logged = len(self._executive_records())
        try:
            op = self._cell.client.create(tree(text))
        except grpc.RpcError as exc:
            assert self.name is not None, f"CreateOperation refused: {rpc_details(exc)}"
            assert rpc_code(exc) == Code.FAILED_PRECONDITION, rpc_details(exc)
            assert self.name in rpc_details(exc), rpc_details(exc)
            rejected = decode_all(self._executive_records()[logged:])
            assert [(r.command, r.accepted) for r in rejected] == [("CreateOperation", False)]
            return
        assert self.name is None, f"a second operation was created next to {self.name}"
        check_operation(op)
        assert state_of(op) == S.ACCEPTED
        assert op.name not in self.gone
        self.name = op.name

    @precondition(lambda self: self.name is not None)
    @rule()
    def start(self) -> None:
        self._command("StartOperation", self._cell.client.start)

    @precondition(lambda self: self.name is not None)
    @rule(then=st.sampled_from(COMMANDS))
    def start_then(self, then: str) -> None:
        """Start, and give a second command at once: it meets the run in progress."""
        self._command("StartOperation", self._cell.client.start)
        self._command(then, self._calls()[then])

    @precondition(lambda self: self.name is not None)
    @rule()
    def suspend(self) -> None:
        self._command("SuspendOperation", self._cell.client.suspend)

    @precondition(lambda self: self.name is not None)
    @rule()
    def resume(self) -> None:
        self._command("ResumeOperation", self._cell.client.resume)

    @precondition(lambda self: self.name is not None)
    @rule()
    def cancel(self) -> None:
        self._command("CancelOperation", self._cell.client.cancel)

    @precondition(lambda self: self.name is not None)
    @rule(keep_blackboard=st.booleans())
    def reset(self, keep_blackboard: bool) -> None:
        self._command("ResetOperation", lambda name: self._cell.client.reset(name, keep_blackboard))

    @precondition(lambda self: self.name is not None)
    @rule()
    def delete(self) -> None:
        self._command("DeleteOperation", self._cell.client.delete)

    @precondition(lambda self: self.name is not None)
    @rule()
    def wait_until_stopped(self) -> None:
        assert self.name is not None
        self._quiesce(self.name)
        assert_rebuild_equals_live(self._cell, self._log, self.name)

    @rule(command=st.sampled_from([*COMMANDS, "GetOperation"]), deleted=st.booleans())
    def unknown_name(self, command: str, deleted: bool) -> None:
        name = self.gone[-1] if deleted and self.gone else f"no-such-{uuid.uuid4()}"
        call = self._calls()
        logged = len(self._executive_records())
        try:
            call[command](name)
        except grpc.RpcError as exc:
            assert rpc_code(exc) == Code.NOT_FOUND, (command, name, rpc_details(exc))
        else:
            raise AssertionError(f"{command} on unknown operation {name} succeeded")
        recorded = decode_all(self._executive_records()[logged:])
        if command == "GetOperation":  # queries are not logged
            assert recorded == []
        else:
            assert [(r.command, r.accepted, r.code) for r in recorded] == [
                (command, False, Code.NOT_FOUND.value[0])
            ]

    @rule()
    def restart(self) -> None:
        """Stop the server and start a new one on the same log; it must answer the same."""
        before: tuple[bytes, bytes] | None = None
        if self.name is not None:
            self._quiesce(self.name)
            md = assert_rebuild_equals_live(self._cell, self._log, self.name)
            # The same answers but for the session id, new after a restart (§5.24).
            before = (
                serialised(sessionless_metadata(md)),
                serialised(sessionless(self._get(self.name))),
            )
        self._cell.restart()
        listed = [op.name for op in self._cell.client.list()]
        assert listed == ([self.name] if self.name else []), (
            f"after restart the executive lists {listed}, expected {self.name}"
        )
        for name in self.gone:
            assert self._state(name) is None, f"deleted operation {name} came back"
        if self.name is not None:
            assert before is not None
            md = live_metadata(self._cell, self.name)
            assert serialised(sessionless_metadata(md)) == before[0], (
                f"after restart:\n{text_format.MessageToString(md)}"
            )
            assert serialised(sessionless(self._get(self.name))) == before[1]

    @precondition(lambda self: self.name is not None)
    @rule()
    def restart_mid_run(self) -> None:
        """Restart without waiting: start-up settles an operation found mid-run (interrupted ones
        SUSPENDED, canceling ones CANCELED), so the new server shows it at rest."""
        assert self.name is not None
        before = self._state(self.name)
        assert before is not None
        self._cell.restart()
        after = self._state(self.name)
        note(f"restart mid-run: {S.Name(before)} -> {after and S.Name(after)}")
        event(f"restart mid-run in {S.Name(before)} -> {after and S.Name(after)}")
        assert after in lifecycle.WAITING, (
            f"after restart the operation is {after and S.Name(after)} (was {S.Name(before)})"
        )
        if before in lifecycle.WAITING:
            assert after == before
        else:
            settled = {s for s in closure(before) if s in lifecycle.WAITING}
            if before != S.CANCELING:
                settled.add(S.SUSPENDED)
            assert after in settled, f"{S.Name(before)} settled as {S.Name(after)}"
        assert_rebuild_equals_live(self._cell, self._log, self.name)

    # -- invariants -----------------------------------------------------------------------------

    @invariant()
    def operation_is_consistent(self) -> None:
        """(a) a legal state, and done/response/error agree with it (checked in `_get`)."""
        if self.name is not None:
            assert self._state(self.name) is not None, f"operation {self.name} vanished"
        listed = [op.name for op in self._cell.client.list()]
        assert listed == ([self.name] if self.name else []), listed

    @invariant()
    def streams_are_lifecycle_walks(self) -> None:
        """(b) every operation stream in the log is a walk of the lifecycle graph."""
        for stream, records in self._log.operation_streams().items():
            assert_walk(stream, decode_all(records))
            assert_lifecycle_fold_agrees(stream, decode_all(records))

    @invariant()
    def rebuild_equals_live_when_quiescent(self) -> None:
        """(c) a quiescent operation rebuilt from the log is the live one, field for field."""
        if self.name is not None and self._state(self.name) in lifecycle.WAITING:
            assert_rebuild_equals_live(self._cell, self._log, self.name)


class PostgresLifecycleMachine(LifecycleMachine):
    """The same machine with the executive's log on PostgreSQL."""

    postgres = True


TestLifecycle = pytest.mark.timeout(300)(LifecycleMachine.TestCase)
TestLifecyclePostgres = pytest.mark.timeout(300)(PostgresLifecycleMachine.TestCase)
# Modest for CI; LIFECYCLE_EXAMPLES=300 LIFECYCLE_STEPS=25 for a deeper hunt (PostgreSQL
# gets half as many examples: the same code above the log).
TestLifecycle.settings = settings(
    max_examples=int(os.environ.get("LIFECYCLE_EXAMPLES", "15")),
    stateful_step_count=int(os.environ.get("LIFECYCLE_STEPS", "12")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
TestLifecyclePostgres.settings = settings(
    TestLifecycle.settings,
    max_examples=max(1, TestLifecycle.settings.max_examples // 2),
)


# -- 2. every prefix of a recorded run ---------------------------------------------------------


def assert_lifecycle_fold_agrees(where: str, events: list[Message]) -> None:
    """What start-up lists a finished operation by (its lifecycle events alone) is the fold."""
    full, light = fold(events), aggregate.fold_lifecycle(events)
    for name in aggregate.LIFECYCLE_FIELDS:
        assert getattr(light, name) == getattr(full, name), (where, name)
    assert light.exists == full.exists, where


def _assert_prefix_is_legal(stream: str, events: list[Message], k: int) -> None:
    state = fold(events[:k])
    walk = [c.to_state for c in state_changes(events[:k])]
    where = f"{stream}[:{k}]"
    assert_lifecycle_fold_agrees(where, events[:k])
    assert state.history == walk, where
    assert lifecycle.first_illegal_step(state.history) is None, (
        f"{where}: {names_in_order(state.history)}"
    )
    if not walk:
        assert state.state == S.UNSPECIFIED and not state.exists, where
        return
    assert state.state == walk[-1] and state.state in LEGAL_STATES, where
    md = views.run_metadata(state)
    assert md.operation_state == walk[-1], where
    assert md.behavior_tree_state == views.TREE_STATE[walk[-1]], where
    assert md.behavior_tree.state == views.TREE_STATE[walk[-1]], where
    nodes = [md.behavior_tree.root]
    node_states: list[int] = []
    while nodes:
        node = nodes.pop()
        assert node.HasField("state") and node.state in NODE_STATES, (where, node.name)
        node_states.append(node.state)
        for field, value in node.ListFields():
            if field.name in ("decorators", "task"):
                continue
            if isinstance(value, Message):
                for inner, child in value.ListFields():
                    if inner.message_type is NodeState.DESCRIPTOR:
                        nodes.extend(child if inner.is_repeated else [child])
    # Right after a change into a waiting state the nodes agree with it.
    if isinstance(events[k - 1], ev.OperationStateChanged):
        now = walk[-1]
        busy = {NodeState.RUNNING, NodeState.CANCELING, NodeState.SELECTED, NodeState.READY}
        if now == S.ACCEPTED:
            assert set(node_states) == {NodeState.ACCEPTED}, (where, node_states)
        elif now == S.SUSPENDED:
            assert not (set(node_states) & busy), (where, node_states)
        elif now in lifecycle.TERMINAL:
            assert not (set(node_states) & (busy | {NodeState.SUSPENDED})), (where, node_states)
    # An operation may be deleted, but only from a waiting state and only as the last word.
    if state.deleted:
        assert isinstance(events[k - 1], ev.OperationDeleted), where
        assert state.state in lifecycle.WAITING, where


def test_every_prefix_rebuilds_to_a_legal_state(cell: Cell) -> None:
    client = cell.client
    # A run suspended and resumed by command that then fails, reset and cancelled mid-wait,
    # reset and run to its failure again, then deleted.
    text = (
        f'name: "prefix" root {{ sequence {{ children {wait(0.3, name="w")} '
        f"children {log('hi')} children {fail('boom')} }} }}"
    )
    first = client.create(tree(text)).name
    client.start(first)
    client.suspend(first)
    assert state_of(client.wait_stopped(first)) == S.SUSPENDED
    client.resume(first)
    done = client.wait_stopped(first)
    assert state_of(done) == S.FAILED and done.error.message == "boom"
    client.reset(first, keep_blackboard=True)
    client.start(first)
    client.cancel(first)
    assert state_of(client.wait_stopped(first)) == S.CANCELED
    client.reset(first)
    client.start(first)
    assert state_of(client.wait_stopped(first)) == S.FAILED
    client.delete(first)
    # A Debug suspend node inside a parallel: suspended by the tree, cancelled while suspended.
    text = (
        f'name: "prefix2" root {{ parallel {{ children {DEBUG_SUSPEND} children {wait(0.05)} }} }}'
    )
    second = client.create(tree(text)).name
    client.start(second)
    assert state_of(client.wait_stopped(second)) == S.SUSPENDED
    client.cancel(second)
    assert state_of(client.wait_stopped(second)) == S.CANCELED

    reader = LogReader(cell.db)
    try:
        streams = reader.operation_streams()
        assert set(streams) == {stream_name(first), stream_name(second)}
        for stream, records in streams.items():
            events = decode_all(records)
            assert_walk(stream, events)
            for k in range(len(events) + 1):
                _assert_prefix_is_legal(stream, events, k)
        walk = [c.to_state for c in state_changes(decode_all(streams[stream_name(first)]))]
        assert {S.SUSPENDING, S.SUSPENDED, S.FAILED, S.CANCELING, S.CANCELED} <= set(walk)
        assert_rebuild_equals_live(cell, reader, second)
    finally:
        reader.close()


# -- 3. the pure decider -----------------------------------------------------------------------

_TREE = load_tree(
    tree(f'name: "pure" root {{ sequence {{ children {NOOP} children {wait(0.01)} }} }}'),
    skills=default_skills(),
    new_tree_id=lambda: "pure-tree",
)

decider_steps = st.lists(
    st.one_of(
        st.tuples(st.just("StartOperation"), st.sampled_from(["normal", "step_wise"])),
        st.tuples(st.just("SuspendOperation"), st.none()),
        st.tuples(
            st.just("ResumeOperation"),
            st.sampled_from(
                [ResumeMode.RESUME_MODE_UNSPECIFIED, ResumeMode.CONTINUE, ResumeMode.STEP]
            ),
        ),
        st.tuples(st.just("CancelOperation"), st.none()),
        st.tuples(st.just("ResetOperation"), st.booleans()),
        st.tuples(st.just("DeleteOperation"), st.none()),
        # What the engine does by itself: any edge, which `transition` must refuse if illegal.
        st.tuples(st.just("transition"), st.sampled_from(sorted({S.UNSPECIFIED, *LEGAL_STATES}))),
    ),
    max_size=40,
)


@settings(max_examples=300, deadline=None)
@given(steps=decider_steps)
def test_decider_follows_the_lifecycle_table(steps: list[tuple[str, object]]) -> None:
    clock = [0]

    def now() -> timestamp_pb2.Timestamp:
        clock[0] += 1
        return timestamp_pb2.Timestamp(seconds=1_700_000_000 + clock[0])

    log_: list[Message] = aggregate.decide_create("pure-op", _TREE, None, now())
    s = fold(log_)
    assert s.state == S.ACCEPTED and s.history == [S.ACCEPTED]

    for command, arg in steps:
        if s.deleted:
            break
        state_before = s.state
        view_before = serialised(views.run_metadata(s))
        history_before = list(s.history)
        decide = _decider(command, arg)
        try:
            events = list(decide(s, now()))
        except WrongStateError as exc:
            assert command != "transition"
            assert state_before not in lifecycle.ALLOWED[command], (command, S.Name(state_before))
            assert exc.state == state_before
            assert f" is {S.Name(state_before)}; {command} requires " in exc.message
        except PreconditionError:  # ResumeOperation(STEP) outside step-wise mode
            assert command == "ResumeOperation" and arg == ResumeMode.STEP
            assert state_before in lifecycle.ALLOWED[command]
        except AssertionError as exc:
            assert command == "transition" and "illegal transition" in str(exc), exc
            assert not lifecycle.is_legal(state_before, arg), (S.Name(state_before), arg)
        else:
            if command == "transition":
                assert lifecycle.is_legal(state_before, arg)
            else:
                assert state_before in lifecycle.ALLOWED[command], (command, state_before)
            for e in events:
                evolve(s, e)
            log_.extend(events)
            s.version = len(log_)
            if command == "StartOperation":  # step-wise is supported: the mode is kept
                step_wise = ExecutionMode.EXECUTION_MODE_STEP_WISE
                assert (s.execution_mode == step_wise) == (arg == "step_wise")
            if command == "DeleteOperation":
                assert s.deleted and not s.exists and s.state == state_before
            else:
                expected = arg if command == "transition" else EFFECT[command]
                assert s.state == expected, (command, S.Name(s.state))
            # The incrementally evolved state is the fold of the whole log.
            assert serialised(views.run_metadata(s)) == serialised(views.run_metadata(fold(log_)))
            continue
        # A refused command changes nothing.
        assert s.state == state_before and s.history == history_before
        assert serialised(views.run_metadata(s)) == view_before
    assert lifecycle.first_illegal_step(s.history) is None, names_in_order(s.history)
    assert s.history == [c.to_state for c in state_changes(log_)]


def _decider(
    command: str, arg: object
) -> Callable[[OperationState, timestamp_pb2.Timestamp], list[Message]]:
    if command == "StartOperation":
        mode = (
            ExecutionMode.EXECUTION_MODE_STEP_WISE
            if arg == "step_wise"
            else ExecutionMode.EXECUTION_MODE_NORMAL
        )
        request = pb.StartOperationRequest(name="pure-op", execution_mode=mode)
        return lambda s, at: aggregate.decide_start(s, request, at)
    if command == "SuspendOperation":
        return aggregate.decide_suspend
    if command == "ResumeOperation":
        resume = pb.ResumeOperationRequest(name="pure-op")
        if arg != ResumeMode.RESUME_MODE_UNSPECIFIED:
            resume.mode = arg  # type: ignore[assignment]
        return lambda s, at: aggregate.decide_resume(s, resume, at)
    if command == "CancelOperation":
        return aggregate.decide_cancel
    if command == "ResetOperation":
        return lambda s, at: aggregate.decide_reset(s, bool(arg), at)
    if command == "DeleteOperation":
        return aggregate.decide_delete
    assert command == "transition"
    return lambda s, at: [aggregate.transition(s, int(arg), at, reason="engine")]  # type: ignore[call-overload]
