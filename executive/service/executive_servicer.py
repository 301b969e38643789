"""intrinsic_proto.executive.ExecutiveService: decode, call the application, encode."""

from __future__ import annotations

import asyncio

import grpc
from executive_pb.intrinsic.executive import (
    behavior_tree_pb2,
    run_metadata_pb2,
)
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.executive import executive_service_pb2_grpc as pb_grpc
from google.longrunning import operations_pb2
from google.protobuf import empty_pb2

from bt.values import duration_problem
from executive import aggregate, controls, log_context, views
from executive.application import Executive
from executive.errors import InvalidRequestError
from executive.lifecycle import TERMINAL
from executive.operation import Operation
from executive.service.actor import actor_of
from executive.service.errors import translate_errors

DEFAULT_WAIT_S = 3600.0
DEADLINE_MARGIN_S = 0.25  # WaitOperation answers this long before the caller's deadline


def _view(op: Operation) -> operations_pb2.Operation:
    return views.operation(op.committed_state(), op.metadata(), session_id=log_context.session_id())


async def _op(op: Operation) -> operations_pb2.Operation:
    return _view(await op.viewable())


class ExecutiveServicer(pb_grpc.ExecutiveServiceServicer):
    def __init__(self, app: Executive) -> None:
        self.app = app

    @translate_errors
    async def CreateOperation(
        self, request: pb.CreateOperationRequest, context: grpc.aio.ServicerContext
    ) -> operations_pb2.Operation:
        return await _op(await self.app.create_operation(request, actor_of(context)))

    @translate_errors
    async def ListOperations(
        self, request: operations_pb2.ListOperationsRequest, context: grpc.aio.ServicerContext
    ) -> operations_pb2.ListOperationsResponse:
        operations = [_view(op) for op in await self.app.viewable_all()]
        return operations_pb2.ListOperationsResponse(operations=operations)

    @translate_errors
    async def GetOperation(
        self, request: operations_pb2.GetOperationRequest, context: grpc.aio.ServicerContext
    ) -> operations_pb2.Operation:
        return await _op(self.app.get(request.name))

    @translate_errors
    async def GetOperationMetadata(
        self, request: pb.GetOperationMetadataRequest, context: grpc.aio.ServicerContext
    ) -> run_metadata_pb2.RunMetadata:
        op = await self.app.viewable(request.name)
        return views.served_metadata(op.committed_state(), op.metadata(), log_context.session_id())

    @translate_errors
    async def GetOperationView(
        self, request: pb.GetOperationViewRequest, context: grpc.aio.ServicerContext
    ) -> operations_pb2.Operation:
        op = await self.app.viewable(request.name)
        session = log_context.session_id()
        served = views.served_metadata(op.committed_state(), op.metadata(), session)
        metadata: run_metadata_pb2.RunMetadata | None = served
        kind = request.WhichOneof("view_type")
        if kind == "metadata_fieldmask":
            metadata = views.masked(served, request.metadata_fieldmask)
        elif kind == "view" and request.view == pb.GetOperationViewRequest.VIEW_STATE_ONLY:
            metadata = views.state_only(served)
        return views.operation(
            op.committed_state(), metadata, session_id=session, served_metadata=True
        )

    @translate_errors
    async def DeleteOperation(
        self, request: operations_pb2.DeleteOperationRequest, context: grpc.aio.ServicerContext
    ) -> empty_pb2.Empty:
        await self.app.command(
            request.name, "DeleteOperation", request, actor_of(context), aggregate.decide_delete
        )
        return empty_pb2.Empty()

    @translate_errors
    async def StartOperation(
        self, request: pb.StartOperationRequest, context: grpc.aio.ServicerContext
    ) -> operations_pb2.Operation:
        return await _op(await self.app.start_operation(request.name, request, actor_of(context)))

    @translate_errors
    async def CancelOperation(
        self, request: operations_pb2.CancelOperationRequest, context: grpc.aio.ServicerContext
    ) -> empty_pb2.Empty:
        await self.app.command(
            request.name, "CancelOperation", request, actor_of(context), aggregate.decide_cancel
        )
        return empty_pb2.Empty()

    @translate_errors(run_to_end=False)
    async def WaitOperation(
        self, request: operations_pb2.WaitOperationRequest, context: grpc.aio.ServicerContext
    ) -> operations_pb2.Operation:
        op = self.app.get(request.name)
        timeout = DEFAULT_WAIT_S
        if request.HasField("timeout"):
            if problem := duration_problem(request.timeout):
                raise InvalidRequestError(f"timeout: not a valid Duration: {problem}")
            timeout = request.timeout.ToTimedelta().total_seconds()
        remaining = context.time_remaining()
        if remaining is not None:
            timeout = min(timeout, max(remaining - DEADLINE_MARGIN_S, 0.0))
        await op.wait(lambda s: s.state in TERMINAL or s.deleted, timeout)
        await asyncio.sleep(0)
        return await _op(op)

    @translate_errors
    async def SuspendOperation(
        self, request: pb.SuspendOperationRequest, context: grpc.aio.ServicerContext
    ) -> empty_pb2.Empty:
        await self.app.command(
            request.name, "SuspendOperation", request, actor_of(context), aggregate.decide_suspend
        )
        return empty_pb2.Empty()

    @translate_errors
    async def ResumeOperation(
        self, request: pb.ResumeOperationRequest, context: grpc.aio.ServicerContext
    ) -> operations_pb2.Operation:
        op = await self.app.command(
            request.name,
            "ResumeOperation",
            request,
            actor_of(context),
            lambda s, now: aggregate.decide_resume(s, request, now),
        )
        return await _op(op)

    @translate_errors
    async def ResetOperation(
        self, request: pb.ResetOperationRequest, context: grpc.aio.ServicerContext
    ) -> empty_pb2.Empty:
        await self.app.command(
            request.name,
            "ResetOperation",
            request,
            actor_of(context),
            lambda s, now: aggregate.decide_reset(s, request.keep_blackboard, now),
        )
        return empty_pb2.Empty()

    async def _control(
        self,
        name: str,
        command: str,
        request: object,
        context: grpc.aio.ServicerContext,
        decide: object,
    ) -> Operation:
        return await self.app.command(name, command, request, actor_of(context), decide)  # type: ignore[arg-type]

    @translate_errors
    async def ForceAbandonOperation(
        self, request: pb.ForceAbandonOperationRequest, context: grpc.aio.ServicerContext
    ) -> empty_pb2.Empty:
        await self._control(
            request.name, "ForceAbandonOperation", request, context, controls.decide_force_abandon
        )
        return empty_pb2.Empty()

    @translate_errors
    async def CreateBreakpoint(
        self, request: pb.CreateBreakpointRequest, context: grpc.aio.ServicerContext
    ) -> behavior_tree_pb2.BehaviorTree.Breakpoint:
        await self._control(
            request.name,
            "CreateBreakpoint",
            request,
            context,
            controls.decide_create_breakpoint(request.breakpoint),
        )
        return request.breakpoint

    @translate_errors
    async def DeleteBreakpoint(
        self, request: pb.DeleteBreakpointRequest, context: grpc.aio.ServicerContext
    ) -> empty_pb2.Empty:
        bp = request.breakpoint
        await self._control(
            request.name,
            "DeleteBreakpoint",
            request,
            context,
            controls.decide_delete_breakpoint(bp.tree_id, bp.node_id),
        )
        return empty_pb2.Empty()

    @translate_errors
    async def DeleteAllBreakpoints(
        self, request: pb.DeleteAllBreakpointsRequest, context: grpc.aio.ServicerContext
    ) -> empty_pb2.Empty:
        await self._control(
            request.name,
            "DeleteAllBreakpoints",
            request,
            context,
            controls.decide_delete_all_breakpoints,
        )
        return empty_pb2.Empty()

    @translate_errors
    async def ListBreakpoints(
        self, request: pb.ListBreakpointsRequest, context: grpc.aio.ServicerContext
    ) -> pb.ListBreakpointsResponse:
        op = await self.app.loaded(request.name)
        return pb.ListBreakpointsResponse(breakpoints=controls.breakpoints(op.state))

    @translate_errors
    async def SetNodeExecutionSettings(
        self, request: pb.SetNodeExecutionSettingsRequest, context: grpc.aio.ServicerContext
    ) -> pb.SetNodeExecutionSettingsResponse:
        await self._control(
            request.name,
            "SetNodeExecutionSettings",
            request,
            context,
            controls.decide_execution_settings(
                request.tree_id, request.node_id, request.execution_settings
            ),
        )
        return pb.SetNodeExecutionSettingsResponse()
