"""`executive skill-server` as any client of the skill protocol sees it (wire contract §8): a
real server process, a plain gRPC client."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path

import grpc
import pytest
from executive_pb.intrinsic.skills import (
    error_pb2,
    skill_service_pb2,
    skill_service_pb2_grpc,
)
from executive_pb.intrinsic.status import extended_status_pb2
from google.longrunning import operations_pb2
from google.protobuf import duration_pb2, empty_pb2, wrappers_pb2
from grpc_health.v1 import health_pb2, health_pb2_grpc
from grpc_reflection.v1alpha import reflection_pb2, reflection_pb2_grpc
from grpc_status import rpc_status

from executive.skill_server.operations import (
    OperationExists,
    OperationTable,
    SkillOperation,
    TooManyOperations,
)
from skills import SkillContext
from skills.protocol import build_message_type, skill_id_of
from tests.skills.remote_skills import CountParams, CountResult
from tests.skills.servers import COUNTING, UNCANCELLABLE, SkillServerProcess

ExtendedStatus = extended_status_pb2.ExtendedStatus
SkillErrorInfo = error_pb2.SkillErrorInfo
Code = grpc.StatusCode


@pytest.fixture
def server(tmp_path: Path) -> Iterator[SkillServerProcess]:
    process = SkillServerProcess(COUNTING, tmp_path)
    yield process
    process.stop()


@pytest.fixture
def stub(server: SkillServerProcess) -> Iterator[skill_service_pb2_grpc.ExecutorStub]:
    with grpc.insecure_channel(server.address) as channel:
        yield skill_service_pb2_grpc.ExecutorStub(channel)


def request(name: str, *, id_version: str = "tests.remote.counting.1.2.3", **params: object):
    out = skill_service_pb2.ExecuteRequest(world_id="world")
    out.instance.instance_name = name
    out.instance.id_version = id_version
    out.parameters.Pack(CountParams(**params))
    return out


def wait(stub: skill_service_pb2_grpc.ExecutorStub, name: str) -> operations_pb2.Operation:
    timeout = duration_pb2.Duration(seconds=10)
    return stub.WaitOperation(operations_pb2.WaitOperationRequest(name=name, timeout=timeout))


def rpc_error(call, *args: object) -> grpc.RpcError:
    with pytest.raises(grpc.RpcError) as err:
        call(*args, timeout=10)
    return err.value


def error_type(err: grpc.RpcError) -> int:
    status = rpc_status.from_call(err)  # type: ignore[arg-type]
    assert status is not None, err
    info = [d for d in status.details if d.Is(SkillErrorInfo.DESCRIPTOR)]
    assert info, status
    out = SkillErrorInfo()
    info[0].Unpack(out)
    return out.error_type


def test_skill_info_describes_the_skill_with_buildable_types(server: SkillServerProcess) -> None:
    with grpc.insecure_channel(server.address) as channel:
        info = skill_service_pb2_grpc.SkillInformationStub(channel).GetSkillInfo(empty_pb2.Empty())
    skill = info.skill
    assert (skill.id, skill.id_version) == ("tests.remote.counting", "tests.remote.counting.1.2.3")
    assert (skill.package_name, skill.skill_name, skill.display_name) == (
        "tests.remote",
        "counting",
        "counting",
    )
    assert skill.execution_options.supports_cancellation
    params = skill.parameter_description
    assert params.parameter_message_full_name == "tests.remote.CountParams"
    built = build_message_type(params.parameter_descriptor_fileset, "tests.remote.CountParams")
    assert built(tag="t").tag == "t" and built is not CountParams
    returns = skill.return_value_description
    assert returns.return_value_message_full_name == "tests.remote.CountResult"


def test_a_call_runs_once_under_its_name_and_keeps_its_result(
    server: SkillServerProcess, stub: skill_service_pb2_grpc.ExecutorStub
) -> None:
    started = stub.StartExecute(request("call-a", tag="a", sleep_ms=200))
    assert started.name == "call-a" and not started.done and not started.HasField("metadata")
    # The same name again: ALREADY_EXISTS, nothing starts.
    again = rpc_error(stub.StartExecute, request("call-a", tag="a"))
    assert (
        again.code() == Code.ALREADY_EXISTS and error_type(again) == SkillErrorInfo.ERROR_TYPE_GRPC
    )
    done = wait(stub, "call-a")
    assert done.done and done.name == "call-a"
    response = skill_service_pb2.ExecuteResult()
    assert done.response.Unpack(response)
    result = CountResult()
    assert response.result.type_url == "type.googleapis.com/tests.remote.CountResult"
    result.ParseFromString(response.result.value)
    assert (result.count, result.tag) == (1, "a")
    assert stub.GetOperation(operations_pb2.GetOperationRequest(name="call-a")) == done
    assert rpc_error(stub.StartExecute, request("call-a")).code() == Code.ALREADY_EXISTS
    assert server.calls() == ["call-a a"]


def test_a_call_outlives_its_client(server: SkillServerProcess) -> None:
    with grpc.insecure_channel(server.address) as channel:
        skill_service_pb2_grpc.ExecutorStub(channel).StartExecute(request("orphan", sleep_ms=300))
    # That client is gone; another one finds the call by name and its result.
    with grpc.insecure_channel(server.address) as channel:
        done = wait(skill_service_pb2_grpc.ExecutorStub(channel), "orphan")
    assert done.done and done.HasField("response")
    assert server.calls() == ["orphan "]


def test_a_failing_skill_ends_its_operation_with_the_statuses_of_8_2(
    stub: skill_service_pb2_grpc.ExecutorStub,
) -> None:
    stub.StartExecute(request("bad", fail_title="gripper jammed"))
    done = wait(stub, "bad")
    assert done.done and done.error.code == Code.INTERNAL.value[0]
    assert "tests.remote.counting" in done.error.message and "execute" in done.error.message
    first, second = done.error.details
    status, info = ExtendedStatus(), SkillErrorInfo()
    assert first.Unpack(status) and second.Unpack(info)
    assert info.error_type == SkillErrorInfo.ERROR_TYPE_SKILL
    # The skill's status came from another component: wrapped, under the skill's id.
    assert status.status_code.component == "tests.remote.counting"
    assert status.status_code.code == 7 and status.title == "gripper jammed"
    assert status.context[0].status_code.component == "executive.skills"
    assert status.HasField("timestamp")


def test_bad_requests_get_the_codes_of_8_7_and_leave_nothing_behind(
    server: SkillServerProcess, stub: skill_service_pb2_grpc.ExecutorStub
) -> None:
    assert rpc_error(stub.StartExecute, request("")).code() == Code.INVALID_ARGUMENT
    malformed = request("m", id_version="not an id")
    assert rpc_error(stub.StartExecute, malformed).code() == Code.INVALID_ARGUMENT
    other = rpc_error(stub.StartExecute, request("o", id_version="tests.remote.other"))
    assert other.code() == Code.NOT_FOUND
    wrong = request("w")
    wrong.parameters.Pack(wrappers_pb2.StringValue(value="x"))
    err = rpc_error(stub.StartExecute, wrong)
    assert err.code() == Code.INVALID_ARGUMENT and "tests.remote.CountParams" in err.details()
    assert error_type(err) == SkillErrorInfo.ERROR_TYPE_SKILL
    # None of them took a name.
    for name in ("m", "o", "w"):
        assert rpc_error(
            stub.GetOperation, operations_pb2.GetOperationRequest(name=name)
        ).code() == (Code.NOT_FOUND)
    stub.StartExecute(request("w", tag="ok"))  # the refused name is free
    assert wait(stub, "w").HasField("response")
    # The bare id works as id_version too.
    stub.StartExecute(request("bare", id_version="tests.remote.counting"))
    assert wait(stub, "bare").HasField("response")
    assert server.calls() == ["w ok", "bare "]


def test_wait_that_times_out_fails_with_deadline_exceeded_and_the_sdk_status(
    stub: skill_service_pb2_grpc.ExecutorStub,
) -> None:
    stub.StartExecute(request("slow", sleep_ms=3000))
    timeout = duration_pb2.Duration(nanos=200_000_000)
    err = rpc_error(
        stub.WaitOperation, operations_pb2.WaitOperationRequest(name="slow", timeout=timeout)
    )
    assert err.code() == Code.DEADLINE_EXCEEDED
    status = rpc_status.from_call(err)  # type: ignore[arg-type]
    assert status is not None
    extended = ExtendedStatus()
    assert status.details[0].Unpack(extended)
    assert (extended.status_code.component, extended.status_code.code) == (
        "ai.intrinsic.skill",
        11010,
    )
    assert error_type(err) == SkillErrorInfo.ERROR_TYPE_SKILL
    # Still running, untouched; ClearOperations refuses while it runs.
    assert not stub.GetOperation(operations_pb2.GetOperationRequest(name="slow")).done
    clear = rpc_error(stub.ClearOperations, empty_pb2.Empty())
    assert clear.code() == Code.FAILED_PRECONDITION and "slow" in clear.details()


def test_cancel_reaches_the_skill_and_the_operation_ends_cancelled(
    server: SkillServerProcess, stub: skill_service_pb2_grpc.ExecutorStub
) -> None:
    stub.StartExecute(request("c", sleep_ms=30_000))
    time.sleep(0.2)
    stub.CancelOperation(operations_pb2.CancelOperationRequest(name="c"))
    done = wait(stub, "c")
    assert done.done and done.error.code == Code.CANCELLED.value[0]
    assert server.cancelled() == ["c"]  # the skill's cancellation handling ran
    again = rpc_error(stub.CancelOperation, operations_pb2.CancelOperationRequest(name="c"))
    assert again.code() == Code.FAILED_PRECONDITION
    unknown = rpc_error(stub.CancelOperation, operations_pb2.CancelOperationRequest(name="x"))
    assert unknown.code() == Code.NOT_FOUND
    stub.ClearOperations(empty_pb2.Empty())  # all finished: dropped
    gone = rpc_error(stub.GetOperation, operations_pb2.GetOperationRequest(name="c"))
    assert gone.code() == Code.NOT_FOUND


def test_a_skill_without_cancellation_answers_unimplemented(tmp_path: Path) -> None:
    process = SkillServerProcess(UNCANCELLABLE, tmp_path)
    try:
        with grpc.insecure_channel(process.address) as channel:
            stub = skill_service_pb2_grpc.ExecutorStub(channel)
            stub.StartExecute(request("u", id_version="tests.remote.uncancellable", sleep_ms=300))
            err = rpc_error(stub.CancelOperation, operations_pb2.CancelOperationRequest(name="u"))
            assert err.code() == Code.UNIMPLEMENTED
            assert error_type(err) == SkillErrorInfo.ERROR_TYPE_SKILL
            assert wait(stub, "u").HasField("response")  # it ran to its end
    finally:
        process.stop()


def test_health_and_reflection(server: SkillServerProcess) -> None:
    with grpc.insecure_channel(server.address) as channel:
        health = health_pb2_grpc.HealthStub(channel)
        for service in ("", "intrinsic_proto.skills.Executor"):
            reply = health.Check(health_pb2.HealthCheckRequest(service=service))
            assert reply.status == health_pb2.HealthCheckResponse.SERVING
        reflection = reflection_pb2_grpc.ServerReflectionStub(channel)
        ask = reflection_pb2.ServerReflectionRequest(list_services="")
        (reply,) = list(reflection.ServerReflectionInfo(iter([ask])))
        names = {s.name for s in reply.list_services_response.service}
        assert {
            "intrinsic_proto.skills.Executor",
            "intrinsic_proto.skills.SkillInformation",
        } <= names


# -- retention (§8.5), on the table itself with a clock of our own ---------------------------


def _finished(name: str) -> SkillOperation:
    op = SkillOperation(
        name, SkillContext(call_id=name, skill_id="t.s"), operations_pb2.Operation(name=name)
    )
    op.operation.done = True
    return op


def _running(name: str) -> SkillOperation:
    return SkillOperation(
        name, SkillContext(call_id=name, skill_id="t.s"), operations_pb2.Operation(name=name)
    )


def test_retention_drops_fetched_first_then_unfetched_and_refuses_when_all_run() -> None:
    now = [0.0]
    table = OperationTable(capacity=3, keep_fetched=600.0, clock=lambda: now[0])
    a, b, c = _finished("a"), _finished("b"), _running("c")
    for op in (a, b, c):
        table.add(op)
    table.fetched(b)
    table.add(_running("d"))  # full: b (fetched) goes before a (older, never fetched)
    assert [name for name in "abcd" if table.get(name)] == ["a", "c", "d"]
    table.add(_running("e"))  # then the oldest finished nobody fetched
    assert [name for name in "acde" if table.get(name)] == ["c", "d", "e"]
    with pytest.raises(TooManyOperations, match="unfinished"):
        table.add(_running("f"))
    with pytest.raises(OperationExists):
        table.add(_running("c"))  # a kept name: refused before anything is dropped
    assert len(table) == 3


def test_a_fetched_operation_is_dropped_ten_minutes_later_an_unfetched_one_is_kept() -> None:
    now = [0.0]
    table = OperationTable(clock=lambda: now[0])
    fetched, kept = _finished("fetched"), _finished("kept")
    table.add(fetched)
    table.add(kept)
    table.fetched(fetched)
    now[0] = 599.0
    assert table.get("fetched") is fetched
    now[0] = 600.0
    assert table.get("fetched") is None and table.get("kept") is kept


def test_ids_and_id_versions() -> None:
    assert skill_id_of("ai.intrinsic.move.1.0.0") == "ai.intrinsic.move"
    assert skill_id_of("ai.intrinsic.move.1.0.0-rc.1+build.5") == "ai.intrinsic.move"
    assert skill_id_of("ai.intrinsic.move") == "ai.intrinsic.move"
    for bad in ("", "move", "a..b", "a.b.", "1a.b", "a b.c"):
        with pytest.raises(ValueError):
            skill_id_of(bad)
