"""Live subscriptions: backlog from the table, then events pushed by the writer.

Correctness argument (no event skipped or repeated):

* A subscriber is registered *before* its backlog is read. The writer pushes each batch
  to every registered subscriber only *after* the commit returned. So an event is either
  committed before the registration (then any read that starts afterwards sees it) or
  pushed to the subscriber (or both, when it commits while the backlog is being read).
* Seqs are gap-free, so the subscriber drops pushed events it already yielded
  (``seq <= last``) and treats a pushed event beyond ``last + 1`` as proof that it missed
  something; it then catches up from the table again.
* Pushed events are buffered up to a cap. A subscriber that falls behind by more than
  the cap drops its buffer and catches up from the table, so the writer never waits
  for, nor buffers without bound for, a slow consumer.
* Events another writer commits (several stores on one PostgreSQL database) are never
  pushed: the backend calls :meth:`SubscriptionHub.committed_elsewhere` once it learns
  of such a commit, and every subscriber catches up from the table. Seqs still commit in
  seq order there (the backend serialises appends), so a table read never skips one.
"""

from __future__ import annotations

import asyncio
from collections import deque
from collections.abc import AsyncIterator, Awaitable, Callable, Sequence

from .recorder import StoredEvent

__all__ = ["SubscriptionHub"]

ReadAfter = Callable[[int, int], Awaitable[list[StoredEvent]]]
"""``read(after_seq, limit)``: events with ``seq > after_seq`` in seq order."""


class _Subscriber:
    """The buffer between the writer and one subscription."""

    __slots__ = ("buffer", "capacity", "closed", "must_catch_up", "wakeup")

    def __init__(self, capacity: int) -> None:
        self.buffer: deque[StoredEvent] = deque()
        self.capacity = capacity
        self.closed = False
        # True at first: the backlog has to come from the table.
        self.must_catch_up = True
        self.wakeup = asyncio.Event()

    def push(self, batch: Sequence[StoredEvent]) -> None:
        """Buffer a committed batch (called by the writer; never blocks)."""
        if self.must_catch_up:
            # The next table read starts after this commit, so it will see the batch.
            return
        if len(self.buffer) + len(batch) > self.capacity:
            self.buffer.clear()
            self.must_catch_up = True
        else:
            self.buffer.extend(batch)
        self.wakeup.set()

    def catch_up(self) -> None:
        """Read from the table next: it holds events that were not pushed."""
        self.buffer.clear()
        self.must_catch_up = True
        self.wakeup.set()

    def close(self) -> None:
        """End the subscription at its next step."""
        self.closed = True
        self.wakeup.set()


class SubscriptionHub:
    """Fans committed batches out to subscriptions.

    Args:
        read_after: Reads events after a seq from the table (the backlog).
        page_size: Events per backlog read.
        buffer_capacity: Pushed events buffered per subscriber before it falls back
            to reading the table.
    """

    def __init__(
        self, read_after: ReadAfter, *, page_size: int = 1000, buffer_capacity: int = 10_000
    ) -> None:
        self._read_after = read_after
        self._page_size = page_size
        self._capacity = buffer_capacity
        self._subscribers: set[_Subscriber] = set()
        self._closed = False

    @property
    def active(self) -> bool:
        """Whether any subscription is open (else publishing can be skipped)."""
        return bool(self._subscribers)

    def publish(self, batch: Sequence[StoredEvent]) -> None:
        """Hand a just-committed batch (in seq order) to every subscriber."""
        for subscriber in self._subscribers:
            subscriber.push(batch)

    def committed_elsewhere(self) -> None:
        """Another writer committed events that are not published here (several stores
        on one PostgreSQL database): every subscriber reads them from the table, which
        already holds them (whoever calls this learnt of the commit after it)."""
        for subscriber in self._subscribers:
            subscriber.catch_up()

    def close(self) -> None:
        """End every subscription; later ones end at once."""
        self._closed = True
        for subscriber in self._subscribers:
            subscriber.close()

    async def subscribe(self, after_seq: int) -> AsyncIterator[StoredEvent]:
        """Yield every committed event with ``seq > after_seq``, in order, until closed.

        Args:
            after_seq: The last seq the caller has already seen.

        Yields:
            Stored events, backlog first, then live ones.
        """
        if self._closed:
            return
        subscriber = _Subscriber(self._capacity)
        # Registered before any table read: see the module docstring.
        self._subscribers.add(subscriber)
        last = after_seq
        try:
            while not subscriber.closed:
                if subscriber.must_catch_up:
                    # Clearing before the read is safe for the same reason registering
                    # before the backlog read is: later commits are pushed again.
                    subscriber.buffer.clear()
                    subscriber.must_catch_up = False
                    while not subscriber.closed:
                        page = await self._read_after(last, self._page_size)
                        for event in page:
                            if subscriber.closed:
                                return
                            yield event
                            last = event.seq
                        if len(page) < self._page_size:
                            break
                    continue
                if not subscriber.buffer:
                    subscriber.wakeup.clear()
                    await subscriber.wakeup.wait()
                    continue
                event = subscriber.buffer.popleft()
                if event.seq <= last:
                    continue  # Already yielded from the table.
                if event.seq != last + 1:
                    subscriber.must_catch_up = True  # A gap: the table has the rest.
                    continue
                yield event
                last = event.seq
        finally:
            self._subscribers.discard(subscriber)
