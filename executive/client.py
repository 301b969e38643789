"""A small synchronous client for the executive's gRPC API (used by the CLI and the tests)."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import grpc
from executive_pb.intrinsic.executive import (
    behavior_tree_pb2,
    run_metadata_pb2,
)
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.executive import executive_service_pb2_grpc as pb_grpc
from google.longrunning import operations_pb2
from google.protobuf import json_format, text_format

S = run_metadata_pb2.RunMetadata.State
STOPPED = frozenset({S.SUSPENDED, S.SUCCEEDED, S.FAILED, S.CANCELED})


def read_tree(path: str | Path) -> behavior_tree_pb2.BehaviorTree:
    """A BehaviorTree from a .textproto/.pbtxt or .json file."""
    from executive import any_types  # noqa: F401  (skill parameters are Anys, found by type name)

    text = Path(path).read_text()
    tree = behavior_tree_pb2.BehaviorTree()
    if str(path).endswith(".json") or text.lstrip().startswith("{"):
        json_format.Parse(text, tree)
    else:
        text_format.Parse(text, tree)
    return tree


def metadata_of(op: operations_pb2.Operation) -> run_metadata_pb2.RunMetadata:
    md = run_metadata_pb2.RunMetadata()
    if op.HasField("metadata"):
        op.metadata.Unpack(md)
    return md


def state_of(op: operations_pb2.Operation) -> int:
    return metadata_of(op).operation_state


class ExecutiveClient:
    def __init__(self, address: str) -> None:
        self.address = address
        self.channel = grpc.insecure_channel(address)
        self.stub = pb_grpc.ExecutiveServiceStub(self.channel)

    def close(self) -> None:
        self.channel.close()

    def __enter__(self) -> ExecutiveClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def create(
        self,
        tree: behavior_tree_pb2.BehaviorTree,
        metadata: tuple[tuple[str, str], ...] = (),
    ) -> operations_pb2.Operation:
        """`metadata` goes with the call and is recorded with the command (who asked, why)."""
        return self.stub.CreateOperation(
            pb.CreateOperationRequest(behavior_tree=tree), metadata=metadata or None
        )

    def start(self, name: str, **options: object) -> operations_pb2.Operation:
        return self.stub.StartOperation(pb.StartOperationRequest(name=name, **options))

    def get(self, name: str) -> operations_pb2.Operation:
        return self.stub.GetOperation(operations_pb2.GetOperationRequest(name=name))

    def list(self) -> list[operations_pb2.Operation]:
        return list(self.stub.ListOperations(operations_pb2.ListOperationsRequest()).operations)

    def suspend(self, name: str) -> None:
        self.stub.SuspendOperation(pb.SuspendOperationRequest(name=name))

    def resume(self, name: str, mode: int | None = None) -> operations_pb2.Operation:
        request = pb.ResumeOperationRequest(name=name)
        if mode is not None:
            request.mode = mode  # type: ignore[assignment]
        return self.stub.ResumeOperation(request)

    def cancel(self, name: str) -> None:
        self.stub.CancelOperation(operations_pb2.CancelOperationRequest(name=name))

    def reset(self, name: str, keep_blackboard: bool = False) -> None:
        self.stub.ResetOperation(
            pb.ResetOperationRequest(name=name, keep_blackboard=keep_blackboard)
        )

    def force_abandon(self, name: str) -> None:
        self.stub.ForceAbandonOperation(pb.ForceAbandonOperationRequest(name=name))

    def breakpoints(self, name: str) -> list[behavior_tree_pb2.BehaviorTree.Breakpoint]:
        return list(self.stub.ListBreakpoints(pb.ListBreakpointsRequest(name=name)).breakpoints)

    def add_breakpoint(self, name: str, tree_id: str, node_id: int, kind: int) -> None:
        bp = behavior_tree_pb2.BehaviorTree.Breakpoint(tree_id=tree_id, node_id=node_id, type=kind)
        self.stub.CreateBreakpoint(pb.CreateBreakpointRequest(name=name, breakpoint=bp))

    def remove_breakpoint(self, name: str, tree_id: str, node_id: int) -> None:
        bp = behavior_tree_pb2.BehaviorTree.Breakpoint(tree_id=tree_id, node_id=node_id)
        self.stub.DeleteBreakpoint(pb.DeleteBreakpointRequest(name=name, breakpoint=bp))

    def remove_all_breakpoints(self, name: str) -> None:
        self.stub.DeleteAllBreakpoints(pb.DeleteAllBreakpointsRequest(name=name))

    def set_execution_settings(
        self,
        name: str,
        tree_id: str,
        node_id: int,
        settings: behavior_tree_pb2.BehaviorTree.Node.ExecutionSettings,
    ) -> None:
        self.stub.SetNodeExecutionSettings(
            pb.SetNodeExecutionSettingsRequest(
                name=name, tree_id=tree_id, node_id=node_id, execution_settings=settings
            )
        )

    def delete(self, name: str) -> None:
        self.stub.DeleteOperation(operations_pb2.DeleteOperationRequest(name=name))

    def wait_for(
        self,
        name: str,
        predicate: Callable[[operations_pb2.Operation], bool],
        *,
        timeout: float = 60.0,
        poll: float = 0.05,
        on_poll: Callable[[operations_pb2.Operation], None] | None = None,
    ) -> operations_pb2.Operation:
        """Poll GetOperation until `predicate` holds (or raise TimeoutError)."""
        deadline = time.monotonic() + timeout
        while True:
            op = self.get(name)
            if on_poll is not None:
                on_poll(op)
            if predicate(op):
                return op
            if time.monotonic() > deadline:
                raise TimeoutError(
                    f"operation {name} is still {S.Name(state_of(op))} after {timeout} s"
                )
            time.sleep(poll)

    def wait_stopped(self, name: str, **kwargs: object) -> operations_pb2.Operation:
        return self.wait_for(name, lambda op: state_of(op) in STOPPED, **kwargs)  # type: ignore[arg-type]
