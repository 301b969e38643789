"""gRPC health with `List` too (grpcio-health-checking's servicer predates it and answers
UNIMPLEMENTED, logging an error per call)."""

from __future__ import annotations

import grpc
from grpc_health.v1 import health, health_pb2

ServingStatus = health_pb2.HealthCheckResponse.ServingStatus


class HealthServicer(health.aio.HealthServicer):
    def __init__(self) -> None:
        super().__init__()
        self._services = {""}

    async def set(self, service: str, status: ServingStatus) -> None:
        self._services.add(service)
        await super().set(service, status)

    async def Check(
        self, request: health_pb2.HealthCheckRequest, context: grpc.aio.ServicerContext
    ) -> health_pb2.HealthCheckResponse:
        if request.service not in self._services:  # the library's NOT_FOUND says nothing
            await context.abort(
                grpc.StatusCode.NOT_FOUND,
                f"no service {request.service!r} here; the services: {sorted(self._services)}",
            )
        return await super().Check(request, context)

    async def List(
        self, request: health_pb2.HealthListRequest, context: grpc.aio.ServicerContext
    ) -> health_pb2.HealthListResponse:
        statuses = {
            name: await self.Check(health_pb2.HealthCheckRequest(service=name), context)
            for name in sorted(self._services)
        }
        return health_pb2.HealthListResponse(statuses=statuses)
