"""Start-up time of the executive on a large log, and the time from a crash to running again.

    python -m bench.recovery [--operations 10000] [--events 1000000] [--live 4] [--rounds 1]

1. Records real runs on an embedded executive: two finished ones whose streams have just
   under and just over events/operations events, and a long one (suspended, and a mid-run
   prefix of it).
2. Writes a log of `--operations` finished operations (the finished streams cloned under new
   operation names, re-encoded with executive.codec only where the name occurs, mixed so that
   the total is `--events`) and `--live` live ones (half suspended, half mid-run), through the
   event store in large batches.
3. Start-up: the executive's open + rebuild (`open_sqlite`, `Executive.start`, which also
   recovers the mid-run ones) on a fresh copy of that log, next to a raw sqlite3 scan of the
   same events table with a protobuf decode of every event, in the same run (goal: at most 2x);
   then what the first listing of every operation costs on top (`viewable_all`).
4. Kill → RUNNING: `executive serve` on the log, a suspended operation resumed, SIGKILL, the
   server started again, ResumeOperation, polled until the operation is RUNNING; the same on a
   log of only the live operations as the baseline.

This is a measurement, not a test: nothing is asserted about the figures.
"""

from __future__ import annotations

import argparse
import asyncio
import math
import shutil
import sqlite3
import statistics
import tempfile
import time
import uuid
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import grpc
from executive_pb.executive.v1 import audit_pb2, events_pb2
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import behavior_tree_pb2, run_metadata_pb2
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.executive import executive_service_pb2_grpc as pb_grpc
from google.longrunning import operations_pb2
from google.protobuf import message_factory, text_format
from google.protobuf.message import Message
from rich.console import Console
from rich.table import Table

from bench.serve import ServeProcess
from eventstore import ANY_VERSION, NO_STREAM, NewEvent, verify
from executive import codec
from executive.aggregate import fold
from executive.application import Executive, ExecutiveConfig
from executive.at_rest import at_rest_summary
from executive.runtime import ServeConfig, default_skills, start_executive
from executive.streams import AT_REST_STREAM, stream_name
from migrations import open_sqlite

S = run_metadata_pb2.RunMetadata.State
BATCH = 500  # appends in flight at once while writing the log (group commit batches them)


def finished_tree(iterations: int) -> behavior_tree_pb2.BehaviorTree:
    """Data nodes with CEL, a loop of skill calls, a skill writing the blackboard."""
    text = f"""
    name: "bench-finished"
    root {{ sequence {{
      children {{ data {{ create_or_update {{ blackboard_key: "k" cel_expression: "0" }} }} }}
      children {{ loop {{ max_times: {iterations} loop_counter_blackboard_key: "i" do {{
        sequence {{
          children {{ data {{ create_or_update {{
            blackboard_key: "k" cel_expression: "k + 1" }} }} }}
          children {{ task {{ call_behavior {{ skill_id: "executive.noop" }} }} }}
        }} }} }} }}
      children {{ task {{ call_behavior {{ skill_id: "executive.log" return_value_name: "done"
        parameters {{ [type.googleapis.com/google.protobuf.StringValue] {{ value: "done" }} }}
      }} }} }}
    }} }}"""
    return text_format.Parse(text, behavior_tree_pb2.BehaviorTree())


LONG_TREE = text_format.Parse(
    """
    name: "bench-live"
    root { loop { max_times: 100000 loop_counter_blackboard_key: "i" do {
      task { call_behavior { skill_id: "executive.wait"
        parameters { [type.googleapis.com/google.protobuf.Duration] { nanos: 50000000 } } } }
    } } }""",
    behavior_tree_pb2.BehaviorTree(),
)


# --- recording real runs --------------------------------------------------------------------


@dataclass
class Recorded:
    finished: tuple[list[Message], list[Message]]  # a loop iteration apart
    suspended: list[Message]
    mid_run: list[Message]


async def _stream(store: object, name: str) -> list[Message]:
    return [codec.decode(r) for r in await store.read_stream(stream_name(name))]  # type: ignore[attr-defined]


async def _wait_state(stub: pb_grpc.ExecutiveServiceStub, name: str, states: set[int]) -> None:
    while True:
        op = await stub.GetOperation(operations_pb2.GetOperationRequest(name=name))
        md = run_metadata_pb2.RunMetadata()
        op.metadata.Unpack(md)
        if md.operation_state in states:
            return
        await asyncio.sleep(0.01)


async def record(directory: Path, events_per_operation: int) -> Recorded:
    running = await start_executive(
        ServeConfig(db=directory / "record.db", listen="127.0.0.1:0", max_operations=100)
    )
    try:
        async with grpc.aio.insecure_channel(running.address) as channel:
            stub = pb_grpc.ExecutiveServiceStub(channel)
            store = running.app.store

            async def run(tree: behavior_tree_pb2.BehaviorTree) -> list[Message]:
                op = await stub.CreateOperation(pb.CreateOperationRequest(behavior_tree=tree))
                await stub.StartOperation(pb.StartOperationRequest(name=op.name))
                await _wait_state(stub, op.name, {S.SUCCEEDED})
                return await _stream(store, op.name)

            # Events grow linearly with the loop's iterations: two runs fix the line.
            small, large = len(await run(finished_tree(4))), len(await run(finished_tree(8)))
            per_iteration = (large - small) / 4
            iterations = max(1, math.floor(4 + (events_per_operation - small) / per_iteration))
            finished = (
                await run(finished_tree(iterations)),
                await run(finished_tree(iterations + 1)),
            )

            op = await stub.CreateOperation(pb.CreateOperationRequest(behavior_tree=LONG_TREE))
            await stub.StartOperation(pb.StartOperationRequest(name=op.name))
            await asyncio.sleep(0.3)
            mid_run = await _stream(store, op.name)  # a committed prefix, taken mid-run
            await stub.SuspendOperation(pb.SuspendOperationRequest(name=op.name))
            await _wait_state(stub, op.name, {S.SUSPENDED})
            suspended = await _stream(store, op.name)
            await stub.CancelOperation(operations_pb2.CancelOperationRequest(name=op.name))
    finally:
        await running.stop()
    return Recorded(finished, suspended, mid_run)


# --- writing the large log ------------------------------------------------------------------


class Cloner:
    """One recorded stream as the events of any operation name: the encoded events are shared,
    only those naming the operation are encoded again."""

    def __init__(self, events: Sequence[Message]) -> None:
        self.events = list(events)
        self.encoded = codec.encode_all(events)
        self.named = [
            i
            for i, e in enumerate(events)
            if isinstance(e, ev.OperationCreated)
            or (isinstance(e, ev.CommandRecorded) and e.operation_name)
        ]

    def at_rest(self, name: str) -> NewEvent:
        """The summary the executive writes when such an operation finishes."""
        summary = at_rest_summary(fold(self.events))
        summary.name = name
        return codec.encode(summary)

    def clone(self, name: str) -> list[NewEvent]:
        out = list(self.encoded)
        for i in self.named:
            event = type(self.events[i])()
            event.CopyFrom(self.events[i])
            if isinstance(event, ev.OperationCreated):
                event.name = name
            else:
                event.operation_name = name  # type: ignore[attr-defined]
            out[i] = codec.encode(event)
        return out


async def write_log(
    db: Path, recorded: Recorded, operations: int, events: int, live: int
) -> tuple[int, list[str], float]:
    """(events written, names of the suspended live operations, seconds)."""
    began = time.perf_counter()
    short, long = (Cloner(f) for f in recorded.finished)
    # So many of the longer stream that the finished operations have `events` in all.
    extra = len(long.encoded) - len(short.encoded)
    n_long = min(operations, max(0, round((events - operations * len(short.encoded)) / extra)))
    jobs = [(str(uuid.uuid4()), long if i < n_long else short) for i in range(operations)]
    kinds = [Cloner(recorded.suspended), Cloner(recorded.mid_run)]
    live_jobs = [(str(uuid.uuid4()), kinds[i % 2]) for i in range(live)]
    suspended = [name for i, (name, _) in enumerate(live_jobs) if i % 2 == 0]
    jobs += live_jobs
    written = 0
    async with await open_sqlite(db) as store:
        for start in range(0, len(jobs), BATCH):
            chunk = [(name, cloner.clone(name)) for name, cloner in jobs[start : start + BATCH]]
            await asyncio.gather(
                *(store.append(stream_name(n), events, NO_STREAM) for n, events in chunk)
            )
            written += sum(len(events) for _, events in chunk)
    write_log.finished_names = [name for name, _ in jobs[:operations]]  # type: ignore[attr-defined]
    return written, suspended, time.perf_counter() - began


async def add_summaries(db: Path, recorded: Recorded, names: list[str]) -> None:
    """Append the at-rest summaries the executive would have written for finished `names`."""
    short, long = (Cloner(f) for f in recorded.finished)
    lengths: dict[int, Cloner] = {len(short.events): short, len(long.events): long}
    async with await open_sqlite(db) as store:
        versions = dict(await store.list_streams())
        batch = [
            lengths[versions[stream_name(name)]].at_rest(name)
            for name in names
            if versions.get(stream_name(name)) in lengths
        ]
        for start in range(0, len(batch), 1000):
            await store.append(AT_REST_STREAM, batch[start : start + 1000], ANY_VERSION)


async def verify_seconds(db: Path) -> float:
    async with await open_sqlite(db) as store:
        began = time.perf_counter()
        report = await verify(store)
        assert report.ok, report
        return time.perf_counter() - began


# --- start-up -------------------------------------------------------------------------------

_CLASSES = {
    name: message_factory.GetMessageClass(desc)
    for module in (events_pb2, audit_pb2)
    for name, desc in module.DESCRIPTOR.message_types_by_name.items()
}


def raw_scan(db: Path, *, decode: bool) -> tuple[float, int]:
    """Seconds to read every event of the table (and parse each payload), and the count."""
    began = time.perf_counter()
    with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as conn:
        cursor = conn.execute("SELECT stream, version, type, data FROM events ORDER BY seq")
        n = 0
        if decode:
            classes = _CLASSES
            for _stream, _version, type_, data in cursor:
                classes[type_].FromString(data)
                n += 1
        else:
            for _ in cursor:
                n += 1
    return time.perf_counter() - began, n


async def executive_start(db: Path, max_operations: int) -> tuple[float, float, float, int]:
    """(open seconds, rebuild seconds, first full listing seconds, operations rebuilt) of the
    executive on `db`. The listing is what the first ListOperations after start-up costs on
    top: every operation ready to show (finished ones without an at-rest summary are folded
    then, and their summaries recorded)."""
    began = time.perf_counter()
    store = await open_sqlite(db)
    opened = time.perf_counter()
    try:
        app = Executive(
            store, default_skills(), config=ExecutiveConfig(max_operations=max_operations)
        )
        await app.start()
        rebuilt = time.perf_counter()
        count = len(app.list())
        listed = time.perf_counter()
        shown = [op.metadata() for op in await app.viewable_all()]
        listed = time.perf_counter() - listed
        assert len(shown) == count
        await app.close()
    finally:
        await store.close()
    return opened - began, rebuilt - opened, listed, count


# --- kill -> RUNNING ------------------------------------------------------------------------


def _state(stub: pb_grpc.ExecutiveServiceStub, name: str) -> int:
    op = stub.GetOperation(operations_pb2.GetOperationRequest(name=name))
    md = run_metadata_pb2.RunMetadata()
    op.metadata.Unpack(md)
    return md.operation_state


def _until(stub: pb_grpc.ExecutiveServiceStub, name: str, state: int) -> None:
    deadline = time.perf_counter() + 120
    while _state(stub, name) != state:
        if time.perf_counter() > deadline:
            raise TimeoutError(f"{name} not {S.Name(state)} after 120 s")
        time.sleep(0.002)


def kill_to_running(db: Path, name: str, max_operations: int) -> tuple[float, float, float]:
    """(kill -> serving, serving -> RUNNING after ResumeOperation, kill -> RUNNING) seconds."""
    server = ServeProcess(db, max_operations)
    address, _ = server.start()
    with grpc.insecure_channel(address) as channel:
        stub = pb_grpc.ExecutiveServiceStub(channel)
        stub.ResumeOperation(pb.ResumeOperationRequest(name=name))
        _until(stub, name, S.RUNNING)
    killed = server.kill()
    address, _ = server.start()
    serving = time.perf_counter()
    with grpc.insecure_channel(address) as channel:
        stub = pb_grpc.ExecutiveServiceStub(channel)
        stub.ResumeOperation(pb.ResumeOperationRequest(name=name))  # it was recovered SUSPENDED
        _until(stub, name, S.RUNNING)
    running = time.perf_counter()
    server.kill()
    return serving - killed, running - serving, running - killed


# --- the report -----------------------------------------------------------------------------


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--operations", type=int, default=10_000, help="finished operations")
    parser.add_argument("--events", type=int, default=1_000_000, help="events in total (about)")
    parser.add_argument("--live", type=int, default=4, help="suspended and mid-run operations")
    parser.add_argument("--rounds", type=int, default=1, help="start-up rounds (median)")
    parser.add_argument("--keep", type=Path, help="build the log in this directory, keep it")
    args = parser.parse_args()
    console = Console()
    directory = args.keep or Path(tempfile.mkdtemp(prefix="bench-recovery-"))
    directory.mkdir(parents=True, exist_ok=True)
    try:
        run(console, directory, args)
    finally:
        if args.keep is None:
            shutil.rmtree(directory, ignore_errors=True)


def run(console: Console, directory: Path, args: argparse.Namespace) -> None:
    per_operation = max(10, math.ceil(args.events / max(1, args.operations)))
    with console.status("recording real runs"):
        recorded = asyncio.run(record(directory, per_operation))
    db = directory / "large.db"
    small = directory / "small.db"
    for path in directory.glob("*.db*"):
        if path.name.startswith(("large.db", "small.db")):
            path.unlink()
    with console.status(f"writing {args.operations} operations"):
        events, suspended, took = asyncio.run(
            write_log(db, recorded, args.operations, args.events, args.live)
        )
        finished_names = write_log.finished_names  # type: ignore[attr-defined]
        _, small_suspended, _ = asyncio.run(write_log(small, recorded, 0, 0, args.live))
    size = sum(p.stat().st_size for p in directory.glob("large.db*"))
    log = Table(title="the log")
    for column in ("operations", "events", "events/op", "live", "size", "written in"):
        log.add_column(column, justify="right")
    log.add_row(
        f"{args.operations:,}",
        f"{events:,}",
        "/".join(str(len(f)) for f in recorded.finished),
        f"{args.live} ({len(suspended)} suspended)",
        f"{size / 1e6:.0f} MB",
        f"{took:.1f} s ({events / took:,.0f} ev/s)",
    )
    console.print(log)

    summarized = directory / "summarized.db"
    for suffix in ("", "-wal", "-shm"):
        if Path(f"{db}{suffix}").exists():
            shutil.copyfile(f"{db}{suffix}", f"{summarized}{suffix}")
    with console.status("adding the at-rest summaries"):
        asyncio.run(add_summaries(summarized, recorded, finished_names))

    max_operations = args.operations + args.live + 10
    med = statistics.median
    table = Table(title=f"start-up on {events:,} events (seconds, median of {args.rounds})")
    for column in (
        "log",
        "raw scan",
        "raw scan + decode",
        "executive open",
        "rebuild",
        "open+rebuild",
        "executive / raw",
        "then first list",
        "verify chain",
    ):
        table.add_column(column, justify="right")
    for label, source in (("no summaries", db), ("with at-rest summaries", summarized)):
        scans, decodes, opens, rebuilds, lists, verifies = [], [], [], [], [], []
        with console.status(f"start-up, {label}"):
            for _ in range(args.rounds):
                copy = directory / "copy.db"
                for suffix in ("", "-wal", "-shm"):
                    if Path(f"{source}{suffix}").exists():
                        shutil.copyfile(f"{source}{suffix}", f"{copy}{suffix}")
                scan, n = raw_scan(copy, decode=False)
                decode, _ = raw_scan(copy, decode=True)
                verifies.append(asyncio.run(verify_seconds(copy)))  # before it gains summaries
                opened, rebuilt, listed, count = asyncio.run(executive_start(copy, max_operations))
                assert count == args.operations + args.live, (n, count)
                scans.append(scan)
                decodes.append(decode)
                opens.append(opened)
                rebuilds.append(rebuilt)
                lists.append(listed)
                for path in directory.glob("copy.db*"):
                    path.unlink()
        total = med(opens) + med(rebuilds)
        table.add_row(
            label,
            f"{med(scans):.2f}",
            f"{med(decodes):.2f}",
            f"{med(opens):.2f}",
            f"{med(rebuilds):.2f}",
            f"{total:.2f}",
            f"{total / med(decodes):.2f}x",
            f"{med(lists):.2f}",
            f"{med(verifies):.2f}",
        )
    console.print(table)
    console.print(
        "goal: <= 2x the raw scan + decode without summaries, far below with them; "
        "`then first list`: the first ListOperations after start-up (without summaries it "
        "folds the finished operations and records their summaries); "
        "`executive serve` also verifies the chain at start-up (--no-verify skips)"
    )

    crash = Table(title="SIGKILL → a resumed operation RUNNING again (seconds)")
    for column in ("log", "kill → serving", "ResumeOperation → RUNNING", "kill → RUNNING"):
        crash.add_column(column, justify="right")
    with console.status("kill → RUNNING"):
        for label, path, name in (
            (f"{events:,} events, with summaries", summarized, suspended[0]),
            (f"{args.live} live operations only", small, small_suspended[0]),
        ):
            to_serving, to_running, total_time = kill_to_running(path, name, max_operations)
            crash.add_row(label, f"{to_serving:.2f}", f"{to_running:.3f}", f"{total_time:.2f}")
    console.print(crash)


if __name__ == "__main__":
    main()
