"""The `executive` command line, as a person runs it (subprocesses, real files)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def executive(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "executive.cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_run_then_export_shows_the_whole_run(tmp_path: Path) -> None:
    db = tmp_path / "cli.db"
    run = executive(
        "run", str(ROOT / "examples" / "hello.textproto"), "--db", str(db), cwd=tmp_path
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert "SUCCEEDED" in run.stdout
    export = executive("log", "export", "--db", str(db), cwd=tmp_path)
    assert export.returncode == 0, export.stderr
    lines = [json.loads(line) for line in export.stdout.splitlines()]
    assert [e["seq"] for e in lines] == list(range(1, len(lines) + 1))
    assert set(lines[0]) == {"seq", "stream", "version", "type", "recorded_at", "data"}
    op_states = [e["data"]["toState"] for e in lines if e["type"] == "OperationStateChanged"]
    assert op_states == ["ACCEPTED", "PREPARING", "RUNNING", "SUCCEEDED"]
    nodes = [e["data"] for e in lines if e["type"] == "NodeStateChanged"]
    assert all({"treeId", "nodeId", "toState"} <= set(n) for n in nodes)
    assert nodes[-1]["toState"] == "SUCCEEDED"
    # A second run on the same log replaces the finished operation and appends.
    again = executive(
        "run", str(ROOT / "examples" / "hello.textproto"), "--db", str(db), cwd=tmp_path
    )
    assert again.returncode == 0, again.stdout + again.stderr
    events = [
        json.loads(line)
        for line in executive("log", "export", "--db", str(db), cwd=tmp_path).stdout.splitlines()
    ]
    streams = list(
        dict.fromkeys(e["stream"] for e in events if e["stream"].startswith("operation-"))
    )
    assert len(streams) == 2
    closed = [e["data"] for e in events if e["stream"] == "executive-closed"]
    assert [c["stream"] for c in closed] == [streams[0]]  # start-up skips the deleted one
    first = [e for e in events if e["stream"] == streams[0]]
    assert first[-1]["type"] == "OperationDeleted"  # deleting closes the stream, keeps history
    only_second = executive(
        "log", "export", "--db", str(db), "--stream", streams[1], cwd=tmp_path
    ).stdout.splitlines()
    assert {json.loads(line)["stream"] for line in only_second} == {streams[1]}


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_serve_and_drive_it_with_ops(tmp_path: Path) -> None:
    server, address = _serve(tmp_path)
    try:
        run = executive(
            "run", str(ROOT / "examples" / "hello.textproto"), "--server", address, cwd=tmp_path
        )
        assert run.returncode == 0 and "SUCCEEDED" in run.stdout, run.stdout + run.stderr
        listed = executive("ops", "list", "--server", address, cwd=tmp_path)
        assert "SUCCEEDED" in listed.stdout and "hello" in listed.stdout
        got = executive("ops", "get", "--server", address, cwd=tmp_path).stdout.splitlines()
        assert got[0].endswith(": SUCCEEDED")  # the state first, then the tree with its states
        assert any("greet task SUCCEEDED" in line for line in got)
        assert any("unexpected fail ACCEPTED" in line for line in got)
        raw = executive("ops", "get", "--format", "textproto", "--server", address, cwd=tmp_path)
        assert "operation_state: SUCCEEDED" in raw.stdout
        as_json = executive("ops", "get", "--format", "json", "--server", address, cwd=tmp_path)
        assert json.loads(as_json.stdout)["operationState"] == "SUCCEEDED"
        reset = executive("ops", "reset", "--server", address, cwd=tmp_path)
        assert "ACCEPTED" in reset.stdout
        bad = executive("ops", "resume", "--server", address, cwd=tmp_path)
        assert bad.returncode == 2 and "FAILED_PRECONDITION" in bad.stderr
        executive("ops", "delete", "--server", address, cwd=tmp_path)
        assert "ACCEPTED" not in executive("ops", "list", "--server", address, cwd=tmp_path).stdout
    finally:
        _stop(server)  # SIGTERM stops it gracefully, exit code 0


STEPPED_TREE = """
name: "stepped"
root { name: "s" sequence {
  children { name: "a" task { call_behavior { skill_id: "executive.noop" } } }
  children { name: "inner" sequence {
    children { name: "b1" task { call_behavior { skill_id: "executive.noop" } } }
    children { name: "b2" task { call_behavior { skill_id: "executive.noop" } } } } }
  children { name: "c" task { call_behavior { skill_id: "executive.noop" } } }
  children { name: "d" task { call_behavior { skill_id: "executive.fail" parameters {
    [type.googleapis.com/google.protobuf.StringValue] { value: "d ran" } } } } } } }
"""

STUBBORN_TREE = """
name: "stuck"
root { name: "stuck" task { call_behavior { skill_id: "executive.test.stubborn" parameters {
  [type.googleapis.com/google.protobuf.Duration] { seconds: 3600 } } } } }
"""


def _serve(tmp_path: Path, *extra: str) -> tuple[subprocess.Popen[str], str]:
    address = f"127.0.0.1:{_free_port()}"
    server = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "executive.cli",
            "serve",
            "--db",
            str(tmp_path / "s.db"),
            "--listen",
            address,
            *extra,
        ],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        text=True,
    )
    assert "serving on" in server.stdout.readline()  # type: ignore[union-attr]
    return server, address


def _stop(server: subprocess.Popen[str]) -> None:
    server.terminate()
    assert server.wait(timeout=20) == 0
    server.stdout.close()  # type: ignore[union-attr]


def test_step_wise_breakpoints_and_disabled_nodes_from_the_cli(tmp_path: Path) -> None:
    (tmp_path / "stepped.textproto").write_text(STEPPED_TREE)
    server, address = _serve(tmp_path)
    try:

        def cli(*args: str) -> subprocess.CompletedProcess[str]:
            out = executive(*args, "--server", address, cwd=tmp_path)
            assert out.returncode == 0, out.stdout + out.stderr
            return out

        # Not on a terminal, a step-wise run stops at the first suspension and says where.
        run = cli("run", "stepped.textproto", "--step-wise")
        assert "SUSPENDED at a" in run.stdout, run.stdout
        assert "SUSPENDED at inner" in cli("ops", "next").stdout
        cli("nodes", "disable", "d")
        assert "DISABLED" in cli("nodes", "ls").stdout
        cli("breakpoints", "add", "c", "--after")
        assert "AFTER" in cli("breakpoints", "ls").stdout
        assert "SUSPENDED at c" in cli("ops", "step").stdout
        cli("breakpoints", "rm", "c")
        assert "AFTER" not in cli("breakpoints", "ls").stdout
        assert "SUCCEEDED" in cli("ops", "continue").stdout  # d was disabled: skipped
        cli("ops", "reset")
        cli("nodes", "enable", "d")
        cli("breakpoints", "add", "b2")
        assert "BEFORE" in cli("breakpoints", "ls").stdout
        cli("breakpoints", "rm", "all")
        assert "BEFORE" not in cli("breakpoints", "ls").stdout
        missing = executive("nodes", "disable", "zz", "--server", address, cwd=tmp_path)
        assert missing.returncode != 0 and "no node named 'zz'" in missing.stderr
        bad = executive("ops", "step", "--server", address, cwd=tmp_path)
        assert bad.returncode == 2 and "FAILED_PRECONDITION" in bad.stderr
    finally:
        _stop(server)


def test_abandon_a_stuck_skill_from_the_cli(tmp_path: Path) -> None:
    from executive.client import ExecutiveClient, read_tree

    (tmp_path / "stuck.textproto").write_text(STUBBORN_TREE)
    server, address = _serve(tmp_path, "--test-skills")
    try:
        with ExecutiveClient(address) as client:
            op = client.create(read_tree(tmp_path / "stuck.textproto"))
            client.start(op.name)
        early = executive("ops", "abandon", "--server", address, cwd=tmp_path)
        assert early.returncode == 2 and "FAILED_PRECONDITION" in early.stderr
        assert "CANCELING" in executive("ops", "cancel", "--server", address, cwd=tmp_path).stdout
        abandon = executive("ops", "abandon", "--server", address, cwd=tmp_path)
        assert abandon.returncode == 0 and "FAILED" in abandon.stdout, abandon.stderr
    finally:
        _stop(server)


def test_serve_refuses_a_corrupt_log_naming_it(tmp_path: Path) -> None:
    bad = tmp_path / "bad.db"
    bad.write_bytes(bytes(range(256)) * 64)  # not an SQLite file
    out = executive("serve", "--db", str(bad), "--listen", "127.0.0.1:0", cwd=tmp_path)
    assert out.returncode == 3
    assert "cannot open the event log" in out.stderr and "bad.db" in out.stderr
    assert "Traceback" not in out.stderr


def test_serve_keeps_a_head_file_and_refuses_a_log_cut_off_before_it(tmp_path: Path) -> None:
    import sqlite3

    head = tmp_path / "head.json"
    server, address = _serve(tmp_path, "--head-file", str(head))
    try:
        run = executive(
            "run", str(ROOT / "examples" / "hello.textproto"), "--server", address, cwd=tmp_path
        )
        assert run.returncode == 0, run.stderr
    finally:
        _stop(server)
    written = json.loads(head.read_text())
    with sqlite3.connect(tmp_path / "s.db") as raw:
        last = raw.execute("SELECT max(seq) FROM events").fetchone()[0]
        assert written["seq"] == last
        raw.execute("DELETE FROM events WHERE seq = ?", (last,))  # cut off the tail
    out = executive(
        "serve",
        "--db",
        str(tmp_path / "s.db"),
        "--listen",
        "127.0.0.1:0",
        "--head-file",
        str(head),
        cwd=tmp_path,
    )
    assert out.returncode == 3 and "s.db" in out.stderr, out.stderr
