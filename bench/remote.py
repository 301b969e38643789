"""Remote-call overhead: a no-op skill in a skill server vs the built-in no-op, same run.

    python -m bench.remote [--calls 300]

`executive skill-server --skill bench.remote:RemoteNoop` runs in a process of its own; an
executive (embedded, fresh log, no simulator) serves it with `skill_servers`. One tree loops
`--calls` times over a sequence of the remote no-op and the local `executive.noop`, so both
share the same run, log and load. Each call's time is read from the log: from its
SkillCallStarted (the call decided, committed, then StartExecute) to its SkillCallFinished (the
result recorded), by the events' own timestamps. The local node is the baseline.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import behavior_tree_pb2
from google.protobuf import text_format
from google.protobuf.message import Message
from rich.console import Console
from rich.table import Table

from executive.client import ExecutiveClient, metadata_of
from executive.history import read_operation_events
from executive.runtime import EmbeddedExecutive, ServeConfig
from skills import Skill, SkillContext

REPO = Path(__file__).resolve().parents[1]


class RemoteNoop(Skill):
    id = "bench.remote_noop"
    description = "Does nothing, in a skill server."

    async def execute(self, parameters: Message | None, context: SkillContext) -> None:
        return None


def _tree(calls: int) -> behavior_tree_pb2.BehaviorTree:
    body = (
        "sequence { "
        f'children {{ task {{ call_behavior {{ skill_id: "{RemoteNoop.id}" }} }} }} '
        'children { task { call_behavior { skill_id: "executive.noop" } } } }'
    )
    return text_format.Parse(
        f'name: "bench_remote" root {{ loop {{ max_times: {calls} do {{ {body} }} }} }}',
        behavior_tree_pb2.BehaviorTree(),
    )


def _durations(events: list[Message]) -> dict[str, list[float]]:
    """Seconds from SkillCallStarted to SkillCallFinished, per skill id."""
    started = {e.call_id: e for e in events if isinstance(e, ev.SkillCallStarted)}
    out: dict[str, list[float]] = {}
    for e in events:
        if isinstance(e, ev.SkillCallFinished):
            assert e.outcome == ev.SkillCallFinished.OUTCOME_SUCCEEDED, e
            begin = started[e.call_id]
            spent = (e.at.ToNanoseconds() - begin.at.ToNanoseconds()) / 1e9
            out.setdefault(begin.skill_id, []).append(spent)
    return out


def _pct(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))] * 1000


def _skill_server() -> tuple[subprocess.Popen[str], str]:
    proc = subprocess.Popen(
        [sys.executable, "-m", "executive.cli", "skill-server", "--skill",
         "bench.remote:RemoteNoop", "--listen", "127.0.0.1:0"],
        cwd=REPO, stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    assert proc.stdout is not None
    line = proc.stdout.readline()
    match = re.search(r" on (\S+)$", line.strip())
    if match is None:
        raise RuntimeError(f"skill server did not start: {line!r}")
    return proc, match.group(1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--calls", type=int, default=300, help="loop iterations (default 300)")
    args = parser.parse_args()
    server, address = _skill_server()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            db = Path(tmp) / "remote.db"
            config = ServeConfig(db=db, listen="127.0.0.1:0", sim=False, skill_servers=(address,))
            with (
                EmbeddedExecutive(config) as executive,
                ExecutiveClient(executive.address) as client,
            ):
                op = client.create(_tree(args.calls))
                client.start(op.name)
                op = client.wait_stopped(op.name, timeout=600)
                md = metadata_of(op)
                assert md.operation_state == md.SUCCEEDED, md
            durations = _durations(read_operation_events(db, op.name))
    finally:
        server.terminate()
        server.wait(timeout=20)
    remote, local = durations[RemoteNoop.id], durations["executive.noop"]
    table = Table(title="skill call, SkillCallStarted to SkillCallFinished (ms)")
    for col in ("node", "n", "p50", "p99", "p50 / local p50"):
        table.add_column(col, justify="right")
    base = _pct(local, 0.5)
    for label, values in (
        ("remote no-op (skill server)", remote),
        ("local executive.noop (baseline)", local),
    ):
        table.add_row(
            label,
            str(len(values)),
            f"{_pct(values, 0.5):.2f}",
            f"{_pct(values, 0.99):.2f}",
            f"{_pct(values, 0.5) / base:.1f}x",
        )
    Console().print(table)


if __name__ == "__main__":
    main()
