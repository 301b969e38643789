"""Events as a timeline a person reads: time, actor, command or transition, node, outcome."""

from __future__ import annotations

from dataclasses import dataclass, field

from executive_pb.executive.v1 import audit_pb2
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import (
    behavior_tree_pb2,
    executive_execution_mode_pb2,
    run_metadata_pb2,
)
from google.protobuf import any_pb2, symbol_database, text_format
from google.protobuf.message import Message
from google.rpc import code_pb2
from rich.table import Table
from rich.text import Text

from bt.model import TreeIndex
from eventstore import StoredEvent
from executive import codec
from executive.cli.tree_view import STYLE

S = run_metadata_pb2.RunMetadata.State
NodeState = behavior_tree_pb2.BehaviorTree.Node.State
Outcome = ev.SkillCallFinished.Outcome
ExecutionMode = executive_execution_mode_pb2.ExecutionMode
COLUMNS = ("seq", "time", "actor", "what", "node", "outcome")


@dataclass
class Row:
    seq: int
    time: str
    actor: str = ""
    what: str = ""
    node: str = ""
    outcome: str = ""

    def cells(self) -> list[Text]:
        outcome = Text(self.outcome, style=STYLE.get(self.outcome.split(" ")[0], ""))
        what = Text(self.what, style="bold" if self.actor else "")
        return [
            Text(str(self.seq)),
            Text(self.time),
            Text(self.actor),
            what,
            Text(self.node),
            outcome,
        ]


@dataclass
class Timeline:
    """Turns events into rows, remembering per stream what later rows need (node names)."""

    trees: dict[str, TreeIndex] = field(default_factory=dict)
    calls: dict[tuple[str, str], tuple[str, int]] = field(default_factory=dict)
    show_stream: bool = False

    def row(self, record: StoredEvent) -> Row:
        event = codec.decode(record)
        at = getattr(event, "at", None)
        when = at.ToDatetime() if at is not None and at.ByteSize() else record.recorded_at
        row = Row(record.seq, when.strftime("%H:%M:%S.%f")[:-3])
        self._describe(record.stream, event, row)
        if self.show_stream:
            row.what = f"{record.stream.removeprefix('operation-')[:8]} {row.what}"
        return row

    def _node(self, stream: str, tree_id: str, node_id: int) -> str:
        index = self.trees.get(stream)
        info = index.nodes.get((tree_id, node_id)) if index else None
        label = ""
        if info is not None:
            skill = info.node.task.call_behavior.skill_id if info.kind == "task" else ""
            label = info.node.name or skill or info.kind
        return f"{label} #{node_id}" if label else f"#{node_id}"

    def _describe(self, stream: str, e: Message, row: Row) -> None:
        if isinstance(e, ev.CommandRecorded):
            row.actor = actor(e.actor)
            row.what = e.command
            row.outcome = (
                "accepted" if e.accepted else f"refused {code_pb2.Code.Name(e.code)}: {e.reason}"
            )
        elif isinstance(e, ev.OperationCreated):
            self.trees[stream] = TreeIndex(e.behavior_tree)
            row.what = f"created {e.behavior_tree.name or 'tree'}"
        elif isinstance(e, audit_pb2.OperationForked):
            row.what = f"forked from {e.source_operation} at seq {e.source_seq}"
        elif isinstance(e, ev.OperationStateChanged):
            row.what = f"operation {_state(e.from_state)} → {S.Name(e.to_state)}"
            row.outcome = f"{S.Name(e.to_state)} {e.error.title or e.reason}".strip()
        elif isinstance(e, ev.NodeStateChanged):
            row.what = f"node {NodeState.Name(e.from_state)} → {NodeState.Name(e.to_state)}"
            row.node = self._node(stream, e.tree_id, e.node_id)
            row.outcome = NodeState.Name(e.to_state)
            if e.to_state == NodeState.FAILED and e.status.title:
                row.outcome += f" {e.status.title}"
        elif isinstance(e, ev.SkillCallStarted):
            self.calls[(stream, e.call_id)] = (e.tree_id, e.node_id)
            row.what = f"call {e.skill_id}"
            row.node = self._node(stream, e.tree_id, e.node_id)
        elif isinstance(e, ev.SkillCallFinished):
            key = self.calls.get((stream, e.call_id))
            row.what = "call finished"
            row.node = self._node(stream, *key) if key else ""
            row.outcome = Outcome.Name(e.outcome).removeprefix("OUTCOME_")
            if e.status.title:
                row.outcome += f" {e.status.title}"
        elif isinstance(e, ev.SkillCallRetried):
            key = self.calls.get((stream, e.call_id))
            row.what = f"call run again (attempt {e.attempt})"
            row.node = self._node(stream, *key) if key else ""
            row.outcome = e.reason
        elif isinstance(e, ev.BlackboardValueSet):
            row.what = f"blackboard {e.key} ="
            row.outcome = value_text(e.value)
        elif isinstance(e, ev.NodeCounterChanged):
            row.what = f"counter = {e.value}"
            row.node = self._node(stream, e.tree_id, e.node_id)
        elif isinstance(e, ev.OperationStarted):
            row.what = "started"
            row.outcome = ExecutionMode.Name(e.execution_mode).removeprefix("EXECUTION_MODE_")
        elif isinstance(e, ev.ConditionEvaluated):
            row.what = f"condition {e.path}"
            row.node = self._node(stream, e.tree_id, e.node_id)
            row.outcome = "satisfied" if e.satisfied else "not satisfied"
        else:
            row.what = type(e).DESCRIPTOR.name
            row.outcome = _short(e)
            node = (getattr(e, "tree_id", None), getattr(e, "node_id", None))
            if node[0] is not None and node[1] is not None:
                row.node = self._node(stream, node[0], node[1])


def actor(a: ev.Actor) -> str:
    """The caller in a few words: peer, and who it says it is (not the client library)."""
    said = [f"{k}={v}" for k, v in sorted(a.metadata.items()) if k != "user-agent"]
    return " ".join([a.peer.removeprefix("ipv4:"), *said]) or "-"


def _state(state: int) -> str:
    return S.Name(state) if state else "∅"


def value_text(value: any_pb2.Any, limit: int = 60) -> str:
    """A blackboard value as a person reads it: a wrapper's value, else one-line text."""
    try:
        cls = symbol_database.Default().GetSymbol(value.TypeName())
    except KeyError:
        return _short(value, limit)
    message = cls()
    value.Unpack(message)
    fields = [f.name for f in message.DESCRIPTOR.fields]
    if fields == ["value"]:  # google.protobuf wrappers
        return repr(message.value)  # type: ignore[attr-defined]
    return _short(message, limit)


def _short(message: Message, limit: int = 60) -> str:
    text = text_format.MessageToString(message, as_one_line=True)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def table(rows: list[Row], title: str = "") -> Table:
    out = Table(*COLUMNS, title=title, title_justify="left", expand=False)
    for row in rows:
        out.add_row(*row.cells())
    return out
