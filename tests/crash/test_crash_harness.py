"""Crash tests: `executive serve` as a subprocess, SIGKILLed at seeded random moments.

After every kill the log alone must show that (a) every command acknowledged over gRPC is in
it, (b) every operation's recorded states are a walk of the lifecycle, and (d) no node that
had finished ran again; the restarted executive must show (c) every interrupted operation
SUSPENDED, saying why, and running to SUCCEEDED when resumed, with (e) the blackboard of an
uninterrupted run of the same tree.

CRASH_KILLS (default 30) and CRASH_SEED (default fixed) scale and vary the random test.
"""

from __future__ import annotations

import asyncio
import os
import random
import shutil
import sqlite3
import threading
import time
from collections import Counter
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import closing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import run_metadata_pb2
from google.protobuf.message import Message

from eventstore import NO_STREAM
from executive import codec
from executive.client import ExecutiveClient, metadata_of, state_of
from migrations import open_sqlite
from tests.conftest import log, task, tree
from tests.crash import oracle
from tests.crash.driver import Driver, Killed, blackboard_of
from tests.crash.harness import Log, Server
from tests.crash.oracle import INTERRUPTED, Ack
from tests.crash.trees import ALL_TEXTS, build
from tests.crash.wal import FRAME_HEADER, backfilled, read_wal
from tests.executive.test_audit_cli import ok
from tests.trees import loop, root, seq

S = run_metadata_pb2.RunMetadata.State
RunMetadata = run_metadata_pb2.RunMetadata

KILLS = int(os.environ.get("CRASH_KILLS", "30"))
SEED = int(os.environ.get("CRASH_SEED", "20240611"))
DONE_TIMEOUT = 30.0


# --- fixtures and checks --------------------------------------------------------------------


@dataclass(frozen=True)
class Reference:
    """Uninterrupted runs of every tree: their blackboards, and the log they left."""

    blackboards: dict[str, dict[str, Any]]
    db: Path  # stopped gracefully: no WAL left
    log: Log
    names: dict[str, str]  # tree -> operation


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Reference:
    db = tmp_path_factory.mktemp("reference") / "reference.db"
    out: dict[str, dict[str, Any]] = {}
    with Server(db, max_operations=len(ALL_TEXTS)) as server:
        server.start()
        with ExecutiveClient(server.address) as client:
            names = {t: client.create(build(t)).name for t in ALL_TEXTS}
            for name in names.values():
                client.start(name)
            for t, name in names.items():
                op = client.wait_stopped(name, timeout=DONE_TIMEOUT)
                assert state_of(op) == S.SUCCEEDED, (t, op)
                out[t] = blackboard_of(client.channel, name)
        server.stop()
    # The references say how each tree ran; were they empty the comparisons would be idle.
    assert out["loop"]["seen"] == [0, 1, 2, 3, 4, 5]
    assert out["retry"]["tries"] == [0, 1, 2]
    assert out["long"]["count"] == 25
    return Reference(out, db, Log.read(db), names)


@pytest.fixture(scope="module")
def references(reference: Reference) -> dict[str, dict[str, Any]]:
    return reference.blackboards


@pytest.fixture
def server(tmp_path: Path) -> Iterator[Server]:
    s = Server(tmp_path / "executive.db", max_operations=20)
    yield s
    s.kill()


def log_problems(db: Path, acks: list[Ack]) -> tuple[Log, list[str]]:
    """(a), (b) and (d) on the log as it is now."""
    the_log = Log.read(db)
    ops = the_log.operations()
    problems = oracle.missing_acks(acks, ops)
    for name, events in ops.items():
        problems += oracle.stream_problems(name, events)
    return the_log, problems


def notices(md: RunMetadata) -> list[str]:
    """Every title in RunMetadata.diagnostics (the notice may sit in its context)."""
    titles = [md.diagnostics.title]
    titles += [c.title for c in md.diagnostics.context]
    return titles


def restart_problems(before: Log, client: ExecutiveClient) -> list[str]:
    """(c): the restarted executive shows what the log before it says it must."""
    problems = []
    ops = before.operations()
    expected = {
        name: oracle.expected_after_restart(events)
        for name, events in ops.items()
        if not oracle.is_deleted(events) and oracle.final_state(events) != S.UNSPECIFIED
    }
    shown = {op.name: metadata_of(op) for op in client.list()}
    if set(shown) != set(expected):
        problems.append(f"operations {sorted(shown)} after restart, log has {sorted(expected)}")
    for name, state in expected.items():
        md = shown.get(name)
        if md is None:
            continue
        if md.operation_state != state:
            was = S.Name(oracle.final_state(ops[name]))
            problems.append(
                f"{name}: {S.Name(md.operation_state)} after restart; it was {was}, "
                f"expected {S.Name(state)}"
            )
        if oracle.final_state(ops[name]) in INTERRUPTED:
            text = " | ".join(notices(md))
            was = S.Name(oracle.final_state(ops[name]))
            if "restart" not in text or was not in text:
                problems.append(f"{name}: diagnostics do not say it was interrupted: {text!r}")
            for key in oracle.calls_in_flight(ops[name]).values():
                named = {
                    (
                        c.related_to.behavior_tree_node.tree_id,
                        c.related_to.behavior_tree_node.node_id,
                    )
                    for c in md.diagnostics.context
                }
                if key not in named and f"{key[0]}:{key[1]}" not in text:
                    problems.append(f"{name}: diagnostics do not name interrupted node {key}")
    return problems


def interrupted(the_log: Log) -> set[str]:
    return {
        name
        for name, events in the_log.operations().items()
        if not oracle.is_deleted(events) and oracle.final_state(events) in INTERRUPTED
    }


def wait_done(client: ExecutiveClient, name: str) -> Any:
    return client.wait_for(name, lambda o: o.done, timeout=DONE_TIMEOUT)


def test_the_checks_catch_what_they_look_for(reference: Reference) -> None:
    """The log checks pass on an uninterrupted run and fail on the faults they are for."""
    name = reference.names["retry"]
    events = reference.log.operations()[name]
    assert not oracle.stream_problems(name, events)
    assert not oracle.missing_acks([Ack(name, "StartOperation", True)], {name: events})
    # The retry re-runs its child after a NodeChildrenReset; without it that is a re-run.
    resets = [i for i, e in enumerate(events) if isinstance(e, ev.NodeChildrenReset)]
    assert resets
    without = events[: resets[0]] + events[resets[0] + 1 :]
    assert any("after one finished" in p for p in oracle.reruns(without))
    # A node that succeeded starting its skill call again.
    started = next(e for e in events if isinstance(e, ev.SkillCallStarted))
    assert any("after it SUCCEEDED" in p for p in oracle.reruns([*events, started]))
    # A finished call finishing again.
    finished = next(e for e in events if isinstance(e, ev.SkillCallFinished))
    assert any("finished twice" in p for p in oracle.reruns([*events, finished]))
    # SUCCEEDED -> RUNNING is no edge of the lifecycle.
    running = ev.OperationStateChanged(from_state=S.SUCCEEDED, to_state=S.RUNNING)
    assert oracle.illegal_step([*events, running]) is not None
    # Two acknowledged starts need two in the log.
    acks = [Ack(name, "StartOperation", True)] * 2
    assert oracle.missing_acks(acks, {name: events})


# --- the random test ------------------------------------------------------------------------


@dataclass
class ChaosSummary:
    kills: int = 0
    rounds: int = 0
    acks: int = 0
    events: int = 0
    operations: int = 0
    interrupted: int = 0  # operations a kill caught PREPARING, RUNNING or SUSPENDING
    calls_cut: int = 0  # skill calls in flight at a kill
    recovered_ok: int = 0  # interrupted operations later resumed to SUCCEEDED
    seconds: Counter[str] = field(default_factory=Counter)


def chaos(
    workdir: Path, seed: int, kills: int, references: dict[str, dict[str, Any]]
) -> ChaosSummary:
    """One executive on one log, killed `kills` times at random moments while a seeded
    random client drives it; every check after every kill; then everything run to its end."""
    rng = random.Random(seed)
    db = workdir / "executive.db"
    server = Server(db, max_operations=6)
    driver = Driver(rng, references, max_operations=6)
    context = f"(seed {seed}, db {db})"
    summary = ChaosSummary(kills=kills)
    ever_interrupted: set[str] = set()
    before: Log | None = None
    clock = time.monotonic()

    def lap(phase: str) -> None:
        nonlocal clock
        now = time.monotonic()
        summary.seconds[phase] += now - clock
        clock = now

    try:
        for kill in range(kills + 1):
            driver.connect(server.start())
            lap("start-up")
            with ExecutiveClient(server.address) as client:
                if before is not None:
                    problems = restart_problems(before, client)
                    assert not problems, f"after kill {kill} {context}: {problems}"
            lap("checks")
            if kill == kills:
                break
            # Now and then right after start-up (a second restart in a row), else mid-run.
            delay = 0.0 if rng.random() < 0.1 else rng.uniform(0.05, 0.5)

            def kill_it() -> None:
                driver.killed.set()  # first: errors after this are the kill's
                server.signal_kill()

            timer = threading.Timer(delay, kill_it)
            timer.start()
            summary.rounds += driver.run_until_killed()
            timer.join()
            server.kill()
            lap("driving")
            before, problems = log_problems(db, driver.acks)
            problems += driver.problems
            assert not problems, f"after kill {kill + 1} {context}: {problems}"
            cut = interrupted(before)
            ever_interrupted |= cut
            summary.calls_cut += sum(
                len(oracle.calls_in_flight(before.operations()[n])) for n in cut
            )
            lap("checks")

        # No more kills: everything runs to its end.
        driver.drain()
        server.stop()
        lap("driving")
        final, problems = log_problems(db, driver.acks)
        problems += driver.problems
        assert not problems, f"at the end {context}: {problems}"
        for name, events in final.operations().items():
            end = oracle.walk(events)[-1]
            canceled = oracle.commands(events)[("CancelOperation", True)] > 0
            if end == S.SUCCEEDED:
                assert name in driver.verified, name  # its blackboard was compared
            else:
                assert end == S.CANCELED and canceled, (name, S.Name(end), context)
    finally:
        driver.close()
        server.kill()
    summary.acks = len(driver.acks)
    summary.events = len(final.events)
    summary.operations = len(final.operations())
    summary.interrupted = len(ever_interrupted)
    summary.recovered_ok = len(ever_interrupted & driver.verified)
    return summary


@pytest.mark.timeout(max(120, 8 * KILLS))  # ~1.5 s a kill; CRASH_KILLS=200 takes minutes
def test_random_kills_lose_no_acknowledged_command_and_rerun_no_finished_node(
    tmp_path: Path, references: dict[str, dict[str, Any]]
) -> None:
    # Two executives side by side (start-up is mostly imports: one per core), the kills
    # shared between them; stream i uses seed CRASH_SEED + i.
    shares = [(KILLS + 1) // 2, KILLS // 2]
    with ThreadPoolExecutor(2) as pool:
        futures = []
        for i, kills in enumerate(shares):
            (tmp_path / f"stream-{i}").mkdir()
            futures.append(
                pool.submit(chaos, tmp_path / f"stream-{i}", SEED + i, kills, references)
            )
        summaries = [f.result() for f in futures]
    total = ChaosSummary()
    for s in summaries:
        for f in ("kills", "rounds", "acks", "events", "operations", "interrupted"):
            setattr(total, f, getattr(total, f) + getattr(s, f))
        total.calls_cut += s.calls_cut
        total.recovered_ok += s.recovered_ok
        total.seconds.update(s.seconds)
    print(
        f"\n{total.kills} kills (CRASH_SEED={SEED}), {total.rounds} rounds, {total.acks} "
        f"acknowledged commands, {total.events} events, {total.operations} operations, "
        f"{total.interrupted} interrupted ({total.calls_cut} skill calls cut), "
        f"{total.recovered_ok} of them resumed to SUCCEEDED; seconds over both: "
        + ", ".join(f"{k} {v:.1f}" for k, v in total.seconds.items())
    )
    # The kills did land mid-run, and recovered runs did finish: the checks had work.
    assert total.kills == KILLS
    assert total.interrupted >= KILLS // 3
    assert total.calls_cut > 0 and total.recovered_ok >= KILLS // 4


# --- kills at chosen moments ----------------------------------------------------------------


def finish(
    client: ExecutiveClient, names: dict[str, str], references: dict[str, dict[str, Any]]
) -> None:
    """Start or resume each operation (name -> tree) and check it ends as if uninterrupted."""
    for name in names:
        state = state_of(client.get(name))
        if state == S.ACCEPTED:
            client.start(name)
        elif state == S.SUSPENDED:
            client.resume(name)
    for name, template in names.items():
        op = wait_done(client, name)
        assert state_of(op) == S.SUCCEEDED, (name, template, op)
        assert blackboard_of(client.channel, name) == references[template], (name, template)


def stream(db: Path, name: str) -> list[Message]:
    return Log.read(db).operations()[name]


def test_kill_while_suspended_changes_nothing(
    server: Server, references: dict[str, dict[str, Any]]
) -> None:
    driver = Driver(random.Random(SEED), references, max_operations=1)
    driver.connect(server.start())
    name = driver.create("loop")
    driver.start(name)
    time.sleep(0.05)
    assert driver.suspend(name)
    with ExecutiveClient(server.address) as client:
        client.wait_for(name, lambda o: state_of(o) == S.SUSPENDED, timeout=DONE_TIMEOUT)
    server.kill()
    before, problems = log_problems(server.db, driver.acks)
    assert not problems
    assert oracle.final_state(before.operations()[name]) == S.SUSPENDED
    assert not oracle.calls_in_flight(before.operations()[name])

    with ExecutiveClient(server.start()) as client:
        assert not restart_problems(before, client)
        # At rest: start-up writes nothing, and the notice still names the SuspendOperation.
        assert len(stream(server.db, name)) == len(before.operations()[name])
        md = metadata_of(client.get(name))
        assert any("SuspendOperation" in t for t in notices(md)), notices(md)
        assert not any("restart" in t for t in notices(md)), notices(md)
        finish(client, {name: "loop"}, references)
    driver.close()
    _, problems = log_problems(server.db, driver.acks)
    assert not problems


STUBBORN = task(
    "executive.test.stubborn",
    name="stubborn",
    params="[type.googleapis.com/google.protobuf.Duration] { seconds: 30 }",
)


def test_kill_while_canceling_ends_canceled_without_running_the_skill_again(
    tmp_path: Path,
) -> None:
    # The stubborn skill ignores cancel requests, so the operation stays CANCELING.
    server = Server(tmp_path / "x.db", args=["--test-skills"])
    try:
        with ExecutiveClient(server.start()) as client:
            name = client.create(tree(root(seq(log("before", into="b"), STUBBORN)))).name
            client.start(name)
            deadline = time.monotonic() + DONE_TIMEOUT
            while not any(
                isinstance(e, ev.SkillCallStarted) and e.skill_id == "executive.test.stubborn"
                for e in stream(server.db, name)
            ):
                assert time.monotonic() < deadline
                time.sleep(0.01)
            client.cancel(name)
            assert state_of(client.get(name)) == S.CANCELING
        server.kill()
        before = Log.read(server.db)
        events = before.operations()[name]
        assert oracle.final_state(events) == S.CANCELING
        assert oracle.commands(events)[("CancelOperation", True)] == 1
        assert len(oracle.calls_in_flight(events)) == 1

        for _ in range(2):  # and a second restart finds it at rest
            with ExecutiveClient(server.start()) as client:
                assert not restart_problems(before, client)
                assert blackboard_of(client.channel, name) == {"b": "before"}
            server.kill()
            after = stream(server.db, name)
            assert not oracle.stream_problems(name, after)
            assert not oracle.calls_in_flight(after)
            starts = [e for e in after if isinstance(e, ev.SkillCallStarted)]
            assert [s.skill_id for s in starts] == ["executive.log", "executive.test.stubborn"]
            before = Log.read(server.db)
    finally:
        server.kill()


def test_kill_right_after_start_is_acknowledged(
    server: Server, references: dict[str, dict[str, Any]]
) -> None:
    # (The log right after PREPARING, which no acknowledged command can leave, is among the
    # commit boundaries of the test below.)
    driver = Driver(random.Random(SEED), references, max_operations=1)
    driver.connect(server.start())
    name = driver.create("retry")
    assert driver.start(name)
    server.kill()  # the moment the answer is in
    driver.close()
    before, problems = log_problems(server.db, driver.acks)
    assert not problems  # (a): StartOperation is in the log
    assert oracle.final_state(before.operations()[name]) in INTERRUPTED
    with ExecutiveClient(server.start()) as client:
        assert not restart_problems(before, client)
        finish(client, {name: "retry"}, references)
    server.kill()
    _, problems = log_problems(server.db, driver.acks)
    assert not problems, problems


def _renamed(events: list[Message], name: str) -> list[Message]:
    """A copy of an operation's events as those of operation `name`."""
    out = []
    for event in events:
        copy = type(event)()
        copy.CopyFrom(event)
        if isinstance(copy, ev.OperationCreated):
            copy.name = name
        elif isinstance(copy, ev.CommandRecorded) and copy.operation_name:
            copy.operation_name = name
        out.append(copy)
    return out


async def _write(db: Path, streams: dict[str, list[Message]]) -> None:
    async with await open_sqlite(db) as store:
        await asyncio.gather(
            *(store.append(s, codec.encode_all(e), NO_STREAM) for s, e in streams.items())
        )


def test_every_commit_boundary_of_a_run_recovers_to_the_same_result(
    tmp_path: Path, reference: Reference
) -> None:
    """What a kill at each commit of an uninterrupted run leaves (SQLite commits atomically,
    so a kill leaves the log as it was after some commit), all recovered in one start-up."""
    streams: dict[str, list[Message]] = {}
    templates: dict[str, str] = {}
    for template in ("sequence", "retry", "parallel", "nested"):
        events = reference.log.operations()[reference.names[template]]
        for end in reference.log.commit_ends(f"operation-{reference.names[template]}"):
            name = f"{template}-cut-{end:03d}"
            streams[f"operation-{name}"] = _renamed(events[:end], name)
            templates[name] = template
    db = tmp_path / "cuts.db"
    asyncio.run(_write(db, streams))
    before = Log.read(db)
    finals = [oracle.final_state(e) for e in before.operations().values()]
    # Every kind of moment is among them, PREPARING (right after StartOperation) included.
    assert {S.ACCEPTED, S.PREPARING, S.RUNNING, S.SUCCEEDED} <= set(finals)

    server = Server(db, max_operations=len(streams))
    try:
        with ExecutiveClient(server.start()) as client:
            assert not restart_problems(before, client)
            finish(client, templates, reference.blackboards)
        server.stop()
    finally:
        server.kill()
    after = Log.read(db)
    for name, events in after.operations().items():
        assert not oracle.stream_problems(name, events)
    print(f"\n{len(streams)} commit boundaries recovered")


def test_two_restarts_in_a_row(server: Server, references: dict[str, dict[str, Any]]) -> None:
    driver = Driver(random.Random(SEED), references, max_operations=3)
    driver.connect(server.start())
    names = {driver.create(t): t for t in ("loop", "nested", "long")}
    for name in names:
        driver.start(name)
    time.sleep(0.1)
    server.kill()
    first, problems = log_problems(server.db, driver.acks)
    assert not problems
    assert interrupted(first) == set(names)
    with ExecutiveClient(server.start()) as client:
        assert not restart_problems(first, client)
    server.kill()  # again, before any command
    second, problems = log_problems(server.db, driver.acks)
    assert not problems
    with ExecutiveClient(server.start()) as client:
        assert not restart_problems(second, client)
        # The second start-up found them at rest and wrote nothing.
        for name in names:
            assert len(stream(server.db, name)) == len(second.operations()[name])
        finish(client, names, references)
    driver.close()
    _, problems = log_problems(server.db, driver.acks)
    assert not problems


def kill_once_the_log_grows(server: Server, head: int, timeout: float = 30.0) -> None:
    """SIGKILL the spawned server as soon as the log has an event after seq `head`."""
    deadline = time.monotonic() + timeout
    while True:
        with closing(sqlite3.connect(f"file:{server.db}?mode=ro", uri=True)) as conn:
            (last,) = conn.execute("SELECT coalesce(max(seq), 0) FROM events").fetchone()
        if last > head:
            server.kill()
            return
        assert server.proc is not None and server.proc.poll() is None, server.stderr()
        assert time.monotonic() < deadline, "start-up wrote nothing"
        time.sleep(0.001)


def test_many_operations_recover_at_once_also_when_killed_during_start_up(
    server: Server, references: dict[str, dict[str, Any]]
) -> None:
    rng = random.Random(SEED)
    driver = Driver(rng, references, max_operations=20)
    driver.connect(server.start())
    names = [driver.create("long") for _ in range(20)]
    for name in names:
        driver.start(name)
    server.kill()
    driver.close()
    latest, problems = log_problems(server.db, driver.acks)
    assert not problems
    assert interrupted(latest) == set(names)
    # Kills while it starts: each as soon as start-up has written something, i.e. in the
    # middle of recovering the twenty (one commit each), until none is left.
    recovered_at_kill = []
    while interrupted(latest) and len(recovered_at_kill) < 2:
        head = latest.events[-1].seq
        server.spawn()
        kill_once_the_log_grows(server, head)
        latest, problems = log_problems(server.db, driver.acks)
        assert not problems
        recovered_at_kill.append(20 - len(interrupted(latest)))
        assert len(latest.events) > head  # each kill let start-up recover at least one more
    print(f"\nrecovered when killed during start-up: {recovered_at_kill}")
    with ExecutiveClient(server.start()) as client:
        assert not restart_problems(latest, client)
        finish(client, dict.fromkeys(names, "long"), references)
    _, problems = log_problems(server.db, driver.acks)
    assert not problems


# --- torn tails and corrupt files -----------------------------------------------------------

BURST = root(loop(task("executive.noop"), max_times=400, counter=""))


@dataclass
class Burst:
    db: Path  # the killed server's files, untouched since the kill
    acks: list[Ack]


def burst_and_kill(tmp_path: Path, seed: int) -> Burst:
    """Four clients create and start runs of many tiny commits; SIGKILL in the middle."""
    rng = random.Random(seed)
    db = tmp_path / "burst" / "burst.db"
    db.parent.mkdir(parents=True)
    server = Server(db, max_operations=500)
    killed = threading.Event()
    drivers = [Driver(random.Random(rng.random()), {}, 500, killed=killed) for _ in range(4)]
    address = server.start()
    for d in drivers:
        d.connect(address)
    burst = tree(BURST)
    errors: list[BaseException] = []

    def hammer(d: Driver) -> None:
        try:
            while not killed.is_set():
                d.start(d.create(burst))
        except Killed:
            pass
        except BaseException as exc:  # an error before the kill: the test fails with it
            errors.append(exc)

    threads = [threading.Thread(target=hammer, args=(d,)) for d in drivers]
    for t in threads:
        t.start()
    time.sleep(rng.uniform(0.4, 0.9))
    killed.set()
    server.signal_kill()
    for t in threads:
        t.join()
    server.kill()
    for d in drivers:
        d.close()
    assert not errors, errors
    # A copy as the kill left it, before anything opens it.
    snapshot = tmp_path / "snapshot"
    snapshot.mkdir()
    for f in db.parent.glob("burst.db*"):
        shutil.copy2(f, snapshot / f.name)
    return Burst(snapshot / "burst.db", [a for d in drivers for a in d.acks])


def copy_db(db: Path, into: Path, *, wal: bytes | None = None) -> Path:
    """The database file and its WAL (or `wal` instead) in `into`; no -shm, so SQLite
    rebuilds its index from the WAL as after a reboot."""
    into.mkdir()
    shutil.copy2(db, into / db.name)
    wal_path = db.with_name(db.name + "-wal")
    if wal is not None:
        (into / wal_path.name).write_bytes(wal)
    elif wal_path.exists():
        shutil.copy2(wal_path, into / wal_path.name)
    return into / db.name


def gap_free(the_log: Log) -> list[str]:
    problems = []
    if [e.seq for e in the_log.events] != list(range(1, len(the_log.events) + 1)):
        problems.append("seq is not 1..n")
    versions: dict[str, list[int]] = {}
    for e in the_log.events:
        versions.setdefault(e.stream, []).append(e.version)
    problems += [
        f"{s}: versions {v[:5]}..." for s, v in versions.items() if v != list(range(1, len(v) + 1))
    ]
    return problems


def test_kill_during_a_burst_of_commits_leaves_a_committed_prefix(tmp_path: Path) -> None:
    burst = burst_and_kill(tmp_path, SEED)
    wal = read_wal(burst.db.with_name("burst.db-wal"))
    db = copy_db(burst.db, tmp_path / "check")
    with closing(sqlite3.connect(db)) as conn:
        assert conn.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
    the_log, problems = log_problems(db, burst.acks)
    problems += gap_free(the_log)
    assert not problems, problems
    assert len(burst.acks) > 20 and len(the_log.events) > 1000  # it was a burst
    print(
        f"\nburst: {len(burst.acks)} acknowledged commands, {len(the_log.events)} events; "
        f"WAL {wal.frames if wal else 0} frames, {wal.torn_frames if wal else 0} after the "
        "last commit"
    )
    server = Server(db, max_operations=500)
    try:
        with ExecutiveClient(server.start()) as client:
            assert not restart_problems(the_log, client)
    finally:
        server.kill()


def test_a_torn_wal_tail_opens_at_the_last_whole_commit(tmp_path: Path) -> None:
    # Only frames no checkpoint has copied yet can be torn (a kill stops checkpoints too).
    # Should the kill land right after a checkpoint, there is no such commit: burst again.
    for attempt in range(3):
        burst = burst_and_kill(tmp_path / f"attempt-{attempt}", SEED + 1 + attempt)
        wal_path = burst.db.with_name("burst.db-wal")
        wal = read_wal(wal_path)
        if wal is not None and len(wal.commits) >= 2:
            last, previous = wal.commits[-1], wal.commits[-2]
            if backfilled(burst.db.with_name("burst.db-shm")) <= previous:
                break
    else:
        pytest.fail("three bursts in a row ended right after a checkpoint")
    raw = wal_path.read_bytes()
    # Tear the last commit: keep its first frame whole if it has more, else half of it.
    first = wal.frame_offset(previous + 1)
    cut = first + FRAME_HEADER + wal.page_size
    if last == previous + 1:
        cut = first + (FRAME_HEADER + wal.page_size) // 2
    whole = Log.read(copy_db(burst.db, tmp_path / "whole"))
    torn_db = copy_db(burst.db, tmp_path / "torn", wal=raw[:cut])
    torn = Log.read(torn_db)
    # Exactly the last commit is gone; what is left is the log as it was before it.
    n = len(torn.events)
    assert 0 < n < len(whole.events)
    assert torn.events == whole.events[:n]
    assert {e.recorded_at for e in whole.events[n:]} == {whole.events[-1].recorded_at}
    assert not gap_free(torn)
    for name, events in torn.operations().items():
        assert not oracle.stream_problems(name, events)
    server = Server(torn_db, max_operations=500)
    try:
        with ExecutiveClient(server.start()) as client:
            assert not restart_problems(torn, client)
    finally:
        server.kill()


class NotRefused(AssertionError):
    """The executive did not refuse a corrupt log as it should (what the xfails expect)."""


def _consolidated_copy(db: Path, into: Path) -> bytearray:
    """The bytes of `db` with everything of its WAL checkpointed into them."""
    copy = copy_db(db, into)
    with closing(sqlite3.connect(copy)) as conn:
        conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    wal = copy.with_name(copy.name + "-wal")
    assert not wal.exists() or wal.stat().st_size == 0
    return bytearray(copy.read_bytes())


@pytest.mark.parametrize("damage", ["garbage", "page", "undecodable", "payload"])
def test_a_corrupt_database_file_is_refused_with_a_message_naming_it(
    tmp_path: Path, reference: Reference, damage: str
) -> None:
    db = tmp_path / "executive.db"
    rng = random.Random(SEED)
    if damage == "garbage":
        db.write_bytes(rng.randbytes(64 * 1024))  # not a database at all
    else:
        raw = _consolidated_copy(reference.db, tmp_path / "source")
        if damage == "page":  # the middle page of the file overwritten with noise
            page_size = int.from_bytes(raw[16:18], "big")
            start = (len(raw) // page_size // 2) * page_size
            raw[start : start + page_size] = rng.randbytes(page_size)
        elif damage == "undecodable":  # a tree's name (a string field) made invalid UTF-8
            assert raw.count(b"sequence") >= 1  # the tree in OperationCreated (and its request)
            raw = bytearray(raw.replace(b"sequence", b"\xff" * 8))
        else:  # one letter of a blackboard value: still valid protobuf, a different value
            assert raw.count(b"oneone-twothree") == 1
            raw = bytearray(raw.replace(b"oneone-twothree", b"oneone-twothreX"))
        db.write_bytes(bytes(raw))
    server = Server(db)
    try:
        began = time.monotonic()
        server.spawn()
        address = server.serving(timeout=15)
        took = time.monotonic() - began
    finally:
        server.kill()
    output = "".join(server.output) + server.stderr()
    if address is not None:
        raise NotRefused(f"it serves the corrupt log on {address}")
    if server.returncode == 0 or took > 10:
        raise NotRefused(f"exit code {server.returncode} after {took:.1f} s")
    if str(db) not in output and str(db.resolve()) not in output:
        raise NotRefused(f"the message does not name {db}: {output[-2000:]}")
    if "Traceback (most recent call last)" in output:
        raise NotRefused(f"a traceback, not a message: {output[-2000:]}")


def test_every_rerun_after_a_kill_is_a_recorded_decision_and_runs_once(tmp_path: Path) -> None:
    """SIGKILL while a call runs, restart, resume, again: the log records exactly one
    SkillCallRetried per interrupted call, and the skill ran exactly that many times more."""
    counted = tmp_path / "invocations.txt"
    counter = task(
        "executive.test.count",
        name="c",
        params=f'[type.googleapis.com/google.protobuf.StringValue] {{ value: "{counted}" }}',
    )
    server = Server(tmp_path / "x.db", args=["--test-skills"])
    rng = random.Random(SEED)

    def lines() -> list[tuple[str, int]]:
        text = counted.read_text() if counted.exists() else ""
        return [(c, int(a)) for c, a in (line.split() for line in text.splitlines())]

    def running_call() -> bool:
        """A call the log shows in flight has begun to run (its line is written)."""
        events = stream(server.db, name) if server.db.exists() else []
        return bool(set(oracle.calls_in_flight(events)) & {c for c, _ in lines()})

    try:
        with ExecutiveClient(server.start()) as client:
            name = client.create(tree(root(loop(seq(counter), max_times=5)))).name
            client.start(name)
            for _ in range(3):
                deadline = time.monotonic() + DONE_TIMEOUT
                while not running_call():
                    assert time.monotonic() < deadline
                    time.sleep(0.01)
                time.sleep(rng.uniform(0.0, 0.3))  # somewhere inside the skill's 0.5 s
                server.kill()
                client.close()
                client = ExecutiveClient(server.start())
                client.wait_for(name, lambda o: state_of(o) == S.SUSPENDED, timeout=DONE_TIMEOUT)
                client.resume(name)
            done = wait_done(client, name)
            assert state_of(done) == S.SUCCEEDED, done
            client.close()
    finally:
        server.kill()
    events = stream(server.db, name)
    assert not oracle.stream_problems(name, events)
    interrupted = [
        c.call_id for e in events if isinstance(e, ev.OperationRecovered) for c in e.interrupted
    ]
    retried = [e for e in events if isinstance(e, ev.SkillCallRetried)]
    assert len(interrupted) == 3  # one call in flight at each kill
    assert [r.call_id for r in retried] == interrupted
    starts = [e for e in events if isinstance(e, ev.SkillCallStarted)]
    assert len(starts) == 5
    # Every invocation is one the log decided: a start (attempt 1) or a retry (attempt n).
    decided = [(s.call_id, 1) for s in starts] + [(r.call_id, r.attempt) for r in retried]
    assert sorted(lines()) == sorted(decided)
    # The audit tools show each attempt.
    shown = ok("log", "show", name, "--db", str(server.db))
    assert shown.count("run again (attempt") == 3, shown
    exported = ok("log", "export", "--db", str(server.db), "--stream", f"operation-{name}")
    assert exported.count('"SkillCallRetried"') == 3
