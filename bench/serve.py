"""`executive serve` as a child process, for the benchmarks that measure it over gRPC."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


class ServeProcess:
    """`executive serve --db DB` on a free port; start it, then terminate or kill it."""

    def __init__(self, db: Path, max_operations: int, extra: tuple[str, ...] = ()) -> None:
        self.db = db
        self.max_operations = max_operations
        self.extra = extra  # more `serve` options
        self.proc: subprocess.Popen[str] | None = None

    def start(self) -> tuple[str, float]:
        """Spawn it; (address, seconds until it serves)."""
        began = time.perf_counter()
        self.proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "executive.cli",
                "serve",
                "--db",
                str(self.db),
                "--listen",
                "127.0.0.1:0",  # a free port each time: a restart never waits for the old one
                "--max-operations",
                str(self.max_operations),
                *self.extra,
            ],
            cwd=REPO,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
        )
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            if match := re.search(r"serving on (\S+)", line):
                return match.group(1), time.perf_counter() - began
        raise RuntimeError(f"executive serve exited ({self.proc.wait()}) before serving")

    def kill(self) -> float:
        """SIGKILL; the moment it was sent (perf_counter)."""
        assert self.proc is not None
        moment = time.perf_counter()
        os.kill(self.proc.pid, signal.SIGKILL)
        self._reap()
        return moment

    def terminate(self) -> None:
        """SIGTERM, and wait for it to shut down."""
        if self.proc is not None:
            self.proc.terminate()
            self._reap()

    def _reap(self) -> None:
        assert self.proc is not None
        self.proc.wait(timeout=30)
        assert self.proc.stdout is not None
        self.proc.stdout.close()
        self.proc = None
