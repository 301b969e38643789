"""`executive skill-server`: one `Skill` served over Intrinsic's skill protocol (wire contract
§8), with gRPC health and reflection, so that any executive speaking it (ours, Intrinsic's) can
call it out of process."""

from __future__ import annotations

import asyncio
import contextlib
import signal
from dataclasses import dataclass

import grpc
from executive_pb.intrinsic.skills import skill_service_pb2, skill_service_pb2_grpc
from grpc_health.v1 import health, health_pb2, health_pb2_grpc
from grpc_reflection.v1alpha import reflection

from executive.skill_server.operations import OperationTable
from executive.skill_server.servicer import SkillService
from skills import Skill
from skills.plugins import PluginError, reference_skills

__all__ = [
    "RunningSkillServer",
    "SkillService",
    "serve_skill",
    "served_skill",
    "start_skill_server",
]

SERVICE_NAMES = tuple(
    skill_service_pb2.DESCRIPTOR.services_by_name[name].full_name
    for name in ("Executor", "SkillInformation")
)


@dataclass
class RunningSkillServer:
    server: grpc.aio.Server
    service: SkillService
    address: str

    async def stop(self, grace: float = 1.0) -> None:
        await self.server.stop(grace)


async def start_skill_server(
    skill: Skill, listen: str, table: OperationTable | None = None
) -> RunningSkillServer:
    server = grpc.aio.server()
    service = SkillService(skill, table)
    skill_service_pb2_grpc.add_ExecutorServicer_to_server(service, server)
    skill_service_pb2_grpc.add_SkillInformationServicer_to_server(service, server)
    health_servicer = health.aio.HealthServicer()
    health_pb2_grpc.add_HealthServicer_to_server(health_servicer, server)
    for name in (*SERVICE_NAMES, ""):
        await health_servicer.set(name, health_pb2.HealthCheckResponse.SERVING)
    reflection.enable_server_reflection(
        (*SERVICE_NAMES, health.SERVICE_NAME, reflection.SERVICE_NAME), server
    )
    port = server.add_insecure_port(listen)
    if port == 0:
        raise OSError(f"cannot listen on {listen}")
    await server.start()
    host = listen.rsplit(":", 1)[0]
    return RunningSkillServer(server, service, f"{host}:{port}")


def served_skill(reference: str) -> Skill:
    """The one skill `module:attribute` names (a server serves one skill, as upstream's)."""
    skills = reference_skills(reference)
    if len(skills) != 1:
        ids = ", ".join(skill.id for skill in skills) or "none"
        raise PluginError(
            f"skill plug-in {reference!r}: a skill server serves one skill, got {ids}"
        )
    return skills[0]


async def serve_skill(reference: str, listen: str) -> None:
    """Serve until SIGINT or SIGTERM."""
    running = await start_skill_server(served_skill(reference), listen)
    print(f"skill server serving {running.service.skill.id} on {running.address}", flush=True)
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        with contextlib.suppress(NotImplementedError):
            loop.add_signal_handler(sig, stop.set)
    await stop.wait()
    await running.stop()
