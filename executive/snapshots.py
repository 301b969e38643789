"""Blackboard snapshots: saved blackboards that outlive operations, in their own stream."""

from __future__ import annotations

import uuid
from collections.abc import Callable

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import blackboard_service_pb2 as bb
from executive_pb.intrinsic.status import extended_status_pb2
from google.protobuf import timestamp_pb2

from eventstore import ANY_VERSION, Recorder
from executive import codec
from executive.errors import OperationNotFoundError
from executive.streams import SNAPSHOT_STREAM

MAX_PAGE = 200
# The code upstream's client takes (with severity INFO) for "snapshot restored, nothing to
# report" (wire contract §5.20); we use it for nothing else.
RESTORED = 80114
DIAGNOSTICS_COMPONENT = "executive.blackboard"


def restored_diagnostics(count: int, handle: str) -> extended_status_pb2.ExtendedStatus:
    """LoadBlackboardSnapshot's diagnostics when every value was restored (MERGE always
    restores all of them: a snapshot holds values only, and each overwrites its key)."""
    status = extended_status_pb2.ExtendedStatus(
        title="Snapshot restored", severity=extended_status_pb2.ExtendedStatus.INFO
    )
    status.status_code.component = DIAGNOSTICS_COMPONENT
    status.status_code.code = RESTORED
    status.user_report.message = f"loaded {count} value(s) from snapshot {handle}"
    return status


class SnapshotNotFoundError(OperationNotFoundError):
    def __init__(self, handle: str) -> None:
        super(OperationNotFoundError, self).__init__(f"blackboard snapshot {handle!r} not found")


class SnapshotBook:
    """The live set of snapshots, folded from the snapshot stream."""

    def __init__(self, store: Recorder, clock: Callable[[], timestamp_pb2.Timestamp]) -> None:
        self._store = store
        self._clock = clock
        self._snapshots: dict[str, ev.BlackboardSnapshotCreated] = {}

    async def load(self) -> None:
        for record in await self._store.read_stream(SNAPSHOT_STREAM):
            self._evolve(codec.decode(record))

    def _evolve(self, event: object) -> None:
        if isinstance(event, ev.BlackboardSnapshotCreated):
            self._snapshots[event.handle] = event
        elif isinstance(event, ev.BlackboardSnapshotDeleted):
            self._snapshots.pop(event.handle, None)

    async def _append(self, *events: object) -> None:
        await self._store.append(SNAPSHOT_STREAM, codec.encode_all(events), ANY_VERSION)
        for event in events:
            self._evolve(event)

    async def create(
        self,
        operation: str,
        display_name: str,
        source: int,
        values: list[ev.BlackboardValueSet],
        record: ev.CommandRecorded,
    ) -> bb.BlackboardSnapshot:
        created = ev.BlackboardSnapshotCreated(
            handle=str(uuid.uuid4()),
            display_name=display_name,
            operation_name=operation,
            snapshot_source=source,
            values=values,
            at=self._clock(),
        )
        record.accepted = True
        record.at.CopyFrom(created.at)
        await self._append(record, created)
        return self.describe(created)

    def get(self, handle: str) -> ev.BlackboardSnapshotCreated:
        try:
            return self._snapshots[handle]
        except KeyError:
            raise SnapshotNotFoundError(handle) from None

    async def delete(self, handle: str, record: ev.CommandRecorded) -> None:
        self.get(handle)
        record.accepted = True
        record.at.CopyFrom(self._clock())
        await self._append(record, ev.BlackboardSnapshotDeleted(handle=handle))

    def page(self, page_size: int, page_token: str) -> tuple[list[bb.BlackboardSnapshot], str]:
        size = MAX_PAGE if page_size <= 0 else min(page_size, MAX_PAGE)
        ordered = sorted(self._snapshots.values(), key=lambda s: (s.at.ToNanoseconds(), s.handle))
        start = int(page_token) if page_token.isdigit() else 0
        chunk = ordered[start : start + size]
        token = str(start + size) if start + size < len(ordered) else ""
        return [self.describe(s) for s in chunk], token

    @staticmethod
    def describe(created: ev.BlackboardSnapshotCreated) -> bb.BlackboardSnapshot:
        return bb.BlackboardSnapshot(
            handle=created.handle,
            display_name=created.display_name,
            save_time=created.at,
            estimated_size_bytes=sum(v.ByteSize() for v in created.values),
            snapshot_source=created.snapshot_source,  # type: ignore[arg-type]
        )
