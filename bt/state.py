"""The execution state of a tree as data, and the one function that changes it.

`TreeState` holds everything the engine needs to continue a run: each node's state and
counters, each condition's result, the skill calls and their outcomes, and the blackboard.
`apply(state, event)` is the only way it changes, live and on rebuild, so a state folded from the
log is exactly the state the engine left (the property the recovery issue relies on).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import behavior_tree_pb2
from executive_pb.intrinsic.status import extended_status_pb2
from google.protobuf import any_pb2
from google.protobuf.message import Message

from bt.model import ConditionKey, NodeKey, TreeIndex

NodeState = behavior_tree_pb2.BehaviorTree.Node
TaskState = behavior_tree_pb2.BehaviorTree.TaskNode
CondState = behavior_tree_pb2.BehaviorTree.Condition
ExtendedStatus = extended_status_pb2.ExtendedStatus
Outcome = ev.SkillCallFinished

PROCESS_SCOPE = "PROCESS_TREE"

TERMINAL_NODE_STATES = frozenset({NodeState.SUCCEEDED, NodeState.FAILED, NodeState.CANCELED})
ACTIVE_NODE_STATES = frozenset(
    {
        NodeState.SELECTED,
        NodeState.EVALUATING_CONDITION,
        NodeState.READY,
        NodeState.RUNNING,
        NodeState.CANCELING,
        NodeState.SUSPENDED,
    }
)

# Every (from, to) a NodeStateChanged of the engine may carry (wire contract §5.17, as the
# engine reads it). A reset (NodeChildrenReset, ResetOperation) puts a node back to ACCEPTED
# without a transition; recovery fast-forwarding (bt/fast_forward.py) is not covered here.
NODE_TRANSITIONS: frozenset[tuple[int, int]] = frozenset(
    {
        (NodeState.ACCEPTED, NodeState.SELECTED),
        (NodeState.SELECTED, NodeState.EVALUATING_CONDITION),
        (NodeState.SELECTED, NodeState.RUNNING),
        # A disabled node finishes with its disabled result without running.
        (NodeState.SELECTED, NodeState.SUCCEEDED),
        (NodeState.SELECTED, NodeState.FAILED),
        (NodeState.EVALUATING_CONDITION, NodeState.RUNNING),
        # Unsatisfied (FAILED_CONDITION) or a condition that could not be evaluated.
        (NodeState.EVALUATING_CONDITION, NodeState.FAILED),
        # A condition tree canceled while it was being evaluated.
        (NodeState.EVALUATING_CONDITION, NodeState.CANCELED),
        (NodeState.RUNNING, NodeState.SUCCEEDED),
        (NodeState.RUNNING, NodeState.FAILED),
        (NodeState.RUNNING, NodeState.CANCELING),
        # A skill that reports itself canceled, without a cancel request.
        (NodeState.RUNNING, NodeState.CANCELED),
        (NodeState.RUNNING, NodeState.SUSPENDED),
        (NodeState.SUSPENDED, NodeState.RUNNING),
        (NodeState.CANCELING, NodeState.CANCELED),
        # The node finished before the cancellation reached it (a skill that returned anyway,
        # a composite whose last child finished).
        (NodeState.CANCELING, NodeState.SUCCEEDED),
        (NodeState.CANCELING, NodeState.FAILED),
    }
)


@dataclass(slots=True)
class NodeRuntime:
    """What one node has done so far in the current activation."""

    state: int = NodeState.ACCEPTED
    failure_reason: int | None = None
    status: ExtendedStatus | None = None
    counter: int | None = None  # retry: index of the current try; loop: completed iterations
    task_state: int | None = None
    call_id: str = ""
    suspend_requested: bool = False
    loop_items: list[any_pb2.Any] | None = None
    recovered: bool = False

    def reset(self) -> None:
        """Back to ACCEPTED, in place (the engine may hold a reference)."""
        fresh = NodeRuntime()
        for name in self.__slots__:  # type: ignore[attr-defined]
            setattr(self, name, getattr(fresh, name))


@dataclass(slots=True)
class ConditionRuntime:
    state: int
    satisfied: bool | None = None
    error: ExtendedStatus | None = None


@dataclass(slots=True)
class SkillCall:
    """One invocation of a skill by a task node, from decision to outcome."""

    call_id: str
    key: NodeKey
    skill_id: str
    parameters: any_pb2.Any
    cancel_requested: bool = False
    outcome: int = Outcome.OUTCOME_UNSPECIFIED
    result: any_pb2.Any | None = None
    status: ExtendedStatus | None = None
    timed_out: bool = False
    attempt: int = 1  # re-runs of an interrupted call (SkillCallRetried) count up

    @property
    def in_flight(self) -> bool:
        return self.outcome == Outcome.OUTCOME_UNSPECIFIED


@dataclass(slots=True)
class TreeState:
    """The fold of an operation's engine events."""

    nodes: dict[NodeKey, NodeRuntime] = field(default_factory=dict)
    conditions: dict[ConditionKey, ConditionRuntime] = field(default_factory=dict)
    calls: dict[str, SkillCall] = field(default_factory=dict)
    blackboard: dict[str, dict[str, any_pb2.Any]] = field(default_factory=dict)
    suspend_requests: list[NodeKey] = field(default_factory=list)
    # Step-wise NEXT: nodes strictly inside this subtree finish without suspending. Pending
    # means the next node selected becomes the scope.
    step_over: NodeKey | None = None
    step_over_pending: bool = False
    # Calls started over the stream's whole life, resets included: call ids are numbered
    # from it, so an id is never reused and a late result of a call from before a reset
    # cannot be taken for a new call's.
    calls_started: int = 0

    @classmethod
    def initial(cls, index: TreeIndex) -> TreeState:
        return cls(nodes={key: NodeRuntime() for key in index.nodes})

    def node(self, key: NodeKey) -> NodeRuntime:
        return self.nodes[key]

    def scope(self, name: str = PROCESS_SCOPE) -> dict[str, any_pb2.Any]:
        return self.blackboard.setdefault(name or PROCESS_SCOPE, {})

    def calls_in_flight(self) -> list[SkillCall]:
        return [c for c in self.calls.values() if c.in_flight]

    def reset_run(self, index: TreeIndex, *, keep_blackboard: bool) -> None:
        """Back to the state right after loading (ResetOperation)."""
        for rt in self.nodes.values():
            rt.reset()
        self.conditions.clear()
        self.calls.clear()
        self.suspend_requests.clear()
        self.step_over = None
        self.step_over_pending = False
        if not keep_blackboard:
            self.blackboard.clear()


def _node_state_changed(state: TreeState, index: TreeIndex, e: ev.NodeStateChanged) -> None:
    key = (e.tree_id, e.node_id)
    rt = state.nodes[key]
    rt.state = e.to_state
    # A parameterised-tree call has no skill call to say its task state is RUNNING.
    if e.to_state == NodeState.RUNNING and rt.task_state is None and index.called_tree(key):
        rt.task_state = TaskState.RUNNING
    if e.recovered:
        rt.recovered = True
    if e.to_state == NodeState.FAILED:
        rt.failure_reason = e.failure_reason
        rt.status = ExtendedStatus()
        rt.status.CopyFrom(e.status)
    if e.to_state in TERMINAL_NODE_STATES and rt.task_state is not None:
        rt.task_state = {
            NodeState.SUCCEEDED: TaskState.SUCCEEDED,
            NodeState.FAILED: TaskState.FAILED,
            NodeState.CANCELED: TaskState.CANCELED,
        }[e.to_state]
    if e.to_state == NodeState.CANCELING and rt.task_state is not None:
        rt.task_state = TaskState.CANCELING


def _children_reset(state: TreeState, index: TreeIndex, e: ev.NodeChildrenReset) -> None:
    key = (e.tree_id, e.node_id)
    for child in index.descendants(key):
        state.nodes[child].reset()
    keys = {key, *index.descendants(key)}
    for ck in [ck for ck in state.conditions if (ck[0], ck[1]) in keys]:
        # The node's own decorator condition belongs to its activation, not to an iteration.
        if (ck[0], ck[1]) != key or not ck[2].startswith("decorators."):
            del state.conditions[ck]


def _condition_evaluated(state: TreeState, index: TreeIndex, e: ev.ConditionEvaluated) -> None:
    rt = ConditionRuntime(state=e.state)
    if e.state == CondState.FINISHED:
        rt.satisfied = e.satisfied
    if e.HasField("error"):
        rt.error = ExtendedStatus()
        rt.error.CopyFrom(e.error)
    state.conditions[(e.tree_id, e.node_id, e.path)] = rt


def _call_started(state: TreeState, index: TreeIndex, e: ev.SkillCallStarted) -> None:
    key = (e.tree_id, e.node_id)
    params = any_pb2.Any()
    params.CopyFrom(e.parameters)
    state.calls[e.call_id] = SkillCall(e.call_id, key, e.skill_id, params)
    state.calls_started += 1
    rt = state.nodes[key]
    rt.call_id = e.call_id
    rt.task_state = TaskState.RUNNING


def _cancel_requested(state: TreeState, index: TreeIndex, e: ev.SkillCallCancelRequested) -> None:
    call = state.calls[e.call_id]
    call.cancel_requested = True
    state.nodes[call.key].task_state = TaskState.CANCELING


def _call_finished(state: TreeState, index: TreeIndex, e: ev.SkillCallFinished) -> None:
    call = state.calls[e.call_id]
    call.outcome = e.outcome
    call.timed_out = e.timed_out
    if e.HasField("result"):
        call.result = any_pb2.Any()
        call.result.CopyFrom(e.result)
    if e.HasField("status"):
        call.status = ExtendedStatus()
        call.status.CopyFrom(e.status)
    if e.timed_out:
        state.nodes[call.key].task_state = TaskState.CANCELING_EXECUTION_TIMEOUT


def _value_set(state: TreeState, index: TreeIndex, e: ev.BlackboardValueSet) -> None:
    value = any_pb2.Any()
    value.CopyFrom(e.value)
    state.scope(e.scope)[e.key] = value


def _value_deleted(state: TreeState, index: TreeIndex, e: ev.BlackboardValueDeleted) -> None:
    state.scope(e.scope).pop(e.key, None)


def _counter_changed(state: TreeState, index: TreeIndex, e: ev.NodeCounterChanged) -> None:
    state.nodes[(e.tree_id, e.node_id)].counter = e.value


def _suspend_requested(state: TreeState, index: TreeIndex, e: ev.SuspendRequested) -> None:
    key = (e.tree_id, e.node_id)
    state.nodes[key].suspend_requested = True
    state.suspend_requests.append(key)


def _step_over_started(state: TreeState, index: TreeIndex, e: ev.StepOverStarted) -> None:
    state.step_over = (e.tree_id, e.node_id)
    state.step_over_pending = False


def _loop_items(state: TreeState, index: TreeIndex, e: ev.LoopItemsGenerated) -> None:
    items = []
    for item in e.items:
        copy = any_pb2.Any()
        copy.CopyFrom(item)
        items.append(copy)
    state.nodes[(e.tree_id, e.node_id)].loop_items = items


_APPLIERS = {
    ev.NodeStateChanged: _node_state_changed,
    ev.NodeChildrenReset: _children_reset,
    ev.ConditionEvaluated: _condition_evaluated,
    ev.SkillCallStarted: _call_started,
    ev.SkillCallCancelRequested: _cancel_requested,
    ev.SkillCallFinished: _call_finished,
    ev.BlackboardValueSet: _value_set,
    ev.BlackboardValueDeleted: _value_deleted,
    ev.NodeCounterChanged: _counter_changed,
    ev.SuspendRequested: _suspend_requested,
    ev.LoopItemsGenerated: _loop_items,
    ev.StepOverStarted: _step_over_started,
}

ENGINE_EVENT_TYPES: tuple[type[Message], ...] = tuple(_APPLIERS)


def apply(state: TreeState, index: TreeIndex, event: Message) -> None:
    """Fold one engine event into the tree state (no I/O, no clock)."""
    _APPLIERS[type(event)](state, index, event)  # type: ignore[operator]
