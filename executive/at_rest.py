"""Summaries of finished operations, so that start-up need not fold their streams.

A summary is valid while its operation's stream is still at the summary's version; start-up
takes such an operation at rest and folds it from its stream only when it is first needed.
Summaries are a derived cache, recorded best effort: one that is missing or old costs only
time.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import run_metadata_pb2

from eventstore import ANY_VERSION, Recorder
from executive import codec
from executive.aggregate import OperationState
from executive.streams import AT_REST_STREAM
from executive.views import run_metadata

log = logging.getLogger("executive.at_rest")

SUMMARIES_PER_APPEND = 1000


def at_rest_summary(
    s: OperationState, metadata: run_metadata_pb2.RunMetadata | None = None
) -> ev.OperationAtRest:
    """The summary of a folded, finished operation that start-up may take instead of folding
    its stream, as long as the stream is still at its version; `metadata` is the view of this
    state if the caller has it (else it is rendered)."""
    summary = ev.OperationAtRest(
        name=s.name,
        version=s.version,
        metadata=run_metadata(s) if metadata is None else metadata,
        error_code=s.error_code,
        has_result=s.result is not None,
        plan_id=s.plan_id,
    )
    if s.error is not None:
        summary.error.CopyFrom(s.error)
    if s.result is not None:
        summary.result.CopyFrom(s.result)
    return summary


def from_summary(summary: ev.OperationAtRest) -> OperationState:
    """What an operation is listed by, from its summary (no tree, no run)."""
    return OperationState(
        name=summary.name,
        version=summary.version,
        state=summary.metadata.operation_state,
        error=summary.error if summary.HasField("error") else None,
        error_code=summary.error_code,
        result=summary.result if summary.has_result else None,
        plan_id=summary.plan_id,
    )


async def record_at_rest(store: Recorder, summaries: Sequence[ev.OperationAtRest]) -> None:
    """Best effort, after the operations' commits: a start-up that finds no summary (or an
    older one) takes the operation from its lifecycle and folds it when it is first shown,
    which is only slower."""
    try:
        for start in range(0, len(summaries), SUMMARIES_PER_APPEND):
            batch = codec.encode_all(summaries[start : start + SUMMARIES_PER_APPEND])
            await store.append(AT_REST_STREAM, batch, ANY_VERSION)
    except Exception:
        names = ", ".join(s.name for s in summaries[:3]) + (", ..." if len(summaries) > 3 else "")
        log.exception("could not record %s at rest; start-up will fold them", names)
