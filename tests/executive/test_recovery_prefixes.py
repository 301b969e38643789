"""For every prefix of a recorded log, recovery gives a legal state and a resumable operation.

A real run is recorded once (through the real server). Each example writes a prefix of its
stream into a fresh SQLite log, as if the executive had died right after that commit, starts an
executive on it, and checks that the operation is at rest in a legal state and, driven on
(started, resumed), ends SUCCEEDED with the same blackboard as the uninterrupted run.
"""

from __future__ import annotations

import asyncio
import tempfile
from pathlib import Path

import pytest
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from eventstore import NO_STREAM, NewEvent, StoredEvent, open_sqlite
from executive import aggregate, lifecycle
from executive.aggregate import stream_name
from executive.application import SYSTEM, Executive
from executive.recovery import INTERRUPTED
from executive.runtime import default_skills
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


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[str, list[StoredEvent], dict]:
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

        return op.name, asyncio.run(read()), final
    finally:
        cell.close()


async def _recover_and_finish(db: Path, name: str, events: list[StoredEvent]) -> tuple[int, dict]:
    async with await open_sqlite(db) as store:
        await store.append(stream_name(name), [NewEvent(e.type, e.data) for e in events], NO_STREAM)
        app = Executive(store, default_skills())
        await app.start()
        try:
            op = app.get(name)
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
                op.resume_interrupted_calls()
            assert await op.wait(lambda st_: st_.state in lifecycle.TERMINAL, 20)
            final = op.committed_state()
            assert lifecycle.first_illegal_step(final.history) is None
            values = {k: v for k, v in final.run.scope().items()}
            return final.state, values
        finally:
            await app.close()


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(data=st.data())
def test_every_prefix_recovers_to_a_legal_resumable_state(recorded, data) -> None:  # type: ignore[no-untyped-def]
    name, events, final = recorded
    k = data.draw(st.integers(min_value=2, max_value=len(events)), label="prefix length")
    with tempfile.TemporaryDirectory() as tmp:
        end, values = asyncio.run(_recover_and_finish(Path(tmp) / "p.db", name, events[:k]))
    assert end == S.SUCCEEDED
    from tests.trees import py

    assert {key: py(v) for key, v in values.items()} == final
