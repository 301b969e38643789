"""The Audit service over a real server and a real SQLite log: the event stream, ListRuns,
time travel, forks and bad input."""

from __future__ import annotations

import asyncio
import sqlite3
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import grpc
import pytest
from executive_pb.executive.v1 import audit_pb2 as pb
from executive_pb.executive.v1 import audit_pb2_grpc
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import (
    behavior_tree_pb2,
    blackboard_service_pb2,
    blackboard_service_pb2_grpc,
    run_metadata_pb2,
)
from google.longrunning import operations_pb2
from grpc_health.v1 import health_pb2, health_pb2_grpc

from bt.model import TreeIndex
from eventstore import StoredEvent, is_database_url
from executive import codec
from executive.aggregate import fold
from executive.client import metadata_of, state_of
from executive.streams import stream_name
from executive.views import run_metadata
from migrations import open_store
from tests import pg
from tests.conftest import NOOP, Cell, fail, log, tree, wait
from tests.crash import oracle

pytestmark = pytest.mark.both_backends

S = run_metadata_pb2.RunMetadata.State
RunMetadata = run_metadata_pb2.RunMetadata

# Every kind of node progress the engine records: tasks with results on the blackboard, a
# loop and a retry with counters, a fallback recovering from a failure, a skill that waits.
RICH_TREE = f"""root {{ sequence {{
  children {log("a", name="first", into="a")}
  children {{ name: "loop" loop {{ do {wait(0.01, "tick")} max_times: 2
                                   loop_counter_blackboard_key: "i" }} }}
  children {{ name: "fb" fallback {{
    tries {{ node {{ name: "retry" retry {{ child {fail("boom", "doomed")} max_tries: 2
                                            retry_counter_blackboard_key: "n" }} }} }}
    tries {{ node {log("b", name="rescue", into="b")} }} }} }}
  children {NOOP}
}} }}"""


def audit(cell: Cell) -> audit_pb2_grpc.AuditStub:
    return audit_pb2_grpc.AuditStub(cell.client.channel)


def log_records(db: Path | str, stream: str | None = None) -> list[StoredEvent]:
    async def read() -> list[StoredEvent]:
        async with await open_store(db) as store:
            return await store.read_stream(stream) if stream else await store.read_all()

    return asyncio.run(read())


def head(db: Path | str) -> int:
    """The log head, read straight from the database (not through the code under test)."""
    if is_database_url(db):
        sql = "SELECT coalesce(max(seq), 0) FROM events"
        return int(pg.run_blocking(pg.fetch(str(db), sql))[0][0])
    with sqlite3.connect(db) as conn:
        return int(conn.execute("SELECT coalesce(max(seq), 0) FROM events").fetchone()[0])


def run_to_end(cell: Cell, text: str) -> operations_pb2.Operation:
    op = cell.client.create(tree(text))
    cell.client.start(op.name)
    return cell.client.wait_stopped(op.name)


def node_states(md: RunMetadata) -> dict[tuple[str, int], int]:
    return {key: info.node.state for key, info in TreeIndex(md.behavior_tree).nodes.items()}


def blackboard_of(values: Iterator[blackboard_service_pb2.BlackboardValue]) -> dict:
    return {(v.scope, v.key): v.value.SerializeToString() for v in values}


def rpc_error(call, *args) -> grpc.RpcError:  # type: ignore[no-untyped-def]
    with pytest.raises(grpc.RpcError) as info:
        result = call(*args)
        if hasattr(result, "__iter__") and not hasattr(result, "ByteSize"):
            list(result)  # a server stream fails on its first read
    return info.value


# -- time travel ------------------------------------------------------------------------------


def test_time_travel_shows_exactly_what_get_operation_showed_then(cell: Cell) -> None:
    text = (
        f"root {{ sequence {{ children {log('one', into='a')} children {wait(0.15, 'w1')} "
        f"children {log('two', into='b')} children {wait(0.15, 'w2')} children {NOOP} }} }}"
    )
    bb = blackboard_service_pb2_grpc.ExecutiveBlackboardStub(cell.client.channel)
    op = cell.client.create(tree(text))
    cell.client.start(op.name)
    samples: list[tuple[int, RunMetadata, dict]] = []
    while True:
        # A sample counts only if the log head did not move while it was taken.
        before = head(cell.db)
        got = metadata_of(cell.client.get(op.name))
        values = bb.ListBlackboardValues(
            blackboard_service_pb2.ListBlackboardValuesRequest(
                operation_name=op.name,
                view=blackboard_service_pb2.ListBlackboardValuesRequest.FULL,
            )
        ).values
        again = metadata_of(cell.client.get(op.name))
        # A view may lag the log by one commit for a moment (the append has returned to the
        # writer, the operation has not folded it yet): take only samples that stayed the
        # same, log and views, for a while (the run waits in its skills most of the time).
        time.sleep(0.03)
        settled = metadata_of(cell.client.get(op.name))
        if head(cell.db) == before and got == again == settled:
            samples.append((before, got, blackboard_of(values)))
        if got.operation_state == S.SUCCEEDED:
            break
        time.sleep(0.01)

    distinct = {s[1].SerializeToString(deterministic=True) for s in samples}
    assert len(distinct) >= 3, "the run should have been seen in several states"
    for seq, shown, values in samples:
        then = audit(cell).GetRunAt(pb.GetRunAtRequest(name=op.name, seq=seq))
        assert then.seq == seq
        # Time travel shows the logged state, which omits the log context (§5.24).
        shown.ClearField("log_context")
        assert then.metadata == shown, f"at seq {seq}"
        assert blackboard_of(then.blackboard) == values, f"at seq {seq}"
    # The blackboard grows over time: at the first sample 'b' is not there yet, at the end it is.
    first, last = samples[0][0], samples[-1][0]

    def keys(seq: int) -> set[str]:
        at = audit(cell).GetRunAt(pb.GetRunAtRequest(name=op.name, seq=seq))
        return {v.key for v in at.blackboard}

    assert "b" not in keys(first) and {"a", "b"} <= keys(last)
    # seq 0 is the log head.
    latest = audit(cell).GetRunAt(pb.GetRunAtRequest(name=op.name))
    now = metadata_of(cell.client.get(op.name))
    now.ClearField("log_context")
    assert latest.seq == head(cell.db) and latest.metadata == now


def test_time_travel_reaches_deleted_runs(cell: Cell) -> None:
    op = run_to_end(cell, RICH_TREE)
    cell.client.delete(op.name)
    with pytest.raises(grpc.RpcError):
        cell.client.get(op.name)
    after = audit(cell).GetRunAt(pb.GetRunAtRequest(name=op.name, seq=head(cell.db)))
    assert after.deleted and after.metadata.operation_state == S.SUCCEEDED


# -- the event stream -------------------------------------------------------------------------


def _stream(stub: audit_pb2_grpc.AuditStub, **request: object):  # type: ignore[no-untyped-def]
    return stub.StreamEvents(pb.StreamEventsRequest(**request))  # type: ignore[arg-type]


def _assert_is_the_log(received: list[pb.LoggedEvent], db: Path) -> None:
    stored = log_records(db)
    assert [e.seq for e in received] == [r.seq for r in stored] == list(range(1, len(stored) + 1))
    for event, record in zip(received, stored, strict=True):
        assert (event.stream, event.version, event.type) == (
            record.stream,
            record.version,
            record.type,
        )
        assert event.data.value == record.data
        assert event.data.type_url.endswith("executive.v1." + record.type)
        assert event.recorded_at.ToMicroseconds() == record.recorded_at_us  # exactly as stored


def test_stream_delivers_every_event_once_across_reconnects_and_concurrent_writers(
    log_db: Path | str,
) -> None:
    cell = Cell(log_db, max_operations=3)
    try:
        stub = audit(cell)
        many_steps = (
            "root { sequence { " + " ".join(f"children {wait(0.002)}" for _ in range(15)) + " } }"
        )
        first = cell.client.create(tree(many_steps))  # a backlog before anyone listens

        # One subscriber stays connected throughout: backlog, then live.
        steady: list[pb.LoggedEvent] = []
        steady_call = _stream(stub, from_seq=1, follow=True)

        def listen() -> None:
            try:
                steady.extend(steady_call)
            except grpc.RpcError as exc:
                assert exc.code() == grpc.StatusCode.CANCELLED

        listener = threading.Thread(target=listen)
        listener.start()

        names = [first.name, *(cell.client.create(tree(many_steps)).name for _ in range(2))]
        starters = [threading.Thread(target=cell.client.start, args=(n,)) for n in names]
        for t in starters:
            t.start()

        # Another reconnects every few events, each time from the last seq it saw + 1.
        hopping: list[pb.LoggedEvent] = []
        reconnects = 0
        while True:
            # Each connection ends after 7 events (cancelled) or 0.3 s (deadline).
            request = pb.StreamEventsRequest(
                from_seq=hopping[-1].seq + 1 if hopping else 0, follow=True
            )
            call = stub.StreamEvents(request, timeout=0.3)
            reconnects += 1
            try:
                for event in call:
                    hopping.append(event)
                    if len(hopping) % 7 == 0:
                        break
            except grpc.RpcError as exc:
                assert exc.code() == grpc.StatusCode.DEADLINE_EXCEEDED, exc
            finally:
                call.cancel()
            done = all(state_of(cell.client.get(n)) in (S.SUCCEEDED,) for n in names)
            if done and hopping and hopping[-1].seq == head(cell.db):
                break
        for t in starters:
            t.join()

        deadline = time.monotonic() + 10
        while (not steady or steady[-1].seq < head(cell.db)) and time.monotonic() < deadline:
            time.sleep(0.01)
        steady_call.cancel()
        listener.join()

        assert reconnects > 10
        streams = {e.stream for e in hopping}
        assert {stream_name(n) for n in names} <= streams
        _assert_is_the_log(hopping, cell.db)
        _assert_is_the_log(steady, cell.db)
        # Without follow: the log up to its head, then the call ends.
        _assert_is_the_log(list(_stream(stub)), cell.db)
    finally:
        cell.close()


def test_stream_filters_by_stream_and_prefix(cell: Cell) -> None:
    op = run_to_end(cell, RICH_TREE)
    stub = audit(cell)
    mine = list(_stream(stub, streams=[stream_name(op.name)]))
    assert [e.version for e in mine] == list(range(1, len(mine) + 1))
    assert {e.stream for e in mine} == {stream_name(op.name)}
    with pytest.raises(grpc.RpcError):
        cell.client.start("no-such-operation")  # a rejection: in the "executive" stream
    everything = list(_stream(stub))
    # The executive's own streams: refused commands, and the summary of the finished run.
    assert {e.stream for e in everything} == {
        stream_name(op.name),
        "executive",
        "executive-at-rest",
    }
    assert list(_stream(stub, stream_prefix="operation-")) == mine
    later = list(_stream(stub, from_seq=mine[-3].seq, streams=[stream_name(op.name)]))
    assert later == mine[-3:]


# -- ListRuns ---------------------------------------------------------------------------------


def _health(cell: Cell) -> int:
    with grpc.insecure_channel(cell.embedded.address) as channel:
        stub = health_pb2_grpc.HealthStub(channel)
        return stub.Check(health_pb2.HealthCheckRequest(), timeout=5).status


def _live(cell: Cell, from_seq: int):  # type: ignore[no-untyped-def]
    # A deadline, so that a stream the stop fails to end fails the test instead of hanging it.
    request = pb.StreamEventsRequest(from_seq=from_seq, follow=True)
    return audit(cell).StreamEvents(request, timeout=30)


def test_a_stopping_executive_ends_live_streams_with_unavailable_and_where_to_resume(
    log_db: Path | str,
) -> None:
    cell = Cell(log_db)
    try:
        run_to_end(cell, RICH_TREE)
        n = head(cell.db)
        first = _live(cell, from_seq=1)
        assert [next(first).seq for _ in range(n)] == list(range(1, n + 1))
        assert _health(cell) == health_pb2.HealthCheckResponse.SERVING

        # The stop begins (the server still serves): the live stream ends, with UNAVAILABLE,
        # the code clients retry, and says where to resume; new live streams are refused.
        cell.embedded.submit(cell.embedded._running.begin_stop())  # type: ignore[union-attr]
        with pytest.raises(grpc.RpcError) as ended:
            next(first)
        assert ended.value.code() == grpc.StatusCode.UNAVAILABLE
        assert f"resume with from_seq {n + 1}" in ended.value.details()
        with pytest.raises(grpc.RpcError) as refused:
            next(_live(cell, from_seq=3))
        assert refused.value.code() == grpc.StatusCode.UNAVAILABLE
        assert "from_seq 3" in refused.value.details()
        assert _health(cell) == health_pb2.HealthCheckResponse.NOT_SERVING
        # What is not open-ended still works until the server stops.
        assert [e.seq for e in _stream(audit(cell), from_seq=n)] == [n]
    finally:
        cell.close()

    # The whole stop, with a live stream open: it ends as UNAVAILABLE, not as the CANCELLED
    # that gRPC gives the calls still running when the stop's grace runs out.
    cell = Cell(log_db, max_operations=2)
    try:
        live = _live(cell, from_seq=n + 1)
        cell.client.create(tree(f"root {NOOP}"))
        received = next(live).seq
        assert received == n + 1
        stopper = threading.Thread(target=cell.embedded.stop)
        stopper.start()
        with pytest.raises(grpc.RpcError) as ended:
            for event in live:
                received = event.seq
        stopper.join()
        assert ended.value.code() == grpc.StatusCode.UNAVAILABLE
        assert f"resume with from_seq {received + 1}" in ended.value.details()
    finally:
        cell.client.close()


def test_list_runs_includes_deleted_runs_with_who_started_them_and_filters_and_pages(
    cell: Cell,
) -> None:
    stub = audit(cell)
    alice = [("x-operator", "alice")]
    a = cell.client.create(tree(RICH_TREE))
    cell.client.stub.StartOperation(pb_start(a.name), metadata=alice)
    cell.client.wait_stopped(a.name)
    cell.client.delete(a.name)
    b = run_to_end(cell, f'name: "doomed" root {fail("it had to")}')
    cell.client.delete(b.name)
    c = cell.client.create(tree(f'name: "pending" root {NOOP}'))

    runs = stub.ListRuns(pb.ListRunsRequest()).runs
    assert [r.name for r in runs] == [a.name, b.name, c.name]
    ra, rb, rc = runs
    assert (ra.state, ra.deleted, rb.state, rb.deleted, rc.state, rc.deleted) == (
        S.SUCCEEDED,
        True,
        S.FAILED,
        True,
        S.ACCEPTED,
        False,
    )
    assert ra.started_by.metadata["x-operator"] == "alice"
    assert "x-operator" not in rb.started_by.metadata and rb.started_by.peer.startswith("ipv4:")
    assert ra.created_by.peer.startswith("ipv4:127.0.0.1")
    assert not rc.HasField("started_by") and not rc.HasField("start_time")
    assert (rb.tree_name, rc.tree_name) == ("doomed", "pending")
    for r in (ra, rb):
        assert r.created_at.ToNanoseconds() <= r.start_time.ToNanoseconds()
        assert r.start_time.ToNanoseconds() <= r.end_time.ToNanoseconds()
        assert r.end_time.ToNanoseconds() <= r.deleted_at.ToNanoseconds()
    stream = log_records(cell.db, stream_name(b.name))
    assert (rb.first_seq, rb.last_seq, rb.events) == (stream[0].seq, stream[-1].seq, len(stream))

    def names(**request: object) -> list[str]:
        return [r.name for r in stub.ListRuns(pb.ListRunsRequest(**request)).runs]  # type: ignore[arg-type]

    assert names(states=[S.FAILED]) == [b.name]
    assert names(states=[S.SUCCEEDED, S.ACCEPTED]) == [a.name, c.name]
    assert names(states=[S.RUNNING]) == []
    just_after_b = ts(rb.deleted_at.ToNanoseconds() + 1)
    assert names(since=just_after_b) == [c.name]  # a and b had ended (and gone) by then
    assert names(until=rb.created_at) == [a.name]
    assert names(since=ra.start_time, until=rb.created_at) == [a.name]
    assert names(until=ra.created_at) == []

    seen: list[str] = []
    token = ""
    pages = 0
    while True:
        page = stub.ListRuns(pb.ListRunsRequest(page_size=1, page_token=token))
        pages += 1
        seen += [r.name for r in page.runs]
        token = page.next_page_token
        if not token:
            break
    assert (seen, pages) == ([a.name, b.name, c.name], 3)
    two = stub.ListRuns(pb.ListRunsRequest(page_size=2, states=[S.SUCCEEDED, S.FAILED]))
    assert [r.name for r in two.runs] == [a.name, b.name] and not two.next_page_token


def pb_start(name: str):  # type: ignore[no-untyped-def]
    from executive_pb.intrinsic.executive import executive_service_pb2

    return executive_service_pb2.StartOperationRequest(name=name)


def ts(nanos: int):  # type: ignore[no-untyped-def]
    from google.protobuf import timestamp_pb2

    out = timestamp_pb2.Timestamp()
    out.FromNanoseconds(nanos)
    return out


# -- forks ------------------------------------------------------------------------------------


def test_fork_at_every_node_boundary_resumes_to_the_same_end(cell: Cell) -> None:
    stub = audit(cell)
    original = run_to_end(cell, RICH_TREE)
    want = metadata_of(original)
    assert want.operation_state == S.SUCCEEDED
    records = log_records(cell.db, stream_name(original.name))
    bb_end = {
        (v.scope, v.key): v.value
        for v in stub.GetRunAt(pb.GetRunAtRequest(name=original.name)).blackboard
    }
    assert {"a", "b", "i", "n"} <= {k for _, k in bb_end}
    cell.client.delete(original.name)  # forks of a deleted run, and room for one operation

    # Node boundaries, and the moments right after a skill call started (forks mid-call).
    boundaries = [r.seq for r in records if r.type in ("NodeStateChanged", "SkillCallStarted")]
    assert len(boundaries) > 20
    forks_mid_call = 0
    for seq in boundaries:
        # What the original was after seq, folded here from the records (not by the service).
        then = fold([codec.decode(r) for r in records if r.seq <= seq])
        before = stub.GetRunAt(pb.GetRunAtRequest(name=original.name, seq=seq))
        assert before.metadata == run_metadata(then)
        fork = stub.ForkRun(pb.ForkRunRequest(name=original.name, seq=seq))
        assert fork.name != original.name
        forked = metadata_of(fork)
        assert forked.operation_state == S.SUSPENDED, f"fork at {seq}"
        # Tree, blackboard and node states are the original's at seq (running ones suspended).
        suspended = {
            k: (NODE_SUSPENDED if v == NODE_RUNNING else v)
            for k, v in node_states(before.metadata).items()
        }
        assert node_states(forked) == suspended, f"fork at {seq}"
        now = stub.GetRunAt(pb.GetRunAtRequest(name=fork.name))
        assert {(v.scope, v.key): v.value for v in now.blackboard} == {
            (scope, key): value
            for scope, values in then.run.blackboard.items()
            for key, value in values.items()
        }

        cell.client.resume(fork.name)
        end = cell.client.wait_stopped(fork.name)
        got = metadata_of(end)
        assert got.operation_state == S.SUCCEEDED, f"fork at {seq}"
        assert node_states(got) == node_states(want), f"fork at {seq}"
        # The calls in flight at the fork point ran again, each once, as recorded decisions.
        forked_events = [codec.decode(r) for r in log_records(cell.db, stream_name(fork.name))]
        retried = [e.call_id for e in forked_events if isinstance(e, ev.SkillCallRetried)]
        assert retried == [c.call_id for c in then.run.calls_in_flight()], f"fork at {seq}"
        forks_mid_call += bool(retried)
        assert not oracle.stream_problems(fork.name, forked_events), f"fork at {seq}"
        bb = stub.GetRunAt(pb.GetRunAtRequest(name=fork.name)).blackboard
        assert {(v.scope, v.key): v.value for v in bb} == bb_end, f"fork at {seq}"
        cell.client.delete(fork.name)

    assert forks_mid_call > 3

    # Every fork records where it came from, and ListRuns shows it.
    forks = [r for r in stub.ListRuns(pb.ListRunsRequest()).runs if r.forked_from]
    assert [r.forked_at_seq for r in forks] == boundaries
    assert {r.forked_from for r in forks} == {original.name}
    first = log_records(cell.db, stream_name(forks[0].name))
    marks = [codec.decode(r) for r in first if r.type == "OperationForked"]
    assert len(marks) == 1 and marks[0].source_seq == boundaries[0]
    assert isinstance(codec.decode(first[0]), ev.CommandRecorded)
    assert codec.decode(first[0]).command == "ForkRun"


NODE_RUNNING = behavior_tree_pb2.BehaviorTree.Node.RUNNING
NODE_SUSPENDED = behavior_tree_pb2.BehaviorTree.Node.SUSPENDED


def test_fork_before_the_start_is_accepted_and_starts_like_the_original(cell: Cell) -> None:
    stub = audit(cell)
    original = run_to_end(cell, RICH_TREE)
    accepted = next(
        r.seq
        for r in log_records(cell.db, stream_name(original.name))
        if r.type == "OperationStateChanged"
    )
    cell.client.delete(original.name)
    fork = stub.ForkRun(pb.ForkRunRequest(name=original.name, seq=accepted))
    assert state_of(fork) == S.ACCEPTED
    cell.client.start(fork.name)
    assert node_states(metadata_of(cell.client.wait_stopped(fork.name))) == node_states(
        metadata_of(original)
    )


# -- bad input --------------------------------------------------------------------------------


def test_bad_input_gets_the_right_code_and_says_what_is_wrong(cell: Cell) -> None:
    stub = audit(cell)
    op = run_to_end(cell, RICH_TREE)
    top = head(cell.db)
    first = log_records(cell.db, stream_name(op.name))[0].seq

    def fails(call, request, code: grpc.StatusCode, *words: str) -> None:  # type: ignore[no-untyped-def]
        exc = rpc_error(call, request)
        assert exc.code() == code, exc.details()
        for word in words:
            assert word in exc.details(), exc.details()

    NOT_FOUND, OUT_OF_RANGE = grpc.StatusCode.NOT_FOUND, grpc.StatusCode.OUT_OF_RANGE
    INVALID, PRECONDITION = grpc.StatusCode.INVALID_ARGUMENT, grpc.StatusCode.FAILED_PRECONDITION
    fails(stub.GetRunAt, pb.GetRunAtRequest(name="nope", seq=1), NOT_FOUND, "'nope'")
    fails(stub.GetRunAt, pb.GetRunAtRequest(name=""), NOT_FOUND, "name is empty")
    fails(
        stub.GetRunAt,
        pb.GetRunAtRequest(name=op.name, seq=top + 5),
        OUT_OF_RANGE,
        f"seq {top + 5}",
        f"head {top}",
    )
    fails(stub.GetRunAt, pb.GetRunAtRequest(name=op.name, seq=-1), INVALID, "seq", "-1")
    fails(
        stub.StreamEvents,
        pb.StreamEventsRequest(from_seq=top + 2),
        OUT_OF_RANGE,
        f"from_seq {top + 2}",
        f"head {top}",
    )
    fails(stub.StreamEvents, pb.StreamEventsRequest(from_seq=-3), INVALID, "from_seq")
    fails(stub.ListRuns, pb.ListRunsRequest(page_token="garbage"), INVALID, "page_token", "garbage")
    fails(stub.ListRuns, pb.ListRunsRequest(page_size=-1), INVALID, "page_size")
    fails(stub.ListRuns, pb.ListRunsRequest(since=ts(2_000), until=ts(1_000)), INVALID, "since")
    fails(stub.ForkRun, pb.ForkRunRequest(name="nope", seq=1), NOT_FOUND, "'nope'")
    fails(
        stub.ForkRun,
        pb.ForkRunRequest(name=op.name, seq=top),
        PRECONDITION,
        "SUCCEEDED",
        f"seq {top}",
    )
    middle = next(
        r.seq for r in log_records(cell.db, stream_name(op.name)) if r.type == "SkillCallStarted"
    )
    fails(
        stub.ForkRun,
        pb.ForkRunRequest(name=op.name, seq=middle),
        PRECONDITION,
        "at most 1 operation",
        op.name,
    )  # the original still exists: no room
    other = cell_with_second_run(cell)
    token = list_runs_token(stub)
    fails(
        stub.ListRuns,
        pb.ListRunsRequest(page_token=token, states=[S.FAILED]),
        INVALID,
        "page_token",
        "different filter",
    )
    fails(
        stub.GetRunAt,
        pb.GetRunAtRequest(name=other, seq=first),
        OUT_OF_RANGE,
        f"run {other} begins at seq",
    )

    # Refused forks are in the log, with who asked and why.
    refused = [
        codec.decode(r) for r in log_records(cell.db, "executive") if r.type == "CommandRecorded"
    ]
    forks = [r for r in refused if r.command == "ForkRun"]
    assert [f.accepted for f in forks] == [False, False, False]
    assert forks[0].code == 5 and "'nope'" in forks[0].reason and forks[0].actor.peer


def list_runs_token(stub: audit_pb2_grpc.AuditStub) -> str:
    token = stub.ListRuns(pb.ListRunsRequest(page_size=1)).next_page_token
    assert token
    return token


def cell_with_second_run(cell: Cell) -> str:
    """Make room and create a second run; its name."""
    for op in cell.client.list():
        cell.client.delete(op.name)
    return cell.client.create(tree(f"root {NOOP}")).name
