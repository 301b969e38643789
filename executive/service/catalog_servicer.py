"""executive.v1.SkillCatalog: every skill with its parameter and result types."""

from __future__ import annotations

import grpc
from executive_pb.executive.v1 import skill_catalog_pb2 as pb
from executive_pb.executive.v1 import skill_catalog_pb2_grpc as pb_grpc
from google.rpc import code_pb2

from executive.errors import ExecutiveError
from executive.service.errors import translate_errors
from skills import SkillRegistry, UnknownSkillError


class UnknownSkill(ExecutiveError):
    grpc_code = code_pb2.NOT_FOUND


class SkillCatalogServicer(pb_grpc.SkillCatalogServicer):
    def __init__(self, skills: SkillRegistry) -> None:
        self.skills = skills

    @translate_errors
    async def ListSkills(
        self, request: pb.ListSkillsRequest, context: grpc.aio.ServicerContext
    ) -> pb.ListSkillsResponse:
        return pb.ListSkillsResponse(skills=self.skills.catalog())

    @translate_errors
    async def GetSkill(
        self, request: pb.GetSkillRequest, context: grpc.aio.ServicerContext
    ) -> pb.SkillDescription:
        try:
            return self.skills.describe(request.id)
        except UnknownSkillError as exc:
            raise UnknownSkill(str(exc)) from exc
