"""What a restarted executive does with operations the log shows mid-run.

An interrupted operation (PREPARING, RUNNING, SUSPENDING) gets an `OperationRecovered` event
naming the skill calls that were in flight, then the state the recovery policy asks for:

- ``suspend`` (the default; a robot never starts moving after a crash without an operator
  saying so): SUSPENDED. ResumeOperation continues from the last committed node transition:
  finished nodes keep their state (marked recovered), counters and the blackboard are folded
  from the log, and interrupted skill calls run again (at-least-once).
- ``resume``: SUSPENDED, then resumed at once by the executive itself (a recorded command).
- ``fail``: FAILED, with an ExtendedStatus naming the interrupted nodes.

A skill that declares itself not safely repeatable is never run twice: its interrupted call is
recorded failed, and its node fails when the operation continues. An operation that was
CANCELING finishes its cancel (its skills died with the process).
"""

from __future__ import annotations

import enum
from collections.abc import Callable

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import run_metadata_pb2
from google.protobuf import timestamp_pb2
from google.protobuf.message import Message
from google.rpc import code_pb2

from bt import status as st
from bt.engine import suspend_events
from executive.aggregate import OperationState, transition

S = run_metadata_pb2.RunMetadata.State
INTERRUPTED = frozenset({S.PREPARING, S.RUNNING, S.SUSPENDING})
Outcome = ev.SkillCallFinished.Outcome


class RecoveryPolicy(enum.StrEnum):
    SUSPEND = "suspend"
    RESUME = "resume"
    FAIL = "fail"


def recovery_events(
    s: OperationState,
    now: timestamp_pb2.Timestamp,
    policy: RecoveryPolicy = RecoveryPolicy.SUSPEND,
    repeatable: Callable[[str], bool] = lambda skill_id: True,
) -> list[Message]:
    """The events that settle an operation found mid-run at start-up (none if it is at rest)."""
    if s.state == S.CANCELING:
        return [
            ev.SkillCallFinished(call_id=c.call_id, outcome=Outcome.OUTCOME_CANCELED, at=now)
            for c in s.run.calls_in_flight()
        ]
    if s.state not in INTERRUPTED:
        return []
    calls = s.run.calls_in_flight()
    running = ", ".join(f"{c.key[0]}:{c.key[1]} ({c.skill_id})" for c in calls) or "none"
    reason = f"the executive restarted while {S.Name(s.state)}; interrupted nodes: {running}"
    recovered = ev.OperationRecovered(
        from_state=s.state, policy=policy.value, reason=reason, at=now
    )
    out: list[Message] = [recovered]
    for call in calls:
        again = repeatable(call.skill_id)
        recovered.interrupted.add(
            call_id=call.call_id,
            tree_id=call.key[0],
            node_id=call.key[1],
            skill_id=call.skill_id,
            repeatable=again,
        )
        if not again:
            status = st.node_status(
                f"skill {call.skill_id} is not safely repeatable and its call was interrupted "
                "by a restart of the executive; it is not run again",
                tree_id=call.key[0],
                node_id=call.key[1],
                code=st.NOT_REPEATABLE,
            )
            out.append(
                ev.SkillCallFinished(
                    call_id=call.call_id, outcome=Outcome.OUTCOME_FAILED, status=status, at=now
                )
            )
    if policy == RecoveryPolicy.FAIL:
        failed = transition(s, S.FAILED, now, reason=reason)
        failed.error.CopyFrom(
            st.node_status(
                f"{reason} (recovery policy: fail)",
                tree_id=s.root[0],
                node_id=s.root[1],
                code=st.INTERRUPTED,
            )
        )
        failed.error_code = code_pb2.ABORTED
        return [*out, failed]
    return [*out, *suspend_events(s.run, now), transition(s, S.SUSPENDED, now, reason=reason)]
