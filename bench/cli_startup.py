"""How long the `executive` command line takes from exec to exit, next to `python -c pass`.

    python -m bench.cli_startup [--runs 15] [--before CHECKOUT]

A server (`executive serve --no-sim`) runs one finished operation of examples/hello.textproto;
each command then runs `--runs` times as a fresh process (`python -m executive.cli ...`), the
commands taking turns so that a busy moment of the machine falls on all of them alike. The
figures are the median wall time and the median CPU time of the process (user + system, from
wait4: what the command costs, whatever else the machine is doing); the baseline is the bare
interpreter measured the same way. `--before` names another checkout (with its own .venv) whose
command line runs the same commands in the same turns, for a before/after. Goal: help and the
commands that only talk to a server start and finish in under 0.3 s.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

from bench.serve import REPO, ServeProcess

GOAL_S = 0.3


def commands(
    address: str, name: str, python: str = sys.executable, *, prefixes: bool = True
) -> dict[str, list[str]]:
    """The commands timed, by label; `prefixes=False` names the operation whole (for a
    checkout whose command line does not take prefixes)."""
    server = ["--server", address]
    short = name[:6] if prefixes else name
    cli = [python, "-m", "executive.cli"]
    return {
        "baseline: python -c pass": [python, "-c", "pass"],
        "executive --help": [*cli, "--help"],
        "executive ops list": [*cli, "ops", "list", *server],
        "executive ops get PREFIX": [*cli, "ops", "get", short, *server],
        "executive nodes ls": [*cli, "nodes", "ls", *server],
        "executive runs --server": [*cli, "runs", *server],
        "executive replay PREFIX --server": [*cli, "replay", short, *server],
        "executive log show PREFIX --server": [*cli, "log", "show", short, *server],
    }


def measure(argv: list[str], cwd: Path = REPO) -> tuple[float, float]:
    """(wall seconds, CPU seconds) of one run of `argv`."""
    began = time.perf_counter()
    child = subprocess.Popen(argv, stdout=subprocess.DEVNULL, cwd=cwd)
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - began
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode != 0:
        raise RuntimeError(f"{argv} exited {child.returncode}")
    return wall, usage.ru_utime + usage.ru_stime


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=15)
    parser.add_argument("--before", type=Path, help="another checkout to compare with")
    args = parser.parse_args()
    from executive.client import ExecutiveClient, read_tree

    with tempfile.TemporaryDirectory() as tmp:
        server = ServeProcess(Path(tmp) / "bench.db", max_operations=1, extra=("--no-sim",))
        address, _ = server.start()
        try:
            with ExecutiveClient(address) as client:
                op = client.create(read_tree(REPO / "examples" / "hello.textproto"))
                client.start(op.name)
                client.wait_stopped(op.name)
            runs = commands(address, op.name)
            before = (
                commands(
                    address,
                    op.name,
                    str(args.before / ".venv" / "bin" / "python"),
                    prefixes=False,
                )
                if args.before
                else {}
            )
            walls: dict[str, list[float]] = {what: [] for what in runs}
            cpus: dict[str, list[float]] = {what: [] for what in runs}
            before_cpus: dict[str, list[float]] = {what: [] for what in before}
            for _ in range(args.runs):
                for what, argv in runs.items():
                    wall, cpu = measure(argv)
                    walls[what].append(wall)
                    cpus[what].append(cpu)
                    if what in before:
                        before_cpus[what].append(measure(before[what], args.before)[1])
        finally:
            server.terminate()
    # On a shared machine the wall median measures the neighbours too: the goal is judged on
    # what the command itself costs (CPU) and on the fastest wall time seen.
    table = Table("command", "wall median s", "wall min s", "CPU median s", "goal")
    if before:
        table.add_column("before: CPU median s")
    table.title = f"{args.runs} runs each, taking turns; load average {os.getloadavg()[0]:.1f}"
    for what in runs:
        cpu = statistics.median(cpus[what])
        fastest = min(walls[what])
        met = cpu < GOAL_S and fastest < GOAL_S
        verdict = "" if what.startswith("baseline") else ("met" if met else "missed")
        row = [what, f"{statistics.median(walls[what]):.3f}", f"{fastest:.3f}", f"{cpu:.3f}"]
        row.append(verdict)
        if before:
            row.append(f"{statistics.median(before_cpus[what]):.3f}")
        table.add_row(*row)
    Console(width=120).print(table)


if __name__ == "__main__":
    main()
