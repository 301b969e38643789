"""VerifyLog: the integrity of the whole log, as the event store's hash chains see it.

The store does the checking (`eventstore.verify`); this adds the wire form, and finding a
remembered head by its hash alone (an operator may have noted just the hash).
"""

from __future__ import annotations

from executive_pb.executive.v1 import audit_pb2

from eventstore import Recorder
from eventstore.audit import verify as verify_chains
from eventstore.chain import Head
from executive.errors import InvalidRequestError

HASH_BYTES = 32


async def _seq_of(store: Recorder, digest: bytes) -> int | None:
    after = 0
    while page := await store.read_all(after_seq=after, limit=1000):
        for record in page:
            if record.hash == digest:
                return record.seq
        after = page[-1].seq
    return None


async def verify(
    store: Recorder, request: audit_pb2.VerifyLogRequest
) -> audit_pb2.VerifyLogResponse:
    expect = None
    if request.expect_head_hash or request.expect_head_seq:
        if len(request.expect_head_hash) != HASH_BYTES:
            raise InvalidRequestError(
                f"expect_head_hash must be {HASH_BYTES} bytes (a SHA-256), not "
                f"{len(request.expect_head_hash)}"
            )
        seq = request.expect_head_seq or await _seq_of(store, request.expect_head_hash)
        if seq is None:
            return audit_pb2.VerifyLogResponse(
                ok=False,
                problem="truncated",
                detail=f"no event of the log has the remembered head hash "
                f"{request.expect_head_hash.hex()}: the log was cut off or rewritten",
            )
        expect = Head(seq, request.expect_head_hash)
    report = await verify_chains(store, expect_head=expect)
    return audit_pb2.VerifyLogResponse(
        ok=report.ok,
        events_checked=report.checked,
        head_seq=report.head.seq,
        head_hash=report.head.hash,
        first_bad_seq=report.first_bad_seq or 0,
        problem=str(report.problem or ""),
        detail=report.detail,
    )
