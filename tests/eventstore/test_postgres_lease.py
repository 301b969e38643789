"""Leases with fencing epochs on PostgreSQL: a takeover refuses the old owner's appends,
checked inside each append's transaction, even for an owner paused past its lease."""

from __future__ import annotations

import asyncio
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from eventstore import ANY_VERSION, FencedError, LeaseHeldError, NewEvent, verify
from migrations import open_postgres
from tests import pg

HOLDER = Path(__file__).with_name("pg_lease_holder.py")


@pytest.fixture
def url() -> Iterator[str]:
    with pg.temporary_database() as database:
        yield database


def ev(text: str) -> list[NewEvent]:
    return [NewEvent("test.Event", text.encode())]


async def test_a_takeover_after_expiry_fences_the_old_owner(url: str) -> None:
    async with (
        await open_postgres(url) as first,
        await open_postgres(url) as second,
        await open_postgres(url) as third,
    ):
        lease = await first.acquire_lease("executive", "first", ttl=0.5)
        assert (lease.owner, lease.epoch) == ("first", 1)
        lost: list[FencedError] = []
        first.fence(lease, on_lost=lost.append)
        await first.append("a", ev("first 1"), ANY_VERSION)
        # Held and live: nobody else gets it, and learns who has it.
        with pytest.raises(LeaseHeldError) as held:
            await second.acquire_lease("executive", "second", ttl=0.5)
        assert held.value.lease.owner == "first" and "first" in str(held.value)
        assert await first.acquire_lease("executive", "first", ttl=0.5) == await first.lease(
            "executive"
        )  # its owner renews it, same epoch
        await asyncio.sleep(0.6)  # first neither renews nor stops appending
        taken = await second.acquire_lease("executive", "second", ttl=5)
        assert (taken.owner, taken.epoch) == ("second", 2)
        second.fence(taken)
        head = await first.head_seq()

        with pytest.raises(FencedError) as refused:
            await first.append("a", ev("first 2, too late"), ANY_VERSION)
        assert (refused.value.epoch, refused.value.current) == (1, 2)
        assert len(lost) == 1 and first.fenced_out is not None
        with pytest.raises(FencedError):  # and every append after it, at once
            await first.append("b", ev("first 3"), ANY_VERSION)
        with pytest.raises(FencedError):
            await first.renew_lease(lease, ttl=5)
        assert await first.head_seq() == head  # nothing of the refused appends
        await second.append("a", ev("second 1"), ANY_VERSION)

        # The old owner's release does nothing; the new owner's hands over at once.
        await first.release_lease(lease)
        with pytest.raises(LeaseHeldError):
            await third.acquire_lease("executive", "third", ttl=5)
        await second.release_lease(await second.renew_lease(taken, ttl=5))
        assert (await third.acquire_lease("executive", "third", ttl=5)).epoch == 3
        log = await third.read_all()
        assert [e.data for e in log] == [b"first 1", b"second 1"]
        assert (await verify(third)).ok


def _line(process: subprocess.Popen[str], prefix: str, timeout: float = 20) -> str:
    deadline = time.monotonic() + timeout
    assert process.stdout is not None
    while time.monotonic() < deadline:
        line = process.stdout.readline()
        if not line:
            break
        if line.startswith(prefix):
            return line.strip()
    raise AssertionError(f"no {prefix!r} from the holder")


async def test_a_paused_owner_wakes_fenced_and_cannot_append(url: str) -> None:
    ttl = 1.0
    holder = await asyncio.to_thread(
        subprocess.Popen,
        [sys.executable, str(HOLDER), url, str(ttl)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert await asyncio.to_thread(_line, holder, "ready") == "ready 1"
        await asyncio.to_thread(_line, holder, "appended")
        holder.send_signal(signal.SIGSTOP)  # paused mid-loop: perhaps mid-append
        async with await open_postgres(url) as standby:
            with pytest.raises(LeaseHeldError):
                await standby.acquire_lease("executive", "standby", ttl=5)
            start = time.monotonic()
            while True:  # as a standby does: try again until the lease expires
                try:
                    lease = await standby.acquire_lease("executive", "standby", ttl=5)
                    break
                except LeaseHeldError:
                    await asyncio.sleep(0.1)
            waited = time.monotonic() - start
            assert lease.epoch == 2 and waited < ttl + 2, waited
            standby.fence(lease)
            taken_at = await standby.head_seq()
            await standby.append("standby", ev("took over"), ANY_VERSION)
            holder.send_signal(signal.SIGCONT)
            assert await asyncio.to_thread(_line, holder, "fenced")
            assert await asyncio.to_thread(holder.wait, 20) == 3
            log = await standby.read_all()
            held = [e.seq for e in log if e.stream == "holder"]
            assert held and max(held) <= taken_at  # nothing of the old owner after
            assert [e.stream for e in log if e.seq > taken_at] == ["standby"]
            assert (await verify(standby)).ok
    finally:
        if holder.poll() is None:
            holder.send_signal(signal.SIGCONT)
            holder.kill()
            holder.wait()
        assert holder.stdout is not None and holder.stderr is not None
        holder.stdout.close()
        holder.stderr.close()
