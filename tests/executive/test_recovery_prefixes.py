"""For every prefix of a recorded log (ending at a commit), recovery gives a legal state and a
resumable operation.

A real run is recorded once (through the real server). For each of its commits in turn, the
test writes the prefix ending there into a fresh SQLite log, as if the executive had died right
after that commit, starts an executive on it, and checks that the operation is at rest in a
legal state and, driven on (started, resumed), ends SUCCEEDED with the same blackboard as the
uninterrupted run.
"""

from __future__ import annotations

import asyncio
import tempfile
from pathlib import Path

import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import executive_service_pb2 as pb

from eventstore import NO_STREAM, NewEvent, StoredEvent
from executive import aggregate, codec, lifecycle
from executive.application import SYSTEM, Executive
from executive.recovery import INTERRUPTED
from executive.runtime import default_skills
from executive.streams import stream_name
from migrations import open_sqlite
from tests.conftest import Cell, log, tree, wait
from tests.trees import S, blackboard, data, loop, par, retry, root, seq

TREE = root(
    seq(
        data("seen", "[]", name="init"),
        loop(
            seq(data("seen", "seen + [i]", name="rec"), wait(0.01, name="w"), name="body"),
            max_times=3,
        ),
        par(log("left", name="l", into="left"), wait(0.02, name="pw"), name="p"),
        retry(log("once", name="r", into="tried"), max_tries=2),
        name="main",
    )
)


class Recorded:
    """The recorded run (a plain class: hypothesis prints arguments, and would print every
    field of a dataclass)."""

    def __init__(self, name: str, events: list[StoredEvent], blackboard: dict) -> None:
        self.name, self.events, self.blackboard = name, events, blackboard

    def __repr__(self) -> str:
        return f"<run {self.name}: {len(self.events)} events>"


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> Recorded:
    cell = Cell(tmp_path_factory.mktemp("rec") / "full.db")
    try:
        op = cell.client.create(tree(TREE))
        cell.client.start(op.name)
        done = cell.client.wait_for(op.name, lambda o: o.done, timeout=20)
        assert done.response.ByteSize() or not done.HasField("error"), done.error
        final = blackboard(cell, done)

        async def read() -> list[StoredEvent]:
            async with await open_sqlite(cell.db) as store:
                return await store.read_stream(stream_name(op.name))

        return Recorded(op.name, asyncio.run(read()), final)
    finally:
        cell.close()


async def _recover_and_finish(
    db: Path, name: str, events: list[StoredEvent]
) -> tuple[int, dict] | None:
    """The final state and blackboard after recovering from `events` and driving the operation
    on; None if the prefix ends before the operation existed (inside its CreateOperation)."""
    async with await open_sqlite(db) as store:
        await store.append(stream_name(name), [NewEvent(e.type, e.data) for e in events], NO_STREAM)
        app = Executive(store, default_skills())
        await app.start()
        try:
            if not app.list():
                created = [codec.decode(e) for e in events]
                assert not any(isinstance(e, ev.OperationStateChanged) for e in created)
                return None
            op = await app.loaded(name)  # its whole state: start-up takes a finished one at rest
            s = op.committed_state()
            assert s.state not in INTERRUPTED, S.Name(s.state)
            assert s.state != S.CANCELING
            assert lifecycle.first_illegal_step(s.history) is None
            if s.state == S.ACCEPTED:
                request = pb.StartOperationRequest(name=name)
                await app.command(
                    name,
                    "StartOperation",
                    request,
                    SYSTEM,
                    lambda st_, now: aggregate.decide_start(st_, request, now),
                )
            elif s.state == S.SUSPENDED:
                request = pb.ResumeOperationRequest(name=name)
                await app.command(
                    name,
                    "ResumeOperation",
                    request,
                    SYSTEM,
                    lambda st_, now: aggregate.decide_resume(st_, request, now),
                )
            assert await op.wait(lambda st_: st_.state in lifecycle.TERMINAL, 20)
            final = op.committed_state()
            assert lifecycle.first_illegal_step(final.history) is None
            values = {k: v for k, v in final.run.scope().items()}
            return final.state, values
        finally:
            await app.close()


def commit_boundaries(events: list[StoredEvent]) -> list[int]:
    """The lengths of the prefixes that end at a commit.

    A crash falls between commits (SQLite commits atomically; tests/crash shows a torn tail is
    rolled back), so a prefix ends where a commit did: the events of one commit share their
    recorded_at."""
    return [
        i + 1
        for i in range(len(events))
        if i + 1 == len(events) or events[i + 1].recorded_at != events[i].recorded_at
    ]


def test_every_prefix_recovers_to_a_legal_resumable_state(recorded: Recorded) -> None:
    from tests.trees import py

    name, events, final = recorded.name, recorded.events, recorded.blackboard
    ends = commit_boundaries(events)
    assert len(ends) >= 10  # the run commits often enough to be interrupted in many places
    recovered = 0
    for k in ends:  # every one of them, from inside CreateOperation to the last commit
        with tempfile.TemporaryDirectory() as tmp:
            outcome = asyncio.run(_recover_and_finish(Path(tmp) / "p.db", name, events[:k]))
        if outcome is None:
            continue
        end, values = outcome
        assert end == S.SUCCEEDED, k
        got = {key: py(v) for key, v in values.items()}
        assert got == final, (k, sorted(got.items()), sorted(final.items()))
        recovered += 1
    assert recovered >= len(ends) - 1  # only a prefix inside CreateOperation has no operation
