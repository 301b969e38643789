"""StartOperation's world ids (§5.8): `init_world` reloads the scene, `world` keeps the world."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import grpc
import numpy as np
import pytest
from executive_pb.executive.v1 import sim_pb2, sim_pb2_grpc
from google.protobuf import text_format

from executive.client import metadata_of, state_of
from executive.runtime import ServeConfig
from tests.conftest import NOOP, BehaviorTree, Cell, tree
from tests.sim.conftest import TARGET
from tests.sim.test_executive_cell import REALITY, checkpoints, pick_and_place, world_of
from tests.trees import TIMEOUT, S


def locate(obj: str) -> BehaviorTree:
    return text_format.Parse(
        'root { name: "look" task { call_behavior { skill_id: "sim.locate" parameters { '
        f'[type.googleapis.com/executive.v1.LocateParams] {{ object: "{obj}" }} }} }} }} }}',
        BehaviorTree(),
    )


@pytest.fixture
def sim_cell(tmp_path: Path) -> Iterator[Cell]:
    cell = Cell(tmp_path / "executive.db")
    yield cell
    cell.close()


def start_state(cell: Cell, scene_id: str, obj: str = "box") -> tuple[sim_pb2.WorldSnapshot, str]:
    """Run a locate-only tree from `scene_id`: (the world it started from, the recorded id)."""
    op = cell.client.create(locate(obj))
    cell.client.start(op.name, scene_id=scene_id, simulation_mode=REALITY)
    done = cell.client.wait_for(op.name, lambda o: o.done, timeout=TIMEOUT * 6)
    assert state_of(done) == S.SUCCEEDED, done.error
    first = checkpoints(cell, op.name)[0]
    cell.client.delete(op.name)
    return first.snapshot, metadata_of(done).scene_id


def box_position(snapshot: sim_pb2.WorldSnapshot) -> np.ndarray:
    (box,) = [o for o in snapshot.objects if o.name == "box"]
    return np.array([box.pose.position.x, box.pose.position.y])


def test_world_keeps_the_world_and_init_world_reloads_its_scene(sim_cell: Cell) -> None:
    initial, _ = start_state(sim_cell, "pick_and_place")
    op = sim_cell.client.create(pick_and_place())
    sim_cell.client.start(op.name, simulation_mode=REALITY)
    assert state_of(sim_cell.client.wait_for(op.name, lambda o: o.done, timeout=60)) == S.SUCCEEDED
    sim_cell.client.delete(op.name)
    moved = world_of(sim_cell).snapshot()
    assert np.linalg.norm(box_position(moved) - TARGET[:2]) < 0.01

    kept, recorded = start_state(sim_cell, "world")
    assert recorded == "world"
    assert kept == moved  # exactly as the last run left it, the clock included

    reloaded, recorded = start_state(sim_cell, "init_world")
    assert recorded == "init_world"
    assert reloaded.scene == "pick_and_place" and reloaded.tick == 0
    assert reloaded == initial  # every object back where the scene puts it


def test_init_world_reloads_the_scene_last_loaded(sim_cell: Cell) -> None:
    sorted_start, _ = start_state(sim_cell, "sort_boxes", "red")
    reloaded, _ = start_state(sim_cell, "init_world", "red")
    assert reloaded.scene == "sort_boxes"
    assert reloaded == sorted_start


@pytest.mark.parametrize("name", ["world", "init_world"])
def test_no_scene_may_take_a_world_id(sim_cell: Cell, name: str) -> None:
    stub = sim_pb2_grpc.WorldStub(sim_cell.client.channel)
    with pytest.raises(grpc.RpcError) as err:
        stub.SaveScene(sim_pb2.SaveSceneRequest(name=name))
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "world id" in err.value.details()


class NoSimCell(Cell):
    def _config(self) -> ServeConfig:
        return ServeConfig(db=self.db, listen="127.0.0.1:0", sim=False)


@pytest.mark.parametrize("scene_id", ["world", "init_world"])
def test_without_a_cell_world_ids_are_accepted_and_change_nothing(
    tmp_path: Path, scene_id: str
) -> None:
    cell = NoSimCell(tmp_path / "executive.db")
    try:
        op = cell.client.create(tree(f"root {NOOP}"))
        cell.client.start(op.name, scene_id=scene_id)
        done = cell.client.wait_for(op.name, lambda o: o.done, timeout=TIMEOUT)
        assert state_of(done) == S.SUCCEEDED
        assert metadata_of(done).scene_id == scene_id
        cell.client.reset(op.name)
        with pytest.raises(grpc.RpcError) as err:  # a scene name still needs a cell
            cell.client.start(op.name, scene_id="pick_and_place")
        assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
        assert "no simulation" in err.value.details()
    finally:
        cell.close()
