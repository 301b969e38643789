"""OpenTelemetry traces from a real run, against the run's node transitions in the log."""

from __future__ import annotations

import collections
from pathlib import Path

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import behavior_tree_pb2, run_metadata_pb2
from opentelemetry.sdk.trace import TracerProvider
from opentelemetry.sdk.trace.export import SimpleSpanProcessor
from opentelemetry.sdk.trace.export.in_memory_span_exporter import InMemorySpanExporter
from opentelemetry.trace import StatusCode

from executive.client import ExecutiveClient, metadata_of
from executive.runtime import EmbeddedExecutive, ServeConfig
from tests.conftest import NOOP, task, tree, wait
from tests.executive.test_metrics import log_events

S = run_metadata_pb2.RunMetadata.State
N = behavior_tree_pb2.BehaviorTree.Node.State

TREE = (
    'tree_id: "t" root { name: "main" sequence { '
    f"children {wait(0.01, name='pause')} children {NOOP} "
    'children { name: "rescue" fallback { '
    f"children {task('executive.fail', name='doomed')} children {NOOP} }} }} }} }}"
)


def test_a_run_is_one_trace_with_a_span_per_node_and_skill_call(tmp_path: Path) -> None:
    exporter = InMemorySpanExporter()
    provider = TracerProvider()
    provider.add_span_processor(SimpleSpanProcessor(exporter))
    db = tmp_path / "executive.db"
    cfg = ServeConfig(db=db, listen="127.0.0.1:0", sim=False, tracer_provider=provider)
    with EmbeddedExecutive(cfg) as running, ExecutiveClient(running.address) as client:
        op = client.create(tree(TREE))
        client.start(op.name)
        md = metadata_of(client.wait_stopped(op.name))
    assert md.operation_state == S.SUCCEEDED
    trace_id = md.tracing_info.trace_id
    assert len(trace_id) == 32 and int(trace_id, 16) != 0

    spans = exporter.get_finished_spans()
    assert {span.context.trace_id for span in spans} == {int(trace_id, 16)}  # one trace
    (run,) = [s for s in spans if s.name == f"run {op.name}"]
    nodes = [s for s in spans if "executive.node_id" in s.attributes and s.name[:6] != "skill "]
    calls = [s for s in spans if s.name.startswith("skill ")]
    by_id = {s.context.span_id: s for s in spans}

    # Each node transition of the log is one event of its node's span, in order.
    logged = [e for stream, e in log_events(db) if stream == f"operation-{op.name}"]
    transitions: dict[tuple[str, int], list[str]] = collections.defaultdict(list)
    for e in logged:
        if isinstance(e, ev.NodeStateChanged):
            transitions[e.tree_id, e.node_id].append(
                f"{N.Name(e.from_state)} → {N.Name(e.to_state)}"
            )
    traced: dict[tuple[str, int], list[str]] = collections.defaultdict(list)
    for span in sorted(nodes, key=lambda s: s.start_time or 0):
        key = (str(span.attributes["executive.tree_id"]), int(span.attributes["executive.node_id"]))
        traced[key].extend(event.name for event in span.events)
    assert traced == transitions
    assert len(nodes) == len(transitions)  # every node ran once: one span each

    names = {s.name: s for s in nodes}
    assert names["pause"].parent.span_id == names["main"].context.span_id
    assert names["main"].parent.span_id == run.context.span_id
    assert names["doomed"].status.status_code == StatusCode.ERROR

    # A span per skill call, under its node's span, ended with its outcome.
    started = [e for e in logged if isinstance(e, ev.SkillCallStarted)]
    assert sorted(str(s.attributes["executive.call_id"]) for s in calls) == sorted(
        e.call_id for e in started
    )
    for call in calls:
        node = by_id[call.parent.span_id]
        assert call.attributes["executive.node_id"] == node.attributes["executive.node_id"]
    outcomes = {str(s.attributes["executive.skill_id"]): s for s in calls}
    assert outcomes["executive.fail"].attributes["executive.outcome"] == "failed"
    assert outcomes["executive.wait"].attributes["executive.outcome"] == "succeeded"
    waited = outcomes["executive.wait"]
    assert waited.end_time is not None and waited.start_time is not None
    assert waited.end_time - waited.start_time >= 10_000_000  # 0.01 s, from the events' times


def test_without_tracing_a_run_has_no_trace_id(tmp_path: Path) -> None:
    cfg = ServeConfig(db=tmp_path / "executive.db", listen="127.0.0.1:0", sim=False)
    with EmbeddedExecutive(cfg) as running, ExecutiveClient(running.address) as client:
        op = client.create(tree(f'tree_id: "t" root {NOOP}'))
        client.start(op.name)
        assert metadata_of(client.wait_stopped(op.name)).tracing_info.trace_id == ""
