"""executive.v1.SkillCatalog: every skill with its parameter and result types, and every
loaded parameterisable tree with its signature (wire contract §5.23)."""

from __future__ import annotations

import grpc
from executive_pb.executive.v1 import skill_catalog_pb2 as pb
from executive_pb.executive.v1 import skill_catalog_pb2_grpc as pb_grpc
from google.rpc import code_pb2

from bt.signature import signature_of
from executive.application import Executive
from executive.errors import ExecutiveError
from executive.service.errors import translate_errors
from skills import SkillRegistry, UnknownSkillError


class UnknownSkill(ExecutiveError):
    grpc_code = code_pb2.NOT_FOUND


class SkillCatalogServicer(pb_grpc.SkillCatalogServicer):
    def __init__(self, skills: SkillRegistry, operations: Executive | None = None) -> None:
        self.skills = skills
        self.operations = operations

    @translate_errors
    async def ListSkills(
        self, request: pb.ListSkillsRequest, context: grpc.aio.ServicerContext
    ) -> pb.ListSkillsResponse:
        return pb.ListSkillsResponse(skills=self.skills.catalog(), trees=await self._trees())

    async def _trees(self) -> list[pb.ParameterisedTree]:
        if self.operations is None:
            return []
        found = []
        for listed in self.operations.list():
            op = await self.operations.loaded(listed.name)
            signature = signature_of(op.state.tree)
            if signature is None:
                continue
            found.append(
                pb.ParameterisedTree(
                    operation_name=op.name,
                    tree_id=op.state.tree.tree_id,
                    description=signature.description,
                    parameter_type=signature.parameter_type,
                    return_type=signature.return_type,
                    resource_slots=signature.resource_slots,
                )
            )
        return found

    @translate_errors
    async def GetSkill(
        self, request: pb.GetSkillRequest, context: grpc.aio.ServicerContext
    ) -> pb.SkillDescription:
        try:
            return self.skills.describe(request.id)
        except UnknownSkillError as exc:
            raise UnknownSkill(str(exc)) from exc
