"""executive.v1.Audit: the log, every run, any past moment, integrity, forks."""

from __future__ import annotations

from collections.abc import AsyncIterator

import grpc
from executive_pb.executive.v1 import audit_pb2 as pb
from executive_pb.executive.v1 import audit_pb2_grpc as pb_grpc
from google.longrunning import operations_pb2
from grpc_status import rpc_status

from executive import audit, integrity, runs, timetravel, views
from executive.application import Executive
from executive.errors import ExecutiveError
from executive.service.actor import actor_of
from executive.service.errors import to_status, translate_errors


class AuditServicer(pb_grpc.AuditServicer):
    def __init__(self, app: Executive) -> None:
        self.app = app

    async def StreamEvents(
        self, request: pb.StreamEventsRequest, context: grpc.aio.ServicerContext
    ) -> AsyncIterator[pb.LoggedEvent]:
        # A streaming method cannot use translate_errors (it wraps coroutines); the refusals
        # all happen before the first event, so they are checked here the same way.
        try:
            after = await audit.check_from_seq(self.app.store, request.from_seq)
        except ExecutiveError as exc:
            await context.abort_with_status(rpc_status.to_status(to_status(exc)))
            return
        keep = audit.StreamFilter(frozenset(request.streams), request.stream_prefix)
        last = after
        async for record in audit.events(
            self.app.store, after_seq=after, keep=keep, follow=request.follow
        ):
            yield audit.logged_event(record)
            last = record.seq
        if request.follow:
            # A followed stream ends only when the executive stops (at once if it began
            # to stop before this call subscribed): tell the client where to go on.
            await context.abort(
                grpc.StatusCode.UNAVAILABLE,
                f"the executive is stopping: reconnect and resume with from_seq {last + 1}",
            )

    @translate_errors
    async def ListRuns(
        self, request: pb.ListRunsRequest, context: grpc.aio.ServicerContext
    ) -> pb.ListRunsResponse:
        return await runs.list_runs(self.app.store, request)

    @translate_errors
    async def GetRunAt(
        self, request: pb.GetRunAtRequest, context: grpc.aio.ServicerContext
    ) -> pb.RunAt:
        return await timetravel.get_run_at(self.app.store, request.name, request.seq)

    @translate_errors
    async def VerifyLog(
        self, request: pb.VerifyLogRequest, context: grpc.aio.ServicerContext
    ) -> pb.VerifyLogResponse:
        return await integrity.verify(self.app.store, request)

    @translate_errors
    async def ForkRun(
        self, request: pb.ForkRunRequest, context: grpc.aio.ServicerContext
    ) -> operations_pb2.Operation:
        op = await self.app.fork(request, actor_of(context))
        return views.operation(op.committed_state(), op.metadata())
