"""The demo in each mode: where the box ends, determinism, snapshots."""

from __future__ import annotations

import numpy as np
import pytest
from executive_pb.executive.v1 import sim_pb2

from sim.station import Mode
from sim.world import World
from tests.sim.conftest import TARGET, call, digest, pick_and_place, run, world

MODES = [Mode.REALITY, Mode.PREVIEW, Mode.FAST_PREVIEW]


@pytest.fixture(scope="module")
def finished() -> dict[Mode, tuple[World, sim_pb2.PlaceResult]]:
    """The demo run once per mode, shared by the tests that only read the outcome."""
    out = {}
    for mode in MODES:
        w = world(mode)
        out[mode] = (w, run(pick_and_place(w)))
    return out


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.name)
def test_box_ends_on_target_resting_on_the_table(finished, mode: Mode) -> None:
    w, placed = finished[mode]
    X = w.object_pose("box")
    p = X.translation()
    assert np.linalg.norm(p[:2] - TARGET[:2]) < 0.01
    assert placed.position_error == pytest.approx(np.linalg.norm(p[:2] - TARGET[:2]))
    assert abs(p[2] - 0.025) < 0.001  # bottom face on the table top (z = 0)
    assert X.rotation().matrix()[2, 2] > 0.999  # upright
    assert w.holding is None
    if mode is Mode.REALITY:  # and it stays there: resting, not sliding or sinking
        later = world(mode)  # a copy, so the shared world stays as the demo left it
        later.restore(w.snapshot())
        later.step(50)
        assert np.linalg.norm(later.object_pose("box").translation() - p) < 1e-4


def test_preview_modes_reach_the_same_place_as_reality(finished) -> None:
    reality = finished[Mode.REALITY][0].object_pose("box").translation()
    preview = finished[Mode.PREVIEW][0].object_pose("box").translation()
    fast = finished[Mode.FAST_PREVIEW][0].object_pose("box").translation()
    assert np.linalg.norm(preview - reality) < 0.01
    np.testing.assert_array_equal(preview, fast)  # the same kinematics, with or without view


@pytest.mark.parametrize("mode", [Mode.REALITY, Mode.FAST_PREVIEW], ids=lambda m: m.name)
def test_two_runs_end_bit_identical(finished, mode: Mode) -> None:
    first = finished[mode][0]
    again = world(mode)
    run(pick_and_place(again))
    assert digest(again) == digest(first)
    assert again.snapshot().SerializeToString() == first.snapshot().SerializeToString()


@pytest.mark.parametrize("mode", [Mode.REALITY, Mode.FAST_PREVIEW], ids=lambda m: m.name)
def test_snapshot_restore_continue_equals_an_uninterrupted_run(finished, mode: Mode) -> None:
    uninterrupted = finished[mode][0]
    w = world(mode)
    run(call(w, "sim.pick", sim_pb2.PickParams(object="box")))
    snap = sim_pb2.WorldSnapshot.FromString(w.snapshot().SerializeToString())
    restored = world(mode)  # a fresh world, as after a restart
    restored.restore(snap)
    assert restored.tick == snap.tick > 0 and restored.holding == "box"
    run(call(restored, "sim.place", sim_pb2.PlaceParams(object="box", place="target")))
    assert digest(restored) == digest(uninterrupted)


@pytest.mark.parametrize("mode", [Mode.REALITY, Mode.FAST_PREVIEW], ids=lambda m: m.name)
def test_snapshot_mid_motion_continues_bit_identically(mode: Mode) -> None:
    w = world(mode)
    run(call(w, "sim.pick", sim_pb2.PickParams(object="box")))
    motion = w.begin_joints(np.array(w.scene.arm_home))
    w.step(15)
    snap = w.snapshot()
    w.step(30)
    assert w.tick < motion.end_tick  # the snapshot and the comparison fall inside the motion
    restored = world(mode)
    restored.restore(snap)
    restored.step(30)
    assert digest(restored) == digest(w)
    assert digest(restored) != digest(world(mode))  # it moved: the comparison can fail


def test_snapshot_of_another_scene_is_refused() -> None:
    from sim.errors import SnapshotMismatch

    snap = world(Mode.FAST_PREVIEW).snapshot()
    with pytest.raises(SnapshotMismatch):
        world(Mode.FAST_PREVIEW, "sort_boxes").restore(snap)
    with pytest.raises(SnapshotMismatch):
        world(Mode.REALITY).restore(snap)


def test_the_plain_state_round_trips_through_its_snapshot_bit_for_bit() -> None:
    from sim.snapshot import state_from_proto, state_to_proto

    w = world(Mode.REALITY)
    run(call(w, "sim.pick", sim_pb2.PickParams(object="box")))
    w.begin_joints(np.array(w.scene.arm_home))
    w.step(7)  # mid-motion, holding the box
    state = w.state()
    assert state.tick == w.tick and state.grasp is not None and state.grasp.name == "box"
    again = state_from_proto(
        sim_pb2.WorldSnapshot.FromString(state_to_proto(state).SerializeToString())
    )
    assert state_to_proto(again) == state_to_proto(state) == w.snapshot()
    other = world(Mode.REALITY)
    other.set_state(again)
    assert digest(other) == digest(w)
    other.step(20)
    w.step(20)
    assert digest(other) == digest(w)


def test_the_snapshot_module_knows_no_world() -> None:
    import ast
    from pathlib import Path

    import sim.snapshot

    tree = ast.parse(Path(sim.snapshot.__file__).read_text())
    imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert "sim.world" not in imported and "sim.state" in imported


@pytest.mark.parametrize("mode", [Mode.REALITY, Mode.FAST_PREVIEW], ids=lambda m: m.name)
def test_a_served_cell_reuses_its_world_for_the_same_scene_bit_identically(
    finished, mode: Mode
) -> None:
    from executive.world import WorldHost

    host = WorldHost("pick_and_place", run_in_thread=True)
    first = host.prepare("pick_and_place", int(mode))
    run(pick_and_place(first))
    again = host.prepare("pick_and_place", int(mode))
    assert again is first and again.tick == 0  # reset, not rebuilt
    run(pick_and_place(again))
    assert digest(again) == digest(finished[mode][0])
    assert host.prepare("sort_boxes", int(mode)) is not first  # another scene: built anew


def test_a_kinematic_motion_jumps_to_its_end_exactly_as_ticks_would() -> None:
    from sim.driver import run_motion

    jumped, ticked = world(Mode.FAST_PREVIEW), world(Mode.FAST_PREVIEW)
    run(call(jumped, "sim.pick", sim_pb2.PickParams(object="box")))
    run(call(ticked, "sim.pick", sim_pb2.PickParams(object="box")))
    for w, one_tick_at_a_time in ((jumped, False), (ticked, True)):
        motion = w.begin_joints(np.array(w.scene.arm_home))
        steps = 0
        while not w.finished(motion):
            w.step() if one_tick_at_a_time else w.step_motion(motion)
            steps += 1
        assert steps == (motion.end_tick - (w.tick - steps) if one_tick_at_a_time else 1)
    assert digest(jumped) == digest(ticked) and jumped.holding == "box"
    run(run_motion(jumped, jumped.begin_gripper(close=False)))  # through the driver too
    run(run_motion(ticked, ticked.begin_gripper(close=False)))
    assert digest(jumped) == digest(ticked)
