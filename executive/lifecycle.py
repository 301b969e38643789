"""The operation lifecycle of shared/spec/lifecycle.md, as data.

The aggregate checks every transition against `TRANSITIONS`; the property tests check that
every recorded stream is a walk through it.
"""

from __future__ import annotations

from collections.abc import Iterable

from executive_pb.intrinsic.executive import run_metadata_pb2

S = run_metadata_pb2.RunMetadata.State

NONE = S.UNSPECIFIED  # "no operation yet" / "deleted"

CANCELLABLE = frozenset({S.PREPARING, S.RUNNING, S.SUSPENDING, S.SUSPENDED})
WAITING = frozenset({S.ACCEPTED, S.SUSPENDED, S.SUCCEEDED, S.FAILED, S.CANCELED})
TERMINAL = frozenset({S.SUCCEEDED, S.FAILED, S.CANCELED})

TRANSITIONS: frozenset[tuple[int, int]] = frozenset(
    {
        (NONE, S.ACCEPTED),
        (S.ACCEPTED, S.PREPARING),
        (S.PREPARING, S.RUNNING),
        (S.PREPARING, S.FAILED),
        (S.PREPARING, S.CANCELING),
        (S.RUNNING, S.SUSPENDING),
        (S.RUNNING, S.SUCCEEDED),
        (S.RUNNING, S.FAILED),
        (S.RUNNING, S.CANCELING),
        (S.SUSPENDING, S.SUSPENDED),
        (S.SUSPENDING, S.SUCCEEDED),
        (S.SUSPENDING, S.FAILED),
        (S.SUSPENDING, S.CANCELING),
        (S.SUSPENDED, S.RUNNING),
        (S.SUSPENDED, S.CANCELING),
        (S.CANCELING, S.CANCELED),
        (S.CANCELING, S.SUCCEEDED),
        (S.CANCELING, S.FAILED),
        *((w, S.ACCEPTED) for w in WAITING),  # ResetOperation
        # Recovery after a restart mid-run.
        (S.PREPARING, S.SUSPENDED),
        (S.RUNNING, S.SUSPENDED),
        (S.SUSPENDING, S.SUSPENDED),
    }
)

# Which states each command accepts (wire contract §5.3).
ALLOWED: dict[str, frozenset[int]] = {
    "StartOperation": frozenset({S.ACCEPTED}),
    "SuspendOperation": frozenset({S.RUNNING}),
    "ResumeOperation": frozenset({S.SUSPENDED}),
    "CancelOperation": CANCELLABLE,
    "ForceAbandonOperation": frozenset({S.CANCELING}),
    "ResetOperation": WAITING,
    "DeleteOperation": WAITING,
}


def is_legal(from_state: int, to_state: int) -> bool:
    return (from_state, to_state) in TRANSITIONS


def first_illegal_step(states: Iterable[int]) -> tuple[int, int] | None:
    """The first edge of a walk (starting from no operation) that the table does not allow."""
    previous = NONE
    for state in states:
        if not is_legal(previous, state):
            return (previous, state)
        previous = state
    return None
