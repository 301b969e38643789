"""VerifyLog: the integrity of the whole log, as the event store's hash chain sees it."""

from __future__ import annotations

from executive_pb.executive.v1 import audit_pb2

from eventstore import Recorder
from executive.errors import NotImplementedYetError


async def verify(store: Recorder, *, expect_head: str = "") -> audit_pb2.VerifyLogResponse:
    raise NotImplementedYetError(
        "VerifyLog: the event store keeps no hash chain yet, so there is nothing to verify"
    )
