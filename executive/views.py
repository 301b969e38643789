"""What clients see of an operation: RunMetadata and google.longrunning.Operation, from state."""

from __future__ import annotations

from executive_pb.intrinsic.executive import (
    behavior_tree_pb2,
    executive_execution_mode_pb2,
    run_metadata_pb2,
    run_response_pb2,
)
from executive_pb.intrinsic.status import extended_status_pb2
from google.longrunning import operations_pb2
from google.protobuf import field_mask_pb2
from google.rpc import code_pb2, status_pb2

from bt.render import render_tree
from executive import log_context
from executive.aggregate import OperationState
from executive.error_reports import error_reports
from executive.errors import COMPONENT, InvalidRequestError
from executive.lifecycle import TERMINAL

S = run_metadata_pb2.RunMetadata.State
RunMetadata = run_metadata_pb2.RunMetadata
BehaviorTree = behavior_tree_pb2.BehaviorTree

# RunMetadata.State → BehaviorTree.State (wire contract §5.2).
TREE_STATE = {
    S.ACCEPTED: BehaviorTree.ACCEPTED,
    S.PREPARING: BehaviorTree.RUNNING,
    S.RUNNING: BehaviorTree.RUNNING,
    S.SUSPENDING: BehaviorTree.SUSPENDING,
    S.SUSPENDED: BehaviorTree.SUSPENDED,
    S.CANCELING: BehaviorTree.CANCELING,
    S.SUCCEEDED: BehaviorTree.SUCCEEDED,
    S.FAILED: BehaviorTree.FAILED,
    S.CANCELED: BehaviorTree.CANCELED,
}


def run_metadata(s: OperationState) -> RunMetadata:
    """The full RunMetadata of an operation (a pure function of its state)."""
    tree_state = TREE_STATE[s.state]
    md = RunMetadata(operation_state=s.state, behavior_tree_state=tree_state)
    bound = s.started.resources if s.started is not None else None
    md.behavior_tree.CopyFrom(
        render_tree(s.tree, s.run, process_tree_state=tree_state, bound=bound)
    )
    if s.started is not None:
        md.execution_mode = s.execution_mode
        md.simulation_mode = s.started.simulation_mode
        md.tracing_info.CopyFrom(s.started.tracing_info)
        md.scene_id = s.started.scene_id
        if s.started.HasField("start_tree_id"):
            md.start_tree_id = s.started.start_tree_id
            md.start_node_id = s.started.start_node_id
    else:
        md.execution_mode = executive_execution_mode_pb2.EXECUTION_MODE_UNSPECIFIED
    if s.start_time is not None:
        md.start_time.CopyFrom(s.start_time)
    if s.execution_time is not None:
        md.execution_time.CopyFrom(s.execution_time)
    if s.diagnostics is not None:
        md.diagnostics.CopyFrom(s.diagnostics)
    if s.suspension is not None:
        _add_notice(md, s.suspension)
    return md


def _add_notice(md: RunMetadata, notice: extended_status_pb2.ExtendedStatus) -> None:
    """Creation warnings stay in diagnostics; a notice (why it is suspended) joins them."""
    if md.HasField("diagnostics"):
        md.diagnostics.context.append(notice)
    else:
        md.diagnostics.CopyFrom(notice)


def operation(
    s: OperationState,
    metadata: RunMetadata | None,
    *,
    session_id: int = 0,
    served_metadata: bool = False,
) -> operations_pb2.Operation:
    """The long-running Operation; `metadata` None leaves `Operation.metadata` unset.

    With `session_id` (what the service returns) our statuses in the error carry the log
    context (§5.24), and so does the metadata unless it is `served_metadata` already (from
    :func:`served_metadata`, perhaps masked). The logged views leave it out.
    """
    ctx = log_context.context_of(s, session_id) if session_id else None
    op = operations_pb2.Operation(name=s.name, done=s.state in TERMINAL)
    if metadata is not None:
        if ctx is not None and not served_metadata and metadata.HasField("diagnostics"):
            metadata = log_context.with_context(metadata, ctx)
        op.metadata.Pack(metadata)
        if ctx is not None and not served_metadata and not metadata.HasField("log_context"):
            op.metadata.value += log_context.context_bytes(ctx)
    if s.state == S.SUCCEEDED:
        response = run_response_pb2.RunResponse()
        if s.result is not None:
            response.result.CopyFrom(s.result)
        op.response.Pack(response)
    elif s.state == S.FAILED:
        op.error.CopyFrom(failure_status(s, ctx))
    elif s.state == S.CANCELED:
        op.error.CopyFrom(
            status_pb2.Status(code=code_pb2.CANCELLED, message=f"operation {s.name} was canceled")
        )
    return op


def failure_status(s: OperationState, ctx: log_context.Context | None = None) -> status_pb2.Status:
    """A FAILED operation's `error`: the ExtendedStatus, then one ErrorReports (§5.22)."""
    error = s.error
    title = error.title if error is not None and error.title else f"operation {s.name} failed"
    status = status_pb2.Status(code=s.error_code or code_pb2.UNKNOWN, message=title)
    if error is None:  # every failure is given a status; this keeps the details' shape anyway
        error = extended_status_pb2.ExtendedStatus(
            title=title, severity=extended_status_pb2.ExtendedStatus.ERROR
        )
        error.status_code.component = COMPONENT
    elif ctx is not None:
        error = _copied(error)
    if ctx is not None:
        log_context.mark_ours(error, ctx)
    status.details.add().Pack(error)
    status.details.add().Pack(error_reports(error, status.code))
    return status


def _copied(status: extended_status_pb2.ExtendedStatus) -> extended_status_pb2.ExtendedStatus:
    out = extended_status_pb2.ExtendedStatus()
    out.CopyFrom(status)
    return out


def served_metadata(s: OperationState, metadata: RunMetadata, session_id: int) -> RunMetadata:
    """GetOperationMetadata's answer: `metadata` with the log context (§5.24)."""
    return log_context.with_context(metadata, log_context.context_of(s, session_id))


def state_only(metadata: RunMetadata) -> RunMetadata:
    """VIEW_STATE_ONLY: the metadata without the runnable."""
    out = RunMetadata()
    out.CopyFrom(metadata)
    out.ClearField("behavior_tree")
    return out


def masked(metadata: RunMetadata, mask: field_mask_pb2.FieldMask) -> RunMetadata | None:
    """The metadata with only the masked fields; None for an empty mask (no metadata at all)."""
    if not mask.paths:
        return None
    if not mask.IsValidForDescriptor(RunMetadata.DESCRIPTOR):
        bad = [
            p
            for p in mask.paths
            if not field_mask_pb2.FieldMask(paths=[p]).IsValidForDescriptor(RunMetadata.DESCRIPTOR)
        ]
        raise InvalidRequestError(
            f"metadata_fieldmask: invalid path(s) for RunMetadata: {', '.join(bad)}"
        )
    out = RunMetadata()
    mask.MergeMessage(metadata, out)
    return out
