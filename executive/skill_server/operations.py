"""The operations a skill server keeps (wire contract §8.5): in memory, at most 100.

A finished operation whose final state was returned at least once is dropped 10 minutes later;
when 100 are kept, a new call first drops the oldest such fetched one, then the oldest finished
one nobody fetched; when all are unfinished the call is refused. Nothing here watches clients:
a call whose client died runs on and keeps its result for the client's return.
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from google.longrunning import operations_pb2

from skills import SkillContext

MAX_OPERATIONS = 100
KEEP_FETCHED_SECONDS = 600.0


class OperationExists(Exception):
    """An operation of that name is kept (running or finished)."""


class TooManyOperations(Exception):
    """Every kept operation is unfinished."""


@dataclass
class SkillOperation:
    """One call of the served skill."""

    name: str
    context: SkillContext
    operation: operations_pb2.Operation
    finished: asyncio.Event = field(default_factory=asyncio.Event)
    cancelled: bool = False
    fetched_at: float | None = None  # when its final state was first returned (monotonic)
    task: asyncio.Task[None] | None = None

    @property
    def done(self) -> bool:
        return self.operation.done


class OperationTable:
    """Operations by name, in the order they were started."""

    def __init__(
        self,
        capacity: int = MAX_OPERATIONS,
        keep_fetched: float = KEEP_FETCHED_SECONDS,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self._capacity = capacity
        self._keep_fetched = keep_fetched
        self._clock = clock
        self._operations: dict[str, SkillOperation] = {}

    def __len__(self) -> int:
        self._expire()
        return len(self._operations)

    def get(self, name: str) -> SkillOperation | None:
        self._expire()
        return self._operations.get(name)

    def add(self, operation: SkillOperation) -> None:
        """Keep `operation`, making room as §8.5 says; the checks come before any drop."""
        self._expire()
        if operation.name in self._operations:
            raise OperationExists(operation.name)
        if len(self._operations) >= self._capacity:
            victim = self._oldest(fetched=True) or self._oldest(fetched=False)
            if victim is None:
                raise TooManyOperations(f"all {self._capacity} kept operations are unfinished")
            del self._operations[victim]
        self._operations[operation.name] = operation

    def fetched(self, operation: SkillOperation) -> None:
        """Its final state has been returned to a client: the expiry clock starts."""
        if operation.done and operation.fetched_at is None:
            operation.fetched_at = self._clock()

    def clear(self) -> list[str]:
        """Drop every operation if all are finished; else drop nothing, return the unfinished."""
        unfinished = [name for name, op in self._operations.items() if not op.done]
        if not unfinished:
            self._operations.clear()
        return unfinished

    def _oldest(self, *, fetched: bool) -> str | None:
        for name, op in self._operations.items():
            if op.done and (op.fetched_at is not None) == fetched:
                return name
        return None

    def _expire(self) -> None:
        deadline = self._clock() - self._keep_fetched
        for name in [
            name
            for name, op in self._operations.items()
            if op.fetched_at is not None and op.fetched_at <= deadline
        ]:
            del self._operations[name]
