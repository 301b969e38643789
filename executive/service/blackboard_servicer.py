"""intrinsic_proto.executive.ExecutiveBlackboard: values and snapshots of an operation."""

from __future__ import annotations

import grpc
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import blackboard_service_pb2 as pb
from executive_pb.intrinsic.executive import blackboard_service_pb2_grpc as pb_grpc
from google.protobuf import any_pb2, empty_pb2

from executive import blackboard
from executive.application import Executive
from executive.errors import InvalidRequestError
from executive.service.actor import actor_of
from executive.service.errors import translate_errors
from executive.snapshots import restored_diagnostics

View = pb.ListBlackboardValuesRequest.View


def _value(operation: str, scope: str, key: str, value: any_pb2.Any) -> pb.BlackboardValue:
    return pb.BlackboardValue(key=key, scope=scope, value=value, operation_name=operation)


class BlackboardServicer(pb_grpc.ExecutiveBlackboardServicer):
    def __init__(self, app: Executive) -> None:
        self.app = app

    @translate_errors
    async def GetBlackboardValue(
        self, request: pb.GetBlackboardValueRequest, context: grpc.aio.ServicerContext
    ) -> pb.BlackboardValue:
        op = await self.app.loaded(request.operation_name)
        scope = blackboard.scope_of(request.scope)
        value = blackboard.lookup(op.name, op.committed_blackboard(), request.key, scope)
        return _value(op.name, scope, request.key, value)

    @translate_errors
    async def ListBlackboardValues(
        self, request: pb.ListBlackboardValuesRequest, context: grpc.aio.ServicerContext
    ) -> pb.ListBlackboardValuesResponse:
        op = await self.app.loaded(request.operation_name)
        out = pb.ListBlackboardValuesResponse()
        for scope, values in sorted(op.committed_blackboard().items()):
            if request.HasField("scope") and scope != blackboard.scope_of(request.scope):
                continue
            for key, value in sorted(values.items()):
                shown = value if request.view == View.FULL else any_pb2.Any(type_url=value.type_url)
                out.values.append(_value(op.name, scope, key, shown))
        return out

    @translate_errors
    async def UpdateBlackboardValue(
        self, request: pb.UpdateBlackboardValueRequest, context: grpc.aio.ServicerContext
    ) -> pb.BlackboardValue:
        value = request.value
        scope = blackboard.scope_of(value.scope)
        op = await self.app.command(
            value.operation_name,
            "UpdateBlackboardValue",
            request,
            actor_of(context),
            blackboard.decide_update(value.key, scope, value.value),
        )
        return _value(
            op.name,
            scope,
            value.key,
            blackboard.lookup(op.name, op.committed_blackboard(), value.key, scope),
        )

    @translate_errors
    async def DeleteBlackboardValue(
        self, request: pb.DeleteBlackboardValueRequest, context: grpc.aio.ServicerContext
    ) -> empty_pb2.Empty:
        await self.app.command(
            request.operation_name,
            "DeleteBlackboardValue",
            request,
            actor_of(context),
            blackboard.decide_delete(request.key, request.scope),
        )
        return empty_pb2.Empty()

    @translate_errors
    async def CreateBlackboardSnapshot(
        self, request: pb.CreateBlackboardSnapshotRequest, context: grpc.aio.ServicerContext
    ) -> pb.CreateBlackboardSnapshotResponse:
        op = await self.app.loaded(request.operation_name)
        values = [
            ev.BlackboardValueSet(scope=scope, key=key, value=value)
            for scope, scoped in sorted(op.committed_blackboard().items())
            for key, value in sorted(scoped.items())
        ]
        record = actor_of(context).record("CreateBlackboardSnapshot", request)
        record.operation_name = op.name
        snapshot = await self.app.snapshots.create(
            op.name, request.display_name, request.snapshot_source, values, record
        )
        return pb.CreateBlackboardSnapshotResponse(snapshot=snapshot)

    @translate_errors
    async def LoadBlackboardSnapshot(
        self, request: pb.LoadBlackboardSnapshotRequest, context: grpc.aio.ServicerContext
    ) -> pb.LoadBlackboardSnapshotResponse:
        if not request.handle:
            raise InvalidRequestError("handle must not be empty")
        snapshot = self.app.snapshots.get(request.handle)
        await self.app.command(
            request.operation_name,
            "LoadBlackboardSnapshot",
            request,
            actor_of(context),
            blackboard.decide_merge(list(snapshot.values)),
        )
        diagnostics = restored_diagnostics(len(snapshot.values), request.handle)
        return pb.LoadBlackboardSnapshotResponse(diagnostics=diagnostics)

    @translate_errors
    async def ListBlackboardSnapshots(
        self, request: pb.ListBlackboardSnapshotsRequest, context: grpc.aio.ServicerContext
    ) -> pb.ListBlackboardSnapshotsResponse:
        snapshots, token = self.app.snapshots.page(request.page_size, request.page_token)
        return pb.ListBlackboardSnapshotsResponse(snapshots=snapshots, next_page_token=token)

    @translate_errors
    async def DeleteBlackboardSnapshot(
        self, request: pb.DeleteBlackboardSnapshotRequest, context: grpc.aio.ServicerContext
    ) -> empty_pb2.Empty:
        record = actor_of(context).record("DeleteBlackboardSnapshot", request)
        await self.app.snapshots.delete(request.handle, record)
        return empty_pb2.Empty()
