"""The run loop under faults: no failed append stalls a run, loses a fact or records one twice.

Each case fails one append of a run (every append in turn, in each flavour of
`tests.executive.faults`) on a real SQLite file, and checks that the operation still ends
(bounded wait), that its stream is a legal walk with every invariant of the crash oracle, that
a store that failed to write loses nothing (the run SUCCEEDS), and that a restart on the same
file shows the same state.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable
from pathlib import Path

import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.executive.executive_execution_mode_pb2 import SimulationMode
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from executive import aggregate, codec, lifecycle
from executive.application import SYSTEM, Executive
from executive.errors import LogError
from executive.runtime import default_skills
from executive.streams import stream_name
from migrations import open_sqlite
from tests.conftest import fail, log, task, tree, wait
from tests.crash import oracle
from tests.executive.faults import FLAVOURS, FaultyLog
from tests.executive.test_lifecycle_properties import _composites
from tests.trees import S, branch, cel, data, loop, par, retry, root, seq

TREE = root(
    seq(
        data("seen", "[]", name="init"),
        loop(seq(data("seen", "seen + [i]", name="rec"), wait(0.01, name="w")), max_times=2),
        par(log("left", name="l", into="left"), wait(0.02, name="pw"), name="p"),
        retry(
            branch(cel("n == 0"), fail("first try", name="f"), log("once", name="r", into="t")),
            max_tries=2,
        ),
        name="main",
    )
)
DONE = 30.0  # seconds: a run that has not ended by then hangs


def view(op_state: aggregate.OperationState) -> tuple[object, ...]:
    """What must be the same before and after a restart."""
    return (
        op_state.state,
        op_state.version,
        {k: (v.state, v.counter) for k, v in op_state.run.nodes.items()},
        {k: v.SerializeToString(deterministic=True) for k, v in op_state.run.scope().items()},
    )


def plain() -> dict[str, object]:
    return {"skills": default_skills()}


async def run_with_fault(
    db: Path,
    flavour: str,
    fail_at: int,
    text: str = TREE,
    parts: Callable[[], dict[str, object]] = plain,
    start: pb.StartOperationRequest | None = None,
) -> tuple[FaultyLog, int, str]:
    """Run the tree `text` with the append `fail_at` failing; the faulty log, the final state
    and the operation's name. Checks the run's stream and a restart on the same file.
    `parts` gives the executive its skills (and world); `start`, the start's options."""
    async with await open_sqlite(db) as store:
        faulty = FaultyLog(store, flavour, fail_at)
        app = Executive(faulty, **parts())  # type: ignore[arg-type]
        await app.start()
        try:
            op = await app.create(tree(text), SYSTEM, pb.CreateOperationRequest())
            faulty.arm()
            request = pb.StartOperationRequest()
            if start is not None:
                request.CopyFrom(start)
            request.name = op.name
            for _ in range(2):  # a start the log refused is given again, as a client would
                try:
                    await app.start_operation(op.name, request, SYSTEM)
                    break
                except LogError:
                    await asyncio.wait_for(app.health.writable(), DONE)
            ended = await op.wait(lambda s: s.state in lifecycle.TERMINAL, DONE)
            final = op.committed_state()
            assert ended, f"{faulty.failed}: hangs in {S.Name(final.state)}"
            before = view(final)
        finally:
            await app.close()
        events = [codec.decode(r) for r in await store.read_stream(stream_name(op.name))]
        assert not oracle.stream_problems(op.name, events), faulty.failed
        assert lifecycle.first_illegal_step(final.history) is None
    async with await open_sqlite(db) as store:
        again = Executive(store, **parts())  # type: ignore[arg-type]
        await again.start()
        try:
            assert view((await again.loaded(op.name)).committed_state()) == before
        finally:
            await again.close()
    return faulty, final.state, op.name


def appends_of_a_clean_run(tmp_path: Path) -> int:
    faulty, state, _ = asyncio.run(run_with_fault(tmp_path / "clean.db", "before", -1))
    assert state == S.SUCCEEDED
    assert not faulty.failed
    return faulty.appends


@pytest.fixture(scope="module")
def appends(tmp_path_factory: pytest.TempPathFactory) -> int:
    return appends_of_a_clean_run(tmp_path_factory.mktemp("clean"))


@pytest.mark.parametrize("flavour", FLAVOURS)
def test_every_append_of_a_run_may_fail(tmp_path: Path, appends: int, flavour: str) -> None:
    assert appends > 10  # the run of the tree (a loop, a retry, a parallel) has that many
    outcomes: dict[int, int] = {}
    for n in range(appends):
        faulty, state, _ = asyncio.run(run_with_fault(tmp_path / f"{n}.db", flavour, n))
        assert len(faulty.failed) == 1, (n, faulty.failed)
        outcomes[n] = state
    if flavour == "conflict":
        # The store refused a result: that call failed, and the tree went on by its rules
        # (a refused step is decided again and loses nothing).
        assert set(outcomes.values()) <= {S.SUCCEEDED, S.FAILED}, outcomes
        assert S.FAILED in outcomes.values(), "no refused skill result failed its node"
    else:
        # A store that could not write (or wrote and said it had not) loses nothing.
        assert set(outcomes.values()) == {S.SUCCEEDED}, outcomes


@settings(
    max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(flavour=st.sampled_from(FLAVOURS), at=st.integers(min_value=0, max_value=80))
def test_random_fault_points(tmp_path_factory: pytest.TempPathFactory, flavour: str, at: int):
    db = tmp_path_factory.mktemp("random") / "x.db"
    _, state, _ = asyncio.run(run_with_fault(db, flavour, at))
    assert state in (S.SUCCEEDED, S.FAILED)
    if flavour != "conflict":
        assert state == S.SUCCEEDED


# Random trees of every composite, of leaves that end by themselves (no debug suspensions).
random_trees = st.recursive(
    st.one_of(
        st.just(task("executive.noop")),
        st.integers(1, 5).map(lambda centis: wait(centis / 100)),
        st.just(fail("boom")),
        st.just(log("hello", into="h")),
    ),
    _composites,
    max_leaves=5,
).map(lambda node: f"root {node}")


@settings(
    max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(text=random_trees, flavour=st.sampled_from(FLAVOURS), at=st.integers(0, 30))
def test_random_trees_with_random_faults(
    tmp_path_factory: pytest.TempPathFactory, text: str, flavour: str, at: int
) -> None:
    folder = tmp_path_factory.mktemp("tree")
    _, clean, _ = asyncio.run(run_with_fault(folder / "clean.db", flavour, -1, text))
    faulty, state, _ = asyncio.run(run_with_fault(folder / "faulty.db", flavour, at, text))
    if flavour != "conflict":
        assert state == clean, (faulty.failed, S.Name(state), S.Name(clean))
    else:
        assert state in (S.SUCCEEDED, S.FAILED)


def test_a_refused_result_fails_its_call_naming_the_store_error(tmp_path: Path) -> None:
    async def main() -> None:
        async with await open_sqlite(tmp_path / "x.db") as store:
            faulty = FaultyLog(store, "conflict", -1)
            app = Executive(faulty, default_skills())  # type: ignore[arg-type]
            await app.start()
            try:
                op = await app.create(
                    tree(root(log("x", into="x"))), SYSTEM, pb.CreateOperationRequest()
                )
                # Appends: 0 the start, 1 the step that starts the call, 2 its result.
                faulty.arm()
                faulty.fail_at = 2
                await app.start_operation(op.name, pb.StartOperationRequest(name=op.name), SYSTEM)
                assert await op.wait(lambda s: s.state in lifecycle.TERMINAL, DONE)
                final = op.committed_state()
                assert final.state == S.FAILED
                (call,) = final.run.calls.values()
                assert call.outcome == ev.SkillCallFinished.OUTCOME_FAILED
                assert call.status is not None
                assert "could not be recorded" in call.status.title
                assert "ConcurrencyError" in call.status.title
            finally:
                await app.close()

    asyncio.run(main())


PICK_AND_PLACE = (Path(__file__).parents[2] / "examples" / "pick_and_place.textproto").read_text()


def cell_parts() -> dict[str, object]:
    from executive.world import WorldHost  # imports pydrake

    world = WorldHost("pick_and_place")
    return {"skills": default_skills(world=world), "world": world}


@pytest.mark.parametrize("flavour", ["before", "after"])
def test_every_append_of_a_pick_and_place_may_fail(tmp_path: Path, flavour: str) -> None:
    fast = pb.StartOperationRequest(
        scene_id="pick_and_place", simulation_mode=SimulationMode.SIMULATION_MODE_FAST_PREVIEW
    )
    clean, state, _ = asyncio.run(
        run_with_fault(tmp_path / "clean.db", flavour, -1, PICK_AND_PLACE, cell_parts, fast)
    )
    assert state == S.SUCCEEDED
    for n in range(clean.appends):
        faulty, state, _ = asyncio.run(
            run_with_fault(tmp_path / f"{n}.db", flavour, n, PICK_AND_PLACE, cell_parts, fast)
        )
        assert len(faulty.failed) == 1
        # The box is on the target (the tree checks it), whichever append failed.
        assert state == S.SUCCEEDED, faulty.failed


def test_a_step_that_raises_fails_the_run_instead_of_leaving_it_running(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A bug in deciding a step (not the log) ends the run FAILED, naming the error."""
    from executive import operation

    decided = operation.next_events
    steps = {"n": 0}

    def buggy(*args: object, **kwargs: object) -> object:
        steps["n"] += 1
        if steps["n"] == 3:  # the start's first steps, then a bug
            raise KeyError("a bug in the engine")
        return decided(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(operation, "next_events", buggy)

    async def main() -> None:
        async with await open_sqlite(tmp_path / "x.db") as store:
            app = Executive(store, default_skills())
            await app.start()
            try:
                op = await app.create(tree(TREE), SYSTEM, pb.CreateOperationRequest())
                await app.start_operation(op.name, pb.StartOperationRequest(name=op.name), SYSTEM)
                assert await op.wait(lambda s: s.state in lifecycle.TERMINAL, DONE)
                final = op.committed_state()
                assert final.state == S.FAILED
                assert final.error is not None and "a bug in the engine" in final.error.title
                assert lifecycle.first_illegal_step(final.history) is None
            finally:
                await app.close()

    asyncio.run(main())
