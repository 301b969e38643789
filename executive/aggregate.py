"""The operation aggregate: its state is a pure fold of its events; commands decide events.

`evolve(state, event)` is the only way an operation's state changes, live and on rebuild.
`decide_*` functions check a command against the current state and the lifecycle table and
return the events it causes, or raise an `ExecutiveError`; they do no I/O and read no clock
(the time comes in with the command).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterable
from dataclasses import dataclass, field

from executive_pb.executive.v1 import audit_pb2
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import (
    behavior_tree_pb2,
    executive_execution_mode_pb2,
    executive_service_pb2,
    run_metadata_pb2,
)
from executive_pb.intrinsic.status import extended_status_pb2
from google.protobuf import any_pb2, duration_pb2, timestamp_pb2
from google.protobuf.message import Message

from bt.engine import resume_events
from bt.fast_forward import FastForwardError, fast_forward_events
from bt.model import TreeIndex
from bt.signature import PARAMS_KEY, SignatureError, check_parameters, signature_of
from bt.state import (
    ENGINE_EVENT_TYPES,
    PROCESS_SCOPE,
    TERMINAL_NODE_STATES,
    TreeState,
    apply,
)
from executive import lifecycle, resources
from executive.errors import InvalidRequestError, PreconditionError, WrongStateError
from executive.log_context import new_id

__all__ = ["OperationState", "evolve", "fold", "fold_lifecycle", "transition"]

S = run_metadata_pb2.RunMetadata.State
BehaviorTree = behavior_tree_pb2.BehaviorTree
ExtendedStatus = extended_status_pb2.ExtendedStatus
ExecutionMode = executive_execution_mode_pb2.ExecutionMode
SimulationMode = executive_execution_mode_pb2.SimulationMode


# The states the fold compares with, as plain ints (an enum wrapper's attribute is a Python
# __getattr__ call: a noticeable part of folding a large log).
_UNSPECIFIED, _RUNNING, _FAILED, _SUCCEEDED = S.UNSPECIFIED, S.RUNNING, S.FAILED, S.SUCCEEDED
_SUSPENSION = frozenset({S.SUSPENDING, S.SUSPENDED})

NodeState = BehaviorTree.Node.State
NOT_YET_RUN = (NodeState.SELECTED, NodeState.ACCEPTED, NodeState.EVALUATING_CONDITION)
SUSPENSION_CODE = 1  # executive status code of the notice in RunMetadata.diagnostics


@dataclass
class OperationState:
    """Everything known about one operation, folded from its stream."""

    name: str = ""
    version: int = 0  # the stream version this state is the fold of
    tree: BehaviorTree = field(default_factory=BehaviorTree)
    index: TreeIndex | None = None
    run: TreeState = field(default_factory=TreeState)
    state: int = S.UNSPECIFIED
    started: ev.OperationStarted | None = None
    plan_id: int = 0  # the current run's log context id (§5.24), 0 before a start
    diagnostics: ExtendedStatus | None = None
    error: ExtendedStatus | None = None
    error_code: int = 0
    result: any_pb2.Any | None = None
    start_time: timestamp_pb2.Timestamp | None = None
    execution_time: duration_pb2.Duration | None = None
    running_since: timestamp_pb2.Timestamp | None = None
    execution_mode: int = ExecutionMode.EXECUTION_MODE_UNSPECIFIED
    deleted: bool = False
    # Why the operation is suspending or suspended, naming the node where one caused it.
    suspension: ExtendedStatus | None = None
    # Calls in flight when the executive restarted; nothing runs them until a resume.
    orphaned_calls: set[str] = field(default_factory=set)
    # The last world checkpoint of the run (simulated cells), folded from WorldCheckpointed.
    world_checkpoint: ev.WorldCheckpointed | None = None
    # The cell may not be in the state the log ends with (after a restart or in a fork): the
    # next resume puts it back to `world_checkpoint` first.
    world_stale: bool = False
    # The world was loaded for this start (the START checkpoint is in the log).
    world_prepared: bool = False
    history: list[int] = field(default_factory=list)  # every state the stream recorded

    @property
    def exists(self) -> bool:
        return self.state != _UNSPECIFIED and not self.deleted

    @property
    def root(self) -> tuple[str, int]:
        assert self.index is not None
        if self.started is not None and self.started.HasField("start_tree_id"):
            return (self.started.start_tree_id, self.started.start_node_id)
        return self.index.root(self.index.process_tree_id)


# -- evolve -----------------------------------------------------------------------------------


def _created(s: OperationState, e: ev.OperationCreated) -> None:
    _named(s, e)
    s.tree = BehaviorTree()
    s.tree.CopyFrom(e.behavior_tree)
    s.index = TreeIndex(s.tree)
    # Checked on create; builds the types of its own and of its called trees' signatures again.
    for tree in [s.tree, *s.index.called_trees()]:
        with contextlib.suppress(SignatureError):
            signature_of(tree)
    s.run = TreeState.initial(s.index)


def _named(s: OperationState, e: ev.OperationCreated) -> None:
    s.name = e.name
    if e.HasField("diagnostics"):
        s.diagnostics = _copy(e.diagnostics)


def _started(s: OperationState, e: ev.OperationStarted) -> None:
    s.started = _copy(e)
    _plan_started(s, e)
    s.execution_mode = e.execution_mode or ExecutionMode.EXECUTION_MODE_NORMAL
    s.world_prepared = False


def _state_changed(s: OperationState, e: ev.OperationStateChanged) -> None:
    to_state = e.to_state
    if s.state == _RUNNING and s.running_since is not None:
        _add_running_time(s, e.at)
    s.state = to_state
    s.history.append(to_state)
    if to_state not in _SUSPENSION:
        s.suspension = None
    elif s.suspension is None:
        # SUSPENDED directly is recovery after a restart; its reason names what was running.
        s.suspension = _suspension(e.reason)
    if to_state == _RUNNING:
        s.running_since = _copy(e.at)
        if s.start_time is None:
            s.start_time = _copy(e.at)
    elif to_state == _FAILED:
        s.error = _copy(e.error)
        s.error_code = e.error_code
    elif to_state == _SUCCEEDED and e.HasField("result"):
        s.result = _copy(e.result)


def _suspension(reason: str, node: tuple[str, int] | None = None) -> ExtendedStatus:
    status = ExtendedStatus(title=f"suspended: {reason}" if reason else "suspended")
    status.severity = ExtendedStatus.INFO
    status.status_code.component = "executive"
    status.status_code.code = SUSPENSION_CODE
    if node is not None:
        status.related_to.behavior_tree_node.tree_id = node[0]
        status.related_to.behavior_tree_node.node_id = node[1]
    return status


def _suspend_requested(s: OperationState, e: ev.SuspendRequested) -> None:
    # The first request of a suspension names it; later ones in the same tick do not.
    if s.suspension is None:
        s.suspension = _suspension(e.reason, (e.tree_id, e.node_id))


def _add_running_time(s: OperationState, until: timestamp_pb2.Timestamp) -> None:
    assert s.running_since is not None
    spent = until.ToNanoseconds() - s.running_since.ToNanoseconds()
    total = (s.execution_time.ToNanoseconds() if s.execution_time else 0) + max(spent, 0)
    s.execution_time = duration_pb2.Duration()
    s.execution_time.FromNanoseconds(total)
    s.running_since = None


def _resumed(s: OperationState, e: ev.OperationResumed) -> None:
    s.orphaned_calls = set()  # the resume runs them again
    s.execution_mode = e.execution_mode
    s.run.step_over = None
    s.run.step_over_pending = e.step_over and not e.step_over_tree_id
    if e.step_over and e.step_over_tree_id:
        s.run.step_over = (e.step_over_tree_id, e.step_over_node_id)


def _call_retried(s: OperationState, e: ev.SkillCallRetried) -> None:
    s.run.calls[e.call_id].attempt = e.attempt


def _decorators_changed(s: OperationState, e: ev.NodeDecoratorsChanged) -> None:
    assert s.index is not None
    s.index.info((e.tree_id, e.node_id)).node.decorators.CopyFrom(e.decorators)


def _recovered(s: OperationState, e: ev.OperationRecovered) -> None:
    # Finished nodes keep the state the log gave them; the view marks them recovered.
    for rt in s.run.nodes.values():
        if rt.state in TERMINAL_NODE_STATES:
            rt.recovered = True
    notice = _suspension(e.reason)
    for call in e.interrupted:
        what = "runs again on resume" if call.repeatable else "is not repeatable: its node fails"
        item = _suspension(f"interrupted: {call.skill_id} ({what})", (call.tree_id, call.node_id))
        item.title = item.title.removeprefix("suspended: ")
        notice.context.append(item)
    s.suspension = notice
    s.orphaned_calls = {c.call_id for c in e.interrupted if c.repeatable}
    s.world_stale = True


def _world_checkpointed(s: OperationState, e: ev.WorldCheckpointed) -> None:
    s.world_checkpoint = e
    if e.reason == ev.WorldCheckpointed.REASON_START:
        s.world_prepared = True
    # Only a restore makes the cell match the log again (a fork's copied history has START).
    if e.reason == ev.WorldCheckpointed.REASON_RESTORED:
        s.world_stale = False


def _forked(s: OperationState, e: audit_pb2.OperationForked) -> None:
    s.world_stale = True


def _reset(s: OperationState, e: ev.OperationReset) -> None:
    assert s.index is not None
    s.run.reset_run(s.index, keep_blackboard=e.keep_blackboard)
    _reset_outcome(s, e)


def _plan_started(s: OperationState, e: ev.OperationStarted) -> None:
    s.plan_id = e.plan_id


def _reset_outcome(s: OperationState, e: ev.OperationReset) -> None:
    s.started = None
    s.plan_id = 0
    s.error = None
    s.error_code = 0
    s.result = None
    s.start_time = None
    s.execution_time = None
    s.running_since = None
    s.execution_mode = ExecutionMode.EXECUTION_MODE_UNSPECIFIED
    s.world_checkpoint = None
    s.world_stale = False
    s.world_prepared = False


def _deleted(s: OperationState, e: ev.OperationDeleted) -> None:
    s.deleted = True


_EVOLVERS = {
    ev.OperationCreated: _created,
    ev.OperationStarted: _started,
    ev.OperationStateChanged: _state_changed,
    ev.OperationResumed: _resumed,
    ev.OperationReset: _reset,
    ev.OperationRecovered: _recovered,
    ev.SkillCallRetried: _call_retried,
    ev.WorldCheckpointed: _world_checkpointed,
    audit_pb2.OperationForked: _forked,
    ev.NodeDecoratorsChanged: _decorators_changed,
    ev.OperationDeleted: _deleted,
}


def _engine_event(s: OperationState, event: Message) -> None:
    assert s.index is not None
    apply(s.run, s.index, event)


def _engine_suspend_requested(s: OperationState, event: ev.SuspendRequested) -> None:
    _engine_event(s, event)
    _suspend_requested(s, event)  # the one engine event with an operation-level effect


# One lookup per event (a fold of a large log is mostly this dispatch): engine events are
# applied to the tree state. The live run folds its steps through here too (the engine is
# given `evolve` as its fold), so a new event is handled in one place.
_HANDLERS = {
    **dict.fromkeys(ENGINE_EVENT_TYPES, _engine_event),
    ev.SuspendRequested: _engine_suspend_requested,
    **_EVOLVERS,
}
assert len(_HANDLERS) == len(ENGINE_EVENT_TYPES) + len(_EVOLVERS)


def evolve(s: OperationState, event: Message) -> None:
    """Fold one event into the operation state (the stream version is the caller's)."""
    handler = _HANDLERS.get(type(event))
    if handler is not None:
        handler(s, event)  # type: ignore[operator]
    # CommandRecorded changes no state: it is the audit trail.


def fold(events: list[Message]) -> OperationState:
    state = OperationState()
    for event in events:
        evolve(state, event)
    state.version = len(events)
    return state


# An operation's lifecycle events, and what each does to the operation without its tree. The
# same handlers as `evolve` (or their part that needs no tree), and no other event changes
# these fields, so a fold of the lifecycle events alone equals `fold` of the whole stream in
# LIFECYCLE_FIELDS (tests/executive/test_start_up.py checks it on recorded streams).
_LIFECYCLE_EVOLVERS = {
    ev.OperationCreated: _named,
    ev.OperationStarted: _plan_started,
    ev.OperationStateChanged: _state_changed,
    ev.OperationReset: _reset_outcome,
    ev.OperationDeleted: _deleted,
}
LIFECYCLE_EVENT_TYPES = frozenset(cls.DESCRIPTOR.name for cls in _LIFECYCLE_EVOLVERS)
LIFECYCLE_FIELDS = (
    "name",
    "plan_id",
    "state",
    "history",
    "error",
    "error_code",
    "result",
    "deleted",
    "diagnostics",
    "start_time",
    "execution_time",
)


def fold_lifecycle(events: Iterable[Message]) -> OperationState:
    """The lifecycle of an operation, from its lifecycle events (others among `events` are
    skipped): exact in LIFECYCLE_FIELDS, everything else left at its default (no tree, no
    run). What start-up lists a finished operation by until it is folded; the stream
    version is the caller's."""
    state = OperationState()
    for event in events:
        handler = _LIFECYCLE_EVOLVERS.get(type(event))
        if handler is not None:
            handler(state, event)  # type: ignore[operator]
    return state


# -- decide -----------------------------------------------------------------------------------


def transition(
    s: OperationState, to_state: int, at: timestamp_pb2.Timestamp, *, reason: str = ""
) -> ev.OperationStateChanged:
    """The event for a lifecycle edge; refuses an edge the table does not have."""
    if not lifecycle.is_legal(s.state, to_state):
        raise AssertionError(f"illegal transition {S.Name(s.state)} -> {S.Name(to_state)}")
    return ev.OperationStateChanged(from_state=s.state, to_state=to_state, at=at, reason=reason)


def require(s: OperationState, command: str) -> None:
    allowed = lifecycle.ALLOWED[command]
    if s.state not in allowed:
        raise WrongStateError(s.name, s.state, command, sorted(allowed))


def decide_create(
    name: str, tree: BehaviorTree, diagnostics: ExtendedStatus | None, at: timestamp_pb2.Timestamp
) -> list[Message]:
    created = ev.OperationCreated(name=name, behavior_tree=tree, at=at)
    if diagnostics is not None:
        created.diagnostics.CopyFrom(diagnostics)
    return [created, ev.OperationStateChanged(from_state=S.UNSPECIFIED, to_state=S.ACCEPTED, at=at)]


def decide_start(
    s: OperationState,
    req: executive_service_pb2.StartOperationRequest,
    at: timestamp_pb2.Timestamp,
    *,
    handles: tuple[str, ...] = (),
) -> list[Message]:
    """`handles`: the cell's resource handles, which the tree's resource slots are bound to."""
    require(s, "StartOperation")
    targets = _check_start_options(s, req)
    bound = resources.bind(signature_of(s.tree), req.resources, handles)
    started = ev.OperationStarted(
        execution_mode=req.execution_mode or ExecutionMode.EXECUTION_MODE_NORMAL,
        simulation_mode=req.simulation_mode or SimulationMode.SIMULATION_MODE_REALITY,
        scene_id=req.scene_id,
        at=at,
        plan_id=new_id(),
    )
    started.tracing_info.skill_trace_handling = req.skill_trace_handling
    started.resources.update(bound)
    if req.HasField("start_tree_id"):
        started.start_tree_id = req.start_tree_id
        started.start_node_id = req.start_node_id
    started.recovery_nodes.extend(req.recovery_nodes)
    given = [started]
    if req.HasField("parameters"):  # checked: the declared message (§5.23)
        started.parameters.CopyFrom(req.parameters)
        given.append(
            ev.BlackboardValueSet(scope=PROCESS_SCOPE, key=PARAMS_KEY, value=req.parameters)
        )
    if not req.recovery_nodes:
        return [*given, transition(s, S.PREPARING, at)]
    assert s.index is not None
    try:
        skipped = fast_forward_events(s.index, s.run, s.root, targets, at)
    except FastForwardError as exc:
        raise InvalidRequestError(f"recovery_nodes: {exc}") from exc
    return [*given, transition(s, S.PREPARING, at), *skipped]


def _recovery_node(s: OperationState, ref: BehaviorTree.NodeIdentifier) -> tuple[str, int]:
    assert s.index is not None
    key = (ref.tree_id, ref.node_id)
    if key not in s.index.nodes:
        raise InvalidRequestError(
            f"recovery_nodes: operation {s.name} has no node {ref.tree_id}:{ref.node_id}"
        )
    if ref.HasField("node_within_task_node"):
        raise InvalidRequestError(
            f"recovery_nodes: node {ref.tree_id}:{ref.node_id} sets node_within_task_node, but "
            "no task node of this executive calls a tree"
        )
    return key


def _check_start_options(
    s: OperationState, req: executive_service_pb2.StartOperationRequest
) -> list[tuple[str, int]]:
    """Refuse options that are wrong for this operation; the recovery nodes, as keys."""
    for option in ("execution_mode", "simulation_mode", "skill_trace_handling"):
        _check_enum(req, option)
    if req.HasField("start_tree_id") != req.HasField("start_node_id"):
        raise InvalidRequestError("start_tree_id and start_node_id must be given together")
    if req.HasField("start_tree_id"):
        assert s.index is not None
        if req.start_tree_id not in s.index.trees:
            raise InvalidRequestError(
                f"start_tree_id {req.start_tree_id!r} is not a tree of operation {s.name}"
            )
        if (req.start_tree_id, req.start_node_id) not in s.index.nodes:
            raise InvalidRequestError(
                f"start_node_id: tree {req.start_tree_id!r} has no node {req.start_node_id}"
            )
    if req.recovery_nodes and (req.HasField("start_tree_id") or req.execution_mode):
        raise InvalidRequestError(
            "recovery_nodes cannot be combined with start_tree_id/start_node_id or an "
            "execution_mode"
        )
    targets = [_recovery_node(s, ref) for ref in req.recovery_nodes]
    try:
        check_parameters(
            signature_of(s.tree), req.parameters if req.HasField("parameters") else None
        )
    except SignatureError as exc:
        raise InvalidRequestError(f"parameters: {exc}") from exc
    return targets


def _check_enum(request: Message, field_name: str) -> None:
    """Refuse a number the field's enum does not define (open enums carry any number)."""
    enum = request.DESCRIPTOR.fields_by_name[field_name].enum_type
    value = getattr(request, field_name)
    if value not in enum.values_by_number:
        raise InvalidRequestError(f"{field_name}: {value} is not a {enum.full_name}")


def decide_suspend(s: OperationState, at: timestamp_pb2.Timestamp) -> list[Message]:
    require(s, "SuspendOperation")
    return [transition(s, S.SUSPENDING, at, reason="SuspendOperation")]


def decide_resume(
    s: OperationState,
    req: executive_service_pb2.ResumeOperationRequest,
    at: timestamp_pb2.Timestamp,
) -> list[Message]:
    require(s, "ResumeOperation")
    _check_enum(req, "mode")
    Mode = executive_service_pb2.ResumeOperationRequest.ResumeMode
    step_wise = s.execution_mode == ExecutionMode.EXECUTION_MODE_STEP_WISE
    if req.mode in (Mode.STEP, Mode.NEXT) and not step_wise:
        _step_outside_step_wise(s, req.mode)
    mode = ExecutionMode.EXECUTION_MODE_NORMAL if req.mode == Mode.CONTINUE else s.execution_mode
    resumed = ev.OperationResumed(execution_mode=mode, at=at)
    if req.mode == Mode.NEXT:
        # Step over the node that caused the suspend if it has not run yet (a BEFORE
        # breakpoint); once it has finished, over the next node that is selected.
        resumed.step_over = True
        last = s.run.suspend_requests[-1] if s.run.suspend_requests else None
        if last is not None and s.run.nodes[last].state in NOT_YET_RUN:
            resumed.step_over_tree_id, resumed.step_over_node_id = last
    return [
        resumed,
        *retry_events(s, at),
        *resume_events(s.run, at),
        transition(s, S.RUNNING, at, reason="ResumeOperation"),
    ]


def retry_events(s: OperationState, at: timestamp_pb2.Timestamp) -> list[ev.SkillCallRetried]:
    """The re-runs a resume decides: while SUSPENDED no skill runs (a suspension waits for
    running skills), so a call the log shows in flight then was interrupted (a restart, or a
    fork taken mid-call) and nothing runs it: it runs again, at least once in all."""
    out = []
    for call in s.run.calls_in_flight():
        why = (
            "interrupted by a restart of the executive"
            if call.call_id in s.orphaned_calls
            else "in flight at the moment the run was forked"
        )
        out.append(
            ev.SkillCallRetried(call_id=call.call_id, attempt=call.attempt + 1, reason=why, at=at)
        )
    return out


def _step_outside_step_wise(s: OperationState, mode: int) -> None:
    name = executive_service_pb2.ResumeOperationRequest.ResumeMode.Name(mode)
    raise PreconditionError(
        f"operation {s.name} is not in step-wise mode; ResumeOperation with "
        f"{name} requires EXECUTION_MODE_STEP_WISE"
    )


def decide_cancel(s: OperationState, at: timestamp_pb2.Timestamp) -> list[Message]:
    require(s, "CancelOperation")
    before = resume_events(s.run, at) if s.state == S.SUSPENDED else []
    # While SUSPENDED a call in flight has no skill running to stop (a restart or a fork
    # interrupted it; see `retry_events`): it ends canceled here.
    orphans = [
        ev.SkillCallFinished(
            call_id=c.call_id, outcome=ev.SkillCallFinished.OUTCOME_CANCELED, at=at
        )
        for c in (s.run.calls_in_flight() if s.state == S.SUSPENDED else ())
    ]
    return [*before, *orphans, transition(s, S.CANCELING, at, reason="CancelOperation")]


def decide_reset(
    s: OperationState, keep_blackboard: bool, at: timestamp_pb2.Timestamp
) -> list[Message]:
    require(s, "ResetOperation")
    return [
        ev.OperationReset(keep_blackboard=keep_blackboard, at=at),
        transition(s, S.ACCEPTED, at, reason="ResetOperation"),
    ]


def decide_delete(s: OperationState, at: timestamp_pb2.Timestamp) -> list[Message]:
    require(s, "DeleteOperation")
    return [ev.OperationDeleted(at=at)]


def _copy(message: Message) -> Message:
    out = type(message)()
    out.CopyFrom(message)
    return out
