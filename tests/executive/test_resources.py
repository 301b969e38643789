"""Resources (§5.16, §5.23) over the wire: the cell's handles, slots bound on StartOperation,
the handles a skill is given, discovery through the World service."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import grpc
import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.executive.v1 import sim_pb2, sim_pb2_grpc
from executive_pb.intrinsic.skills import skills_pb2
from google.protobuf import text_format

from executive.client import metadata_of, state_of
from executive.runtime import ServeConfig
from tests.conftest import BehaviorTree, Cell, task
from tests.executive.test_operator_controls import stream_events
from tests.trees import S, blackboard_value, node, py, seq, state


def tree_with_slots(*slots: str, calls: str) -> BehaviorTree:
    skill = skills_pb2.Skill(id="acme.move")
    for slot in slots:
        skill.resource_selectors[slot].capability_names.append("acme.Motion")
    text = (
        f'tree_id: "t" description {{ {text_format.MessageToString(skill, as_one_line=True)} }} '
        f"root {calls}"
    )
    return text_format.Parse(text, BehaviorTree())


def reporting(into: str, **resources: tuple[str, str]) -> str:
    """A task calling the resource-reporting test skill with `slot=(kind, name)` resources."""
    specs = " ".join(
        f'resources {{ key: "{slot}" value {{ {kind}: "{name}" }} }}'
        for slot, (kind, name) in resources.items()
    )
    return task("executive.test.resources", name=into, extra=f'{specs} return_value_name: "{into}"')


def handles_seen(cell: Cell, op, key: str) -> str:  # type: ignore[no-untyped-def]
    return py(blackboard_value(cell, op, key))


def test_a_skill_receives_the_handles_bound_for_its_call(cell: Cell) -> None:
    calls = seq(
        reporting("direct", tool=("handle", "gripper")),
        reporting("through_slot", motion=("reference", "robot"), tool=("reference", "hand")),
        reporting("none"),
    )
    op = cell.client.create(tree_with_slots("robot", "hand", calls=calls))
    # `robot` bound explicitly; `hand` left out: no resource of that name, so it must be bound.
    with pytest.raises(grpc.RpcError) as err:
        cell.client.start(op.name, resources={"robot": "arm"})
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "slot 'hand'" in err.value.details() and "arm, gripper" in err.value.details()

    cell.client.start(op.name, resources={"robot": "arm", "hand": "gripper"})
    done = cell.client.wait_stopped(op.name, timeout=10)
    assert state_of(done) == S.SUCCEEDED, done.error
    assert handles_seen(cell, done, "direct") == "tool=gripper"
    assert handles_seen(cell, done, "through_slot") == "motion=arm,tool=gripper"
    assert handles_seen(cell, done, "none") == ""
    # The binding is in the log, with the start.
    (started,) = [e for e in stream_events(cell, op.name) if isinstance(e, ev.OperationStarted)]
    assert dict(started.resources) == {"robot": "arm", "hand": "gripper"}


def test_a_slot_left_out_takes_the_handle_of_its_name(cell: Cell) -> None:
    calls = reporting("seen", a=("reference", "arm"), g=("reference", "gripper"))
    op = cell.client.create(tree_with_slots("arm", "gripper", calls=calls))
    cell.client.start(op.name)
    done = cell.client.wait_stopped(op.name, timeout=10)
    assert state_of(done) == S.SUCCEEDED, done.error
    assert handles_seen(cell, done, "seen") == "a=arm,g=gripper"


@pytest.mark.parametrize(
    ("resources", "mentions"),
    [
        ({"wheels": "arm"}, "'wheels' is not a resource slot of the tree (slots: robot)"),
        ({"robot": "crane"}, "slot 'robot': no resource 'crane' (available: arm, gripper)"),
    ],
)
def test_bad_bindings_are_invalid_argument(
    cell: Cell, resources: dict[str, str], mentions: str
) -> None:
    op = cell.client.create(tree_with_slots("robot", calls=reporting("x")))
    with pytest.raises(grpc.RpcError) as err:
        cell.client.start(op.name, resources=resources)
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert mentions in err.value.details(), err.value.details()
    assert state_of(cell.client.get(op.name)) == S.ACCEPTED


@pytest.mark.parametrize(
    ("spec", "mentions"),
    [
        (("handle", "crane"), "no resource 'crane' (available: arm, gripper)"),
        (("reference", "wheels"), "the tree declares no resource slot 'wheels' (slots: robot)"),
    ],
)
def test_bad_call_resources_are_refused_on_create(
    cell: Cell, spec: tuple[str, str], mentions: str
) -> None:
    with pytest.raises(grpc.RpcError) as err:
        cell.client.create(tree_with_slots("robot", calls=reporting("x", motion=spec)))
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "tree 't', node 1" in err.value.details()
    assert mentions in err.value.details(), err.value.details()


def test_the_world_service_lists_the_cells_resources(cell: Cell) -> None:
    stub = sim_pb2_grpc.WorldStub(cell.client.channel)
    listed = stub.ListResources(sim_pb2.ListResourcesRequest()).resources
    assert [r.name for r in listed] == ["arm", "gripper"]
    assert all(r.description for r in listed)


class NoSimCell(Cell):
    def _config(self) -> ServeConfig:
        return ServeConfig(db=self.db, listen="127.0.0.1:0", sim=False, test_skills=True)


@pytest.fixture
def no_sim(tmp_path: Path) -> Iterator[Cell]:
    cell = NoSimCell(tmp_path / "executive.db")
    yield cell
    cell.close()


def test_without_a_cell_no_resource_is_available(no_sim: Cell) -> None:
    op = no_sim.client.create(tree_with_slots("robot", calls=reporting("x")))
    with pytest.raises(grpc.RpcError) as err:
        no_sim.client.start(op.name, resources={"robot": "arm"})
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "(available: none)" in err.value.details()


def test_a_running_call_shows_its_handles_in_resources_current(cell: Cell) -> None:
    waiting = task(
        "executive.wait",
        name="moving",
        params="[type.googleapis.com/google.protobuf.Duration] { seconds: 30 }",
        extra='resources { key: "motion" value { reference: "robot" } } '
        'resources { key: "tool" value { handle: "gripper" } }',
    )
    op = cell.client.create(tree_with_slots("robot", calls=waiting))
    cell.client.start(op.name, resources={"robot": "arm"})

    def call_of(o):  # type: ignore[no-untyped-def]
        return node(metadata_of(o), "moving").task.call_behavior

    running = cell.client.wait_for(op.name, lambda o: state(metadata_of(o), "moving") == "RUNNING")
    assert dict(call_of(running).resources_current) == {"motion": "arm", "tool": "gripper"}
    cell.client.cancel(op.name)
    done = cell.client.wait_stopped(op.name, timeout=10)
    assert state_of(done) == S.CANCELED
    assert not call_of(done).resources_current  # shown only while the call runs
