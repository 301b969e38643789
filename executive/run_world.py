"""The simulated cell as one operation's run uses it: loaded at the start, checkpointed,
put back to a checkpoint after a restart or in a fork.

Each method does the world's part (which may take a while: it runs in a worker thread unless
the world steps on the event loop) and returns the events that record it; the operation
appends them. An executive without a simulated cell has a `RunWorld` that drives nothing.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import run_metadata_pb2
from google.protobuf import timestamp_pb2
from google.protobuf.message import Message

from bt.status import node_status
from executive.aggregate import OperationState
from executive.run_step import failure_event
from skills import SkillRegistry

if TYPE_CHECKING:
    from executive.world import WorldHost  # imports pydrake: only where a world is used

S = run_metadata_pb2.RunMetadata.State
Reason = ev.WorldCheckpointed
Clock = Callable[[], timestamp_pb2.Timestamp]

log = logging.getLogger("executive.run_world")


class RunWorld:
    """The world of an executive, seen from one operation's run."""

    def __init__(self, host: WorldHost | None, skills: SkillRegistry, clock: Clock) -> None:
        self._host = host
        self._skills = skills
        self._clock = clock

    def drives_world(self, skill_id: str) -> bool:
        """Whether a call of `skill_id` moves the simulated world."""
        skill = self._skills.find(skill_id)
        return self._host is not None and skill is not None and skill.uses_world

    def used_by(self, s: OperationState) -> bool:
        """Whether this run drives the simulated world (a task of it calls such a skill)."""
        if self._host is None or s.index is None:
            return False
        return any(
            self.drives_world(info.node.task.call_behavior.skill_id)
            for info in s.index.nodes.values()
            if info.kind == "task"
        )

    def for_call(self, skill_id: str) -> Any:
        """The world a call of `skill_id` moves (a `sim.World`), or None."""
        if not self.drives_world(skill_id):
            return None
        assert self._host is not None
        return self._host.current()

    async def settle(self, s: OperationState) -> list[Message]:
        """Put the world where the log says the run is before anything runs: a started run's
        scene is loaded (PREPARING), a recovered or forked run's world put back to its last
        checkpoint (RUNNING again, not yet restored). The events recording it (none if there
        is nothing to do)."""
        if not self.used_by(s):
            return []
        if s.state == S.PREPARING and not s.world_prepared:
            return [await self._prepare(s)]
        if s.state == S.RUNNING and s.world_stale and s.world_checkpoint is not None:
            await self._in_world(self._host_of().restore, s.world_checkpoint.snapshot)
            return [self.checkpoint(Reason.REASON_RESTORED)]
        return []

    def suspend_checkpoint(self, s: OperationState) -> Callable[[], Message] | None:
        """What a suspending run of `s` records of the world, if it drives a built one."""
        if self._host is None or not self._host.built or not self.used_by(s):
            return None
        return lambda: self.checkpoint(Reason.REASON_SUSPENDED)

    def checkpoint(self, reason: int, call_id: str = "") -> ev.WorldCheckpointed:
        return ev.WorldCheckpointed(
            reason=reason, call_id=call_id, snapshot=self._host_of().snapshot(), at=self._clock()
        )

    async def _prepare(self, s: OperationState) -> Message:
        """Load the run's scene (or carry the world over) and checkpoint it; a world that
        cannot be built fails the run."""
        assert s.started is not None
        try:
            await self._in_world(
                self._host_of().prepare, s.started.scene_id, s.started.simulation_mode
            )
        except Exception as exc:
            log.exception("cannot prepare the world")
            status = node_status(
                f"the simulated world cannot be built: {exc}",
                tree_id=s.tree.tree_id,
                node_id=s.root[1],
            )
            return failure_event(s, self._clock(), status)
        return self.checkpoint(Reason.REASON_START)

    async def _in_world(self, function: Callable[..., object], *args: object) -> None:
        """Run `function` where the world steps: on this thread (a live view paced on the
        event loop) or in a worker thread (Drake releases the GIL)."""
        if self._host_of().inline:
            function(*args)
        else:
            await asyncio.to_thread(function, *args)

    def _host_of(self) -> WorldHost:
        assert self._host is not None
        return self._host
