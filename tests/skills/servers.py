"""`executive skill-server` in a process of its own, for tests."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

from tests.skills.remote_skills import CANCEL_FILE, COUNT_FILE

ROOT = Path(__file__).resolve().parents[2]
COUNTING = "tests.skills.remote_skills:CountingSkill"
UNCANCELLABLE = "tests.skills.remote_skills:UncancellableSkill"


class SkillServerProcess:
    """A skill server subprocess; its calls are counted in `count_file`."""

    def __init__(self, reference: str, directory: Path, listen: str = "127.0.0.1:0") -> None:
        self.reference = reference
        self.directory = directory
        self.count_file = directory / "count.txt"
        self.cancel_file = directory / "cancel.txt"
        self.count_file.touch()
        self.cancel_file.touch()
        self.process = self._spawn(listen)

    def _spawn(self, listen: str) -> subprocess.Popen[str]:
        env = dict(
            os.environ,
            PYTHONPATH=str(ROOT),
            **{COUNT_FILE: str(self.count_file), CANCEL_FILE: str(self.cancel_file)},
        )
        process = subprocess.Popen(
            [sys.executable, "-m", "executive.cli", "skill-server", "--skill", self.reference,
             "--listen", listen],
            cwd=self.directory, env=env, stdout=subprocess.PIPE, text=True,
        )  # fmt: skip
        line = process.stdout.readline()  # type: ignore[union-attr]
        assert " serving " in line, f"skill server did not start: {line!r}"
        self.address = line.rsplit(" on ", 1)[1].strip()
        return process

    def calls(self) -> list[str]:
        """One line per call the skill ran: `<call name> <tag>`."""
        return self.count_file.read_text().splitlines()

    def cancelled(self) -> list[str]:
        return self.cancel_file.read_text().splitlines()

    def kill(self) -> None:
        self.process.send_signal(signal.SIGKILL)
        self.process.wait(timeout=20)
        self.process.stdout.close()  # type: ignore[union-attr]

    def restart(self) -> None:
        """A new process on the same address (it knows none of the old operations)."""
        self.process = self._spawn(self.address)

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.terminate()
            self.process.wait(timeout=20)
            self.process.stdout.close()  # type: ignore[union-attr]
