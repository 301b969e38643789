"""One live operation: commands in, events appended, state folded, effects acted on.

The `Operation` is the single writer of its stream. Under its lock it decides (a command, or
the run's next step: `run_step`), appends the events with the stream's expected version, and
only then lets anything act on them: the world is prepared or restored (`run_world`), skills
are started and cancelled (`skill_runner`) after the events that decided it are durable.
Readers get a view of committed state only (`committed_view`).

Every failed append goes through `_commit`, the one place that handles it: the operation is
rebuilt from the log before anything else (the append may have committed although it
reported an error), and then

- the store cannot write (`store_health.cannot_write`): the store is marked down, nothing new
  starts, and whatever could not be recorded waits for it and is tried again from the log
  (a held skill result is recorded then, once; a step is decided again);
- the store refused the append (`store_health.refused`: a conflict, or a request it cannot
  take): a skill result becomes a failure of that call naming the store's error, so the tree
  goes on by its rules; a step is decided again from the log.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import run_metadata_pb2
from google.protobuf import any_pb2, timestamp_pb2
from google.protobuf.message import Message
from google.rpc import code_pb2

from bt.state import SkillCall
from bt.status import node_status
from eventstore import Recorder
from executive import codec
from executive.aggregate import OperationState, evolve, fold
from executive.at_rest import at_rest_summary, from_summary, record_at_rest
from executive.committed_view import CommittedView
from executive.errors import ExecutiveError, StoreUnavailableError, log_error
from executive.history import operation_events
from executive.lifecycle import TERMINAL
from executive.recovery import RecoveryPolicy, recovery_events
from executive.resources import bound_handles
from executive.run_step import MOVING, failure_event, next_events
from executive.run_world import RunWorld
from executive.skill_runner import SkillRunner, log_if_failed
from executive.store_health import StoreHealth, cannot_write, refused
from executive.streams import stream_name
from skills import SkillContext, SkillRegistry, skill_status

if TYPE_CHECKING:
    from executive.application import Clock
    from executive.world import WorldHost  # imports pydrake: only where a world is used

S = run_metadata_pb2.RunMetadata.State
Outcome = ev.SkillCallFinished
Decide = Callable[[OperationState, timestamp_pb2.Timestamp], Sequence[Message]]

log = logging.getLogger("executive.operation")

RESULT_NOT_RECORDED = 102  # the log refused a skill's result: the call fails with why
STEP_FAILED = 103  # deciding the run's next step raised: the run fails with why
# States in which every call the log shows in flight has a task of ours (or gets one).
ATTENDED = frozenset({S.RUNNING, S.SUSPENDING, S.CANCELING})
MAX_BACKOFF = 2.0  # seconds


class Operation:
    """A live operation: its state, its lock, and the effects of its run."""

    def __init__(
        self,
        state: OperationState,
        *,
        store: Recorder,
        skills: SkillRegistry,
        clock: Clock,
        health: StoreHealth,
        world: WorldHost | None = None,
    ) -> None:
        self.state = state
        self._store = store
        self._health = health
        self._skills = skills
        self._clock = clock
        self._world = RunWorld(world, skills, clock)
        self._runner = SkillRunner(state.name, skills, self._world, self._record_outcome)
        self._view = CommittedView()
        self._lock = asyncio.Lock()
        self._changed = asyncio.Condition()
        self._deciding = False
        # The state may be ahead of the log (a failed append that could not be re-read):
        # rebuild from the log before anything is decided.
        self._stale = False
        self._driver: asyncio.Task[None] | None = None  # drives the run once the log writes
        # Finished and not folded yet (start-up took it at rest): `state` has only what the
        # operation is listed by, and the view is the summary's, if there is one.
        self._folded = True
        self._at_rest: ev.OperationAtRest | None = None

    @classmethod
    def at_rest(cls, summary: ev.OperationAtRest, **parts: object) -> Operation:
        """A finished operation from its summary; folded from its stream on first need."""
        op = cls(from_summary(summary), **parts)  # type: ignore[arg-type]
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
    def name(self) -> str:
        return self.state.name

    # -- folding on first need -----------------------------------------------------------------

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
                await record_at_rest(self._store, [at_rest_summary(self.state, self.metadata())])

    def take_fold(self, state: OperationState) -> bool:
        """Take `state`, a fold of this operation's whole stream read elsewhere (a scan for
        many operations at once), if this one is not folded yet and `state` is of its
        current version; whether it was taken."""
        if self._folded or self._lock.locked() or state.version != self.state.version:
            return False
        self._take(state)
        return True

    def _take(self, state: OperationState) -> None:
        self.state, self._folded, self._at_rest = state, True, None
        self._view.forget()

    # -- reading -------------------------------------------------------------------------------

    def metadata(self) -> run_metadata_pb2.RunMetadata:
        """The RunMetadata of the committed state (never of a step still being appended)."""
        if self.needs_view:
            raise AssertionError(f"operation {self.name} has no view yet: await viewable()")
        return self._view.metadata(self.state, deciding=self._deciding, summary=self._at_rest)

    def committed_blackboard(self) -> dict[str, dict[str, any_pb2.Any]]:
        """The blackboard of the committed state, by scope (what blackboard reads show)."""
        if not self._folded:
            raise AssertionError("load the operation first (Operation.loaded)")
        self.metadata()
        return self._view.blackboard

    def committed_state(self) -> OperationState:
        """The state `metadata()` renders: what `views.operation` may read (done, result,
        error), never a step still being appended. Not folded yet, the state is only what the
        operation is listed by, and nothing changes it before it is folded."""
        if self.needs_view:
            return self.state
        self.metadata()
        return self._view.state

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
            if not await self._catch_up():
                raise StoreUnavailableError(f"operation {self.name} cannot be read from it")
            now = self._clock()
            record.at.CopyFrom(now)
            record.operation_name = self.name
            try:
                events = list(decide(self.state, now))
            except ExecutiveError as exc:
                record.accepted = False
                record.code = exc.grpc_code
                record.reason = exc.message
                await self._commit_command([record])
                raise
            record.accepted = True
            await self._commit_command([record, *events])
            self._dispatch(events)
            await self._advance_locked()

    async def record_only(self, record: ev.CommandRecorded) -> None:
        """Record a command that changes nothing of the operation (with its outcome)."""
        async with self._lock:
            record.at.CopyFrom(self._clock())
            record.operation_name = self.name
            await self._commit_command([record])

    async def _commit_command(self, events: list[Message]) -> None:
        """A command's append; a failure reaches the client as the log's error (after the
        state is rebuilt, and whatever the log now shows is acted on)."""
        try:
            await self._commit(events, applied=False)
        except Exception as exc:
            error = log_error(exc)
            await self._advance_locked()  # act on what the log shows (nothing, mostly)
            if error is None:
                raise
            raise error from exc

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
        """Stop the tasks of this process (the log keeps the operation's state)."""
        if self._driver is not None:
            self._driver.cancel()
            await asyncio.gather(self._driver, return_exceptions=True)
        await self._runner.close()

    # -- the run -------------------------------------------------------------------------------

    async def _advance_locked(self) -> None:
        """Act on the committed state and decide and commit the run's next steps until it
        waits for something; a step the log could not take is decided again from the log,
        now or once the log writes."""
        refusals = 0
        while True:
            if not await self._catch_up():
                return
            self.metadata()  # keep a view of committed state while the next step is decided
            try:
                settled = await self._world.settle(self.state)
                if settled:
                    await self._commit(settled, applied=False)
                self._start_unattended_calls()
                self._deciding = True
                events = next_events(
                    self.state,
                    self._clock(),
                    suspend_checkpoint=self._world.suspend_checkpoint(self.state),
                )
                if events:
                    await self._commit(events, applied=True)
            except Exception as exc:
                if refused(exc) and not refusals:
                    refusals += 1
                    log.warning("operation %s: step refused by the log (%s); again", self.name, exc)
                    continue
                if cannot_write(exc) or refused(exc):
                    if not cannot_write(exc):
                        log.exception("operation %s: the log refused a step twice", self.name)
                    self._drive_when_writable()
                    return
                # A bug while deciding or recording the step: nothing would drive the run on,
                # so it fails, naming the error, rather than stay RUNNING with nothing running.
                log.exception("operation %s: the next step could not be decided", self.name)
                self._deciding = False
                await self._fail_on_bug(exc)
                return
            finally:
                self._deciding = False
            if not events and not settled:
                return
            self._dispatch(events)

    async def _fail_on_bug(self, exc: Exception) -> None:
        """End a run whose next step raised (a bug, not the log): FAILED, with an INTERNAL
        ExtendedStatus naming the error, decided on the state rebuilt from the log."""
        if not await self._resync() or self.state.state not in MOVING:
            return
        status = node_status(
            f"internal error deciding the run's next step: {type(exc).__name__}: {exc}",
            tree_id=self.state.tree.tree_id,
            node_id=self.state.root[1],
            code=STEP_FAILED,
        )
        failed = failure_event(self.state, self._clock(), status)
        failed.error_code = code_pb2.INTERNAL
        try:
            await self._commit([failed], applied=False)
        except Exception:
            log.exception("operation %s: could not record that it failed", self.name)

    def _start_unattended_calls(self) -> None:
        """Start every call the log shows in flight that no task of ours runs: those a step
        or a resume (SkillCallRetried) just committed, and after a failed append, those the
        log shows started although the append said otherwise. While SUSPENDED nothing runs:
        a call in flight then is an orphan that only a resume runs again (`retry_events`)."""
        if self.state.state not in ATTENDED:
            return
        for call in self.state.run.calls_in_flight():
            if not self._runner.running(call.call_id):
                resources = bound_handles(self.state, call)  # §5.16: the call's handles
                self._runner.start(call, self._execute_timeout(call), resources)

    def _dispatch(self, events: list[Message]) -> None:
        """Act on committed events: pass on cancel requests, stop waiting for abandoned
        calls (calls are started by `_start_unattended_calls`)."""
        for event in events:
            if isinstance(event, ev.SkillCallCancelRequested):
                self._runner.request_cancel(event.call_id)
            elif (
                isinstance(event, ev.SkillCallFinished)
                and event.outcome == Outcome.OUTCOME_ABANDONED
            ):
                self._runner.abandon(event.call_id)

    def _execute_timeout(self, call: SkillCall) -> float | None:
        assert self.state.index is not None
        options = self.state.index.info(call.key).node.task.call_behavior.skill_execution_options
        if options.HasField("execute_timeout"):
            return options.execute_timeout.ToTimedelta().total_seconds()
        return None

    async def _record_outcome(
        self, call: SkillCall, context: SkillContext, finished: ev.SkillCallFinished
    ) -> None:
        """Record a call's outcome and let the run react: held while the log cannot be
        written and recorded once it can (once: the log is read again after every failed
        append), or, if the log refuses it, recorded as the call's failure naming why."""
        delay = 0.0  # backoff while the log cannot be read, or refuses even the failure
        while True:
            await self._health.writable()
            await asyncio.sleep(delay)
            delay = min(max(delay * 2, 0.05), MAX_BACKOFF)
            async with self._lock:
                if not await self._catch_up():
                    continue
                known = self.state.run.calls.get(call.call_id)
                if known is None or known.attempt != context.attempt:
                    # From before a reset (call ids are never reused) or an older attempt.
                    log.warning(
                        "operation %s: stale result of %s (attempt %d) dropped",
                        self.name,
                        call.call_id,
                        context.attempt,
                    )
                    return
                if not known.in_flight:
                    return  # abandoned, or recorded by an append that reported an error
                finished.at.CopyFrom(self._clock())
                events: list[Message] = [finished]
                if context.world is not None:
                    reason = ev.WorldCheckpointed.REASON_SKILL_FINISHED
                    events.append(self._world.checkpoint(reason, call.call_id))
                try:
                    await self._commit(events, applied=False)
                except Exception as exc:
                    if not cannot_write(exc):  # else held until the log writes again
                        finished = _not_recorded(call, finished, exc)
                    continue
                await self._advance_locked()
                return

    # -- the log ---------------------------------------------------------------------------

    async def _commit(self, events: list[Message], *, applied: bool) -> None:
        """Append `events` after the stream's current version; fold them unless `applied`.

        Events of an engine step are folded while they are decided (the engine reads its own
        effects), so the state runs ahead of the log until the append returns. If the append
        fails, the state is rebuilt from the log, which is the truth, and the error raised
        unless the log shows the events committed after all.
        """
        base = self.state.version
        try:
            await self._store.append(stream_name(self.name), codec.encode_all(events), base)
        except Exception as exc:
            if cannot_write(exc):
                self._health.failed(exc)
            # The append may have committed although it failed (the connection died during
            # COMMIT): the log says. This is the stream's only writer, so a stream that is
            # now exactly these events longer has them.
            if not await self._resync() or self.state.version != base + len(events):
                raise
            log.warning("operation %s: an append reported %r but committed", self.name, exc)
        else:
            if not applied:
                for event in events:
                    evolve(self.state, event)
            self.state.version = base + len(events)
        if self.state.state in TERMINAL and any(
            isinstance(e, ev.OperationStateChanged) and e.to_state in TERMINAL for e in events
        ):
            await record_at_rest(self._store, [at_rest_summary(self.state)])
        async with self._changed:
            self._changed.notify_all()

    async def _resync(self) -> bool:
        """Rebuild the state from the log (the truth); false, and the state marked stale,
        if the log cannot be read now."""
        try:
            self.state = fold(await operation_events(self._store, self.name))
        except Exception:
            log.exception("operation %s: cannot read its stream to rebuild it", self.name)
            self._stale = True
            return False
        self._stale = False
        self._view.forget()
        return True

    async def _catch_up(self) -> bool:
        """Rebuild from the log if the state may be ahead of it; whether it is in step."""
        if self._stale:
            await self._resync()
        return not self._stale

    def _drive_when_writable(self) -> None:
        """Go on with the run once the log can be written again (one driver at a time)."""
        if self._driver is not None and not self._driver.done():
            return

        async def drive() -> None:
            delay = 0.05
            while True:
                await self._health.writable()
                async with self._lock:
                    await self._advance_locked()
                    if not self._stale:
                        return
                await asyncio.sleep(delay)  # the log cannot even be read: wait, read again
                delay = min(delay * 2, MAX_BACKOFF)

        self._driver = asyncio.create_task(drive(), name=f"{self.name}/drive")
        self._driver.add_done_callback(log_if_failed)


def _not_recorded(
    call: SkillCall, finished: ev.SkillCallFinished, exc: BaseException
) -> ev.SkillCallFinished:
    """What is recorded instead of a skill's outcome that the log refused: the call failed,
    with the store's error (refused again, the refusal is retried as any append is)."""
    if finished.outcome == Outcome.OUTCOME_FAILED and finished.status.status_code.code == (
        RESULT_NOT_RECORDED
    ):
        return finished
    status = skill_status(
        f"the outcome of skill {call.skill_id} ({call.call_id}) could not be recorded: "
        f"the event log refused it ({type(exc).__name__}: {exc})",
        code=RESULT_NOT_RECORDED,
    )
    return ev.SkillCallFinished(call_id=call.call_id, outcome=Outcome.OUTCOME_FAILED, status=status)
