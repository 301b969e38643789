"""Prometheus metrics (`executive serve --metrics HOST:PORT`), read off what the log records.

The counters follow the events as they are committed (`observe_append` watches the store's
appends, executive.observed), so they agree with the log: a command counted is a
`CommandRecorded` in the log, a skill call timed is a `SkillCallStarted` and its
`SkillCallFinished`. Operations by state are read from the live operations at each scrape, the
log's size from its files.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import run_metadata_pb2
from google.rpc import code_pb2
from prometheus_client import CollectorRegistry, Counter, Histogram, start_http_server
from prometheus_client.core import GaugeMetricFamily
from prometheus_client.registry import Collector

from eventstore import NewEvent

S = run_metadata_pb2.RunMetadata.State
Outcome = ev.SkillCallFinished.Outcome

_BATCH_BUCKETS = (1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 4096)
_SKILL_BUCKETS = (0.001, 0.01, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 300)
_CALLS_REMEMBERED = 10_000  # started calls awaiting their end (bounded against leaks)


def _seconds(stamp: Any) -> float:
    return float(stamp.seconds) + stamp.nanos / 1e9


class ExecutiveMetrics:
    """The executive's metrics, in a registry of their own (one per executive)."""

    def __init__(self) -> None:
        self.registry = CollectorRegistry()
        r = self.registry
        self.commands = Counter(
            "executive_commands",
            "Commands recorded in the log, by RPC and the gRPC code of the answer",
            ["rpc", "code"],
            registry=r,
        )
        self.append_seconds = Histogram(
            "executive_log_append_duration_seconds",
            "Time from an append's request to its durable commit",
            registry=r,
        )
        self.append_events = Histogram(
            "executive_log_append_events",
            "Events per append (the batch one command or step writes)",
            buckets=_BATCH_BUCKETS,
            registry=r,
        )
        self.skill_seconds = Histogram(
            "executive_skill_call_duration_seconds",
            "Skill calls from SkillCallStarted to SkillCallFinished, by skill and outcome",
            ["skill", "outcome"],
            buckets=_SKILL_BUCKETS,
            registry=r,
        )
        self.recoveries = Counter(
            "executive_recoveries",
            "Runs found interrupted at start-up, by the recovery policy applied",
            ["policy"],
            registry=r,
        )
        # (stream, call_id) → (skill, started at); call ids are an operation's own.
        self._started: dict[tuple[str, str], tuple[str, float]] = {}

    def observe_append(self, stream: str, events: Sequence[NewEvent], seconds: float) -> None:
        self.append_seconds.observe(seconds)
        self.append_events.observe(len(events))
        for event in events:
            observe = self._OBSERVERS.get(event.type)
            if observe is not None:
                observe(self, stream, event.data)

    def _command(self, stream: str, data: bytes) -> None:
        record = ev.CommandRecorded.FromString(data)
        self.commands.labels(record.command, code_pb2.Code.Name(record.code)).inc()

    def _call_started(self, stream: str, data: bytes) -> None:
        started = ev.SkillCallStarted.FromString(data)
        if len(self._started) < _CALLS_REMEMBERED:
            self._started[stream, started.call_id] = (started.skill_id, _seconds(started.at))

    def _call_finished(self, stream: str, data: bytes) -> None:
        finished = ev.SkillCallFinished.FromString(data)
        started = self._started.pop((stream, finished.call_id), None)
        if started is None:  # started before this process (a recovered call): no start time
            return
        skill, at = started
        outcome = Outcome.Name(finished.outcome).removeprefix("OUTCOME_").lower()
        self.skill_seconds.labels(skill, outcome).observe(max(0.0, _seconds(finished.at) - at))

    def _recovered(self, stream: str, data: bytes) -> None:
        self.recoveries.labels(ev.OperationRecovered.FromString(data).policy).inc()

    _OBSERVERS: dict[str, Callable[[ExecutiveMetrics, str, bytes], None]] = {
        ev.CommandRecorded.DESCRIPTOR.name: _command,
        ev.SkillCallStarted.DESCRIPTOR.name: _call_started,
        ev.SkillCallFinished.DESCRIPTOR.name: _call_finished,
        ev.OperationRecovered.DESCRIPTOR.name: _recovered,
    }

    def watch(self, states: Callable[[], Iterable[int]], db: Path | None) -> None:
        """Report the operations' states (`states()` at each scrape) and, for a log in a file
        (`db`; None for a database server's), the log's size."""
        self.registry.register(_Live(states, db))

    def serve(self, address: str) -> tuple[Any, int]:
        """Serve /metrics on HOST:PORT (port 0: any); returns the server and its port."""
        host, _, port = address.rpartition(":")
        server, _thread = start_http_server(int(port), host or "127.0.0.1", self.registry)
        return server, int(server.server_port)


class _Live(Collector):
    def __init__(self, states: Callable[[], Iterable[int]], db: Path | None) -> None:
        self._states = states
        self._db = db

    def collect(self) -> Iterable[GaugeMetricFamily]:
        counts = dict.fromkeys(S.values(), 0)
        for state in self._states():
            counts[state] = counts.get(state, 0) + 1
        operations = GaugeMetricFamily(
            "executive_operations", "Operations that exist, by state", labels=["state"]
        )
        for state, count in counts.items():
            operations.add_metric([S.Name(state)], count)
        yield operations
        if self._db is None:
            return
        size = sum(
            path.stat().st_size
            for path in (self._db, self._db.with_name(self._db.name + "-wal"))
            if path.exists()
        )
        yield GaugeMetricFamily(
            "executive_log_size_bytes", "The event log's files (database and WAL)", value=size
        )
