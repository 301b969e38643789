"""An operation as a person looks at it: its state, why it stopped, its tree (`ops get`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from rich.console import Group
from rich.text import Text

if TYPE_CHECKING:
    from google.longrunning import operations_pb2

__all__ = ["SIM_MODES", "summary", "why_stopped"]

# SimulationMode's names by number, written out: PREVIEW has a deprecated alias (DRAFT) that
# the enum's Name() may return instead.
SIM_MODES = {1: "REALITY", 2: "PREVIEW", 3: "FAST_PREVIEW"}


def why_stopped(op: operations_pb2.Operation) -> str:
    """What ended or suspended the operation, in a line ("" while it runs or when it succeeded):
    the failing node's status for a failed run, the notice for a suspended one."""
    from executive_pb.intrinsic.executive import run_metadata_pb2
    from executive_pb.intrinsic.status import extended_status_pb2

    from executive.cli._common import stop_line
    from executive.client import metadata_of

    state = run_metadata_pb2.RunMetadata.State
    md = metadata_of(op)
    if md.operation_state == state.FAILED:
        why = op.error.message
        for detail in op.error.details:
            status = extended_status_pb2.ExtendedStatus()
            if detail.Unpack(status):
                node = status.related_to.behavior_tree_node
                why = f"{status.title} (tree {node.tree_id}, node {node.node_id})"
        return why
    if md.operation_state == state.SUSPENDED:
        return stop_line(op).partition(": SUSPENDED")[2].strip()
    if md.operation_state == state.CANCELED:
        return "canceled" + (f": {op.error.message}" if op.error.message else "")
    return ""


def summary(op: operations_pb2.Operation) -> Group:
    """State first, then why it stopped, when it ran, and the tree with each node's state."""
    from executive_pb.intrinsic.executive import executive_execution_mode_pb2 as modes
    from executive_pb.intrinsic.executive import run_metadata_pb2

    from executive.cli.tree_view import state_text, tree_of
    from executive.client import metadata_of

    md = metadata_of(op)
    state = run_metadata_pb2.RunMetadata.State.Name(md.operation_state)
    lines: list[Text] = [Text.assemble((op.name, "bold"), ": ", state_text(state))]
    why = why_stopped(op)
    if why:
        lines.append(Text(f"why: {why}"))
    facts = [modes.ExecutionMode.Name(md.execution_mode).removeprefix("EXECUTION_MODE_")]
    if md.simulation_mode:
        facts.append(f"sim {SIM_MODES.get(md.simulation_mode, str(md.simulation_mode))}")
    if md.scene_id:
        facts.append(f"scene {md.scene_id}")
    if md.HasField("start_time"):
        when = md.start_time.ToDatetime().replace(tzinfo=None).astimezone()
        facts.append(f"started {when:%Y-%m-%d %H:%M:%S}")
    if md.HasField("execution_time"):
        facts.append(f"ran {md.execution_time.ToTimedelta().total_seconds():.3f} s")
    lines.append(Text(", ".join(facts)))
    tree_name = md.behavior_tree.name or md.behavior_tree.tree_id
    return Group(*lines, tree_of(md.behavior_tree, Text(f"tree {tree_name}".rstrip())))
