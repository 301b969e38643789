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
    streams = list(dict.fromkeys(e["stream"] for e in events))
    assert len(streams) == 2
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
        ],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert "serving on" in server.stdout.readline()  # type: ignore[union-attr]
        run = executive(
            "run", str(ROOT / "examples" / "hello.textproto"), "--server", address, cwd=tmp_path
        )
        assert run.returncode == 0 and "SUCCEEDED" in run.stdout, run.stdout + run.stderr
        listed = executive("ops", "list", "--server", address, cwd=tmp_path)
        assert "SUCCEEDED" in listed.stdout and "hello" in listed.stdout
        got = executive("ops", "get", "--server", address, cwd=tmp_path)
        assert "operation_state: SUCCEEDED" in got.stdout
        reset = executive("ops", "reset", "--server", address, cwd=tmp_path)
        assert "ACCEPTED" in reset.stdout
        bad = executive("ops", "resume", "--server", address, cwd=tmp_path)
        assert bad.returncode == 2 and "FAILED_PRECONDITION" in bad.stderr
        executive("ops", "delete", "--server", address, cwd=tmp_path)
        assert "ACCEPTED" not in executive("ops", "list", "--server", address, cwd=tmp_path).stdout
    finally:
        server.terminate()
        assert server.wait(timeout=20) == 0  # SIGTERM stops it gracefully
        server.stdout.close()  # type: ignore[union-attr]
