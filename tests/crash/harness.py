"""A real `executive serve` subprocess to SIGKILL, and its log read behind its back.

The log is read with plain sqlite3 (or asyncpg, for a log in PostgreSQL) and decoded from the
events' type names, not through the executive or the event store, so the checks do not share
the code they check.
"""

from __future__ import annotations

import os
import queue
import re
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from collections.abc import Sequence
from contextlib import closing
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

from executive_pb.executive.v1 import audit_pb2, events_pb2
from google.protobuf import message_factory
from google.protobuf.message import Message

from tests import pg

REPO = Path(__file__).resolve().parents[2]
SERVING = re.compile(r"serving on (\S+)")


class ServerError(AssertionError):
    pass


class Server:
    """`python -m executive.cli serve` on a db, restartable; every run's stderr is kept."""

    def __init__(
        self,
        db: Path | str,
        *,
        max_operations: int = 1,
        args: Sequence[str] = (),
        workdir: Path | None = None,
    ) -> None:
        self.db = db
        self.max_operations = max_operations
        self.args = list(args)
        if workdir is None:
            assert isinstance(db, Path), "a server on a PostgreSQL log needs a workdir"
            workdir = db.parent
        self.workdir = workdir
        self.runs = 0
        self.proc: subprocess.Popen[bytes] | None = None
        self.address = ""
        self.returncode: int | None = None
        self.output: list[str] = []  # stdout lines of the current run, up to "serving on"
        self._stderr: IO[bytes] | None = None
        self._lines: queue.Queue[str | None] = queue.Queue()
        self._reader: threading.Thread | None = None

    @property
    def command(self) -> list[str]:
        return [
            sys.executable,
            "-m",
            "executive.cli",
            "serve",
            "--db",
            str(self.db),
            # Port 0: each run gets a free port, so a restart never waits for the old one.
            "--listen",
            "127.0.0.1:0",
            "--max-operations",
            str(self.max_operations),
            *self.args,
        ]

    @property
    def stderr_path(self) -> Path:
        return self.workdir / f"server-{self.runs}.stderr"

    def spawn(self) -> None:
        """Start the process without waiting for it to serve."""
        assert self.proc is None, "already running"
        self.runs += 1
        self._stderr = open(self.stderr_path, "wb")  # noqa: SIM115 (closed in _reap)
        self.proc = subprocess.Popen(
            self.command,
            cwd=REPO,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=self._stderr,
            start_new_session=True,  # signals to the test's process group stay there
        )
        self._lines = queue.Queue()
        self.output = []
        self.returncode = None
        self._reader = threading.Thread(
            target=self._read_stdout, args=(self.proc.stdout, self._lines), daemon=True
        )
        self._reader.start()

    @staticmethod
    def _read_stdout(stream: IO[bytes], lines: queue.Queue[str | None]) -> None:
        for raw in stream:
            lines.put(raw.decode(errors="replace"))
        lines.put(None)

    def start(self, timeout: float = 30.0) -> str:
        """Start the process and wait for its "serving on" line; the address it serves on."""
        self.spawn()
        address = self.serving(timeout)
        if address is None:
            raise ServerError(
                f"the server exited ({self.returncode}) before serving: {self.stderr()}"
            )
        return address

    def serving(self, timeout: float) -> str | None:
        """Wait for the spawned process to serve (its address) or to exit (None, and
        `returncode` is set)."""
        deadline = time.monotonic() + timeout
        while True:
            try:
                line = self._lines.get(timeout=max(deadline - time.monotonic(), 0.01))
            except queue.Empty:
                self.kill()
                raise ServerError(
                    f"no 'serving on' line after {timeout} s: {self.stderr()}"
                ) from None
            if line is None:
                self.returncode = self._reap()
                return None
            self.output.append(line)
            if match := SERVING.search(line):
                self.address = match.group(1)
                return self.address

    def wait_for_line(self, text: str, timeout: float) -> str:
        """Wait for a stdout line of the spawned process containing `text` (before it
        serves: a standby says so)."""
        deadline = time.monotonic() + timeout
        while True:
            try:
                line = self._lines.get(timeout=max(deadline - time.monotonic(), 0.01))
            except queue.Empty:
                raise ServerError(f"no {text!r} line after {timeout} s: {self.stderr()}") from None
            if line is None:
                raise ServerError(f"the server exited before {text!r}: {self.stderr()}")
            self.output.append(line)
            if text in line:
                return line

    def signal_kill(self) -> None:
        """Send SIGKILL and return at once (from another thread); `kill()` then reaps."""
        proc = self.proc
        if proc is not None and proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)

    def kill(self) -> None:
        """SIGKILL: no handler runs, nothing is flushed or checkpointed."""
        if self.proc is None:
            return
        # The pid is ours until we reap it, so this cannot hit another process.
        if self.proc.poll() is None:
            os.kill(self.proc.pid, signal.SIGKILL)
        self._reap()

    def stop(self, timeout: float = 20.0) -> int:
        """SIGTERM and wait: a graceful stop (the store closes, the WAL is checkpointed)."""
        assert self.proc is not None
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            raise ServerError(f"the server did not stop on SIGTERM in {timeout} s") from None
        return self._reap()

    def _reap(self) -> int:
        assert self.proc is not None
        rc = self.proc.wait()
        if self._reader is not None:
            self._reader.join(timeout=5)
        assert self.proc.stdout is not None
        self.proc.stdout.close()
        if self._stderr is not None:
            self._stderr.close()
        self.proc = None
        return rc

    def stderr(self, last: int = 4000) -> str:
        return self.stderr_path.read_text(errors="replace")[-last:]

    def __enter__(self) -> Server:
        return self

    def __exit__(self, *exc: object) -> None:
        self.kill()


# --- the log, read behind the executive's back ----------------------------------------------

_CLASSES: dict[str, type[Message]] = {
    name: message_factory.GetMessageClass(desc)
    for module in (events_pb2, audit_pb2)
    for name, desc in module.DESCRIPTOR.message_types_by_name.items()
}


@dataclass(frozen=True)
class LogEvent:
    seq: int
    stream: str
    version: int
    type: str
    data: bytes
    recorded_at: int  # microseconds; the same for every event of one commit

    def message(self) -> Message:
        cls = _CLASSES.get(self.type)
        if cls is None:
            raise AssertionError(f"event {self.seq} has unknown type {self.type!r}")
        return cls.FromString(self.data)


@dataclass
class Log:
    events: list[LogEvent]
    streams: dict[str, list[Message]] = field(default_factory=dict)

    @classmethod
    def read(cls, db: Path | str) -> Log:
        sql = "SELECT seq, stream, version, type, data, recorded_at FROM events ORDER BY seq"
        if isinstance(db, str):  # a PostgreSQL URL: what is committed
            rows = pg.run_blocking(pg.fetch(db, sql))
        else:
            # Read-only: the executive opens the file next, not us; a WAL left by a kill is
            # read as SQLite reads it, up to its last commit.
            with closing(sqlite3.connect(f"file:{db}?mode=ro", uri=True)) as conn:
                rows = conn.execute(sql).fetchall()
        log = cls([LogEvent(*row) for row in rows])
        for event in log.events:
            log.streams.setdefault(event.stream, []).append(event.message())
        return log

    def commit_ends(self, stream: str) -> list[int]:
        """The stream's length after each commit that wrote to it (the writer stamps every
        event of one commit with the same time; one append is one commit)."""
        times = [e.recorded_at for e in self.events if e.stream == stream]
        return [i + 1 for i in range(len(times)) if i + 1 == len(times) or times[i + 1] != times[i]]

    def operations(self) -> dict[str, list[Message]]:
        """Each operation's events, by operation name."""
        return {
            stream.removeprefix("operation-"): events
            for stream, events in self.streams.items()
            if stream.startswith("operation-")
        }
