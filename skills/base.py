"""The skill interface: what the executive calls when a task node runs.

A skill is a class with a stable id, typed parameter and result messages, and an async
`execute`. Cancellation is cooperative: the executive sets `SkillContext.cancel_requested`, and
the skill stops at its next opportunity by raising `SkillCanceled` (waiting through
`context.sleep` does this for it). Failures are `SkillError`s carrying an ExtendedStatus.
"""

from __future__ import annotations

import asyncio
import logging
from abc import ABC, abstractmethod
from collections.abc import Awaitable, Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

from executive_pb.intrinsic.status import extended_status_pb2
from google.protobuf.message import Message

ExtendedStatus = extended_status_pb2.ExtendedStatus

COMPONENT = "executive.skills"


class SkillError(Exception):
    """The skill failed; `status` says why (title, codes, user report)."""

    def __init__(self, status: ExtendedStatus) -> None:
        super().__init__(status.title)
        self.status = status


class SkillCanceled(Exception):
    """The skill stopped because cancellation was requested."""


def skill_status(
    title: str, *, code: int, message: str = "", component: str = COMPONENT
) -> ExtendedStatus:
    """An error status as skills report it."""
    status = ExtendedStatus(title=title, severity=ExtendedStatus.ERROR)
    status.status_code.component = component
    status.status_code.code = code
    if message:
        status.user_report.message = message
    return status


@dataclass
class SkillContext:
    """What a running skill may use; given by the executive, one per call."""

    call_id: str
    skill_id: str
    cancel_requested: asyncio.Event = field(default_factory=asyncio.Event)
    logger: logging.Logger = field(default_factory=lambda: logging.getLogger("executive.skills"))
    # Waiting goes through the context so a caller can substitute its clock.
    sleep_fn: Callable[[float], Awaitable[None]] = asyncio.sleep
    # The simulated world of the operation (a `sim.World`), for skills that move it.
    world: Any = None
    # The resource handles bound for this call, by the skill's slot (wire contract §5.16).
    resources: Mapping[str, str] = field(default_factory=dict)
    # 1 for a call's first invocation; more when an interrupted call runs again.
    attempt: int = 1
    # The call's name, stable across restarts of the executive (`executive/<operation>/<call>`):
    # remote skills name their server-side operation after it (wire contract §8.6).
    call_name: str = ""

    async def sleep(self, seconds: float) -> None:
        """Wait `seconds`, or raise SkillCanceled as soon as cancellation is requested."""
        waiter = asyncio.ensure_future(self.cancel_requested.wait())
        timer = asyncio.ensure_future(self.sleep_fn(seconds))
        try:
            await asyncio.wait({waiter, timer}, return_when=asyncio.FIRST_COMPLETED)
        finally:
            waiter.cancel()
            timer.cancel()
        self.raise_if_canceled()

    def raise_if_canceled(self) -> None:
        if self.cancel_requested.is_set():
            raise SkillCanceled(f"{self.skill_id} ({self.call_id}) canceled")


class Skill(ABC):
    """A skill: id, parameter and result types, and how to execute it."""

    id: ClassVar[str]
    description: ClassVar[str] = ""
    # What a skill server reports in GetSkillInfo (wire contract §8.8); semver, 0.0.0 if unset.
    version: ClassVar[str] = ""
    display_name: ClassVar[str] = ""
    parameter_type: ClassVar[type[Message] | None] = None
    return_type: ClassVar[type[Message] | None] = None
    # Whether running the skill again after an interruption is safe (at-least-once recovery).
    safely_repeatable: ClassVar[bool] = True
    # Whether the skill acts on the simulated world (`SkillContext.world`): the executive then
    # prepares the world when a run starts and checkpoints it after each call.
    uses_world: ClassVar[bool] = False
    # Whether the skill stops on `SkillContext.cancel_requested` (skill servers advertise this as
    # `ExecutionOptions.supports_cancellation`; without it CancelOperation is UNIMPLEMENTED).
    supports_cancellation: ClassVar[bool] = True

    @abstractmethod
    async def execute(self, parameters: Message | None, context: SkillContext) -> Message | None:
        """Run the skill to completion.

        Returns:
            The result message (of `return_type`), or None.
        Raises:
            SkillError: the skill failed.
            SkillCanceled: the skill stopped on request.
        """

    async def preview(self, parameters: Message | None, context: SkillContext) -> Message | None:
        """Execute without effect on the real world; by default the same as `execute`."""
        return await self.execute(parameters, context)
