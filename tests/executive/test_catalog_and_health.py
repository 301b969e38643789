"""SkillCatalog, gRPC health and reflection on a real server."""

from __future__ import annotations

import grpc
import pytest
from executive_pb.executive.v1 import skill_catalog_pb2 as cat
from executive_pb.executive.v1 import skill_catalog_pb2_grpc as cat_grpc
from google.protobuf import descriptor_pool, message_factory
from grpc_health.v1 import health_pb2, health_pb2_grpc
from grpc_reflection.v1alpha import reflection_pb2, reflection_pb2_grpc

from tests.conftest import Cell


def test_catalog_lists_every_skill_with_buildable_parameter_types(cell: Cell) -> None:
    stub = cat_grpc.SkillCatalogStub(cell.client.channel)
    skills = {s.id: s for s in stub.ListSkills(cat.ListSkillsRequest()).skills}
    assert set(skills) >= {"executive.noop", "executive.wait", "executive.fail", "executive.log"}
    wait = skills["executive.wait"]
    assert wait.parameter_type == "google.protobuf.Duration" and wait.return_type == ""
    assert skills["executive.noop"].parameter_type == ""
    # A generic client builds parameters from the descriptors alone, in a pool of its own.
    pool = descriptor_pool.DescriptorPool()
    for file in skills["executive.log"].descriptors.file:
        pool.Add(file)
    cls = message_factory.GetMessageClass(pool.FindMessageTypeByName("google.protobuf.StringValue"))
    assert cls(value="hi").value == "hi"
    with pytest.raises(grpc.RpcError) as err:
        stub.GetSkill(cat.GetSkillRequest(id="no.such"))
    assert err.value.code() == grpc.StatusCode.NOT_FOUND
    assert stub.GetSkill(cat.GetSkillRequest(id="executive.fail")).parameter_type == (
        "google.protobuf.StringValue"
    )


def test_health_reports_serving(cell: Cell) -> None:
    stub = health_pb2_grpc.HealthStub(cell.client.channel)
    for service in (
        "",
        "intrinsic_proto.executive.ExecutiveService",
        "intrinsic_proto.executive.ExecutiveBlackboard",
    ):
        reply = stub.Check(health_pb2.HealthCheckRequest(service=service))
        assert reply.status == health_pb2.HealthCheckResponse.SERVING


def test_reflection_lists_every_service(cell: Cell) -> None:
    stub = reflection_pb2_grpc.ServerReflectionStub(cell.client.channel)
    request = reflection_pb2.ServerReflectionRequest(list_services="")
    (reply,) = list(stub.ServerReflectionInfo(iter([request])))
    names = {s.name for s in reply.list_services_response.service}
    assert {
        "intrinsic_proto.executive.ExecutiveService",
        "intrinsic_proto.executive.ExecutiveBlackboard",
        "executive.v1.SkillCatalog",
        "grpc.health.v1.Health",
    } <= names
    # And the descriptors are there for grpcurl to call them.
    request = reflection_pb2.ServerReflectionRequest(
        file_containing_symbol="intrinsic_proto.executive.ExecutiveService"
    )
    (reply,) = list(stub.ServerReflectionInfo(iter([request])))
    assert reply.file_descriptor_response.file_descriptor_proto
