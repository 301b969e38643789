"""The log under faults, over the wire: a full disk, store errors' codes, late results.

- A real disk that fills up mid-run (a small tmpfs): health goes NOT_SERVING, commands answer
  UNAVAILABLE naming the store's error, queries answer, no skill is invoked whose start is not
  in the log, and once there is space again the run completes by itself with a legal,
  verifiable log that records the outage.
- Each class of store error reaches the client with its code.
- A result that arrives for a call from before a reset touches nothing of the new run.
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import sqlite3
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import grpc
import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.executive import executive_service_pb2_grpc as pb_grpc
from google.longrunning import operations_pb2
from grpc_health.v1 import health_pb2, health_pb2_grpc

from eventstore import verify
from executive import codec, lifecycle
from executive.application import Executive
from executive.runtime import default_skills
from executive.service.server import build_server
from executive.streams import stream_name
from migrations import open_sqlite
from tests.conftest import Cell, task, tree
from tests.crash import oracle
from tests.executive.faults import FaultyLog
from tests.trees import S, loop, metadata_of, node, root, seq, state

Serving = health_pb2.HealthCheckResponse


def count(path: Path, name: str = "") -> str:
    return task(
        "executive.test.count",
        name=name,
        params=f'[type.googleapis.com/google.protobuf.StringValue] {{ value: "{path}" }}',
    )


@contextlib.contextmanager
def small_disk(where: Path, size: str = "4m") -> Iterator[Path]:
    """A tmpfs of `size` at `where` (root only); CI runs as root and must not skip this."""
    where.mkdir()
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(where)],
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        if os.environ.get("CI"):
            pytest.fail(f"cannot mount a tmpfs in CI: {done.stderr}")
        pytest.skip(f"mounting a small tmpfs needs root: {done.stderr.strip()}")
    try:
        yield where
    finally:
        subprocess.run(["umount", "-l", str(where)], check=False)


def fill(disk: Path) -> Path:
    """Fill `disk` to the last byte; the filler file, to remove for space again."""
    filler = disk / "filler"
    fd = os.open(filler, os.O_WRONLY | os.O_CREAT)
    try:
        for size in (65536, 1):
            with contextlib.suppress(OSError):
                while os.write(fd, b"\0" * size):
                    pass
    finally:
        os.close(fd)
    return filler


def health(channel: grpc.Channel) -> int:
    stub = health_pb2_grpc.HealthStub(channel)
    return stub.Check(health_pb2.HealthCheckRequest(service=""), timeout=5).status


def until(predicate, timeout: float = 30.0) -> None:  # type: ignore[no-untyped-def]
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.02)


def log_events(db: Path, name: str) -> list:  # type: ignore[type-arg]
    async def read() -> list:  # type: ignore[type-arg]
        async with await open_sqlite(db) as store:
            return [codec.decode(r) for r in await store.read_stream(stream_name(name))]

    return asyncio.run(read())


def test_a_full_disk_stops_everything_new_and_the_run_completes_when_space_returns(
    tmp_path: Path,
) -> None:
    counted = tmp_path / "invocations.txt"
    with small_disk(tmp_path / "disk") as disk:
        cell = Cell(disk / "executive.db")
        try:
            body = seq(count(counted, name="c"))
            op = cell.client.create(tree(root(loop(body, max_times=12))))
            cell.client.start(op.name)
            until(lambda: counted.exists() and len(counted.read_text().splitlines()) >= 2)
            filler = fill(disk)
            until(lambda: health(cell.client.channel) == Serving.NOT_SERVING)
            # Queries answer from committed state; commands are refused, naming the cause.
            assert cell.client.get(op.name).name == op.name
            with pytest.raises(grpc.RpcError) as refused:
                cell.client.suspend(op.name)
            assert refused.value.code() == grpc.StatusCode.UNAVAILABLE
            assert "cannot be written" in refused.value.details()
            assert "full" in refused.value.details()
            time.sleep(1.5)  # three calls' worth: none may start while nothing is recorded
            held = len(counted.read_text().splitlines())
            assert cell.client.get(op.name).done is False
            filler.unlink()
            until(lambda: health(cell.client.channel) == Serving.SERVING)
            done = cell.client.wait_for(op.name, lambda o: o.done, timeout=60)
            assert not done.HasField("error"), done.error
        finally:
            cell.close()
        events = log_events(disk / "executive.db", op.name)

        async def check() -> None:
            async with await open_sqlite(disk / "executive.db") as store:
                assert (await verify(store)).ok
                outages = [
                    codec.decode(r)
                    for r in await store.read_stream("executive")
                    if r.type == "StoreOutageEnded"
                ]
                assert len(outages) == 1 and "full" in outages[0].error, outages

        asyncio.run(check())
    starts = [e for e in events if isinstance(e, ev.SkillCallStarted)]
    lines = counted.read_text().splitlines()
    # Every invocation's start is in the log, once; the held one was not invoked twice.
    assert len(starts) == 12 == len(lines), (len(starts), lines)
    assert held <= len(lines)
    assert [line.split()[0] for line in lines] == [s.call_id for s in starts]
    assert not oracle.stream_problems(op.name, events)
    assert lifecycle.first_illegal_step(oracle.walk(events)) is None


@contextlib.asynccontextmanager
async def served(app: Executive):  # type: ignore[no-untyped-def]
    server, port, _ = await build_server(app, "127.0.0.1:0")
    await server.start()
    try:
        async with grpc.aio.insecure_channel(f"127.0.0.1:{port}") as channel:
            yield pb_grpc.ExecutiveServiceStub(channel)
    finally:
        await server.stop(0.5)
        await app.close()


async def _start_code(db: Path, flavour: str) -> tuple[grpc.StatusCode, str]:
    async with await open_sqlite(db) as store:
        faulty = FaultyLog(store, flavour)
        app = Executive(faulty, default_skills())  # type: ignore[arg-type]
        await app.start()
        async with served(app) as stub:
            created = await stub.CreateOperation(
                pb.CreateOperationRequest(behavior_tree=tree(root(seq(task("executive.noop")))))
            )
            faulty.arm()
            faulty.fail_at = 0  # the StartOperation's append
            try:
                await stub.StartOperation(pb.StartOperationRequest(name=created.name))
            except grpc.aio.AioRpcError as exc:
                return exc.code(), exc.details() or ""
    raise AssertionError("the start was not refused")


@pytest.mark.parametrize(
    ("flavour", "code", "says"),
    [
        ("before", grpc.StatusCode.UNAVAILABLE, "disk I/O error"),
        ("closed", grpc.StatusCode.UNAVAILABLE, "closed"),
        ("conflict", grpc.StatusCode.ABORTED, "expected version"),
    ],
)
def test_each_store_error_reaches_the_client_with_its_code(
    tmp_path: Path, flavour: str, code: grpc.StatusCode, says: str
) -> None:
    got, details = asyncio.run(_start_code(tmp_path / "x.db", flavour))
    assert got == code, details
    assert says in details


def test_a_damaged_log_answers_data_loss(tmp_path: Path) -> None:
    db = tmp_path / "x.db"
    cell = Cell(db)
    try:
        op = cell.client.create(tree(root(seq(task("executive.noop")))))
        cell.client.start(op.name)
        cell.client.wait_for(op.name, lambda o: o.done, timeout=20)
    finally:
        cell.close()
    # Damage a finished run's stream inside; start-up takes it at rest (no verification).
    with sqlite3.connect(db) as raw:
        raw.execute(
            "UPDATE events SET data = X'FFFFFFFF' WHERE type = 'NodeStateChanged' AND "
            "seq = (SELECT MIN(seq) FROM events WHERE type = 'NodeStateChanged')"
        )
        raw.execute("DELETE FROM events WHERE stream = 'executive-at-rest'")

    async def main() -> tuple[grpc.StatusCode, str]:
        async with await open_sqlite(db) as store:
            app = Executive(store, default_skills())
            await app.start()
            async with served(app) as stub:
                try:
                    await stub.GetOperation(operations_pb2.GetOperationRequest(name=op.name))
                except grpc.aio.AioRpcError as exc:
                    return exc.code(), exc.details() or ""
        raise AssertionError("a damaged stream was shown")

    got, details = asyncio.run(main())
    assert got == grpc.StatusCode.DATA_LOSS, details
    assert "damaged" in details


def deaf(seconds: float, name: str) -> str:
    whole, part = int(seconds), round((seconds % 1) * 1e9)
    return task(
        "executive.test.deaf",
        name=name,
        params=(
            f"[type.googleapis.com/google.protobuf.Duration] {{ seconds: {whole} nanos: {part} }}"
        ),
    )


def test_a_late_result_from_before_a_reset_does_not_touch_the_new_run(tmp_path: Path) -> None:
    cell = Cell(tmp_path / "x.db")
    try:
        c = cell.client
        op = c.create(tree(root(seq(deaf(1.5, "short"), deaf(4.0, "long")))))
        c.start(op.name)
        until(lambda: any(isinstance(e, ev.SkillCallStarted) for e in log_events(cell.db, op.name)))
        began = time.monotonic()
        c.cancel(op.name)
        c.force_abandon(op.name)  # the deaf skill runs on regardless
        md = metadata_of(c.wait_for(op.name, lambda o: o.done, timeout=10))
        long = node(md, "long")
        c.reset(op.name)
        # The new run calls only the long node: its call is in flight for 4 s.
        c.start(op.name, start_tree_id=md.behavior_tree.tree_id, start_node_id=long.id)
        # The first call's result comes now; the new run must not take it for its own.
        time.sleep(max(0.0, began + 1.5 + 0.3 - time.monotonic()))
        events = log_events(cell.db, op.name)
        starts = [e for e in events if isinstance(e, ev.SkillCallStarted)]
        assert len(starts) == 2 and starts[0].call_id != starts[1].call_id
        assert not c.get(op.name).done, "the stale result finished the new run"
        finished = [e.call_id for e in events if isinstance(e, ev.SkillCallFinished)]
        assert finished == [starts[0].call_id]  # its abandonment only
        assert state(metadata_of(c.get(op.name)), "long") == "RUNNING"
        done = c.wait_for(op.name, lambda o: o.done, timeout=10)
        assert not done.HasField("error")
        events = log_events(cell.db, op.name)
        finished = [e.call_id for e in events if isinstance(e, ev.SkillCallFinished)]
        assert finished == [starts[0].call_id, starts[1].call_id]
        assert not oracle.stream_problems(op.name, events)
    finally:
        cell.close()


def test_a_restart_while_the_disk_is_full_recovers_as_after_a_crash(tmp_path: Path) -> None:
    counted = tmp_path / "invocations.txt"
    with small_disk(tmp_path / "disk") as disk:
        db = disk / "executive.db"
        cell = Cell(db)
        try:
            op = cell.client.create(tree(root(loop(seq(count(counted, name="c")), max_times=6))))
            cell.client.start(op.name)
            until(lambda: counted.exists() and len(counted.read_text().splitlines()) >= 2)
            filler = fill(disk)
            until(lambda: health(cell.client.channel) == Serving.NOT_SERVING)
        finally:
            cell.close()  # stops with a result held: it was never recorded
        filler.unlink()
        cell = Cell(db)
        try:
            md = metadata_of(cell.client.get(op.name))
            assert md.operation_state == S.SUSPENDED, md
            assert "restarted" in md.diagnostics.title
            cell.client.resume(op.name)
            done = cell.client.wait_for(op.name, lambda o: o.done, timeout=60)
            assert not done.HasField("error"), done.error
        finally:
            cell.close()
        events = log_events(db, op.name)
    assert not oracle.stream_problems(op.name, events)
    starts = [(e.call_id, 1) for e in events if isinstance(e, ev.SkillCallStarted)]
    retries = [(e.call_id, e.attempt) for e in events if isinstance(e, ev.SkillCallRetried)]
    assert len(starts) == 6 and len(retries) == 1
    lines = [(c, int(a)) for c, a in (line.split() for line in counted.read_text().splitlines())]
    assert sorted(lines) == sorted(starts + retries)


def test_a_create_the_log_cannot_take_is_unavailable_and_marks_the_store_down(
    tmp_path: Path,
) -> None:
    async def main() -> None:
        async with await open_sqlite(tmp_path / "x.db") as store:
            faulty = FaultyLog(store, "before", fail_at=0)
            app = Executive(faulty, default_skills())  # type: ignore[arg-type]
            await app.start()
            ups: list[bool] = []
            app.health.on_change(ups.append)
            request = pb.CreateOperationRequest(
                behavior_tree=tree(root(seq(task("executive.noop"))))
            )
            async with served(app) as stub:
                faulty.arm()
                with pytest.raises(grpc.aio.AioRpcError) as refused:
                    await stub.CreateOperation(request)
                assert refused.value.code() == grpc.StatusCode.UNAVAILABLE
                assert "disk I/O error" in (refused.value.details() or "")
                await asyncio.wait_for(app.health.writable(), 10)
                assert ups == [False, True]  # down, then up again once the probe wrote
                created = await stub.CreateOperation(request)
                assert created.name

    asyncio.run(main())


def test_a_create_that_committed_although_it_failed_is_taken_on(tmp_path: Path) -> None:
    async def main() -> None:
        async with await open_sqlite(tmp_path / "x.db") as store:
            faulty = FaultyLog(store, "after", fail_at=0)  # written, then reported failed
            app = Executive(faulty, default_skills())  # type: ignore[arg-type]
            await app.start()
            request = pb.CreateOperationRequest(
                behavior_tree=tree(root(seq(task("executive.noop"))))
            )
            async with served(app) as stub:
                faulty.arm()
                created = await stub.CreateOperation(request)  # the log has it: it exists
                assert faulty.failed
                # The failure marked the store down until its probe wrote (a few ms).
                await asyncio.wait_for(app.health.writable(), 10)
                await stub.StartOperation(pb.StartOperationRequest(name=created.name))
                wait = operations_pb2.WaitOperationRequest(name=created.name)
                wait.timeout.FromSeconds(10)
                done = await stub.WaitOperation(wait)
                assert done.done and not done.HasField("error")
                listed = await stub.ListOperations(operations_pb2.ListOperationsRequest())
                assert [o.name for o in listed.operations] == [created.name]

    asyncio.run(main())
