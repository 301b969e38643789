"""Prometheus metrics, scraped over HTTP after real runs, against the log's own counts."""

from __future__ import annotations

import asyncio
import collections
import urllib.request
from pathlib import Path

import grpc
import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import run_metadata_pb2
from google.rpc import code_pb2
from prometheus_client.parser import text_string_to_metric_families

from executive import codec
from executive.client import ExecutiveClient, metadata_of
from executive.runtime import EmbeddedExecutive, ServeConfig
from migrations import open_sqlite
from tests.conftest import NOOP, task, tree, wait

S = run_metadata_pb2.RunMetadata.State
Outcome = ev.SkillCallFinished.Outcome


def scrape(address: str) -> dict[tuple[str, tuple[tuple[str, str], ...]], float]:
    with urllib.request.urlopen(f"http://{address}/metrics", timeout=10) as answer:
        text = answer.read().decode()
    return {
        (sample.name, tuple(sorted(sample.labels.items()))): sample.value
        for family in text_string_to_metric_families(text)
        for sample in family.samples
    }


def log_events(db: Path) -> list[tuple[str, object]]:
    """Every event of the log with its stream."""

    async def read() -> list[tuple[str, object]]:
        async with await open_sqlite(db) as store:
            return [(r.stream, codec.decode(r)) for r in await store.read_all()]

    return asyncio.run(read())


def samples(scraped: dict, name: str) -> dict[tuple[tuple[str, str], ...], float]:  # type: ignore[type-arg]
    return {labels: value for (n, labels), value in scraped.items() if n == name and value}


def config(db: Path) -> ServeConfig:
    return ServeConfig(
        db=db, listen="127.0.0.1:0", sim=False, test_skills=True, metrics="127.0.0.1:0"
    )


def test_metrics_after_runs_agree_with_the_log(tmp_path: Path) -> None:
    db = tmp_path / "executive.db"
    fails = task("executive.fail")
    with EmbeddedExecutive(config(db)) as running, ExecutiveClient(running.address) as client:
        ok = client.create(tree(f"root {{ sequence {{ children {wait(0.01)} children {NOOP} }} }}"))
        client.start(ok.name)
        client.wait_stopped(ok.name)
        client.delete(ok.name)
        with pytest.raises(grpc.RpcError):
            client.start("no-such-operation")
        bad = client.create(tree(f"root {fails}"))
        client.start(bad.name)
        assert metadata_of(client.wait_stopped(bad.name)).operation_state == S.FAILED
        assert running.metrics_address is not None
        scraped = scrape(running.metrics_address)
    logged = log_events(db)
    events = [e for _, e in logged]

    # Commands, by RPC and code, exactly as the log records them.
    recorded = collections.Counter(
        (("code", code_pb2.Code.Name(e.code)), ("rpc", e.command))
        for e in events
        if isinstance(e, ev.CommandRecorded)
    )
    assert samples(scraped, "executive_commands_total") == dict(recorded)
    assert recorded[(("code", "NOT_FOUND"), ("rpc", "StartOperation"))] == 1

    # Skill calls, by skill and outcome.
    skill_of = {
        (stream, e.call_id): e.skill_id
        for stream, e in logged
        if isinstance(e, ev.SkillCallStarted)
    }
    finished = collections.Counter(
        (
            ("outcome", Outcome.Name(e.outcome).removeprefix("OUTCOME_").lower()),
            ("skill", skill_of[stream, e.call_id]),
        )
        for stream, e in logged
        if isinstance(e, ev.SkillCallFinished)
    )
    assert samples(scraped, "executive_skill_call_duration_seconds_count") == dict(finished)
    assert finished[(("outcome", "failed"), ("skill", "executive.fail"))] == 1
    waited = scraped[
        (
            "executive_skill_call_duration_seconds_sum",
            (("outcome", "succeeded"), ("skill", "executive.wait")),
        )
    ]
    assert waited >= 0.01

    # Every event of the log went through a timed append.
    assert scraped[("executive_log_append_events_sum", ())] == len(events)
    appends = scraped[("executive_log_append_duration_seconds_count", ())]
    assert appends == scraped[("executive_log_append_events_count", ())] > 0
    assert scraped[("executive_log_size_bytes", ())] > 0

    # Operations by state: the deleted one is gone, the failed one is there.
    assert samples(scraped, "executive_operations") == {(("state", "FAILED"),): 1.0}


def test_recoveries_are_counted(tmp_path: Path) -> None:
    db = tmp_path / "executive.db"
    with EmbeddedExecutive(config(db)) as running, ExecutiveClient(running.address) as client:
        op = client.create(tree(f"root {wait(30)}"))
        client.start(op.name)
        client.wait_for(op.name, lambda o: metadata_of(o).operation_state == S.RUNNING)
    with EmbeddedExecutive(config(db)) as running:
        assert running.metrics_address is not None
        scraped = scrape(running.metrics_address)
    recovered = [e for _, e in log_events(db) if isinstance(e, ev.OperationRecovered)]
    assert len(recovered) == 1
    assert samples(scraped, "executive_recoveries_total") == {(("policy", "suspend"),): 1.0}
    assert samples(scraped, "executive_operations") == {(("state", "SUSPENDED"),): 1.0}
