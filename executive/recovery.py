"""What a restarted executive does with operations the log shows mid-run.

A robot never starts moving after a crash without an operator saying so: an interrupted
operation (PREPARING, RUNNING, SUSPENDING) becomes SUSPENDED through a state change that names
the nodes that were running; one that was CANCELING finishes its cancel (its skills died with
the process). ResumeOperation then runs the interrupted skill calls again (at-least-once).
"""

from __future__ import annotations

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import run_metadata_pb2
from google.protobuf import timestamp_pb2
from google.protobuf.message import Message

from bt.engine import suspend_events
from executive.aggregate import OperationState, transition

S = run_metadata_pb2.RunMetadata.State
INTERRUPTED = frozenset({S.PREPARING, S.RUNNING, S.SUSPENDING})


def recovery_events(s: OperationState, now: timestamp_pb2.Timestamp) -> list[Message]:
    """The events that settle an operation found mid-run at start-up (none if it is at rest)."""
    if s.state in INTERRUPTED:
        calls = s.run.calls_in_flight()
        running = ", ".join(f"{c.key[0]}:{c.key[1]} ({c.skill_id})" for c in calls) or "none"
        reason = f"the executive restarted while {S.Name(s.state)}; interrupted nodes: {running}"
        return [*suspend_events(s.run, now), transition(s, S.SUSPENDED, now, reason=reason)]
    if s.state == S.CANCELING:
        # The skills stopped with the process; the next engine step cancels their nodes.
        return [
            ev.SkillCallFinished(
                call_id=c.call_id, outcome=ev.SkillCallFinished.OUTCOME_CANCELED, at=now
            )
            for c in s.run.calls_in_flight()
        ]
    return []
