"""Checking the log's hash chain, and remembering its head outside the database.

:func:`verify` walks the whole log in seq order, recomputes every event's hash
(:mod:`eventstore.chain`) and reports the first event where the stored log departs from
what was committed, with what kind of departure it looks like. The seq is exact; the
kind is a diagnosis from the evidence around that event (does the next event link to
its hash? would the next event link in its place?).

What the chain cannot show is a log cut off after its last intact event: for that the
caller remembers a :class:`~eventstore.chain.Head` elsewhere (``head_file`` of
:func:`eventstore.open_sqlite` keeps one up to date) and passes it as ``expect_head``.
Nor can it show events appended after the remembered head by someone who knows this
module and computes valid hashes; that would need a secret (an HMAC key).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import os
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

from .chain import GENESIS, HEADER, Head, link
from .recorder import Recorder, StoredEvent

__all__ = [
    "Problem",
    "VerifyReport",
    "read_head_file",
    "verify",
    "write_head_file",
    "write_head_file_quietly",
]

_log = logging.getLogger(__name__)


class Problem(StrEnum):
    """What is wrong at the first bad event."""

    CHANGED = "changed"
    """The event's content differs from what its hash was computed over."""
    DELETED = "deleted"
    """An event is missing: the seqs, or the versions of a stream, have a gap."""
    INSERTED = "inserted"
    """The event is not part of the chain: forged, or repeating a stream's version."""
    REORDERED = "reordered"
    """The event is intact but not where it was in the log (or in its stream)."""
    TRUNCATED = "truncated"
    """The log ends before the remembered head: its tail was cut off."""


@dataclass(frozen=True, slots=True)
class VerifyReport:
    """The outcome of :func:`verify`.

    Attributes:
        ok: Every event links (and the remembered head, if given, is in the log).
        head: The last event that verified (``Head(0, GENESIS)`` if none): when ``ok``,
            the head of the log, to remember for the next check.
        checked: Events verified before the first bad one (all of them when ``ok``).
        first_bad_seq: The seq where the log first departs from what was committed.
        problem: What that departure looks like.
        detail: A sentence for humans naming the event and the evidence.
    """

    ok: bool
    head: Head
    checked: int
    first_bad_seq: int | None = None
    problem: Problem | None = None
    detail: str = ""


async def verify(
    store: Recorder, *, expect_head: Head | None = None, page_size: int = 1000
) -> VerifyReport:
    """Walk the whole log and check every event's link to its two predecessors.

    Args:
        store: The store to check (it may be appended to meanwhile: any prefix of the
            log verifies on its own).
        expect_head: A head remembered earlier: the log must still contain that event
            with that hash (events after it are fine: the log grew).
        page_size: Events per read.

    Returns:
        The report; ``ok`` is false at the first bad event.
    """
    head = Head(0, GENESIS)
    streams: dict[str, tuple[int, bytes]] = {}
    checked = 0

    def bad(seq: int, problem: Problem, detail: str) -> VerifyReport:
        return VerifyReport(False, head, checked, seq, problem, detail)

    # The hot loop works on the rows as stored and inlines chain.link: at a million events
    # a StoredEvent and a datetime per event cost more than the digest.
    sha256, pack, join = hashlib.sha256, HEADER.pack, b"".join
    names: dict[str, bytes] = {}  # encoded names, once each
    seq, last_hash = head
    async for page in store.scan_rows(page_size=page_size):
        for index, row in enumerate(page):
            event_seq, stream, version, type_, data, micros, stored_hash = row
            if event_seq != seq + 1:
                head = Head(seq, last_hash)
                return bad(
                    seq + 1,
                    Problem.DELETED,
                    f"event {seq + 1} is missing: the log goes from seq {seq} to seq {event_seq}",
                )
            known, previous_in_stream = streams.get(stream, (0, GENESIS))
            # A column whose storage class was changed cannot be hashed (nor be original).
            intact = (
                type(data) is bytes
                and type(stored_hash) is bytes
                and type(micros) is int
                and type(stream) is str
                and type(type_) is str
            )
            if intact:
                stream_bytes = names.get(stream) or names.setdefault(stream, stream.encode())
                type_bytes = names.get(type_) or names.setdefault(type_, type_.encode())
                header = pack(
                    event_seq, version, micros, len(stream_bytes), len(type_bytes), len(data)
                )
                computed = sha256(
                    join((last_hash, previous_in_stream, header, stream_bytes, type_bytes, data))
                ).digest()
            if version != known + 1 or not intact or computed != stored_hash:
                # The slow path, once: say what is wrong from the events around it.
                head = Head(seq, last_hash)
                event = StoredEvent._make(row)
                if intact and version != known + 1:
                    return await _version_gap(store, event, known + 1, bad)
                if index + 1 < len(page):
                    following: StoredEvent | None = StoredEvent._make(page[index + 1])
                else:
                    following = next(iter(await store.read_all(after_seq=event.seq, limit=1)), None)
                problem, why = _diagnose(event, following, head, streams, expect_head)
                where = f"event {event.seq} (stream {event.stream!r} version {event.version})"
                return bad(event.seq, problem, f"{where} {why}")
            if (
                expect_head is not None
                and event_seq == expect_head.seq
                and stored_hash != expect_head.hash
            ):
                head = Head(seq, last_hash)
                return bad(
                    event_seq,
                    Problem.CHANGED,
                    f"event {event_seq} links, but its hash differs from the remembered "
                    f"head's: the log up to it was rewritten with recomputed hashes",
                )
            seq, last_hash = event_seq, stored_hash
            streams[stream] = (version, stored_hash)
            checked += 1
    head = Head(seq, last_hash)
    if expect_head is not None and expect_head.seq > head.seq:
        return bad(
            head.seq + 1,
            Problem.TRUNCATED,
            f"the log ends at seq {head.seq}, but the remembered head is seq {expect_head.seq}: "
            f"events {head.seq + 1}..{expect_head.seq} were cut off",
        )
    return VerifyReport(True, head, checked)


def _links(
    event: StoredEvent, previous: bytes, previous_in_stream: bytes, seq: int | None = None
) -> bool:
    """Whether ``event`` (placed at ``seq``, by default its own) links to the two hashes."""
    if not (
        all(isinstance(b, bytes) for b in (event.data, event.hash, previous, previous_in_stream))
        and type(event.recorded_at_us) is int
        and isinstance(event.stream, str)
        and isinstance(event.type, str)
    ):
        return False  # A column's storage class was changed (here or in a neighbour).
    computed = link(
        previous,
        previous_in_stream,
        event.seq if seq is None else seq,
        event.stream.encode(),
        event.version,
        event.type.encode(),
        event.recorded_at_us,
        event.data,
    )
    return computed == event.hash


def _diagnose(
    event: StoredEvent,
    following: StoredEvent | None,
    head: Head,
    streams: dict[str, tuple[int, bytes]],
    expect_head: Head | None,
) -> tuple[Problem, str]:
    """Tell from its neighbours why ``event`` does not link to the verified prefix."""

    def last_of(stream: str) -> bytes:
        return streams.get(stream, (0, GENESIS))[1]

    if following is not None:
        # Its stored hash is genuine if the next event links to it: the content changed.
        in_stream = event.hash if following.stream == event.stream else last_of(following.stream)
        if _links(following, event.hash, in_stream):
            return Problem.CHANGED, "was changed: the next event links to its hash, not its content"
        # The next event links to the prefix as if it were at this seq: it was here.
        if _links(following, head.hash, last_of(following.stream), seq=event.seq):
            in_stream = (
                following.hash if event.stream == following.stream else last_of(event.stream)
            )
            if _links(event, following.hash, in_stream, seq=event.seq + 1):
                return Problem.REORDERED, f"was swapped with event {following.seq}"
            return (
                Problem.INSERTED,
                f"is not part of the chain: it was inserted before the event now at seq "
                f"{following.seq}",
            )
    elif expect_head is not None:
        if expect_head == (event.seq, event.hash):
            return Problem.CHANGED, "was changed: the remembered head vouches for its hash"
        if event.seq > expect_head.seq:
            return (
                Problem.INSERTED,
                "is after the remembered head and not part of the chain: it was forged",
            )
    return (
        Problem.CHANGED,
        "does not match its hash: its content was changed, or it was forged or moved",
    )


async def _version_gap(
    store: Recorder,
    event: StoredEvent,
    missing: int,
    bad: Callable[[int, Problem, str], VerifyReport],
) -> VerifyReport:
    """Report an event whose version is not the next one of its stream."""
    where = f"event {event.seq} is version {event.version} of stream {event.stream!r}"
    if event.version < missing:
        return bad(event.seq, Problem.INSERTED, f"{where}, which the log already holds")
    later = await store.read_stream(event.stream, from_version=missing)
    moved = next((e for e in later if e.version == missing and e.seq > event.seq), None)
    if moved is not None:
        return bad(
            event.seq,
            Problem.REORDERED,
            f"{where}, but version {missing} comes after it, at seq {moved.seq}",
        )
    return bad(event.seq, Problem.DELETED, f"{where}: version {missing} is missing")


def write_head_file(path: Path, head: Head) -> None:
    """Replace ``path`` with ``head``, atomically (a temporary file, then a rename).

    A reader sees the old head or the new one, never a mix. The file is not fsynced:
    after a power failure it may lag the log, which :func:`verify` accepts (the log
    may hold events after the remembered head).
    """
    temporary = path.with_name(path.name + ".tmp")
    text = json.dumps({"seq": head.seq, "hash": head.hash.hex()}) + "\n"
    with open(temporary, "w", encoding="ascii") as file:
        file.write(text)
    os.replace(temporary, path)


def read_head_file(path: Path) -> Head:
    """Read a head written by :func:`write_head_file`.

    Raises:
        FileNotFoundError: There is no such file.
        ValueError: The file does not hold a head.
    """
    text = path.read_text(encoding="ascii")
    try:
        content = json.loads(text)
        head = Head(int(content["seq"]), bytes.fromhex(content["hash"]))
    except (ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{path} does not hold an event-log head: {text[:80]!r}") from exc
    if head.seq < 0 or len(head.hash) != len(GENESIS):
        raise ValueError(f"{path} does not hold an event-log head: {text[:80]!r}")
    return head


def write_head_file_quietly(path: Path, head: Head) -> None:
    """:func:`write_head_file`, logging instead of raising: the batch is committed."""
    try:
        write_head_file(path, head)
    except Exception:
        _log.exception("could not write the event-log head to %s", path)
        with contextlib.suppress(OSError):
            path.with_name(path.name + ".tmp").unlink()
