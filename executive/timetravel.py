"""A run as it was right after any global seq (GetRunAt), and a new run forked from there.

Both fold the run's stream up to that seq, exactly as the live operation folded it then, so
what they show is what GetOperation showed at that moment.
"""

from __future__ import annotations

from dataclasses import dataclass

from executive_pb.executive.v1 import audit_pb2
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import blackboard_service_pb2, run_metadata_pb2
from google.protobuf import timestamp_pb2
from google.protobuf.message import Message

from bt.engine import suspend_events
from eventstore import Recorder, StoredEvent
from executive import codec
from executive.aggregate import OperationState, fold, transition
from executive.audit import SeqOutOfRangeError
from executive.errors import InvalidRequestError, OperationNotFoundError, PreconditionError
from executive.streams import stream_name
from executive.views import run_metadata

S = run_metadata_pb2.RunMetadata.State
# At rest after the fork: an operator resumes it (or starts it, if it had not started yet).
SUSPEND_ON_FORK = frozenset({S.PREPARING, S.RUNNING, S.SUSPENDING})
FORKABLE = frozenset({S.ACCEPTED, S.SUSPENDED, *SUSPEND_ON_FORK})


class RunNotFoundError(OperationNotFoundError):
    def __init__(self, name: str) -> None:
        super(OperationNotFoundError, self).__init__(
            f"run {name!r} not found: the log has no stream {stream_name(name)!r}"
            if name
            else "name is empty: give the run's operation name"
        )


@dataclass(frozen=True)
class Moment:
    """A run folded up to `seq`: its state and the records folded."""

    name: str
    seq: int
    state: OperationState
    records: list[StoredEvent]


async def moment(store: Recorder, name: str, seq: int) -> Moment:
    """The run `name` right after global event `seq` (0: the log head)."""
    if seq < 0:
        raise InvalidRequestError(f"seq must be >= 0 (0 for the log head), not {seq}")
    head = await store.head_seq()  # before the stream: its later events are left out below
    records = await store.read_stream(stream_name(name)) if name else []
    if not records:
        raise RunNotFoundError(name)
    seq = seq or head
    if seq > head:
        raise SeqOutOfRangeError(f"seq {seq} is beyond the log head {head}")
    # The run exists from its first state change (ACCEPTED) on, not from its first event.
    begins = next((r.seq for r in records if r.type == "OperationStateChanged"), records[-1].seq)
    if seq < begins:
        raise SeqOutOfRangeError(
            f"run {name} begins at seq {begins}; it did not exist at seq {seq}"
        )
    prefix = [r for r in records if r.seq <= seq]
    return Moment(name, seq, fold([codec.decode(r) for r in prefix]), prefix)


def run_at(m: Moment) -> audit_pb2.RunAt:
    s = m.state
    out = audit_pb2.RunAt(name=m.name, seq=m.seq, version=len(m.records), deleted=s.deleted)
    out.metadata.CopyFrom(run_metadata(s))
    for scope, values in sorted(s.run.blackboard.items()):
        for key, value in sorted(values.items()):
            out.blackboard.append(
                blackboard_service_pb2.BlackboardValue(
                    key=key, scope=scope, value=value, operation_name=m.name
                )
            )
    out.recorded_at.FromMicroseconds(m.records[-1].recorded_at_us)
    return out


async def get_run_at(store: Recorder, name: str, seq: int) -> audit_pb2.RunAt:
    return run_at(await moment(store, name, seq))


# -- forking ----------------------------------------------------------------------------------


def check_forkable(m: Moment) -> None:
    s = m.state
    if s.deleted:
        raise PreconditionError(
            f"run {m.name} was deleted at or before seq {m.seq}; fork it at an earlier seq"
        )
    if s.state not in FORKABLE:
        raise PreconditionError(
            f"run {m.name} was {S.Name(s.state)} after seq {m.seq}; ForkRun needs a run "
            "that had not finished (ACCEPTED, PREPARING, RUNNING, SUSPENDING or SUSPENDED)"
        )


def fork_events(m: Moment, name: str, now: timestamp_pb2.Timestamp) -> list[Message]:
    """The first events of fork `name` of `m` (after its CommandRecorded).

    The fork's stream carries its own copy of the source's history: an operation is rebuilt
    from its stream alone, so the fork must not depend on reading another one.
    """
    check_forkable(m)
    out: list[Message] = [
        audit_pb2.OperationForked(
            source_operation=m.name, source_seq=m.seq, source_version=len(m.records), at=now
        )
    ]
    for record in m.records:
        event = codec.decode(record)
        if isinstance(event, ev.CommandRecorded):
            continue  # the source's commands are its audit trail, not the fork's
        if isinstance(event, ev.OperationCreated):
            event.name = name
        out.append(event)
    s = m.state  # the fold of exactly these events (under the source's name)
    if s.state in SUSPEND_ON_FORK:
        # As after a restart mid-run: nothing moves until an operator resumes it, and resuming
        # runs again the skill calls that were in flight at the fork point.
        reason = f"forked from {m.name} at seq {m.seq}"
        out += [*suspend_events(s.run, now), transition(s, S.SUSPENDED, now, reason=reason)]
    return out
