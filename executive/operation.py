"""One live operation: commands in, events appended, state folded, skills called.

The `Operation` is the single writer of its stream. Under its lock it decides (a command, or the
engine's next step), appends the events with the stream's expected version, and only then lets
anything act on them: skills are started and cancelled after the events that decided it are
durable. Readers get a view rendered from committed state only.
"""

from __future__ import annotations

import asyncio
import copy
import logging
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import executive_execution_mode_pb2, run_metadata_pb2
from executive_pb.intrinsic.status import extended_status_pb2
from google.protobuf import any_pb2, timestamp_pb2
from google.protobuf.message import Message
from google.rpc import code_pb2

from bt.cel import CelError
from bt.engine import Engine, TickOptions, suspend_events
from bt.signature import tree_result
from bt.state import NodeState, SkillCall
from bt.status import node_status
from eventstore import ANY_VERSION, Recorder
from executive import codec
from executive.aggregate import (
    OperationState,
    evolve,
    fold,
    observe,
    stream_name,
    transition,
)
from executive.controls import abandon_status
from executive.errors import ExecutiveError
from executive.history import operation_events
from executive.lifecycle import TERMINAL
from executive.recovery import RecoveryPolicy, recovery_events
from executive.resources import bound_handles
from executive.views import run_metadata
from skills import SkillCanceled, SkillContext, SkillError, SkillRegistry, skill_status

if TYPE_CHECKING:
    from executive.application import Clock
    from executive.world import WorldHost  # imports pydrake: only where a world is used

S = run_metadata_pb2.RunMetadata.State
ExecutionMode = executive_execution_mode_pb2.ExecutionMode
Outcome = ev.SkillCallFinished
ExtendedStatus = extended_status_pb2.ExtendedStatus
Decide = Callable[[OperationState, timestamp_pb2.Timestamp], Sequence[Message]]

log = logging.getLogger("executive.operation")

AT_REST_STREAM = "executive-at-rest"
SKILL_RAISED = 100
SKILL_TIMED_OUT = 101


class Operation:
    """A live operation and the tasks running its skills."""

    def __init__(
        self,
        state: OperationState,
        *,
        store: Recorder,
        skills: SkillRegistry,
        clock: Clock,
        world: WorldHost | None = None,
    ) -> None:
        self.state = state
        self._store = store
        self._skills = skills
        self._world = world
        self._clock = clock
        self._lock = asyncio.Lock()
        self._changed = asyncio.Condition()
        self._calls: dict[str, tuple[asyncio.Task[None], SkillContext]] = {}
        self._view: run_metadata_pb2.RunMetadata | None = None
        self._view_state: OperationState | None = None
        self._view_version = -1
        self._view_blackboard: dict[str, dict[str, any_pb2.Any]] = {}
        self._deciding = False
        # Finished and not folded yet (start-up took it at rest): `state` has only what the
        # operation is listed by, and the view is the summary's, if there is one.
        self._folded = True
        self._at_rest: ev.OperationAtRest | None = None

    @classmethod
    def at_rest(cls, summary: ev.OperationAtRest, **parts: object) -> Operation:
        """A finished operation from its summary; folded from its stream on first need."""
        state = OperationState(
            name=summary.name,
            version=summary.version,
            state=summary.metadata.operation_state,
            error=summary.error if summary.HasField("error") else None,
            error_code=summary.error_code,
            result=summary.result if summary.has_result else None,
            plan_id=summary.plan_id,
        )
        op = cls(state, **parts)  # type: ignore[arg-type]
        op._folded = False
        op._at_rest = summary
        return op

    @classmethod
    def finished(cls, lifecycle: OperationState, **parts: object) -> Operation:
        """A finished operation without a summary, from the fold of its lifecycle events
        (`aggregate.fold_lifecycle`, with the stream's version); folded from its stream on
        first need, its view (`viewable`) included."""
        op = cls(lifecycle, **parts)  # type: ignore[arg-type]
        op._folded = False
        return op

    @property
    def folded(self) -> bool:
        """Whether `state` is the fold of the whole stream (false: taken at rest)."""
        return self._folded

    @property
    def needs_view(self) -> bool:
        """Taken at rest without a summary: `metadata()` needs `viewable()` first."""
        return not self._folded and self._at_rest is None

    async def loaded(self) -> Operation:
        """This operation with its whole state folded (for commands and blackboard reads)."""
        if not self._folded:
            await self._fold(record_summary=False)
        return self

    async def viewable(self) -> Operation:
        """This operation ready to show (`metadata()`): a finished one that start-up took
        without a summary is folded now, and its summary recorded, so that the next start-up
        takes it at rest with its view."""
        if self.needs_view:
            await self._fold(record_summary=True)
        return self

    async def _fold(self, *, record_summary: bool) -> None:
        async with self._lock:  # one fold, and no commit while it reads
            if self._folded:
                return
            self._take(fold(await operation_events(self._store, self.name)))
            if record_summary and self.state.state in TERMINAL:
                await self._record_at_rest(self.metadata())

    def take_fold(self, state: OperationState) -> bool:
        """Take `state`, a fold of this operation's whole stream read elsewhere (a scan for
        many operations at once), if this one is not folded yet and `state` is of its
        current version; whether it was taken."""
        if self._folded or self._lock.locked() or state.version != self.state.version:
            return False
        self._take(state)
        return True

    def _take(self, state: OperationState) -> None:
        self.state, self._folded, self._at_rest, self._view_version = state, True, None, -1

    @property
    def name(self) -> str:
        return self.state.name

    # -- reading -------------------------------------------------------------------------------

    def metadata(self) -> run_metadata_pb2.RunMetadata:
        """The RunMetadata of the committed state (never of a step still being appended)."""
        if self.needs_view:
            raise AssertionError(f"operation {self.name} has no view yet: await viewable()")
        if self._at_rest is not None and self._view_version != self.state.version:
            self._view = self._at_rest.metadata
            self._view_state = copy.copy(self.state)
            self._view_version = self.state.version
        elif not self._deciding and self._view_version != self.state.version:
            self._view = run_metadata(self.state)
            self._view_state = copy.copy(self.state)
            # The tree state is changed in place while a step is decided: keep the blackboard
            # as committed (values are replaced, never changed, so copying the dicts suffices).
            self._view_blackboard = {
                scope: dict(values) for scope, values in self.state.run.blackboard.items()
            }
            self._view_version = self.state.version
        assert self._view is not None
        return self._view

    def committed_blackboard(self) -> dict[str, dict[str, any_pb2.Any]]:
        """The blackboard of the committed state, by scope (what blackboard reads show)."""
        if not self._folded:
            raise AssertionError("load the operation first (Operation.loaded)")
        self.metadata()
        return self._view_blackboard

    def committed_state(self) -> OperationState:
        """The state `metadata()` renders: what `views.operation` may read (done, result,
        error), never a step still being appended. A shallow copy: evolve replaces those
        fields, it does not change them in place. Not folded yet, the state is only what the
        operation is listed by, and nothing changes it before it is folded."""
        if self.needs_view:
            return self.state
        self.metadata()
        assert self._view_state is not None
        return self._view_state

    async def wait(self, predicate: Callable[[OperationState], bool], seconds: float) -> bool:
        """Wait until `predicate(state)` holds for committed state, at most `seconds`."""
        async with self._changed:
            try:
                await asyncio.wait_for(
                    self._changed.wait_for(lambda: predicate(self.committed_state())), seconds
                )
            except TimeoutError:
                return False
        return True

    # -- commands ------------------------------------------------------------------------------

    async def execute(self, decide: Decide, record: ev.CommandRecorded) -> None:
        """Decide a command, append its events with the record of it, then act on them.

        A rejected command is recorded with its reason and the error is re-raised.
        """
        await self.loaded()
        async with self._lock:
            now = self._clock()
            record.at.CopyFrom(now)
            record.operation_name = self.name
            try:
                events = list(decide(self.state, now))
            except ExecutiveError as exc:
                record.accepted = False
                record.code = exc.grpc_code
                record.reason = exc.message
                await self._commit([record], applied=False)
                raise
            record.accepted = True
            world_stale = self.state.world_stale
            await self._commit([record, *events], applied=False)
            if any(isinstance(e, ev.OperationStarted) for e in events) and self._uses_world():
                await self._prepare_world()
            if world_stale and any(isinstance(e, ev.OperationResumed) for e in events):
                await self._restore_world()
            self._dispatch(events)
            await self._advance_locked()

    async def record_only(self, record: ev.CommandRecorded) -> None:
        async with self._lock:
            record.at.CopyFrom(self._clock())
            record.operation_name = self.name
            await self._commit([record], applied=False)

    async def recover(self, policy: RecoveryPolicy = RecoveryPolicy.SUSPEND) -> bool:
        """Settle an operation the log shows mid-run (see `executive.recovery`); true if it
        was interrupted."""

        def repeatable(skill_id: str) -> bool:
            skill = self._skills.find(skill_id)
            return skill is None or skill.safely_repeatable

        async with self._lock:
            events = recovery_events(self.state, self._clock(), policy, repeatable)
            if events:
                await self._commit(events, applied=False)
            await self._advance_locked()
        return any(isinstance(e, ev.OperationRecovered) for e in events)

    async def advance(self) -> None:
        """Let the engine move the tree on as far as it can, committing each step."""
        async with self._lock:
            await self._advance_locked()

    async def close(self) -> None:
        """Stop the skill tasks of this process (the log keeps their state)."""
        tasks = [task for task, _ in self._calls.values()]
        for task in tasks:
            task.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)
        self._calls.clear()

    # -- the engine loop -----------------------------------------------------------------------

    async def _advance_locked(self) -> None:
        while True:
            self.metadata()  # keep a view of committed state while the next step is decided
            self._deciding = True
            try:
                events = self._step()
                if events:
                    await self._commit(events, applied=True)
            finally:
                self._deciding = False
            if not events:
                return
            self._dispatch(events)

    def _step(self) -> list[Message]:
        """The next events of the run, already folded into `self.state` (see `_commit`)."""
        s = self.state
        if s.state not in (S.PREPARING, S.RUNNING, S.SUSPENDING, S.CANCELING):
            return []
        now = self._clock()
        out: list[Message] = []

        def emit(event: Message) -> None:
            evolve(s, event)
            out.append(event)

        if s.state == S.PREPARING:
            emit(transition(s, S.RUNNING, now, reason="tree bound"))
        assert s.index is not None
        opts = TickOptions(
            now=now,
            allow_start=s.state == S.RUNNING,
            cancel=s.state == S.CANCELING,
            step_wise=s.execution_mode == ExecutionMode.EXECUTION_MODE_STEP_WISE,
        )
        engine = Engine(s.index, s.run)
        ticked = engine.settle(opts) if s.state == S.SUSPENDING else engine.tick(s.root, opts)
        out.extend(ticked)
        for event in ticked:
            observe(s, event)
        root = s.run.nodes[s.root]
        abandoned = any(c.outcome == Outcome.OUTCOME_ABANDONED for c in s.run.calls.values())
        if root.state == NodeState.SUCCEEDED:
            emit(self._success(now))
        elif abandoned and root.state in (NodeState.FAILED, NodeState.CANCELED):
            emit(self._failure(now, abandon_status(s, now)))
        elif root.state == NodeState.FAILED:
            emit(self._failure(now, root.status))
        elif root.state == NodeState.CANCELED or (
            s.state == S.CANCELING and root.state == NodeState.ACCEPTED
        ):
            emit(transition(s, S.CANCELED, now, reason="every running node has stopped"))
        elif s.state == S.RUNNING and any(isinstance(e, ev.SuspendRequested) for e in ticked):
            reason = next(e.reason for e in ticked if isinstance(e, ev.SuspendRequested))
            emit(transition(s, S.SUSPENDING, now, reason=reason))
        if s.state == S.SUSPENDING and not s.run.calls_in_flight():
            for event in suspend_events(s.run, now):
                emit(event)
            if self._world is not None and self._world.built and self._uses_world():
                emit(self._checkpoint(ev.WorldCheckpointed.REASON_SUSPENDED))
            emit(transition(s, S.SUSPENDED, now, reason="every running node has finished"))
        return out

    def _success(self, now: timestamp_pb2.Timestamp) -> Message:
        s = self.state
        event = transition(s, S.SUCCEEDED, now, reason="the tree succeeded")
        expression = s.tree.return_value_expression
        if expression:
            try:
                event.result.CopyFrom(tree_result(s.tree, s.run.scope()))  # typed (§5.23)
            except CelError as exc:
                status = node_status(
                    f"return_value_expression failed: {exc}",
                    tree_id=s.tree.tree_id,
                    node_id=s.root[1],
                )
                return self._failure(now, status)
        return event

    def _failure(self, now: timestamp_pb2.Timestamp, status: ExtendedStatus | None) -> Message:
        event = transition(self.state, S.FAILED, now, reason="the tree failed")
        if status is not None:
            event.error.CopyFrom(status)
        if not event.error.title:
            event.error.title = f"operation {self.name} failed"
        event.error.timestamp.CopyFrom(now)
        timed_out = any(c.timed_out for c in self.state.run.calls.values())
        event.error_code = code_pb2.DEADLINE_EXCEEDED if timed_out else code_pb2.UNKNOWN
        return event

    async def _commit(self, events: list[Message], *, applied: bool) -> None:
        """Append `events` after the stream's current version; fold them unless `applied`.

        Events of an engine step are folded while they are decided (the engine reads its own
        effects), so the state runs ahead of the log until the append returns; if it fails,
        the operation is rebuilt from the log, which is the truth.
        """
        base = self.state.version
        try:
            await self._store.append(stream_name(self.name), codec.encode_all(events), base)
        except Exception:
            if applied:
                await self._rebuild()
            raise
        if not applied:
            for event in events:
                evolve(self.state, event)
        self.state.version = base + len(events)
        if self.state.state in TERMINAL and any(
            isinstance(e, ev.OperationStateChanged) and e.to_state in TERMINAL for e in events
        ):
            await self._record_at_rest()
        async with self._changed:
            self._changed.notify_all()

    async def _record_at_rest(self, metadata: run_metadata_pb2.RunMetadata | None = None) -> None:
        await record_at_rest(self._store, [at_rest_summary(self.state, metadata)])

    async def _rebuild(self) -> None:
        self.state = fold(await operation_events(self._store, self.name))

    # -- skills --------------------------------------------------------------------------------

    def _dispatch(self, events: list[Message]) -> None:
        """Act on committed events: start decided calls, pass on cancel requests."""
        for event in events:
            if isinstance(event, ev.SkillCallStarted):
                self.start_call(self.state.run.calls[event.call_id])
            elif isinstance(event, ev.SkillCallCancelRequested):
                running = self._calls.get(event.call_id)
                if running is not None:
                    running[1].cancel_requested.set()
            elif (
                isinstance(event, ev.SkillCallFinished)
                and event.outcome == Outcome.OUTCOME_ABANDONED
            ):
                # Abandoned: stop waiting for the skill; whatever it does now is not recorded.
                abandoned = self._calls.pop(event.call_id, None)
                if abandoned is not None:
                    abandoned[0].cancel()

    # -- the simulated world ------------------------------------------------------------------

    def _uses_world(self) -> bool:
        """Whether this run drives the simulated world (a task of it calls such a skill)."""
        if self._world is None or self.state.index is None:
            return False
        return any(
            self._drives_world(info.node.task.call_behavior.skill_id)
            for info in self.state.index.nodes.values()
            if info.kind == "task"
        )

    def _drives_world(self, skill_id: str) -> bool:
        skill = self._skills.find(skill_id)
        return self._world is not None and skill is not None and skill.uses_world

    async def _prepare_world(self) -> None:
        """PREPARING: load the run's scene (or carry the world over) and checkpoint it; a world
        that cannot be built fails the run."""
        assert self._world is not None and self.state.started is not None
        started = self.state.started
        host = self._world
        try:
            if host.inline:
                host.prepare(started.scene_id, started.simulation_mode)
            else:
                await asyncio.to_thread(host.prepare, started.scene_id, started.simulation_mode)
        except Exception as exc:
            log.exception("cannot prepare the world")
            status = node_status(
                f"the simulated world cannot be built: {exc}",
                tree_id=self.state.tree.tree_id,
                node_id=self.state.root[1],
            )
            await self._commit([self._failure(self._clock(), status)], applied=False)
            return
        await self._commit([self._checkpoint(ev.WorldCheckpointed.REASON_START)], applied=False)

    async def _restore_world(self) -> None:
        """Before a recovered or forked run goes on, the world goes back to the last checkpoint
        its log has (after a crash: the state after the last finished skill)."""
        checkpoint = self.state.world_checkpoint
        if checkpoint is None or self._world is None or not self._uses_world():
            return
        if self._world.inline:
            self._world.restore(checkpoint.snapshot)
        else:
            await asyncio.to_thread(self._world.restore, checkpoint.snapshot)
        restored = self._checkpoint(ev.WorldCheckpointed.REASON_RESTORED)
        await self._commit([restored], applied=False)

    def _checkpoint(self, reason: int, call_id: str = "") -> ev.WorldCheckpointed:
        assert self._world is not None
        return ev.WorldCheckpointed(
            reason=reason, call_id=call_id, snapshot=self._world.snapshot(), at=self._clock()
        )

    # -- skills --------------------------------------------------------------------------------

    def start_call(self, call: SkillCall) -> None:
        context = SkillContext(
            call_id=call.call_id, skill_id=call.skill_id, resources=bound_handles(self.state, call)
        )
        if self._drives_world(call.skill_id):
            assert self._world is not None
            context.world = self._world.current()
        if call.cancel_requested:
            context.cancel_requested.set()
        task = asyncio.create_task(
            self._run_call(call, context), name=f"{self.name}/{call.call_id}"
        )
        self._calls[call.call_id] = (task, context)

    def resume_interrupted_calls(self) -> None:
        """Start again every call the log shows in flight but no task of ours runs."""
        for call in self.state.run.calls_in_flight():
            if call.call_id not in self._calls:
                self.start_call(call)

    async def _run_call(self, call: SkillCall, context: SkillContext) -> None:
        finished = await self._call_skill(call, context)
        finished.call_id = call.call_id
        async with self._lock:
            known = self.state.run.calls.get(call.call_id)
            if known is None or not known.in_flight:
                return  # abandoned (ForceAbandonOperation) while the skill ran
            finished.at.CopyFrom(self._clock())
            self._calls.pop(call.call_id, None)
            events: list[Message] = [finished]
            if context.world is not None:
                reason = ev.WorldCheckpointed.REASON_SKILL_FINISHED
                events.append(self._checkpoint(reason, call.call_id))
            await self._commit(events, applied=False)
            await self._advance_locked()

    async def _call_skill(self, call: SkillCall, context: SkillContext) -> ev.SkillCallFinished:
        skill = self._skills.get(call.skill_id)
        params = None
        if skill.parameter_type is not None:
            params = skill.parameter_type()
            if call.parameters.type_url:
                call.parameters.Unpack(params)
        timeout = self._execute_timeout(call)
        try:
            result = await asyncio.wait_for(skill.execute(params, context), timeout)
        except SkillCanceled:
            return ev.SkillCallFinished(outcome=Outcome.OUTCOME_CANCELED)
        except SkillError as exc:
            return ev.SkillCallFinished(outcome=Outcome.OUTCOME_FAILED, status=exc.status)
        except TimeoutError:
            status = skill_status(
                f"skill {call.skill_id} timed out after {timeout} s", code=SKILL_TIMED_OUT
            )
            return ev.SkillCallFinished(
                outcome=Outcome.OUTCOME_FAILED, status=status, timed_out=True
            )
        except asyncio.CancelledError:
            raise
        except Exception as exc:  # a skill bug must fail its node, not the executive
            log.exception("skill %s raised", call.skill_id)
            status = skill_status(
                f"skill {call.skill_id} raised {type(exc).__name__}: {exc}", code=SKILL_RAISED
            )
            return ev.SkillCallFinished(outcome=Outcome.OUTCOME_FAILED, status=status)
        finished = ev.SkillCallFinished(outcome=Outcome.OUTCOME_SUCCEEDED)
        if result is not None:
            packed = any_pb2.Any()
            packed.Pack(result)
            finished.result.CopyFrom(packed)
        return finished

    def _execute_timeout(self, call: SkillCall) -> float | None:
        assert self.state.index is not None
        node = self.state.index.info(call.key).node
        options = node.task.call_behavior.skill_execution_options
        if options.HasField("execute_timeout"):
            return options.execute_timeout.ToTimedelta().total_seconds()
        return None


SUMMARIES_PER_APPEND = 1000


def at_rest_summary(
    s: OperationState, metadata: run_metadata_pb2.RunMetadata | None = None
) -> ev.OperationAtRest:
    """The summary of a folded, finished operation that start-up may take instead of folding
    its stream, as long as the stream is still at its version; `metadata` is the view of this
    state if the caller has it (else it is rendered)."""
    summary = ev.OperationAtRest(
        name=s.name,
        version=s.version,
        metadata=run_metadata(s) if metadata is None else metadata,
        error_code=s.error_code,
        has_result=s.result is not None,
        plan_id=s.plan_id,
    )
    if s.error is not None:
        summary.error.CopyFrom(s.error)
    if s.result is not None:
        summary.result.CopyFrom(s.result)
    return summary


async def record_at_rest(store: Recorder, summaries: Sequence[ev.OperationAtRest]) -> None:
    """Best effort, after the operations' commits: a start-up that finds no summary (or an
    older one) takes the operation from its lifecycle and folds it when it is first shown,
    which is only slower."""
    try:
        for start in range(0, len(summaries), SUMMARIES_PER_APPEND):
            batch = codec.encode_all(summaries[start : start + SUMMARIES_PER_APPEND])
            await store.append(AT_REST_STREAM, batch, ANY_VERSION)
    except Exception:
        names = ", ".join(s.name for s in summaries[:3]) + (", ..." if len(summaries) > 3 else "")
        log.exception("could not record %s at rest; start-up will fold them", names)
