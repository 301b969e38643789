"""`executive migrate`: a log copied from SQLite to PostgreSQL and back, verified by its chain."""

from __future__ import annotations

import json
import os
import re
import sqlite3
import subprocess
import sys
from pathlib import Path

from tests import pg

ROOT = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "COLUMNS": "250"}  # a head on one line


def executive(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "executive.cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
        env=ENV,
    )


def _export(db: Path | str, cwd: Path) -> list[dict[str, object]]:
    done = executive("log", "export", "--db", str(db), cwd=cwd)
    assert done.returncode == 0, done.stderr
    return [json.loads(line) for line in done.stdout.splitlines()]


def _head(db: Path | str, cwd: Path) -> str:
    done = executive("verify", "--db", str(db), cwd=cwd)
    assert done.returncode == 0, done.stdout + done.stderr
    found = re.search(r"head (\d+:[0-9a-f]{64})", done.stdout)
    assert found, done.stdout
    return found.group(1)


def test_a_log_goes_to_postgres_and_back_unchanged(tmp_path: Path) -> None:
    original = tmp_path / "original.db"
    hello = str(ROOT / "examples" / "hello.textproto")
    for _ in range(2):
        run = executive("run", hello, "--db", str(original), cwd=tmp_path)
        assert run.returncode == 0, run.stdout + run.stderr
    events, head = _export(original, tmp_path), _head(original, tmp_path)
    with pg.temporary_database() as url:
        there = executive("migrate", "--from", str(original), "--to", url, cwd=tmp_path)
        assert there.returncode == 0, there.stdout + there.stderr
        assert f"copied {len(events)} events" in there.stdout and head in there.stdout
        assert _export(url, tmp_path) == events and _head(url, tmp_path) == head
        # The copy is a working log: the executive carries on with it.
        run = executive("run", hello, "--db", url, cwd=tmp_path)
        assert run.returncode == 0, run.stdout + run.stderr
        grown = _export(url, tmp_path)
        assert grown[: len(events)] == events and len(grown) > len(events)
        # A log that is not empty is not copied into.
        again = executive("migrate", "--from", str(original), "--to", url, cwd=tmp_path)
        assert again.returncode == 1 and "not empty" in again.stderr
        assert _export(url, tmp_path) == grown

        back = tmp_path / "back.db"
        home = executive("migrate", "--from", url, "--to", str(back), cwd=tmp_path)
        assert home.returncode == 0, home.stdout + home.stderr
        assert _export(back, tmp_path) == grown
        assert _head(back, tmp_path) == _head(url, tmp_path)


def test_a_tampered_log_is_copied_but_reported_bad(tmp_path: Path) -> None:
    original = tmp_path / "original.db"
    run = executive(
        "run", str(ROOT / "examples" / "hello.textproto"), "--db", str(original), cwd=tmp_path
    )
    assert run.returncode == 0, run.stdout + run.stderr
    with sqlite3.connect(original) as connection:
        (data,) = connection.execute("SELECT data FROM events WHERE seq = 3").fetchone()
        connection.execute("UPDATE events SET data = ? WHERE seq = 3", (b"\0" + data,))
    with pg.temporary_database() as url:
        done = executive("migrate", "--from", str(original), "--to", url, cwd=tmp_path)
        assert done.returncode == 1 and "BAD" in done.stderr and "event 3" in done.stderr
    missing = executive(
        "migrate", "--from", str(tmp_path / "absent.db"), "--to", "x.db", cwd=tmp_path
    )
    assert missing.returncode == 1 and "no event log" in missing.stderr
