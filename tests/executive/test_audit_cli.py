"""The audit commands as a person runs them: subprocesses against a real server and its log."""

from __future__ import annotations

import json
import os
import queue
import re
import sqlite3
import subprocess
import sys
import threading
import time

import pytest
from executive_pb.intrinsic.executive import (
    behavior_tree_pb2,
    executive_service_pb2,
    run_metadata_pb2,
)

from executive import codec
from executive.client import metadata_of, state_of
from executive.codec import to_json_line
from executive.streams import stream_name
from tests.conftest import Cell, tree
from tests.executive.test_audit import RICH_TREE, log_records, node_states

S = run_metadata_pb2.RunMetadata.State
NODE_SUCCEEDED = behavior_tree_pb2.BehaviorTree.Node.SUCCEEDED
ENV = {**os.environ, "COLUMNS": "250"}  # wide enough that no table cell wraps


def executive(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "executive.cli", *args],
        capture_output=True,
        text=True,
        timeout=120,
        env=ENV,
    )


def ok(*args: str) -> str:
    done = executive(*args)
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout


def line_of(text: str, word: str) -> str:
    found = [line for line in text.splitlines() if word in line]
    assert len(found) == 1, f"{word!r} in {found}"
    return found[0]


def run_as_alice(cell: Cell) -> str:
    op = cell.client.create(tree(RICH_TREE))
    cell.client.stub.StartOperation(
        executive_service_pb2.StartOperationRequest(name=op.name),
        metadata=[("x-operator", "alice")],
    )
    cell.client.wait_stopped(op.name)
    return op.name


@pytest.mark.both_backends
def test_runs_log_show_replay_and_export_read_the_log(cell: Cell) -> None:
    name = run_as_alice(cell)
    server = ("--server", cell.embedded.address)
    db = ("--db", str(cell.db))
    records = log_records(cell.db, stream_name(name))

    runs = ok("runs", *server)
    row = line_of(runs, name)
    assert "SUCCEEDED" in row and "alice" in row
    assert ok("runs", *db) == runs  # the file and the server tell the same story
    assert name not in ok("runs", "--state", "FAILED", *server)

    shown = ok("log", "show", name, *server)
    assert ok("log", "show", name, *db) == shown
    assert "x-operator=alice" in line_of(shown, "StartOperation")
    assert "accepted" in line_of(shown, "StartOperation")
    failed = [x for x in shown.splitlines() if "node RUNNING → FAILED" in x]
    assert [("doomed #" in x, "retry #" in x, "boom" in x) for x in failed] == [
        (True, False, True),
        (True, False, True),
        (False, True, True),  # two tries, then retry
    ]
    assert "SUCCEEDED" in line_of(shown, "operation RUNNING → SUCCEEDED")
    assert len(re.findall(r"call executive\.wait", shown)) == 2  # the loop ran twice

    # Right after the first log task finished: it SUCCEEDED, the rest had not run yet.
    first_done = next(
        r.seq
        for r in records
        if r.type == "NodeStateChanged" and codec.decode(r).to_state == NODE_SUCCEEDED
    )
    then = ok("replay", name, "--at", str(first_done), *server)
    assert f"after seq {first_done}: RUNNING" in then
    assert "SUCCEEDED" in line_of(then, "first") and "ACCEPTED" in line_of(then, "rescue")
    assert "ACCEPTED" in line_of(then, "doomed")
    end = ok("replay", name, *db)
    assert "SUCCEEDED" in line_of(end, "rescue") and "FAILED" in line_of(end, "doomed")
    assert "iterations 2" in line_of(end, "loop")
    assert re.search(r"PROCESS_TREE\W+b\W+'b'", end)  # the blackboard table

    lines = [json.loads(line) for line in ok("export", name, *server).splitlines()]
    assert lines == [to_json_line(r) for r in records]
    document = json.loads(ok("export", name, "--format", "json", *db))
    assert document["operation"] == name and document["events"] == lines


@pytest.mark.both_backends
def test_fork_then_resume_from_the_command_line(cell: Cell) -> None:
    name = run_as_alice(cell)
    end = node_states(metadata_of(cell.client.get(name)))
    cell.client.delete(name)
    records = log_records(cell.db, stream_name(name))
    middle = [r.seq for r in records if r.type == "SkillCallStarted"]
    out = ok("fork", name, "--at", str(middle[1]), "--server", cell.embedded.address)
    fork = out.split(":")[0].strip()
    assert f"SUSPENDED, forked from {name} at seq {middle[1]}" in out
    assert f"executive ops resume {fork}" in out
    ok("ops", "resume", fork, "--server", cell.embedded.address)
    done = cell.client.wait_stopped(fork)
    assert state_of(done) == S.SUCCEEDED and node_states(metadata_of(done)) == end
    assert "fork of " + name in line_of(ok("runs", "--server", cell.embedded.address), fork)


def test_bad_input_exits_non_zero_and_says_what_is_wrong(cell: Cell) -> None:
    name = run_as_alice(cell)
    server = ("--server", cell.embedded.address)
    unknown = executive("replay", "nope", *server)
    assert unknown.returncode == 2 and "NOT_FOUND" in unknown.stderr and "'nope'" in unknown.stderr
    far = executive("replay", name, "--at", "99999", "--db", str(cell.db))
    assert far.returncode == 2 and "OUT_OF_RANGE" in far.stderr and "99999" in far.stderr
    finished = executive("fork", name, "--at", "0", *server)
    assert finished.returncode == 2 and "SUCCEEDED" in finished.stderr
    missing = executive("log", "show", "nope", "--db", str(cell.db))
    assert missing.returncode == 2 and "NOT_FOUND" in missing.stderr and "'nope'" in missing.stderr
    assert name in missing.stderr  # the candidates
    no_file = executive("runs", "--db", str(cell.db.with_name("absent.db")))
    assert no_file.returncode == 1 and "no event log" in no_file.stderr
    assert not cell.db.with_name("absent.db").exists()


def test_verify_names_the_first_bad_seq(cell: Cell) -> None:
    run_as_alice(cell)
    good = ok("verify", "--db", str(cell.db))
    found = re.search(r"(\d+) events verified; head (\d+):([0-9a-f]{64})", good)
    assert found, good
    count, seq, digest = found.groups()
    assert int(count) == int(seq) == len(log_records(cell.db))
    assert "ok" in ok("verify", "--db", str(cell.db), "--expect-head", f"{seq}:{digest}")
    assert "ok" in ok("verify", "--server", cell.embedded.address, "--expect-head", digest)

    # A copy of the log with one payload changed: verify names that event.
    tampered = cell.db.with_name("tampered.db")
    with sqlite3.connect(cell.db) as src, sqlite3.connect(tampered) as dst:
        src.backup(dst)
    with sqlite3.connect(tampered) as conn:
        (data,) = conn.execute("SELECT data FROM events WHERE seq = 7").fetchone()
        conn.execute("UPDATE events SET data = ? WHERE seq = 7", (b"\0" + data,))
    bad = executive("verify", "--db", str(tampered))
    assert bad.returncode == 1 and "BAD at seq 7" in bad.stderr and "changed" in bad.stderr
    # A copy cut short: only the remembered head shows it.
    with sqlite3.connect(tampered) as conn:
        conn.execute("UPDATE events SET data = ? WHERE seq = 7", (data,))
        conn.execute(f"DELETE FROM events WHERE seq > {int(seq) - 2}")
    assert executive("verify", "--db", str(tampered)).returncode == 0
    cut = executive("verify", "--db", str(tampered), "--expect-head", f"{seq}:{digest}")
    assert cut.returncode == 1 and f"BAD at seq {int(seq) - 1}" in cut.stderr


@pytest.mark.both_backends
def test_log_tail_follows_new_events_as_they_commit(cell: Cell) -> None:
    op = cell.client.create(tree(RICH_TREE))
    tail = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "executive.cli",
            "log",
            "tail",
            "-f",
            "-n",
            "1",
            "--server",
            cell.embedded.address,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=ENV,
    )
    lines: queue.Queue[str] = queue.Queue()
    reader = threading.Thread(target=lambda: [lines.put(x) for x in tail.stdout], daemon=True)  # type: ignore[union-attr]
    reader.start()
    try:
        first = lines.get(timeout=30)
        assert "ACCEPTED" in first  # the last event before following: the creation
        cell.client.start(op.name)
        seen = [first]
        deadline = time.monotonic() + 30
        while not any("operation RUNNING → SUCCEEDED" in x for x in seen):
            seen.append(lines.get(timeout=max(deadline - time.monotonic(), 0.1)))
        seqs = [int(x.split()[0]) for x in seen]
        assert seqs == list(range(seqs[0], seqs[0] + len(seqs)))  # every event, once, in order
        # The terminal transition is the run's last event; only the executive's summary of the
        # finished run (stream executive-at-rest) may follow it.
        after = log_records(cell.db)[seqs[-1] :]
        assert {r.stream for r in after} <= {"executive-at-rest"}
    finally:
        tail.terminate()
        tail.wait(timeout=10)
        tail.stdout.close()  # type: ignore[union-attr]
        tail.stderr.close()  # type: ignore[union-attr]


def test_log_tail_follows_across_a_server_restart_without_gaps_or_repeats(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import socket

    from executive.client import ExecutiveClient
    from executive.runtime import EmbeddedExecutive, ServeConfig

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        address = f"127.0.0.1:{s.getsockname()[1]}"
    config = ServeConfig(db=tmp_path / "e.db", listen=address)
    server = EmbeddedExecutive(config).start()
    tail = subprocess.Popen(
        [sys.executable, "-m", "executive.cli", "log", "tail", "-f", "--server", address],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=ENV,
    )
    lines: queue.Queue[str] = queue.Queue()
    threading.Thread(target=lambda: [lines.put(x) for x in tail.stdout], daemon=True).start()  # type: ignore[union-attr]

    def until(text: str) -> list[str]:
        seen = []
        while not seen or text not in seen[-1]:
            seen.append(lines.get(timeout=30))
        return seen

    try:
        with ExecutiveClient(address) as client:
            first = client.create(tree(RICH_TREE)).name
            seen = until("ACCEPTED")
        server.stop()  # the tail loses its server ...
        server = EmbeddedExecutive(config).start()  # ... and finds it again on the same log
        with ExecutiveClient(address) as client:
            client.delete(first)
            client.create(tree(RICH_TREE))
            seen += until("ACCEPTED")
        seqs = [int(x.split()[0]) for x in seen]
        assert seqs == list(range(1, len(log_records(config.db)) + 1))
    finally:
        server.stop()
        tail.terminate()
        tail.wait(timeout=10)
        stderr = tail.stderr.read()  # type: ignore[union-attr]
        tail.stdout.close()  # type: ignore[union-attr]
        tail.stderr.close()  # type: ignore[union-attr]
    assert "reconnecting" in stderr
