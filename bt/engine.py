"""The behavior-tree engine: decides the next node transitions from the tree state alone.

The engine keeps no progress of its own. `Engine.tick` walks the tree from the root, looks at
each node's folded state and emits the events that move it on (select, evaluate a condition,
start a skill call, finish). Every event is applied to the state through `bt.state.apply` as it
is emitted, so the state after a tick is exactly the fold of the events it returned, and a tree
rebuilt from the log continues where it stopped.

A tick never waits: a task node emits `SkillCallStarted` and stays RUNNING until a
`SkillCallFinished` event (recorded by the caller when the skill returns) is folded in; the next
tick then finishes it. Rules that hold for every node:

- A node starts (ACCEPTED → SELECTED) only when `allow_start` is true; while the operation is
  suspending, running skills finish and composites react, but nothing new starts.
- Under cancellation a running node goes to CANCELING, its running children are cancelled, and it
  is CANCELED once none of them is active; a node that never started stays ACCEPTED.
- A failing node carries an ExtendedStatus; parents propagate their child's status.
"""

from __future__ import annotations

import contextlib
import enum
from collections.abc import Callable
from dataclasses import dataclass

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import any_list_pb2, behavior_tree_pb2
from executive_pb.intrinsic.status import extended_status_pb2
from google.protobuf import any_pb2, descriptor_pool, timestamp_pb2
from google.protobuf.message import Message

from bt import status as st
from bt.cel import CelError, compile_condition, compile_expression
from bt.model import NodeInfo, NodeKey, TreeIndex
from bt.paths import PathError, apply_assignments
from bt.signature import PARAMS_KEY, SignatureError, check_parameters, signature_of, tree_result
from bt.state import (
    PROCESS_SCOPE,
    TERMINAL_NODE_STATES,
    CondState,
    NodeState,
    Outcome,
    TreeState,
    apply,
)

ExtendedStatus = extended_status_pb2.ExtendedStatus
BehaviorTree = behavior_tree_pb2.BehaviorTree
Disabled = NodeState.ExecutionSettings
Breakpoint = behavior_tree_pb2.BehaviorTree.Breakpoint


class Pending(enum.Enum):
    """A condition result that is not known yet (its tree is still running)."""

    PENDING = "pending"
    ERROR = "error"
    CANCELED = "canceled"


ConditionResult = bool | Pending


@dataclass(frozen=True, slots=True)
class TickOptions:
    """What the operation allows this tick."""

    now: timestamp_pb2.Timestamp
    allow_start: bool = True
    cancel: bool = False
    # Step-wise execution: suspend whenever a node finishes, except strictly inside the
    # step-over subtree of a NEXT (`TreeState.step_over`).
    step_wise: bool = False


# The states `Engine._drive` can move a node on from.
_MOVABLE = frozenset(
    {
        NodeState.ACCEPTED,
        NodeState.SELECTED,
        NodeState.EVALUATING_CONDITION,
        NodeState.RUNNING,
        NodeState.CANCELING,
    }
)


class _Halt(Exception):
    """Stop the tick here: the operation suspends before anything else reacts."""


class Engine:
    """Drives one operation's trees; stateless apart from the `TreeState` it is given."""

    def __init__(
        self,
        index: TreeIndex,
        state: TreeState,
        *,
        scope: str = PROCESS_SCOPE,
        fold: Callable[[Message], None] | None = None,
    ) -> None:
        """`fold` folds each event as it is emitted; by default `bt.state.apply` into
        `state`. An owner whose state holds `state` passes its own fold (the same path its
        rebuild from the log takes), which must apply engine events to `state` as `apply`
        does: the engine reads its own effects."""
        self.index = index
        self.state = state
        self._process_scope = scope
        # The blackboard scope of the nodes being driven: the process scope, or the scope of
        # the parameterisable-tree call they run in (`TreeIndex.scopes`); switched only where
        # a call's tree is entered, so other trees pay nothing for it.
        self.scope = scope
        self._fold = fold or (lambda event: apply(state, index, event))
        self._events: list[Message] = []
        self._opts = TickOptions(now=timestamp_pb2.Timestamp())

    # -- the public step -------------------------------------------------------------------

    def tick(self, root: NodeKey, opts: TickOptions) -> list[Message]:
        """Advance the tree from `root` as far as it can go without waiting; return the events."""
        self._events = []
        self._opts = opts
        self.scope = self._scope_of(root)
        # On _Halt every event so far is applied; the next tick resumes from the state.
        with contextlib.suppress(_Halt):
            self._drive(root, opts.cancel)
        return self._events

    def settle(self, opts: TickOptions) -> list[Message]:
        """While suspending: finish the task nodes whose skill calls returned, nothing else."""
        self._events = []
        self._opts = opts
        for call in list(self.state.calls.values()):
            rt = self.state.nodes[call.key]
            if (
                not call.in_flight
                and rt.call_id == call.call_id
                and rt.state in (NodeState.RUNNING, NodeState.CANCELING)
            ):
                self.scope = self._scope_of(call.key)
                self._update_task(self.index.info(call.key), False)
        return self._events

    def _scope_of(self, key: NodeKey) -> str:
        return self.index.scopes.get(key[0], self._process_scope)

    def emit(self, event: Message) -> None:
        self._fold(event)
        self._events.append(event)

    # -- node lifecycle ----------------------------------------------------------------------

    def _drive(self, key: NodeKey, cancel: bool) -> int:
        """Move one node on as far as possible; return its state afterwards."""
        rt = self.state.nodes[key]
        if rt.state not in _MOVABLE:
            return rt.state  # finished, or suspended: nothing to do (the common case)
        if rt.state == NodeState.ACCEPTED:
            if cancel or not self._opts.allow_start:
                return rt.state
            self._set_state(key, NodeState.SELECTED)
            if self.state.step_over_pending:
                self.emit(ev.StepOverStarted(tree_id=key[0], node_id=key[1]))
            if self.index.info(key).node.decorators.breakpoint == Breakpoint.BEFORE:
                self._suspend(
                    key,
                    ev.SuspendRequested.KIND_BREAKPOINT_BEFORE,
                    f"breakpoint before node {self._name(self.index.info(key))}",
                )
        if rt.state in (NodeState.SELECTED, NodeState.EVALUATING_CONDITION):
            self._enter(key, cancel)
        if rt.state in (NodeState.RUNNING, NodeState.CANCELING):
            if cancel and rt.state == NodeState.RUNNING:
                self._set_state(key, NodeState.CANCELING)
            self._update(key, cancel)
            if cancel and rt.state == NodeState.CANCELING and not self._has_active_child(key):
                self._finish(key, NodeState.CANCELED)
        return rt.state

    def _enter(self, key: NodeKey, cancel: bool) -> None:
        """SELECTED → (condition) → RUNNING, or straight to a result."""
        info = self.index.info(key)
        settings = info.node.decorators.execution_settings
        if settings.mode == Disabled.DISABLED:
            self._finish_disabled(info)
            return
        if "decorators.condition" in info.conditions:
            if self.state.nodes[key].state == NodeState.SELECTED:
                self._set_state(key, NodeState.EVALUATING_CONDITION)
            result = self._evaluate(info, "decorators.condition", cancel)
            if result is Pending.PENDING:
                return
            if result is Pending.CANCELED:
                self._finish(key, NodeState.CANCELED)
                return
            if result is Pending.ERROR:
                self._fail(key, self._condition_error(info, "decorators.condition"))
                return
            if not result:
                status = st.node_status(
                    f"condition of node {self._name(info)} not satisfied",
                    tree_id=key[0],
                    node_id=key[1],
                )
                self._finish(key, NodeState.FAILED, NodeState.FAILED_CONDITION, status)
                return
        self._set_state(key, NodeState.RUNNING)

    def _finish_disabled(self, info: NodeInfo) -> None:
        settings = info.node.decorators.execution_settings
        wanted = settings.disabled_result_state
        parent_kind = self.index.info(info.parent).kind if info.parent else ""
        fail = wanted == Disabled.FAILED or (
            wanted == Disabled.DISABLED_RESULT_STATE_UNSPECIFIED and parent_kind == "fallback"
        )
        if fail:
            self._fail(
                info.key,
                st.node_status(
                    f"node {self._name(info)} is disabled", tree_id=info.key[0], node_id=info.key[1]
                ),
            )
        else:
            self._finish(info.key, NodeState.SUCCEEDED)

    def _update(self, key: NodeKey, cancel: bool) -> None:
        info = self.index.nodes[key]
        _UPDATERS[info.kind](self, info, cancel)

    def _set_state(self, key: NodeKey, to_state: int) -> None:
        rt = self.state.nodes[key]
        self.emit(
            ev.NodeStateChanged(
                tree_id=key[0],
                node_id=key[1],
                from_state=rt.state,
                to_state=to_state,
                at=self._opts.now,
            )
        )

    def _finish(
        self,
        key: NodeKey,
        to_state: int,
        reason: int = NodeState.FAILED_EXECUTION,
        status: ExtendedStatus | None = None,
    ) -> None:
        rt = self.state.nodes[key]
        event = ev.NodeStateChanged(
            tree_id=key[0],
            node_id=key[1],
            from_state=rt.state,
            to_state=to_state,
            at=self._opts.now,
        )
        if to_state == NodeState.FAILED:
            event.failure_reason = reason
            if status is not None:
                event.status.CopyFrom(status)
        self.emit(event)
        if to_state == NodeState.FAILED:
            self._emit_failure_status(self.index.info(key), status)
        if to_state in (NodeState.SUCCEEDED, NodeState.FAILED) and self._opts.allow_start:
            self._maybe_pause_after(key)

    def _maybe_pause_after(self, key: NodeKey) -> None:
        info = self.index.info(key)
        if info.node.decorators.breakpoint == Breakpoint.AFTER:
            self._suspend(
                key,
                ev.SuspendRequested.KIND_BREAKPOINT_AFTER,
                f"breakpoint after node {self._name(info)}",
            )
        if self._opts.step_wise and not self._stepping_over(key):
            self._suspend(
                key, ev.SuspendRequested.KIND_STEP, f"step-wise: node {self._name(info)} finished"
            )

    def _stepping_over(self, key: NodeKey) -> bool:
        scope = self.state.step_over
        return scope is not None and key != scope and key in set(self.index.descendants(scope))

    def _suspend(self, key: NodeKey, kind: int, reason: str) -> None:
        """Ask the operation to suspend at this node, and stop the tick before anyone reacts."""
        self.emit(ev.SuspendRequested(tree_id=key[0], node_id=key[1], reason=reason, kind=kind))
        raise _Halt

    def _fail(self, key: NodeKey, status: ExtendedStatus) -> None:
        self._finish(key, NodeState.FAILED, NodeState.FAILED_EXECUTION, status)

    def _finish_like(self, key: NodeKey, child: NodeKey) -> None:
        """Finish `key` with its child's result (and status)."""
        crt = self.state.nodes[child]
        if crt.state == NodeState.FAILED:
            self._fail(key, crt.status or ExtendedStatus())
        else:
            self._finish(key, crt.state)

    def _emit_failure_status(self, info: NodeInfo, status: ExtendedStatus | None) -> None:
        decorators = info.node.decorators
        if not decorators.HasField("on_failure"):
            return
        settings = decorators.on_failure.emit_extended_status
        if not settings.to_blackboard_key:
            return
        if settings.HasField("extended_status"):
            written = ExtendedStatus()
            written.CopyFrom(settings.extended_status)
            if status is not None and status != settings.extended_status:
                written.context.append(status)
        else:
            written = status or ExtendedStatus()
        self._set_value(settings.to_blackboard_key, written)

    def _has_active_child(self, key: NodeKey) -> bool:
        info = self.index.info(key)
        roots = [self.index.root(t) for t in info.condition_trees.values()]
        for child in [*info.children, *roots]:
            s = self.state.nodes[child].state
            if s not in TERMINAL_NODE_STATES and s != NodeState.ACCEPTED:
                return True
        if info.kind == "task":
            call = self.state.calls.get(self.state.nodes[key].call_id)
            return call is not None and call.in_flight
        return False

    # -- composites --------------------------------------------------------------------------

    def _update_sequence(self, info: NodeInfo, cancel: bool) -> None:
        nodes = self.state.nodes
        for child in info.children:
            if nodes[child].state == NodeState.SUCCEEDED:
                continue  # done in an earlier tick (`_drive` would change nothing)
            s = self._drive(child, cancel)
            if s == NodeState.SUCCEEDED:
                continue
            if s == NodeState.FAILED:
                self._finish_like(info.key, child)
            return
        self._finish(info.key, NodeState.SUCCEEDED)

    def _update_parallel(self, info: NodeInfo, cancel: bool) -> None:
        nodes = self.state.nodes
        # Once a child has failed (in an earlier tick or this one) the rest are cancelled.
        failed = any(nodes[c].state == NodeState.FAILED for c in info.children)
        for child in info.children:
            if self._drive(child, cancel or failed) == NodeState.FAILED:
                failed = True
        if failed:
            for child in info.children:
                self._drive(child, True)
            if not self._has_active_child(info.key):
                statuses = [
                    self.state.nodes[c].status or ExtendedStatus()
                    for c in info.children
                    if self.state.nodes[c].state == NodeState.FAILED
                ]
                self._fail(info.key, st.collect(statuses, tree_id=info.key[0], node_id=info.key[1]))
            return
        if all(self.state.nodes[c].state == NodeState.SUCCEEDED for c in info.children):
            self._finish(info.key, NodeState.SUCCEEDED)

    def _update_sub_tree(self, info: NodeInfo, cancel: bool) -> None:
        if not info.children:
            self._finish(info.key, NodeState.SUCCEEDED)
            return
        if self._drive(info.children[0], cancel) in (NodeState.SUCCEEDED, NodeState.FAILED):
            self._finish_like(info.key, info.children[0])

    def _update_selector(self, info: NodeInfo, cancel: bool) -> None:
        chosen = next(
            (c for c in info.children if self.state.nodes[c].state != NodeState.ACCEPTED), None
        )
        if chosen is None:
            for i, child in enumerate(info.children):
                path, owner = self._selector_guard(info, i)
                if not (path and self._may_evaluate(owner, path, cancel)) and (
                    cancel or not self._opts.allow_start
                ):
                    return
                result = self._evaluate(owner, path, cancel) if path else True
                if result is Pending.PENDING or result is Pending.CANCELED:
                    return
                if result is Pending.ERROR:
                    self._fail(info.key, self._condition_error(owner, path))
                    return
                if result:
                    chosen = child
                    break
            else:
                self._fail(
                    info.key,
                    st.node_status(
                        f"no branch of selector {self._name(info)} has a satisfied condition",
                        tree_id=info.key[0],
                        node_id=info.key[1],
                    ),
                )
                return
        if self._drive(chosen, cancel) in (NodeState.SUCCEEDED, NodeState.FAILED):
            self._finish_like(info.key, chosen)

    def _selector_guard(self, info: NodeInfo, i: int) -> tuple[str, NodeInfo]:
        """The condition guarding branch i: on the selector, or (deprecated form) on the child."""
        if info.node.selector.branches:
            path = f"branches[{i}].condition"
            return (path if path in info.conditions else ""), info
        child = self.index.info(info.children[i])
        path = "decorators.condition"
        return (path if path in child.conditions else ""), child

    def _update_fallback(self, info: NodeInfo, cancel: bool) -> None:
        statuses: list[ExtendedStatus] = []
        guarded = bool(info.conditions)
        for i, child in enumerate(info.children):
            crt = self.state.nodes[child]
            if crt.state == NodeState.FAILED:
                statuses.append(crt.status or ExtendedStatus())  # tried in an earlier tick
                continue
            path = f"tries[{i}].condition" if guarded else ""
            if crt.state == NodeState.ACCEPTED and path in info.conditions:
                if not self._may_evaluate(info, path, cancel):
                    return
                result = self._evaluate(info, path, cancel)
                if result is Pending.PENDING or result is Pending.CANCELED:
                    return
                if result is Pending.ERROR:
                    self._fail(info.key, self._condition_error(info, path))
                    return
                if not result:
                    continue
            s = self._drive(child, cancel)
            if s == NodeState.SUCCEEDED:
                self._finish(info.key, NodeState.SUCCEEDED)
                return
            if s != NodeState.FAILED:
                return
            statuses.append(crt.status or ExtendedStatus())
        self._fail(
            info.key,
            st.node_status(
                f"every try of fallback {self._name(info)} failed",
                tree_id=info.key[0],
                node_id=info.key[1],
                context=statuses,
            ),
        )

    def _update_branch(self, info: NodeInfo, cancel: bool) -> None:
        branch = info.node.branch
        if "if" in info.conditions:
            result = self._evaluate(info, "if", cancel)
            if result is Pending.PENDING or result is Pending.CANCELED:
                return
            if result is Pending.ERROR:
                self._fail(info.key, self._condition_error(info, "if"))
                return
        else:
            result = False
        field = "then" if result else "else"
        if not branch.HasField(field):
            self._finish(info.key, NodeState.SUCCEEDED)
            return
        child = (info.key[0], getattr(branch, field).id)
        if self._drive(child, cancel) in (NodeState.SUCCEEDED, NodeState.FAILED):
            self._finish_like(info.key, child)

    def _update_retry(self, info: NodeInfo, cancel: bool) -> None:
        retry = info.node.retry
        rt = self.state.nodes[info.key]
        if rt.counter is None:
            self._set_counter(info, 0, retry.retry_counter_blackboard_key)
        if not retry.HasField("child"):
            self._finish(info.key, NodeState.SUCCEEDED)
            return
        child = (info.key[0], retry.child.id)
        recovery = (info.key[0], retry.recovery.id) if retry.HasField("recovery") else None
        while True:
            s = self._drive(child, cancel)
            if s == NodeState.SUCCEEDED:
                self._finish(info.key, NodeState.SUCCEEDED)
                return
            if s != NodeState.FAILED:
                return
            tries = (rt.counter or 0) + 1
            if retry.max_tries > 0 and tries >= retry.max_tries:
                self._finish_like(info.key, child)
                return
            if recovery is not None:
                rs = self._drive(recovery, cancel)
                if rs == NodeState.FAILED:
                    self._finish_like(info.key, recovery)
                    return
                if rs != NodeState.SUCCEEDED:
                    return
            if cancel or not self._opts.allow_start:
                return
            self.emit(ev.NodeChildrenReset(tree_id=info.key[0], node_id=info.key[1]))
            self._set_counter(info, tries, retry.retry_counter_blackboard_key)

    def _update_loop(self, info: NodeInfo, cancel: bool) -> None:
        loop = info.node.loop
        rt = self.state.nodes[info.key]
        if rt.counter is None and not self._start_loop(info):
            return
        if not loop.HasField("do"):
            self._finish(info.key, NodeState.SUCCEEDED)
            return
        body = (info.key[0], loop.do.id)
        while True:
            count = rt.counter or 0
            if self.state.nodes[body].state == NodeState.ACCEPTED:
                if not self._may_evaluate(info, "while", cancel):
                    return
                go_on = self._loop_may_continue(info, count, cancel)
                if go_on is not True:
                    if go_on is False:
                        self._finish(info.key, NodeState.SUCCEEDED)
                    return
            s = self._drive(body, cancel)
            if s == NodeState.FAILED:
                self._finish_like(info.key, body)
                return
            if s != NodeState.SUCCEEDED:
                return
            self._set_counter(info, count + 1, "")
            if loop.max_times and count + 1 >= loop.max_times:
                self._finish(info.key, NodeState.SUCCEEDED)
                return
            self.emit(ev.NodeChildrenReset(tree_id=info.key[0], node_id=info.key[1]))

    def _start_loop(self, info: NodeInfo) -> bool:
        """First entry: fix the for_each items, set the counter. False if that failed."""
        loop = info.node.loop
        if loop.WhichOneof("loop_type") == "for_each":
            items = self._loop_items(info)
            if items is None:
                return False
            self.emit(ev.LoopItemsGenerated(tree_id=info.key[0], node_id=info.key[1], items=items))
        self._set_counter(info, 0, "")
        return True

    def _loop_items(self, info: NodeInfo) -> list[any_pb2.Any] | None:
        for_each = info.node.loop.for_each
        if for_each.WhichOneof("for_each_generator_type") == "protos":
            return list(for_each.protos.items)
        try:
            value = compile_expression(for_each.generator_cel_expression).evaluate_any(
                self._variables()
            )
        except CelError as exc:
            self._fail(
                info.key,
                st.node_status(
                    f"for_each generator of loop {self._name(info)} failed: {exc}",
                    tree_id=info.key[0],
                    node_id=info.key[1],
                    code=st.CONDITION_ERROR,
                ),
            )
            return None
        return _as_items(value)

    def _loop_may_continue(self, info: NodeInfo, count: int, cancel: bool) -> bool | None:
        """Before iteration `count`: True to run it, False when the loop is done, None to wait."""
        loop = info.node.loop
        if loop.max_times and count >= loop.max_times:
            return False
        if loop.loop_counter_blackboard_key:
            # The blackboard counter is the index of the iteration about to run.
            self._set_value(loop.loop_counter_blackboard_key, _int64(count))
        items = self.state.nodes[info.key].loop_items
        if items is not None:
            if count >= len(items):
                return False
            self._set_value(loop.for_each.value_blackboard_key, items[count])
        if "while" in info.conditions:
            result = self._evaluate(info, "while", cancel)
            if result is Pending.PENDING or result is Pending.CANCELED:
                return None
            if result is Pending.ERROR:
                self._fail(info.key, self._condition_error(info, "while"))
                return None
            return bool(result)
        return True

    def _set_counter(self, info: NodeInfo, value: int, blackboard_key: str) -> None:
        self.emit(ev.NodeCounterChanged(tree_id=info.key[0], node_id=info.key[1], value=value))
        if blackboard_key:
            self._set_value(blackboard_key, _int64(value))

    # -- leaves ------------------------------------------------------------------------------

    def _update_task(self, info: NodeInfo, cancel: bool) -> None:
        called = self.index.called_tree(info.key)
        if called is not None:
            self._update_tree_call(info, called, cancel)
            return
        rt = self.state.nodes[info.key]
        if not rt.call_id:
            if cancel:
                self._finish(info.key, NodeState.CANCELED)
            else:
                self._start_call(info)
            return
        call = self.state.calls[rt.call_id]
        if call.in_flight:
            if cancel and not call.cancel_requested:
                self.emit(ev.SkillCallCancelRequested(call_id=call.call_id, at=self._opts.now))
            return
        if call.outcome == Outcome.OUTCOME_SUCCEEDED:
            name = info.node.task.call_behavior.return_value_name
            if name and call.result is not None:
                self._set_value(name, call.result)
            self._finish(info.key, NodeState.SUCCEEDED)
        elif call.outcome == Outcome.OUTCOME_CANCELED:
            self._finish(info.key, NodeState.CANCELED)
        else:
            self._fail(
                info.key,
                _pointing_at(info, call.status)
                if call.status
                else st.node_status(
                    f"skill {call.skill_id} failed",
                    tree_id=info.key[0],
                    node_id=info.key[1],
                    code=st.SKILL_FAILED,
                ),
            )

    def _effective_parameters(self, info: NodeInfo) -> any_pb2.Any | None:
        """The call's parameters with its assignments applied (§5.16); None after failing the
        node because an assignment could not be applied."""
        behavior = info.node.task.call_behavior
        try:
            values = [
                (a.parameter_path, compile_expression(a.cel_expression).evaluate(self._variables()))
                for a in behavior.assignments
            ]
            return apply_assignments(behavior.parameters, values) if values else behavior.parameters
        except (CelError, PathError, LookupError) as exc:
            self._fail(
                info.key,
                st.node_status(
                    f"parameters of node {self._name(info)} could not be assigned: {exc}",
                    tree_id=info.key[0],
                    node_id=info.key[1],
                    code=st.ASSIGNMENT_ERROR,
                ),
            )
            return None

    def _start_call(self, info: NodeInfo) -> None:
        behavior = info.node.task.call_behavior
        params = self._effective_parameters(info)
        if params is None:
            return
        call_id = f"call-{self.state.calls_started + 1}"
        self.emit(
            ev.SkillCallStarted(
                call_id=call_id,
                tree_id=info.key[0],
                node_id=info.key[1],
                skill_id=behavior.skill_id,
                parameters=params,
                at=self._opts.now,
            )
        )

    def _update_tree_call(self, info: NodeInfo, called: BehaviorTree, cancel: bool) -> None:
        """A task node calling a parameterisable tree (§5.23): runs the tree's instance like a
        sub-tree, in the call's own scope, with the effective parameters as `params` there;
        the tree's return value is the call's result."""
        root = info.children[0]
        if self.state.nodes[root].state == NodeState.ACCEPTED and not cancel:
            if not self._opts.allow_start:
                return
            if not self._pass_parameters(info, called):
                return
        outer, self.scope = self.scope, self.index.scopes[called.tree_id]
        try:
            s = self._drive(root, cancel)
        finally:
            self.scope = outer
        if s == NodeState.FAILED:
            self._finish_like(info.key, root)
        elif s == NodeState.SUCCEEDED:
            self._finish_tree_call(info, called)

    def _pass_parameters(self, info: NodeInfo, called: BehaviorTree) -> bool:
        behavior = info.node.task.call_behavior
        params = self._effective_parameters(info)
        if params is None:
            return False
        given = params if behavior.HasField("parameters") else None
        try:
            check_parameters(signature_of(called), given)
        except SignatureError as exc:
            self._fail(info.key, self._call_status(info, f"parameters: {exc}"))
            return False
        if given is not None:
            scope = self.index.scopes[called.tree_id]
            self.emit(ev.BlackboardValueSet(scope=scope, key=PARAMS_KEY, value=given))
        return True

    def _finish_tree_call(self, info: NodeInfo, called: BehaviorTree) -> None:
        name = info.node.task.call_behavior.return_value_name
        if called.return_value_expression:
            variables = self.state.scope(self.index.scopes[called.tree_id])
            try:
                result = tree_result(called, variables)
            except CelError as exc:
                self._fail(info.key, self._call_status(info, f"return value: {exc}"))
                return
            if name:
                self._set_value(name, result)
        self._finish(info.key, NodeState.SUCCEEDED)

    def _call_status(self, info: NodeInfo, problem: str) -> ExtendedStatus:
        skill_id = info.node.task.call_behavior.skill_id
        return st.node_status(
            f"node {self._name(info)} calling parameterised tree {skill_id!r}: {problem}",
            tree_id=info.key[0],
            node_id=info.key[1],
            code=st.SKILL_FAILED,
        )

    def _update_debug(self, info: NodeInfo, cancel: bool) -> None:
        rt = self.state.nodes[info.key]
        if cancel:
            self._finish(info.key, NodeState.CANCELED)
        elif not info.node.debug.HasField("suspend"):
            self._finish(info.key, NodeState.SUCCEEDED)
        elif not rt.suspend_requested:
            self._suspend(
                info.key,
                ev.SuspendRequested.KIND_DEBUG_NODE,
                f"debug node {self._name(info)} suspends the operation",
            )
        elif self._opts.allow_start:
            if info.node.debug.suspend.fail_on_resume:
                self._fail(
                    info.key,
                    st.node_status(
                        f"debug node {self._name(info)} fails on resume",
                        tree_id=info.key[0],
                        node_id=info.key[1],
                        code=st.DEBUG_FAIL_ON_RESUME,
                    ),
                )
            else:
                self._finish(info.key, NodeState.SUCCEEDED)

    def _update_fail(self, info: NodeInfo, cancel: bool) -> None:
        settings = info.node.decorators.on_failure.emit_extended_status
        if settings.HasField("extended_status"):
            status = ExtendedStatus()
            status.CopyFrom(settings.extended_status)
            if not status.HasField("related_to"):
                status.related_to.behavior_tree_node.tree_id = info.key[0]
                status.related_to.behavior_tree_node.node_id = info.key[1]
        else:
            status = st.node_status(
                f"fail node {self._name(info)}",
                tree_id=info.key[0],
                node_id=info.key[1],
                code=st.FAIL_NODE,
            )
        self._finish(info.key, NodeState.FAILED, NodeState.FAILED_EXECUTION, status)

    def _update_data(self, info: NodeInfo, cancel: bool) -> None:
        data = info.node.data
        if data.WhichOneof("operation_type") == "remove":
            key = data.remove.blackboard_key
            if key in self.state.scope(self.scope):
                self.emit(ev.BlackboardValueDeleted(scope=self.scope, key=key))
            self._finish(info.key, NodeState.SUCCEEDED)
            return
        update = data.create_or_update
        try:
            value = self._data_value(update)
        except (CelError, LookupError) as exc:
            self._fail(
                info.key,
                st.node_status(
                    f"data node {self._name(info)} could not compute "
                    f"{update.blackboard_key!r}: {exc}",
                    tree_id=info.key[0],
                    node_id=info.key[1],
                    code=st.DATA_ERROR,
                ),
            )
            return
        self._set_value(update.blackboard_key, value)
        self._finish(info.key, NodeState.SUCCEEDED)

    def _data_value(self, update: NodeState.Decorators) -> any_pb2.Any:  # type: ignore[name-defined]
        kind = update.WhichOneof("input_type")
        if kind == "cel_expression":
            return compile_expression(update.cel_expression).evaluate_any(self._variables())
        if kind == "protos":
            packed = any_pb2.Any()
            packed.Pack(update.protos)
            return packed
        type_name = update.proto.type_url.rsplit("/", 1)[-1]
        try:
            descriptor_pool.Default().FindMessageTypeByName(type_name)
        except KeyError as exc:
            raise LookupError(f"unknown message type {type_name!r}") from exc
        return update.proto

    # -- conditions --------------------------------------------------------------------------

    def _may_evaluate(self, info: NodeInfo, path: str, cancel: bool) -> bool:
        """Whether a composite may go on to evaluate its condition at `path` now: always when
        it may start nodes; under cancellation (or while suspending) only a condition already
        begun (a condition tree, or a part of one, still running must be brought to its end)."""
        if not cancel and self._opts.allow_start:
            return True
        conditions = self.state.conditions
        prefix = path + "."
        return any(
            (info.key[0], info.key[1], p) in conditions
            for p in info.all_conditions
            if p == path or p.startswith(prefix)
        )

    def _evaluate(self, info: NodeInfo, path: str, cancel: bool) -> ConditionResult:
        """Evaluate (or continue evaluating) the condition at `path` of a node."""
        ckey = (info.key[0], info.key[1], path)
        known = self.state.conditions.get(ckey)
        if known is not None and known.state == CondState.FINISHED:
            return bool(known.satisfied)
        if known is not None and known.state == CondState.ERROR:
            return Pending.ERROR
        cond = info.all_conditions[path]
        kind = cond.WhichOneof("condition_type")
        if kind == "behavior_tree":
            return self._evaluate_tree(info, path, cancel)
        if kind in ("all_of", "any_of"):
            result = self._evaluate_compound(info, path, kind, cancel)
        elif kind == "not":
            inner = self._evaluate(info, f"{path}.not", cancel)
            result = inner if isinstance(inner, Pending) else not inner
        elif kind == "status_match":
            result = self._status_matches(cond.status_match)
        else:
            try:
                program = compile_condition(cond.blackboard)
                result = program.evaluate_bool(self._variables())
            except CelError as exc:
                self._condition_finished(ckey, error=str(exc))
                return Pending.ERROR
        if result is Pending.ERROR:
            self._condition_finished(ckey, error="a part of the condition failed")
        elif not isinstance(result, Pending):
            self._condition_finished(ckey, satisfied=result)
        return result

    def _evaluate_compound(
        self, info: NodeInfo, path: str, kind: str, cancel: bool
    ) -> ConditionResult:
        parts = getattr(info.all_conditions[path], kind).conditions
        decisive = kind == "any_of"  # the value that ends the evaluation early
        for i in range(len(parts)):
            result = self._evaluate(info, f"{path}.{kind}[{i}]", cancel)
            if isinstance(result, Pending) or result == decisive:
                return result
        return not decisive

    def _evaluate_tree(self, info: NodeInfo, path: str, cancel: bool) -> ConditionResult:
        ckey = (info.key[0], info.key[1], path)
        root = self.index.root(info.condition_trees[path])
        if ckey not in self.state.conditions:
            if cancel:
                return Pending.CANCELED  # never started: nothing to wait for
            if not self._opts.allow_start:
                return Pending.PENDING
            self.emit(
                ev.ConditionEvaluated(
                    tree_id=ckey[0], node_id=ckey[1], path=path, state=CondState.EVALUATING
                )
            )
        s = self._drive(root, cancel)
        if s in (NodeState.SUCCEEDED, NodeState.FAILED):
            self._condition_finished(ckey, satisfied=s == NodeState.SUCCEEDED)
            return s == NodeState.SUCCEEDED
        if s == NodeState.CANCELED or (cancel and s == NodeState.ACCEPTED):
            self.emit(
                ev.ConditionEvaluated(
                    tree_id=ckey[0], node_id=ckey[1], path=path, state=CondState.CANCELED
                )
            )
            return Pending.CANCELED
        return Pending.PENDING

    def _condition_finished(
        self, ckey: tuple[str, int, str], *, satisfied: bool = False, error: str = ""
    ) -> None:
        event = ev.ConditionEvaluated(
            tree_id=ckey[0],
            node_id=ckey[1],
            path=ckey[2],
            state=CondState.ERROR if error else CondState.FINISHED,
            satisfied=satisfied,
        )
        if error:
            event.error.CopyFrom(
                st.node_status(
                    f"condition {ckey[2]} failed: {error}",
                    tree_id=ckey[0],
                    node_id=ckey[1],
                    code=st.CONDITION_ERROR,
                )
            )
        self.emit(event)

    def _condition_error(self, info: NodeInfo, path: str) -> ExtendedStatus:
        known = self.state.conditions.get((info.key[0], info.key[1], path))
        if known is not None and known.error is not None:
            return known.error
        return st.node_status(
            f"condition {path} of node {self._name(info)} failed",
            tree_id=info.key[0],
            node_id=info.key[1],
            code=st.CONDITION_ERROR,
        )

    def _status_matches(self, match: NodeState.Decorators) -> bool:  # type: ignore[name-defined]
        value = self.state.scope(self.scope).get(match.blackboard_key)
        found = ExtendedStatus()
        if value is None or not value.Unpack(found):
            return False
        want = match.status_code
        return (not want.component or want.component == found.status_code.component) and (
            want.code == 0 or want.code == found.status_code.code
        )

    # -- helpers -----------------------------------------------------------------------------

    def _variables(self) -> dict[str, any_pb2.Any]:
        return self.state.scope(self.scope)

    def _set_value(self, key: str, value: Message) -> None:
        packed = value if isinstance(value, any_pb2.Any) else _pack(value)
        self.emit(ev.BlackboardValueSet(scope=self.scope, key=key, value=packed))

    @staticmethod
    def _name(info: NodeInfo) -> str:
        node = info.node
        label = f"{node.name!r} " if node.name else ""
        return f"{label}({info.key[0]}:{info.key[1]})"


# Each node kind's update, by `NodeInfo.kind` (a dict lookup per node driven, not a getattr).
_UPDATERS = {
    name.removeprefix("_update_"): method
    for name, method in vars(Engine).items()
    if name.startswith("_update_")
}


def _pointing_at(info: NodeInfo, status: ExtendedStatus) -> ExtendedStatus:
    """A skill's status, related to the task node that called it (unless it says otherwise)."""
    out = ExtendedStatus()
    out.CopyFrom(status)
    if not out.HasField("related_to"):
        out.related_to.behavior_tree_node.tree_id = info.key[0]
        out.related_to.behavior_tree_node.node_id = info.key[1]
    return out


def _pack(message: Message) -> any_pb2.Any:
    packed = any_pb2.Any()
    packed.Pack(message)
    return packed


def _int64(value: int) -> Message:
    from google.protobuf import wrappers_pb2

    return wrappers_pb2.Int64Value(value=value)


def _as_items(value: any_pb2.Any) -> list[any_pb2.Any]:
    """The elements of a list value produced by a for_each generator."""
    items = any_list_pb2.AnyList()
    if value.Unpack(items):
        return list(items.items)
    from google.protobuf import struct_pb2

    values = struct_pb2.ListValue()
    if value.Unpack(values):
        return [_pack(v) for v in values.values]
    return [value]


def suspend_events(state: TreeState, now: timestamp_pb2.Timestamp) -> list[Message]:
    """Node transitions when the operation becomes SUSPENDED: nodes in progress show SUSPENDED."""
    return [
        ev.NodeStateChanged(
            tree_id=k[0], node_id=k[1], from_state=rt.state, to_state=NodeState.SUSPENDED, at=now
        )
        for k, rt in state.nodes.items()
        if rt.state == NodeState.RUNNING
    ]


def resume_events(state: TreeState, now: timestamp_pb2.Timestamp) -> list[Message]:
    """Node transitions when a suspended operation resumes: SUSPENDED nodes run again."""
    return [
        ev.NodeStateChanged(
            tree_id=k[0], node_id=k[1], from_state=rt.state, to_state=NodeState.RUNNING, at=now
        )
        for k, rt in state.nodes.items()
        if rt.state == NodeState.SUSPENDED
    ]
