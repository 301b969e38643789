"""OpenTelemetry traces: one trace per run, a span per node and per skill call.

Spans are made from the events as they are committed (executive.observed), timed by the
events' own timestamps, so a trace shows what the log holds. A run's trace id is chosen when it
starts and recorded in its `OperationStarted` (RunMetadata.tracing_info.trace_id); the run
span's parent is that trace's root context, which no span of ours represents. Runs found
interrupted at start-up are not traced again.

    run <operation>                      from OperationStarted to SUCCEEDED/FAILED/CANCELED
      <node name or kind tree:id>        from the node's first transition to its end; every
                                         NodeStateChanged is an event of the span
        skill <skill_id>                 from SkillCallStarted to SkillCallFinished
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import behavior_tree_pb2, run_metadata_pb2
from opentelemetry import trace
from opentelemetry.context import Context
from opentelemetry.sdk.trace.id_generator import RandomIdGenerator
from opentelemetry.trace import NonRecordingSpan, Span, SpanContext, Status, StatusCode, TraceFlags

from bt.model import NodeKey, TreeIndex, node_kind
from eventstore import NewEvent

S = run_metadata_pb2.RunMetadata.State
N = behavior_tree_pb2.BehaviorTree.Node.State
Outcome = ev.SkillCallFinished.Outcome

_RUN_ENDS = frozenset({S.SUCCEEDED, S.FAILED, S.CANCELED})
_NODE_ENDS = frozenset({N.SUCCEEDED, N.FAILED, N.CANCELED})


def _ns(stamp: Any) -> int:
    return int(stamp.seconds) * 1_000_000_000 + int(stamp.nanos)


@dataclass
class _Run:
    name: str
    index: TreeIndex
    span: Span | None = None
    nodes: dict[NodeKey, Span] = field(default_factory=dict)
    calls: dict[str, Span] = field(default_factory=dict)


class RunTracer:
    def __init__(self, provider: Any) -> None:
        self._tracer = provider.get_tracer("executive")
        self._ids = RandomIdGenerator()
        self._runs: dict[str, _Run] = {}

    def new_trace_id(self) -> str:
        return f"{self._ids.generate_trace_id():032x}"

    def observe_append(self, stream: str, events: Sequence[NewEvent], seconds: float) -> None:
        del seconds
        for event in events:
            handle = self._HANDLERS.get(event.type)
            if handle is not None:
                message, method = handle
                method(self, stream, message.FromString(event.data))

    # -- events --------------------------------------------------------------------------------

    def _created(self, stream: str, e: ev.OperationCreated) -> None:
        self._runs[stream] = _Run(e.name, TreeIndex(e.behavior_tree))

    def _started(self, stream: str, e: ev.OperationStarted) -> None:
        run = self._runs.get(stream)
        if run is None or not e.tracing_info.trace_id:
            return
        root = SpanContext(
            trace_id=int(e.tracing_info.trace_id, 16),
            span_id=self._ids.generate_span_id(),
            is_remote=True,
            trace_flags=TraceFlags(TraceFlags.SAMPLED),
        )
        run.span = self._tracer.start_span(
            f"run {run.name}",
            context=trace.set_span_in_context(NonRecordingSpan(root)),
            start_time=_ns(e.at),
            attributes={
                "executive.operation": run.name,
                "executive.tree_id": run.index.process_tree_id,
            },
        )

    def _node(self, stream: str, e: ev.NodeStateChanged) -> None:
        run = self._runs.get(stream)
        if run is None or run.span is None:
            return
        key = (e.tree_id, e.node_id)
        span = run.nodes.get(key)
        if span is None:
            span = run.nodes[key] = self._tracer.start_span(
                self._node_name(run, key),
                context=self._parent_of(run, key),
                start_time=_ns(e.at),
                attributes={
                    "executive.operation": run.name,
                    "executive.tree_id": e.tree_id,
                    "executive.node_id": e.node_id,
                },
            )
        span.add_event(
            f"{N.Name(e.from_state)} → {N.Name(e.to_state)}",
            attributes={"recovered": e.recovered},
            timestamp=_ns(e.at),
        )
        if e.to_state in _NODE_ENDS:
            if e.to_state == N.FAILED:
                span.set_status(Status(StatusCode.ERROR, e.status.title or "failed"))
            span.end(end_time=_ns(e.at))
            del run.nodes[key]

    def _call_started(self, stream: str, e: ev.SkillCallStarted) -> None:
        run = self._runs.get(stream)
        if run is None or run.span is None:
            return
        node = run.nodes.get((e.tree_id, e.node_id), run.span)
        run.calls[e.call_id] = self._tracer.start_span(
            f"skill {e.skill_id}",
            context=trace.set_span_in_context(node),
            start_time=_ns(e.at),
            attributes={
                "executive.operation": run.name,
                "executive.tree_id": e.tree_id,
                "executive.node_id": e.node_id,
                "executive.skill_id": e.skill_id,
                "executive.call_id": e.call_id,
            },
        )

    def _call_finished(self, stream: str, e: ev.SkillCallFinished) -> None:
        run = self._runs.get(stream)
        span = run.calls.pop(e.call_id, None) if run is not None else None
        if span is None:
            return
        outcome = Outcome.Name(e.outcome).removeprefix("OUTCOME_").lower()
        span.set_attribute("executive.outcome", outcome)
        if e.outcome == Outcome.OUTCOME_FAILED:
            span.set_status(Status(StatusCode.ERROR, e.status.title or "failed"))
        span.end(end_time=_ns(e.at))

    def _state(self, stream: str, e: ev.OperationStateChanged) -> None:
        run = self._runs.get(stream)
        if run is None or run.span is None or e.to_state not in _RUN_ENDS:
            return
        end = _ns(e.at)
        for span in [*run.calls.values(), *run.nodes.values()]:  # cut short by the run's end
            span.end(end_time=end)
        run.calls.clear()
        run.nodes.clear()
        if e.to_state == S.FAILED:
            run.span.set_status(Status(StatusCode.ERROR, e.error.title or e.reason or "failed"))
        run.span.end(end_time=end)
        run.span = None

    def _deleted(self, stream: str, e: ev.OperationDeleted) -> None:
        self._runs.pop(stream, None)

    # -- helpers -------------------------------------------------------------------------------

    @staticmethod
    def _node_name(run: _Run, key: NodeKey) -> str:
        node = run.index.nodes[key].node if key in run.index.nodes else None
        if node is not None and node.name:
            return node.name
        kind = node_kind(node) if node is not None else "node"
        return f"{kind} {key[0]}:{key[1]}"

    @staticmethod
    def _parent_of(run: _Run, key: NodeKey) -> Context:
        info = run.index.nodes.get(key)
        parent = info.parent if info is not None else None
        span = run.nodes.get(parent) if parent is not None else None
        return trace.set_span_in_context(span or run.span)  # type: ignore[arg-type]

    _HANDLERS: dict[str, tuple[Any, Any]] = {
        ev.OperationCreated.DESCRIPTOR.name: (ev.OperationCreated, _created),
        ev.OperationStarted.DESCRIPTOR.name: (ev.OperationStarted, _started),
        ev.NodeStateChanged.DESCRIPTOR.name: (ev.NodeStateChanged, _node),
        ev.SkillCallStarted.DESCRIPTOR.name: (ev.SkillCallStarted, _call_started),
        ev.SkillCallFinished.DESCRIPTOR.name: (ev.SkillCallFinished, _call_finished),
        ev.OperationStateChanged.DESCRIPTOR.name: (ev.OperationStateChanged, _state),
        ev.OperationDeleted.DESCRIPTOR.name: (ev.OperationDeleted, _deleted),
    }
