"""Failover: two executives on one PostgreSQL log, one serving and one standby.

The owner is SIGKILLed mid-run: the standby takes the log's lease once it expires, recovers
the run as crash recovery does (suspended: nothing moves until an operator resumes it), and
the run completes there; the log stays a legal walk. An owner paused with SIGSTOP past its
lease wakes to find its appends refused, and stops.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

from executive_pb.intrinsic.executive import run_metadata_pb2

from executive.client import ExecutiveClient, metadata_of, state_of
from tests import pg
from tests.conftest import tree, wait
from tests.crash import oracle
from tests.crash.harness import Log, Server

S = run_metadata_pb2.RunMetadata.State
TTL = 2.0
SLOW = f"root {{ sequence {{ {' '.join(f'children {wait(0.4)}' for _ in range(10))} }} }}"


def _servers(url: str, tmp_path: Path) -> tuple[Server, Server]:
    args = ["--lease-ttl", str(TTL), "--no-sim"]
    return tuple(  # type: ignore[return-value]
        Server(url, args=args, workdir=(tmp_path / name)) for name in ("first", "second")
    )


def _running_op(address: str) -> str:
    with ExecutiveClient(address) as client:
        name = client.create(tree(SLOW)).name
        client.start(name)
        client.wait_for(name, lambda op: metadata_of(op).operation_state == S.RUNNING)
    time.sleep(1.0)  # two or three of its ten waits done: truly mid-run
    return name


def _legal(url: str) -> Log:
    log = Log.read(url)
    for name, events in log.operations().items():
        assert oracle.stream_problems(name, events) == [], name
    return log


def _finish_on(address: str, name: str) -> None:
    with ExecutiveClient(address) as client:
        assert state_of(client.get(name)) == S.SUSPENDED  # recovered, and nothing moves
        client.resume(name)
        assert state_of(client.wait_stopped(name)) == S.SUCCEEDED


def test_the_standby_takes_over_a_killed_owner_within_the_lease_and_recovers(
    tmp_path: Path,
) -> None:
    for name in ("first", "second"):
        (tmp_path / name).mkdir()
    with pg.temporary_database() as url:
        first, second = _servers(url, tmp_path)
        with first, second:
            address = first.start(60)
            second.spawn()
            assert "standby" in second.wait_for_line("standby", 60)
            name = _running_op(address)
            killed = time.monotonic()
            first.kill()
            taken = second.serving(TTL + 30)
            took = time.monotonic() - killed
            assert taken is not None, second.stderr()
            assert took < TTL + 2, f"the standby served {took:.1f} s after the kill"
            _finish_on(taken, name)
            assert second.stop() == 0
        log = _legal(url)
        recovered = [e for e in log.operations()[name] if type(e).__name__ == "OperationRecovered"]
        assert len(recovered) == 1


def test_a_paused_owner_wakes_fenced_appends_nothing_and_stops(tmp_path: Path) -> None:
    for name in ("first", "second"):
        (tmp_path / name).mkdir()
    with pg.temporary_database() as url:
        first, second = _servers(url, tmp_path)
        with first, second:
            address = first.start(60)
            second.spawn()
            second.wait_for_line("standby", 60)
            name = _running_op(address)
            assert first.proc is not None
            os.kill(first.proc.pid, signal.SIGSTOP)
            try:
                taken = second.serving(TTL + 30)
                assert taken is not None, second.stderr()
                head = len(Log.read(url).events)
            finally:
                os.kill(first.proc.pid, signal.SIGCONT)
            # Awake, its run wants to go on: every append is refused, and it stops.
            assert first.proc.wait(30) == 4, first.stderr()
            assert "lost the log's lease" in first.stderr()
            assert len(Log.read(url).events) == head  # nothing written after the takeover
            _finish_on(taken, name)
            assert second.stop() == 0
        _legal(url)
