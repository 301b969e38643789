"""Copying a whole log into another (SQLite to PostgreSQL and back), checked by its chain.

The events are copied as stored, seq, ``recorded_at`` and hash included, so the copy is
the same log: its hash chain verifies, and its head is an event of the source with the
same hash. Since every hash covers everything before it, that one comparison proves the
copy equal to the source up to that head (the source may have grown meanwhile).
"""

from __future__ import annotations

from dataclasses import dataclass

from .audit import VerifyReport, verify
from .sql import SQLRecorder

__all__ = ["CopyReport", "copy_log"]


@dataclass(frozen=True, slots=True)
class CopyReport:
    """The outcome of :func:`copy_log`.

    Attributes:
        events: Events copied.
        copy: The copy's verification (its head is the copied head).
        source: The source's verification against the copy's head.
    """

    events: int
    copy: VerifyReport
    source: VerifyReport

    @property
    def ok(self) -> bool:
        """The copy verifies, holds every copied event, and its head is in the source."""
        return self.copy.ok and self.source.ok and self.copy.checked == self.events


async def copy_log(
    source: SQLRecorder, target: SQLRecorder, *, page_size: int = 5000
) -> CopyReport:
    """Copy every event of ``source`` into the empty ``target`` in one transaction, then
    verify the copy and the source against the copy's head.

    Raises:
        ValueError: ``target`` is not empty (nothing was written).
        EventStoreError: Either database failed (nothing was written).
    """
    events = await target.restore(source.scan_rows(page_size=page_size))
    copied = await verify(target, page_size=page_size)
    against = await verify(source, expect_head=copied.head, page_size=page_size)
    return CopyReport(events, copied, against)
