"""Build the gRPC server: the executive's services, health and reflection."""

from __future__ import annotations

import asyncio

import grpc
from executive_pb.executive.v1 import (
    audit_pb2,
    audit_pb2_grpc,
    skill_catalog_pb2,
    skill_catalog_pb2_grpc,
)
from executive_pb.intrinsic.executive import (
    blackboard_service_pb2,
    blackboard_service_pb2_grpc,
    executive_service_pb2,
    executive_service_pb2_grpc,
)
from grpc_health.v1 import health, health_pb2, health_pb2_grpc
from grpc_reflection.v1alpha import reflection

from executive.application import Executive
from executive.service.audit_servicer import AuditServicer
from executive.service.blackboard_servicer import BlackboardServicer
from executive.service.catalog_servicer import SkillCatalogServicer
from executive.service.decoding import ParseRequests
from executive.service.executive_servicer import ExecutiveServicer
from executive.service.health import HealthServicer

SERVICE_NAMES = (
    executive_service_pb2.DESCRIPTOR.services_by_name["ExecutiveService"].full_name,
    blackboard_service_pb2.DESCRIPTOR.services_by_name["ExecutiveBlackboard"].full_name,
    skill_catalog_pb2.DESCRIPTOR.services_by_name["SkillCatalog"].full_name,
    audit_pb2.DESCRIPTOR.services_by_name["Audit"].full_name,
)

MAX_MESSAGE_BYTES = 16 * 1024 * 1024


# Health reports in flight (kept referenced until they are done).
_background: set[asyncio.Future[None]] = set()


async def build_server(
    app: Executive, address: str
) -> tuple[grpc.aio.Server, int, health.aio.HealthServicer]:
    """A ready (not yet started) server bound to `address`; returns it, its port and its
    health service (which a stopping executive turns NOT_SERVING)."""
    server = grpc.aio.server(
        interceptors=[ParseRequests()],
        options=[
            ("grpc.max_receive_message_length", MAX_MESSAGE_BYTES),
            ("grpc.max_send_message_length", MAX_MESSAGE_BYTES),
        ],
    )
    executive_service_pb2_grpc.add_ExecutiveServiceServicer_to_server(
        ExecutiveServicer(app), server
    )
    blackboard_service_pb2_grpc.add_ExecutiveBlackboardServicer_to_server(
        BlackboardServicer(app), server
    )
    skill_catalog_pb2_grpc.add_SkillCatalogServicer_to_server(
        SkillCatalogServicer(app.skills, app), server
    )
    audit_pb2_grpc.add_AuditServicer_to_server(AuditServicer(app), server)
    names = list(SERVICE_NAMES)
    if app.world is not None:
        from executive_pb.executive.v1 import sim_pb2, sim_pb2_grpc

        from executive.service.world_servicer import WorldServicer

        sim_pb2_grpc.add_WorldServicer_to_server(WorldServicer(app.world), server)
        names.append(sim_pb2.DESCRIPTOR.services_by_name["World"].full_name)
    health_servicer = HealthServicer()
    health_pb2_grpc.add_HealthServicer_to_server(health_servicer, server)

    async def report(status: health_pb2.HealthCheckResponse.ServingStatus) -> None:
        for name in (*names, ""):
            await health_servicer.set(name, status)

    def store_changed(up: bool) -> None:
        # While the log cannot be written the executive cannot do what it is for.
        Status = health_pb2.HealthCheckResponse
        status = Status.SERVING if up else Status.NOT_SERVING
        _background.add(task := asyncio.ensure_future(report(status)))
        task.add_done_callback(_background.discard)

    await report(health_pb2.HealthCheckResponse.SERVING)
    app.health.on_change(store_changed)
    reflection.enable_server_reflection(
        (*names, health.SERVICE_NAME, reflection.SERVICE_NAME), server
    )
    port = server.add_insecure_port(address)
    if port == 0:
        raise OSError(f"cannot listen on {address}")
    return server, port, health_servicer
