"""The example trees run end to end on a real executive with its simulated cell: each run names
its scene and simulation mode in StartOperation, as a client would."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from executive_pb.executive.v1 import sim_pb2
from google.protobuf import text_format

from executive.client import ExecutiveClient, metadata_of
from executive.runtime import EmbeddedExecutive, ServeConfig
from sim.station import Mode
from sim.world import World
from tests.conftest import BehaviorTree
from tests.sim.conftest import TARGET
from tests.trees import ExtendedStatus, blackboard_value, error_status, op_state, result

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


class SimCell:
    def __init__(self, db: Path, scene: str, mode: Mode) -> None:
        self.scene, self.mode = scene, mode
        self.embedded = EmbeddedExecutive(ServeConfig(db=db, listen="127.0.0.1:0", scene=scene))
        self.embedded.start()
        self.client = ExecutiveClient(self.embedded.address)

    @property
    def world(self) -> World:
        """The executive's own world (white-box: the cell inside the server)."""
        return self.embedded._running.app.world.current()  # type: ignore[union-attr]

    def start(self, name: str, *, fresh: bool = True) -> None:
        """Start in this cell's mode; `fresh` loads the scene, otherwise the world is as left."""
        self.client.start(
            name, scene_id=self.scene if fresh else "", simulation_mode=int(self.mode)
        )

    def run(self, example: str, timeout: float = 60.0, *, fresh: bool = True):
        text = (EXAMPLES / f"{example}.textproto").read_text()
        op = self.client.create(text_format.Parse(text, BehaviorTree()))
        self.start(op.name, fresh=fresh)
        op = self.client.wait_stopped(op.name, timeout=timeout)
        md = metadata_of(op)
        assert md.simulation_mode == int(self.mode)
        return op, md

    def close(self) -> None:
        self.client.close()
        self.embedded.stop()


@pytest.fixture
def sim_cell(tmp_path: Path, request: pytest.FixtureRequest) -> Iterator[SimCell]:
    scene, mode = request.param
    cell = SimCell(tmp_path / "executive.db", scene, mode)
    yield cell
    cell.close()


@pytest.mark.parametrize(
    "sim_cell",
    [("pick_and_place", Mode.REALITY), ("pick_and_place", Mode.FAST_PREVIEW)],
    indirect=True,
    ids=["reality", "fast_preview"],
)
def test_pick_and_place_example_puts_the_box_on_the_target(sim_cell: SimCell) -> None:
    op, _ = sim_cell.run("pick_and_place")
    assert op_state(op) == "SUCCEEDED", op
    assert result(op) < 0.01
    p = sim_cell.world.object_pose("box").translation()
    assert np.linalg.norm(p[:2] - TARGET[:2]) < 0.01


@pytest.mark.parametrize("sim_cell", [("sort_boxes", Mode.FAST_PREVIEW)], indirect=True)
def test_sort_boxes_example_puts_every_cube_in_its_bin_once(sim_cell: SimCell) -> None:
    op, _ = sim_cell.run("sort_boxes")
    assert op_state(op) == "SUCCEEDED", op
    w = sim_cell.world
    for name in ("red", "green", "blue"):
        bin_xy = np.array(w.place(f"bin_{name}").position[:2])
        p = w.object_pose(name).translation()
        assert np.linalg.norm(p[:2] - bin_xy) < 0.01, name
        assert abs(p[2] - w.object(name).size / 2) < 0.002, name
    # Run again: the located poses say every cube is sorted, so nothing moves.
    sorted_at = w.tick
    sim_cell.client.delete(op.name)
    op, _ = sim_cell.run("sort_boxes", fresh=False)
    assert op_state(op) == "SUCCEEDED", op
    assert w.tick == sorted_at


@pytest.mark.parametrize("sim_cell", [("pick_and_place", Mode.FAST_PREVIEW)], indirect=True)
def test_retry_grasp_example_misses_once_then_places_the_box(sim_cell: SimCell) -> None:
    op, _ = sim_cell.run("retry_grasp")
    assert op_state(op) == "SUCCEEDED", op
    assert result(op) == 1  # the second attempt (counter 1) held the box
    placed = sim_pb2.PlaceResult()
    blackboard_value(sim_cell, op, "placed").Unpack(placed)
    assert placed.position_error < 0.01


@pytest.mark.parametrize("sim_cell", [("pick_and_place", Mode.FAST_PREVIEW)], indirect=True)
def test_retry_grasp_falls_back_when_every_attempt_misses(sim_cell: SimCell) -> None:
    text = (EXAMPLES / "retry_grasp.textproto").read_text()
    # Every attempt descends on the stale estimate.
    text = text.replace("attempt == 0 ? estimate_x : located.pose.position.x", "estimate_x")
    op = sim_cell.client.create(text_format.Parse(text, BehaviorTree()))
    sim_cell.start(op.name)
    op = sim_cell.client.wait_stopped(op.name, timeout=60)
    assert op_state(op) == "FAILED"
    why = ExtendedStatus()
    assert blackboard_value(sim_cell, op, "why").Unpack(why)
    assert why.title == "could not grasp the box in 3 attempts"
    assert "fallback 'grasp or give up'" in error_status(op).title
    assert sim_cell.world.holding is None
    np.testing.assert_allclose(
        sim_cell.world.arm_positions(), sim_cell.world.scene.arm_home, atol=1e-9
    )
