"""Log context (wire contract §5.24): the ids that tie what the service returns to its logs.

Every RunMetadata the service returns carries `log_context` with the executive's session id (a
random non-zero number drawn when the application starts serving, so new after each restart;
one per process, as one executive serves per process) and, once
the operation has been started, `executive_plan_id`, the id of its current run (drawn by
StartOperation and kept in its `OperationStarted` event, so a restart keeps it; Reset and Delete
end it). Our own ExtendedStatus of a run carry the same ids in `related_to.log_context`; statuses
that already carry a context (from a skill, or uploaded in a tree) keep theirs. None of this is
written into the log's metadata (at-rest summaries), as upstream's logged states omit it too.
"""

from __future__ import annotations

import secrets
from typing import TYPE_CHECKING

from executive_pb.intrinsic.executive import run_metadata_pb2
from executive_pb.intrinsic.logging import context_pb2
from executive_pb.intrinsic.status import extended_status_pb2

if TYPE_CHECKING:
    from executive.aggregate import OperationState

Context = context_pb2.Context
ExtendedStatus = extended_status_pb2.ExtendedStatus
OUR_COMPONENT = "executive"  # our components are "executive" and "executive.<part>"


def new_id() -> int:
    """A random non-zero id that fits int64 as well as uint64 (safe for every client)."""
    return secrets.randbelow(2**63 - 1) + 1


_session = [new_id()]


def begin_session() -> int:
    """Draw the session id anew; the application does it when it starts serving."""
    _session[0] = new_id()
    return _session[0]


def session_id() -> int:
    """The id of this server process's session (one executive serves per process)."""
    return _session[0]


def context_of(s: OperationState, session_id: int) -> Context:
    ctx = Context(executive_session_id=session_id)
    if s.plan_id:
        ctx.executive_plan_id = s.plan_id
    return ctx


def with_context(
    metadata: run_metadata_pb2.RunMetadata, ctx: Context
) -> run_metadata_pb2.RunMetadata:
    """A copy of `metadata` (the cached view is never changed) with `log_context` and the
    context on our diagnostics."""
    out = run_metadata_pb2.RunMetadata()
    out.CopyFrom(metadata)
    out.log_context.CopyFrom(ctx)
    if out.HasField("diagnostics"):
        mark_ours(out.diagnostics, ctx)
    return out


def context_bytes(ctx: Context) -> bytes:
    """`RunMetadata{log_context: ctx}` serialised: appended to a serialised RunMetadata that
    has no log context, it parses as that metadata with `ctx` (protobuf merges concatenations),
    which spares copying a large tree for every GetOperation."""
    return run_metadata_pb2.RunMetadata(log_context=ctx).SerializeToString()


def mark_ours(status: ExtendedStatus, ctx: Context) -> None:
    """Give `ctx` to every status of ours in the tree under `status` that has none."""
    stack = [status]
    while stack:
        current = stack.pop()
        component = current.status_code.component
        ours = component == OUR_COMPONENT or component.startswith(OUR_COMPONENT + ".")
        if ours and not current.related_to.HasField("log_context"):
            current.related_to.log_context.CopyFrom(ctx)
        stack.extend(current.context)
