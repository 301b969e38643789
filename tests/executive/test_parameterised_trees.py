"""Parameterisable trees (§5.23) over the wire: a description declares parameters, a return
value and resource slots; the client's types travel only as descriptor sets."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import grpc
import pytest
from executive_pb.executive.v1 import skill_catalog_pb2, skill_catalog_pb2_grpc
from executive_pb.intrinsic.executive import (
    blackboard_service_pb2,
    blackboard_service_pb2_grpc,
    run_metadata_pb2,
    run_response_pb2,
)
from executive_pb.intrinsic.skills import skills_pb2
from google.protobuf import (
    any_pb2,
    descriptor_pb2,
    descriptor_pool,
    message_factory,
    text_format,
    wrappers_pb2,
)
from google.protobuf.message import Message

from executive.client import metadata_of, state_of
from tests.conftest import NOOP, BehaviorTree, Cell, task
from tests.trees import S, blackboard_value, error_status, state

F = descriptor_pb2.FieldDescriptorProto
RunMetadata = run_metadata_pb2.RunMetadata
TaskNode = BehaviorTree.TaskNode


def client_types() -> descriptor_pb2.FileDescriptorProto:
    """The client's own proto file (the executive has never seen it): Args and Result."""
    file = descriptor_pb2.FileDescriptorProto(
        name="acme/pbt/args.proto", package="acme.pbt", syntax="proto3"
    )
    args = file.message_type.add(name="Args")
    args.field.add(name="count", number=1, type=F.TYPE_INT64, label=F.LABEL_OPTIONAL)
    args.field.add(name="label", number=2, type=F.TYPE_STRING, label=F.LABEL_OPTIONAL)
    result = file.message_type.add(name="Result")
    result.field.add(name="summary", number=1, type=F.TYPE_STRING, label=F.LABEL_OPTIONAL)
    return file


# The client side: its own pool, so the server's default pool learns the types from the wire.
CLIENT_POOL = descriptor_pool.DescriptorPool()
CLIENT_POOL.Add(client_types())
Args = message_factory.GetMessageClass(CLIENT_POOL.FindMessageTypeByName("acme.pbt.Args"))
Result = message_factory.GetMessageClass(CLIENT_POOL.FindMessageTypeByName("acme.pbt.Result"))
FILES = descriptor_pb2.FileDescriptorSet(file=[client_types()])


def description(*, params: str = "acme.pbt.Args", returns: str = "acme.pbt.Result") -> str:
    skill = skills_pb2.Skill(id="acme.pick_count", display_name="Pick count")
    skill.behavior_tree_description.SetInParent()
    if params:
        skill.parameter_description.parameter_message_full_name = params
        skill.parameter_description.parameter_descriptor_fileset.CopyFrom(FILES)
    if returns:
        skill.return_value_description.return_value_message_full_name = returns
        skill.return_value_description.descriptor_fileset.CopyFrom(FILES)
    return text_format.MessageToString(skill, as_one_line=True)


def pbt(root: str, *, returns: str = "", **declared: str) -> BehaviorTree:
    ret = f'return_value_expression: "{returns}"' if returns else ""
    text = f'tree_id: "pbt" description {{ {description(**declared)} }} root {root} {ret}'
    return text_format.Parse(text, BehaviorTree())


def pack(message: Message, prefix: str = "type.googleapis.com/") -> any_pb2.Any:
    packed = any_pb2.Any()
    packed.Pack(message, type_url_prefix=prefix)
    return packed


COUNTING = (
    '{ name: "br" branch { if { blackboard { cel_expression: "params.count > 2" } } '
    f"then {task('executive.noop', name='picked')} }} }}"
)


def test_the_parameters_reach_the_tree_and_the_result_has_the_declared_type(cell: Cell) -> None:
    returns = "acme.pbt.Result{summary: params.label + '/' + string(params.count)}"
    sent = pbt(COUNTING, returns=returns)
    op = cell.client.create(sent)
    assert metadata_of(op).behavior_tree.description == sent.description  # kept, unchanged
    # Parameters packed the way skill clients pack them (a non-Google prefix).
    cell.client.start(op.name, parameters=pack(Args(count=3, label="boxes"), "type.acme.ai/x/"))
    done = cell.client.wait_stopped(op.name, timeout=10)
    assert state_of(done) == S.SUCCEEDED, done.error
    assert state(metadata_of(done), "picked") == "SUCCEEDED"
    response = run_response_pb2.RunResponse()
    assert done.response.Unpack(response)
    # The client unpacks the result with the description echoed in the metadata.
    echoed = metadata_of(done).behavior_tree.description.return_value_description
    assert echoed.return_value_message_full_name == "acme.pbt.Result"
    result = Result()
    assert response.result.Unpack(result) and result.summary == "boxes/3"
    # `params` is on the blackboard of the process tree, as the declared message.
    stored = blackboard_value(cell, done, "params")
    assert stored.type_url.endswith("acme.pbt.Args")
    args = Args()
    args.ParseFromString(stored.value)
    assert (args.count, args.label) == (3, "boxes")


def test_the_parameters_decide(cell: Cell) -> None:
    op = cell.client.create(pbt(COUNTING, returns=""))
    cell.client.start(op.name, parameters=pack(Args(count=1)))
    done = cell.client.wait_stopped(op.name, timeout=10)
    assert state_of(done) == S.SUCCEEDED  # the condition does not hold; a missing else succeeds
    assert state(metadata_of(done), "picked") == "ACCEPTED"


@pytest.mark.parametrize(
    ("parameters", "mentions"),
    [
        (None, ["acme.pbt.Args", "none were given"]),
        (
            pack(wrappers_pb2.StringValue(value="x")),
            ["acme.pbt.Args", "google.protobuf.StringValue"],
        ),
        (
            any_pb2.Any(type_url="type.googleapis.com/acme.pbt.Args", value=b"\xff\xff\xff"),
            ["do not parse as acme.pbt.Args"],
        ),
    ],
)
def test_wrong_parameters_are_invalid_argument_naming_both_types(
    cell: Cell, parameters: any_pb2.Any | None, mentions: list[str]
) -> None:
    op = cell.client.create(pbt(NOOP))
    options = {} if parameters is None else {"parameters": parameters}
    with pytest.raises(grpc.RpcError) as err:
        cell.client.start(op.name, **options)
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    for text in mentions:
        assert text in err.value.details(), err.value.details()
    assert state_of(cell.client.get(op.name)) == S.ACCEPTED


def test_parameters_for_a_tree_that_declares_none_are_refused(cell: Cell) -> None:
    op = cell.client.create(pbt(NOOP, params=""))
    with pytest.raises(grpc.RpcError) as err:
        cell.client.start(op.name, parameters=pack(Args(count=1)))
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "declares no parameter message" in err.value.details()


def test_a_result_of_another_type_fails_the_operation_naming_both(cell: Cell) -> None:
    op = cell.client.create(pbt(NOOP, params="", returns="'just text'"))
    cell.client.start(op.name)
    done = cell.client.wait_stopped(op.name, timeout=10)
    assert state_of(done) == S.FAILED
    title = error_status(done).title
    assert "google.protobuf.StringValue" in title and "acme.pbt.Result" in title, title


@pytest.mark.parametrize(
    ("declared", "expression", "expected"),
    [
        ("google.protobuf.StringValue", "'hi'", wrappers_pb2.StringValue(value="hi")),
        ("google.protobuf.Int32Value", "40 + 2", wrappers_pb2.Int32Value(value=42)),
        ("google.protobuf.DoubleValue", "2.5", wrappers_pb2.DoubleValue(value=2.5)),
    ],
)
def test_a_plain_value_is_wrapped_in_the_declared_wrapper(
    cell: Cell, declared: str, expression: str, expected: Message
) -> None:
    sent = pbt(NOOP, params="", returns=expression)
    sent.description.return_value_description.return_value_message_full_name = declared
    files = descriptor_pb2.FileDescriptorSet()
    files.file.add().ParseFromString(expected.DESCRIPTOR.file.serialized_pb)
    sent.description.return_value_description.descriptor_fileset.CopyFrom(files)
    op = cell.client.create(sent)
    cell.client.start(op.name)
    done = cell.client.wait_stopped(op.name, timeout=10)
    assert state_of(done) == S.SUCCEEDED, done.error
    response = run_response_pb2.RunResponse()
    done.response.Unpack(response)
    got = type(expected)()
    assert response.result.Unpack(got) and got == expected


@pytest.mark.parametrize(
    ("change", "mentions"),
    [
        ("params", "parameter message acme.pbt.Nope is not in the description's descriptor set"),
        ("import", "imports acme/missing.proto"),
    ],
)
def test_a_description_that_does_not_build_is_refused_on_create(
    cell: Cell, change: str, mentions: str
) -> None:
    sent = pbt(NOOP)
    if change == "params":
        sent.description.parameter_description.parameter_message_full_name = "acme.pbt.Nope"
    else:
        files = sent.description.parameter_description.parameter_descriptor_fileset
        files.file[0].name = "acme/pbt/other.proto"
        files.file[0].package = "acme.other"
        files.file[0].dependency.append("acme/missing.proto")
        sent.description.parameter_description.parameter_message_full_name = "acme.other.Args"
    with pytest.raises(grpc.RpcError) as err:
        cell.client.create(sent)
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "tree 'pbt'" in err.value.details() and mentions in err.value.details()
    assert cell.client.list() == []


def test_the_catalog_lists_the_loaded_tree_signature(cell: Cell) -> None:
    sent = pbt(NOOP)
    sent.description.resource_selectors["robot"].capability_names.append("acme.Arm")
    op = cell.client.create(sent)
    stub = skill_catalog_pb2_grpc.SkillCatalogStub(cell.client.channel)
    (listed,) = stub.ListSkills(skill_catalog_pb2.ListSkillsRequest()).trees
    assert (listed.operation_name, listed.tree_id) == (op.name, "pbt")
    assert listed.description == sent.description
    assert (listed.parameter_type, listed.return_type) == ("acme.pbt.Args", "acme.pbt.Result")
    assert list(listed.resource_slots) == ["robot"]
    cell.client.delete(op.name)
    assert not stub.ListSkills(skill_catalog_pb2.ListSkillsRequest()).trees


# --- calling a parameterised tree from a task node (§5.16, §5.23) -----------------------------


@pytest.fixture
def cell2(tmp_path: Path) -> Iterator[Cell]:
    """An executive that holds two operations: the parameterised tree and its caller."""
    c = Cell(tmp_path / "executive.db", max_operations=2)
    yield c
    c.close()


def calling(parameters: any_pb2.Any | None, *, name: str = "call") -> BehaviorTree:
    """A process tree whose task node calls `acme.pick_count` and keeps its result."""
    sent = text_format.Parse(
        f'tree_id: "main" root {{ sequence {{ children {{ name: "{name}" task {{ call_behavior {{ '
        'skill_id: "acme.pick_count" return_value_name: "summary" } } } } }',
        BehaviorTree(),
    )
    if parameters is not None:
        sent.root.sequence.children[0].task.call_behavior.parameters.CopyFrom(parameters)
    return sent


def called(md: RunMetadata) -> BehaviorTree:
    return md.behavior_tree.root.sequence.children[0].task.called_tree_state


SUMMARY = "acme.pbt.Result{summary: params.label + '/' + string(params.count)}"


def test_a_task_node_calls_a_loaded_parameterised_tree(cell2: Cell) -> None:
    library = cell2.client.create(pbt(COUNTING, returns=SUMMARY))
    op = cell2.client.create(calling(pack(Args(count=3, label="boxes"))))
    cell2.client.start(op.name)
    done = cell2.client.wait_stopped(op.name, timeout=10)
    assert state_of(done) == S.SUCCEEDED, done.error
    md = metadata_of(done)
    # The instance is shown with its live states, under a tree id of its own and its own scope.
    instance = called(md)
    assert instance.tree_id not in ("pbt", "main")
    assert instance.description.id == "acme.pick_count"
    assert instance.state == BehaviorTree.SUCCEEDED
    assert instance.blackboard_scope not in ("", "PROCESS_TREE")
    assert state(md, "picked") == "SUCCEEDED" and state(md, "br") == "SUCCEEDED"
    assert md.behavior_tree.root.sequence.children[0].task.state == TaskNode.SUCCEEDED
    # The tree's return value is the task's result, under return_value_name.
    stored = blackboard_value(cell2, done, "summary")
    assert stored.type_url.endswith("acme.pbt.Result")
    assert Result.FromString(stored.value).summary == "boxes/3"
    # `params` lives in the call's scope, not in the caller's.
    stub = blackboard_service_pb2_grpc.ExecutiveBlackboardStub(cell2.client.channel)
    full = blackboard_service_pb2.ListBlackboardValuesRequest.FULL
    listed = stub.ListBlackboardValues(
        blackboard_service_pb2.ListBlackboardValuesRequest(operation_name=op.name, view=full)
    )
    scopes = {v.key: v.scope for v in listed.values}
    assert scopes["params"] == instance.blackboard_scope
    assert scopes["summary"] in ("", "PROCESS_TREE")
    # The library operation itself never ran.
    assert state_of(cell2.client.get(library.name)) == S.ACCEPTED


def test_the_call_is_recorded_with_the_caller_and_survives_deleting_the_library(
    cell2: Cell,
) -> None:
    library = cell2.client.create(pbt(COUNTING, returns=SUMMARY))
    op = cell2.client.create(calling(pack(Args(count=1, label="none"))))
    cell2.client.delete(library.name)
    cell2.restart()  # the caller is rebuilt from its own log alone
    cell2.client.start(op.name)
    done = cell2.client.wait_stopped(op.name, timeout=10)
    assert state_of(done) == S.SUCCEEDED, done.error
    assert state(metadata_of(done), "picked") == "ACCEPTED"  # count 1: the branch is not taken
    assert Result.FromString(blackboard_value(cell2, done, "summary").value).summary == "none/1"


def test_an_unknown_tree_id_is_invalid_argument_naming_node_and_id(cell2: Cell) -> None:
    with pytest.raises(grpc.RpcError) as err:
        cell2.client.create(calling(pack(Args(count=1))))
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "tree 'main', node 2: unknown skill 'acme.pick_count'" in err.value.details()


def test_parameters_of_another_type_are_invalid_argument_naming_both(cell2: Cell) -> None:
    cell2.client.create(pbt(COUNTING, returns=SUMMARY))
    with pytest.raises(grpc.RpcError) as err:
        cell2.client.create(calling(pack(wrappers_pb2.StringValue(value="x"))))
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    details = err.value.details()
    assert "node 2" in details and "acme.pick_count" in details
    assert "acme.pbt.Args" in details and "google.protobuf.StringValue" in details


def test_missing_parameters_fail_the_node_naming_the_declared_type(cell2: Cell) -> None:
    cell2.client.create(pbt(COUNTING, returns=SUMMARY))
    op = cell2.client.create(calling(None))
    cell2.client.start(op.name)
    done = cell2.client.wait_stopped(op.name, timeout=10)
    assert state_of(done) == S.FAILED
    title = error_status(done).title
    assert "acme.pick_count" in title and "acme.pbt.Args; none were given" in title, title
    assert state(metadata_of(done), "call") == "FAILED"


def test_a_failure_inside_the_called_tree_fails_the_caller(cell2: Cell) -> None:
    failing = '{ name: "broken" fail { } decorators { on_failure { emit_extended_status { ' \
        'extended_status { title: "no boxes left" } } } } }'  # fmt: skip
    cell2.client.create(pbt(failing, returns=SUMMARY))
    op = cell2.client.create(calling(pack(Args(count=3))))
    cell2.client.start(op.name)
    done = cell2.client.wait_stopped(op.name, timeout=10)
    assert state_of(done) == S.FAILED
    assert error_status(done).title == "no boxes left"
    md = metadata_of(done)
    assert state(md, "broken") == "FAILED" and state(md, "call") == "FAILED"
    assert called(md).state == BehaviorTree.FAILED


def test_the_called_trees_slots_are_bound_by_the_calls_resources(cell2: Cell) -> None:
    inner = (
        '{ name: "inner" task { call_behavior { skill_id: "executive.test.resources" '
        'resources { key: "motion" value { reference: "robot" } } '
        'resources { key: "tool" value { reference: "hand" } } return_value_name: "seen" } } }'
    )
    library = pbt(inner, params="", returns="seen")
    library.description.return_value_description.return_value_message_full_name = (
        "google.protobuf.StringValue"
    )
    for slot in ("robot", "hand"):
        library.description.resource_selectors[slot].capability_names.append("acme.Motion")
    cell2.client.create(library)
    caller = calling(None)
    caller.description.id = "acme.cell"
    caller.description.resource_selectors["tool"].capability_names.append("acme.Motion")
    resources = caller.root.sequence.children[0].task.call_behavior.resources
    resources["robot"].handle = "arm"
    resources["hand"].reference = "tool"  # the caller's own slot, bound on StartOperation
    op = cell2.client.create(caller)
    cell2.client.start(op.name, resources={"tool": "gripper"})
    done = cell2.client.wait_stopped(op.name, timeout=10)
    assert state_of(done) == S.SUCCEEDED, done.error
    seen = wrappers_pb2.StringValue.FromString(blackboard_value(cell2, done, "summary").value)
    assert seen.value == "motion=arm,tool=gripper"


def test_call_resources_the_called_tree_does_not_declare_are_refused(cell2: Cell) -> None:
    library = pbt(NOOP, params="", returns="")
    library.description.resource_selectors["hand"].capability_names.append("acme.Motion")
    cell2.client.create(library)
    for spec, mentions in [
        ({"robot": "arm"}, "declares no resource slot 'robot' (slots: hand)"),
        ({}, "no resource for slot 'hand' of parameterised tree 'acme.pick_count'"),
    ]:
        caller = calling(None)
        for slot, handle in spec.items():
            caller.root.sequence.children[0].task.call_behavior.resources[slot].handle = handle
        with pytest.raises(grpc.RpcError) as err:
            cell2.client.create(caller)
        assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
        assert "node 2" in err.value.details() and mentions in err.value.details()
