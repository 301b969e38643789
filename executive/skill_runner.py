"""The effects of an operation's skill calls: one task per call, started and stopped as the
log says.

The runner acts only on what is committed: it starts a call the log shows started (or
retried), passes on a cancel request the log shows, and stops waiting for a call the log shows
abandoned. A call's outcome goes back to the operation (`Record`), which records it; nothing
here writes to the log.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Awaitable, Callable, Mapping

from executive_pb.executive.v1 import events_pb2 as ev
from google.protobuf import any_pb2

from bt.state import SkillCall
from executive.run_world import RunWorld
from skills import SkillCanceled, SkillContext, SkillError, SkillRegistry, skill_status
from skills.protocol import call_name

Outcome = ev.SkillCallFinished
Record = Callable[[SkillCall, SkillContext, ev.SkillCallFinished], Awaitable[None]]

log = logging.getLogger("executive.skills")

SKILL_RAISED = 100
SKILL_TIMED_OUT = 101


class SkillRunner:
    """The running skill calls of one operation."""

    def __init__(self, name: str, skills: SkillRegistry, world: RunWorld, record: Record) -> None:
        self._name = name
        self._skills = skills
        self._world = world
        self._record = record
        self._calls: dict[str, tuple[asyncio.Task[None], SkillContext]] = {}

    def running(self, call_id: str) -> bool:
        """Whether a task of this process runs (or holds the outcome of) the call."""
        return call_id in self._calls

    def start(
        self,
        call: SkillCall,
        execute_timeout: float | None,
        resources: Mapping[str, str] | None = None,
    ) -> None:
        """Invoke the skill of `call` (committed as started or retried), for at most
        `execute_timeout` seconds (None: as long as it takes), with the resource handles
        bound for it."""
        context = SkillContext(
            call_id=call.call_id,
            skill_id=call.skill_id,
            attempt=call.attempt,
            resources=dict(resources or {}),
            # A remote call is named after the call in the log: the same name on every
            # attempt, so a skill server that still has it re-attaches (wire contract §8.6).
            call_name=call_name(self._name, call.call_id),
        )
        context.world = self._world.for_call(call.skill_id)
        if call.cancel_requested:
            context.cancel_requested.set()
        task = asyncio.create_task(
            self._run(call, context, execute_timeout), name=f"{self._name}/{call.call_id}"
        )
        task.add_done_callback(log_if_failed)
        self._calls[call.call_id] = (task, context)

    def request_cancel(self, call_id: str) -> None:
        """Pass on a committed cancel request (skills stop cooperatively)."""
        running = self._calls.get(call_id)
        if running is not None:
            running[1].cancel_requested.set()

    def abandon(self, call_id: str) -> None:
        """Stop waiting for the call (ForceAbandon): whatever it does now is not recorded."""
        abandoned = self._calls.pop(call_id, None)
        if abandoned is not None:
            abandoned[0].cancel()

    async def close(self) -> None:
        """Stop every task of this process (the log keeps the calls' state)."""
        tasks = [task for task, _ in self._calls.values()]
        for task in tasks:
            task.cancel()
        await asyncio.gather(*tasks, return_exceptions=True)
        self._calls.clear()

    async def _run(
        self, call: SkillCall, context: SkillContext, execute_timeout: float | None
    ) -> None:
        try:
            finished = await invoke(self._skills, call, context, execute_timeout)
            finished.call_id = call.call_id
            await self._record(call, context, finished)
        finally:
            current = self._calls.get(call.call_id)
            if current is not None and current[1] is context:
                del self._calls[call.call_id]


async def invoke(
    skills: SkillRegistry, call: SkillCall, context: SkillContext, execute_timeout: float | None
) -> ev.SkillCallFinished:
    """Run the skill of `call` and turn what it did into its outcome: a result, a failure
    with its status, canceled, or timed out. A skill that raises something else fails its
    node, not the executive."""
    skill = skills.get(call.skill_id)
    params = None
    if skill.parameter_type is not None:
        params = skill.parameter_type()
        if call.parameters.type_url:
            call.parameters.Unpack(params)
    try:
        result = await asyncio.wait_for(skill.execute(params, context), execute_timeout)
    except SkillCanceled:
        return ev.SkillCallFinished(outcome=Outcome.OUTCOME_CANCELED)
    except SkillError as exc:
        return ev.SkillCallFinished(outcome=Outcome.OUTCOME_FAILED, status=exc.status)
    except TimeoutError:
        status = skill_status(
            f"skill {call.skill_id} timed out after {execute_timeout} s", code=SKILL_TIMED_OUT
        )
        return ev.SkillCallFinished(outcome=Outcome.OUTCOME_FAILED, status=status, timed_out=True)
    except asyncio.CancelledError:
        raise
    except Exception as exc:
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


def log_if_failed(task: asyncio.Task[None]) -> None:
    """No task of an operation dies silently: a bug in one is logged where it happened."""
    if not task.cancelled() and task.exception() is not None:
        log.error("task %s failed", task.get_name(), exc_info=task.exception())
