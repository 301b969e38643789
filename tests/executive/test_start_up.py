"""Start-up on a log without at-rest summaries: finished operations are taken from their
lifecycle events alone and folded on first need; what clients see is what a full fold shows.

The log is written by a real executive whose at-rest summaries are switched off (as a log of
an executive that predates them, or one that crashed between a run's end and its summary).
"""

from __future__ import annotations

import asyncio
from pathlib import Path

import grpc
import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import behavior_tree_pb2
from google.longrunning import operations_pb2
from google.protobuf.message import Message

from executive import aggregate, codec
from executive.aggregate import fold, fold_lifecycle
from executive.client import metadata_of, state_of
from executive.streams import AT_REST_STREAM, stream_name
from migrations import open_sqlite
from tests.conftest import Cell, fail, log, task, tree, wait
from tests.trees import S, blackboard, error_status, node, result, root, seq, sessionless, state

TIMED_OUT = task(
    "executive.wait",
    name="late",
    params="[type.googleapis.com/google.protobuf.Duration] { seconds: 30 }",
    extra="skill_execution_options { execute_timeout { nanos: 50000000 } }",
)


def _streams(db: Path) -> dict[str, list[Message]]:
    async def read() -> dict[str, list[Message]]:
        async with await open_sqlite(db) as store:
            return {
                stream: [codec.decode(r) for r in await store.read_stream(stream)]
                for stream, _ in await store.list_streams()
            }

    return asyncio.run(read())


def _write_log(cell: Cell) -> dict[str, str]:
    """Operations in every finished state and a few that are not; {role: name}."""
    client = cell.client
    ops: dict[str, str] = {}

    def run(role: str, text: str) -> operations_pb2.Operation:
        op = client.create(tree(text))
        client.start(op.name)
        ops[role] = op.name
        return client.wait_stopped(op.name)

    done = run("succeeded", root(seq(log("kept", name="l", into="k"), name="s"), returns="k"))
    assert state_of(done) == S.SUCCEEDED and result(done) == "kept"
    assert state_of(run("failed", root(seq(log("x"), fail("boom"), name="s")))) == S.FAILED
    timed_out = run("timed out", root(seq(TIMED_OUT, name="s")))
    assert state_of(timed_out) == S.FAILED and "timed out" in error_status(timed_out).title
    ops["canceled"] = client.create(tree(root(seq(wait(30, name="slow"), name="s")))).name
    client.start(ops["canceled"])
    client.wait_for(ops["canceled"], lambda o: state(metadata_of(o), "slow") == "RUNNING")
    client.cancel(ops["canceled"])
    assert state_of(client.wait_stopped(ops["canceled"])) == S.CANCELED
    # Failed, reset, its failing node disabled, run to its end again: nothing of the first
    # run's outcome is left, and the tree shows the node's new settings.
    failed = run("rerun", root(seq(wait(0.01), fail("boom", name="f"), name="s")))
    assert state_of(failed) == S.FAILED
    client.reset(ops["rerun"])
    md = metadata_of(client.get(ops["rerun"]))
    Settings = behavior_tree_pb2.BehaviorTree.Node.ExecutionSettings
    client.set_execution_settings(
        ops["rerun"], md.behavior_tree.tree_id, node(md, "f").id, Settings(mode=Settings.DISABLED)
    )
    client.start(ops["rerun"])
    assert state_of(client.wait_stopped(ops["rerun"])) == S.SUCCEEDED
    # A command refused after the end: the stream is longer than its last transition.
    with pytest.raises(grpc.RpcError) as refused:
        client.suspend(ops["succeeded"])
    assert refused.value.code() == grpc.StatusCode.FAILED_PRECONDITION
    ops["accepted"] = client.create(tree(root(seq(wait(0.01), name="s")))).name
    gone = client.create(tree(root(seq(wait(0.01), name="s")))).name
    client.delete(gone)
    ops["live"] = client.create(tree(root(seq(wait(30, name="slow"), name="s")))).name
    client.start(ops["live"])
    client.wait_for(ops["live"], lambda o: state(metadata_of(o), "slow") == "RUNNING")
    return ops


FINISHED = ("succeeded", "failed", "timed out", "canceled", "rerun")


async def _no_summary(store: object, summaries: object) -> None:
    return None  # the operation's record_at_rest, switched off


@pytest.mark.parametrize(
    ("scan", "first"), [(False, "get"), (False, "list"), (True, "list"), (True, "get")]
)
def test_finished_operations_are_shown_as_a_full_fold_shows_them(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, scan: bool, first: str
) -> None:
    if scan:  # one scan of the log instead of a read per stream, at start-up and for views
        monkeypatch.setattr("executive.application.SCAN_THRESHOLD", 0)
    cell = Cell(tmp_path / "x.db", max_operations=20)
    try:
        with monkeypatch.context() as without:
            without.setattr("executive.operation.record_at_rest", _no_summary)
            ops = _write_log(cell)
            listed = {op.name: op for op in cell.client.list()}
            before = {name: cell.client.get(name) for name in ops.values()}
        assert sorted(listed) == sorted(ops.values())
        assert all(listed[name] == before[name] for name in ops.values())
        assert AT_REST_STREAM not in _streams(cell.db)

        cell.restart()
        for role, name in ops.items():
            op = cell.app.get(name)
            # Finished: taken at rest from their lifecycle (no summary); the others folded.
            assert op.folded == (role not in FINISHED), role
            assert op._at_rest is None
        # In the order of their names, whatever start-up took them from.
        assert [op.name for op in cell.app.list()] == sorted(ops.values())

        if first == "list":
            reads: list[str] = []
            store = cell.app.store
            read_stream = store.read_stream

            async def counted(stream: str, **options: object) -> object:
                reads.append(stream)
                return await read_stream(stream, **options)

            monkeypatch.setattr(store, "read_stream", counted)
            after = {op.name: op for op in cell.client.list()}
            monkeypatch.setattr(store, "read_stream", read_stream)
            assert list(after) == sorted(ops.values())
            # Each finished operation folded from its own read, or all from one scan.
            expected = [] if scan else sorted(stream_name(ops[role]) for role in FINISHED)
            assert sorted(reads) == expected
        else:
            after = {name: cell.client.get(name) for name in sorted(ops.values())}
        for role, name in ops.items():
            if role == "live":  # recovered: suspended, naming the interrupted call
                md = metadata_of(after[name])
                assert md.operation_state == S.SUSPENDED
                assert "restarted while RUNNING" in md.diagnostics.title
                continue
            # The same answer, byte for byte, but for the new session id.
            assert sessionless(after[name]) == sessionless(before[name]), role
            assert sessionless(cell.client.get(name)) == sessionless(before[name]), role
            assert metadata_of(after[name]).log_context.executive_session_id not in (
                0,
                metadata_of(before[name]).log_context.executive_session_id,
            )
        assert [op.name for op in cell.client.list()] == sorted(ops.values())
        for role in FINISHED:
            assert cell.app.get(ops[role]).folded, role  # folded to be shown

        # Shown once, a finished operation has its summary: the next start-up takes it.
        summaries = {
            e.name: e.version
            for e in _streams(cell.db)[AT_REST_STREAM]
            if isinstance(e, ev.OperationAtRest)
        }
        assert summaries == {
            ops[role]: len(_streams(cell.db)[stream_name(ops[role])]) for role in FINISHED
        }
        cell.restart()
        for role in FINISHED:
            op = cell.app.get(ops[role])
            assert op._at_rest is not None and not op.folded, role
            assert sessionless(cell.client.get(ops[role])) == sessionless(before[ops[role]]), role
        listed = {op.name: op for op in cell.client.list()}
        assert all(
            sessionless(listed[ops[role]]) == sessionless(before[ops[role]]) for role in FINISHED
        )
        assert blackboard(cell, before[ops["succeeded"]]) == {"k": "kept"}  # folded on demand
    finally:
        cell.close()


def test_a_finished_operation_without_summary_takes_commands(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    cell = Cell(tmp_path / "x.db", max_operations=2)
    try:
        with monkeypatch.context() as without:
            without.setattr("executive.operation.record_at_rest", _no_summary)
            op = cell.client.create(tree(root(seq(log("kept", name="l", into="k"), name="s"))))
            cell.client.start(op.name)
            cell.client.wait_stopped(op.name)
        cell.restart()
        assert not cell.app.get(op.name).folded
        # A command folds it first (under the operation's lock), then decides on the fold.
        cell.client.reset(op.name, keep_blackboard=True)
        assert state_of(cell.client.get(op.name)) == S.ACCEPTED
        cell.client.start(op.name)
        done = cell.client.wait_stopped(op.name)
        assert state_of(done) == S.SUCCEEDED
        assert blackboard(cell, done) == {"k": "kept"}
        history = [
            e.to_state
            for e in _streams(cell.db)[stream_name(op.name)]
            if isinstance(e, ev.OperationStateChanged)
        ]
        assert history.count(S.SUCCEEDED) == 2 and history.count(S.ACCEPTED) == 2
    finally:
        cell.close()


def test_the_lifecycle_fold_is_the_full_fold_in_what_operations_are_listed_by(
    tmp_path: Path,
) -> None:
    cell = Cell(tmp_path / "x.db", max_operations=20)
    try:
        _write_log(cell)
    finally:
        cell.close()
    streams = {s: e for s, e in _streams(tmp_path / "x.db").items() if s.startswith("operation-")}
    assert len(streams) == 8
    checked = 0
    for stream, events in streams.items():
        only = [e for e in events if e.DESCRIPTOR.name in aggregate.LIFECYCLE_EVENT_TYPES]
        assert 0 < len(only) < len(events)
        for k in range(len(events) + 1):  # every prefix
            full, light = fold(events[:k]), fold_lifecycle(events[:k])
            lifecycle_only = [
                e for e in events[:k] if e.DESCRIPTOR.name in aggregate.LIFECYCLE_EVENT_TYPES
            ]
            assert fold_lifecycle(lifecycle_only) == light
            for name in aggregate.LIFECYCLE_FIELDS:
                assert getattr(light, name) == getattr(full, name), (stream, k, name)
            assert light.exists == full.exists
            checked += 1
    assert checked > 100
