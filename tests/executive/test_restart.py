"""A restarted executive settles operations it finds mid-run, and they resume."""

from __future__ import annotations

import asyncio

import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import run_metadata_pb2

from eventstore import is_database_url
from executive import codec
from executive.client import metadata_of, state_of
from executive.history import read_operation_events
from executive.streams import stream_name
from migrations import open_store
from tests import pg
from tests.conftest import Cell, tree, wait

pytestmark = pytest.mark.both_backends

S = run_metadata_pb2.RunMetadata.State


def events_of(cell: Cell, name: str) -> list[object]:
    return read_operation_events(cell.db, name)


def _running(op) -> bool:
    return any(n.state == 5 and n.name == "slow" for n in _nodes(op))


def _nodes(op):
    from bt.model import TreeIndex

    return [i.node for i in TreeIndex(metadata_of(op).behavior_tree).nodes.values()]


def test_restart_mid_run_suspends_and_resume_finishes(cell: Cell) -> None:
    text = f"root {{ sequence {{ children {wait(0.01, 'quick')} children {wait(5, 'slow')} }} }}"
    op = cell.client.create(tree(text))
    cell.client.start(op.name)
    cell.client.wait_for(op.name, _running)
    cell.restart()  # the skill dies with the process

    op = cell.client.get(op.name)
    assert state_of(op) == S.SUSPENDED
    changes = [e for e in events_of(cell, op.name) if isinstance(e, ev.OperationStateChanged)]
    assert changes[-1].from_state == S.RUNNING and changes[-1].to_state == S.SUSPENDED
    assert "restarted" in changes[-1].reason and "executive.wait" in changes[-1].reason
    # A suspended operation stays suspended across another restart.
    cell.restart()
    assert state_of(cell.client.get(op.name)) == S.SUSPENDED

    cell.client.resume(op.name)
    cell.client.wait_for(op.name, _running)
    cell.client.cancel(op.name)  # (5 s is long; cancel the re-run instead of waiting)
    assert state_of(cell.client.wait_stopped(op.name)) == S.CANCELED
    starts = [e for e in events_of(cell, op.name) if isinstance(e, ev.SkillCallStarted)]
    assert [s.skill_id for s in starts] == ["executive.wait", "executive.wait"]


def test_restart_while_canceling_ends_canceled(cell: Cell) -> None:
    op = cell.client.create(tree(f"root {{ sequence {{ children {wait(5, 'slow')} }} }}"))
    cell.client.start(op.name)
    cell.client.wait_for(op.name, _running)
    # Cancel, and restart before the skill reports back: freeze the skill's cancellation by
    # stopping the server right after the CANCELING state is committed.
    cell.client.cancel(op.name)
    cell.restart()
    op = cell.client.get(op.name)
    assert state_of(op) == S.CANCELED
    assert all(n.state in (1, 10) for n in _nodes(op))  # ACCEPTED or CANCELED


def test_start_up_does_not_read_the_streams_of_deleted_operations(cell: Cell) -> None:
    import sqlite3

    op = cell.client.create(tree(f"root {{ sequence {{ children {wait(0.01, 'quick')} }} }}"))
    cell.client.start(op.name)
    cell.client.wait_for(op.name, lambda o: o.done)
    cell.client.delete(op.name)
    kept = cell.client.create(tree(f"root {{ sequence {{ children {wait(0.01, 'quick')} }} }}"))
    cell.client.close()
    cell.embedded.stop()
    # Make the deleted operation's history undecodable: a start-up that read it would fail.
    if is_database_url(cell.db):
        update = "UPDATE events SET data = '\\xff00ff'::bytea WHERE stream = $1"
        changed = len(
            pg.run_blocking(pg.fetch(str(cell.db), update + " RETURNING 1", stream_name(op.name)))
        )
    else:
        with sqlite3.connect(cell.db) as raw:
            changed = raw.execute(
                "UPDATE events SET data = x'ff00ff' WHERE stream = ?", (stream_name(op.name),)
            ).rowcount
    assert changed > 0
    import dataclasses

    from executive.client import ExecutiveClient
    from executive.runtime import EmbeddedExecutive

    # Without the start-up verification (which would refuse this log, see tests/crash).
    config = dataclasses.replace(cell._config(), verify_on_start=False)
    cell.embedded = EmbeddedExecutive(config).start()
    cell.client = ExecutiveClient(cell.embedded.address)
    assert [o.name for o in cell.client.list()] == [kept.name]


def test_a_finished_operation_is_taken_at_rest_and_folded_when_needed(cell: Cell) -> None:
    from tests.conftest import log
    from tests.trees import blackboard, root, seq, sessionless

    op = cell.client.create(tree(root(seq(log("kept", name="l", into="k"), name="s"))))
    cell.client.start(op.name)
    done = cell.client.wait_for(op.name, lambda o: o.done)
    assert any(
        isinstance(e, ev.OperationAtRest) for e in events_of_stream(cell, "executive-at-rest")
    )
    cell.restart()
    at_rest = cell.app.get(op.name)
    assert at_rest._at_rest is not None  # not folded by start-up
    # The same answer, byte for byte, but for the session id (new after a restart).
    assert sessionless(cell.client.get(op.name)) == sessionless(done)
    assert blackboard(cell, done) == {"k": "kept"}  # folded on demand
    cell.client.reset(op.name)
    cell.client.start(op.name)
    assert state_of(cell.client.wait_for(op.name, lambda o: o.done)) == S.SUCCEEDED
    cell.restart()  # the summary is older than the stream now: it is folded, not taken
    assert cell.app.get(op.name)._at_rest is not None  # ...and the newer summary is taken
    assert state_of(cell.client.get(op.name)) == S.SUCCEEDED


def events_of_stream(cell: Cell, stream: str) -> list[object]:
    async def read() -> list[object]:
        async with await open_store(cell.db) as store:
            return [codec.decode(r) for r in await store.read_stream(stream)]

    return asyncio.run(read())
