"""Failures come out as SkillErrors with clear titles and stable codes."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from executive_pb.executive.v1 import sim_pb2

from sim import errors
from sim.scene import load_scene
from sim.station import Mode
from sim.world import World
from skills import SkillContext, SkillError
from skills.sim import COMPONENT
from tests.sim.conftest import SKILLS, call, run, world

KINEMATIC_AND_REAL = [Mode.FAST_PREVIEW, Mode.REALITY]


def failure(w: World, skill_id: str, params) -> SkillError:
    with pytest.raises(SkillError) as caught:
        run(call(w, skill_id, params))
    assert caught.value.status.status_code.component == COMPONENT
    return caught.value


def test_unknown_object() -> None:
    w = world(Mode.FAST_PREVIEW)
    for skill_id, params in [
        ("sim.pick", sim_pb2.PickParams(object="anvil")),
        ("sim.locate", sim_pb2.LocateParams(object="anvil")),
        ("sim.place", sim_pb2.PlaceParams(object="anvil", place="target")),
    ]:
        error = failure(w, skill_id, params)
        assert error.status.title == "unknown object 'anvil'"
        assert error.status.status_code.code == errors.UnknownObject.code
        assert "box" in error.status.user_report.message  # names what the scene has
    assert w.tick == 0  # nothing moved


def test_unknown_place() -> None:
    error = failure(
        world(Mode.FAST_PREVIEW), "sim.place", sim_pb2.PlaceParams(object="box", place="moon")
    )
    assert error.status.title == "unknown place 'moon'"


@pytest.mark.parametrize("mode", KINEMATIC_AND_REAL, ids=lambda m: m.name)
def test_unreachable_pose(mode: Mode) -> None:
    w = world(mode)
    params = sim_pb2.MoveToPoseParams()
    params.target.position.x, params.target.position.z = 1.6, 0.2
    error = failure(w, "sim.move_to_pose", params)
    assert error.status.title.startswith("unreachable pose")
    assert "(1.600, 0.000, 0.200)" in error.status.title
    assert error.status.status_code.code == errors.UnreachablePose.code
    assert w.tick == 0


def test_an_object_out_of_reach_cannot_be_picked() -> None:
    scene = load_scene("pick_and_place")
    far = dataclasses.replace(scene.objects[0], position=[1.5, 0.0, 0.025])
    w = World(dataclasses.replace(scene, objects=[far]), Mode.FAST_PREVIEW)
    error = failure(w, "sim.pick", sim_pb2.PickParams(object="box"))
    assert error.status.title.startswith("unreachable pose")
    assert w.tick == 0  # fails before the gripper opens


@pytest.mark.parametrize("mode", KINEMATIC_AND_REAL, ids=lambda m: m.name)
def test_closing_on_nothing_is_a_missed_grasp(mode: Mode) -> None:
    w = world(mode)
    error = failure(w, "sim.close_gripper", sim_pb2.CloseGripperParams())
    assert error.status.title == "grasp missed: the gripper closed on nothing"
    assert error.status.status_code.code == errors.GraspMissed.code
    assert w.holding is None and w.opening() < 0.005


@pytest.mark.parametrize("mode", KINEMATIC_AND_REAL, ids=lambda m: m.name)
def test_closing_on_the_box_holds_it(mode: Mode) -> None:
    w = world(mode)
    X = w.object_pose("box")
    params = sim_pb2.MoveToPoseParams(approach_offset=0.1)
    p = X.translation()
    params.target.position.x, params.target.position.y, params.target.position.z = p
    run(call(w, "sim.move_to_pose", params))
    held = run(call(w, "sim.close_gripper", sim_pb2.CloseGripperParams()))
    assert held.holding == "box"
    assert held.opening == pytest.approx(0.05, abs=0.004)  # squeezing the 5 cm cube


@pytest.mark.parametrize("mode", KINEMATIC_AND_REAL, ids=lambda m: m.name)
def test_a_box_too_heavy_for_the_squeeze_drops(mode: Mode) -> None:
    scene = load_scene("pick_and_place")
    heavy = dataclasses.replace(scene.objects[0], mass=12.0)  # 118 N > 2 * mu * 40 N
    w = World(dataclasses.replace(scene, objects=[heavy]), mode)
    error = failure(w, "sim.pick", sim_pb2.PickParams(object="box"))
    assert error.status.title == "object dropped: 'box' slipped out of the gripper"
    assert error.status.status_code.code == errors.ObjectDropped.code
    assert w.holding is None
    assert w.object_pose("box").translation()[2] < 0.03  # it stayed on (or fell to) the table
    q = w.arm_positions()
    w.step(20)  # the arm was halted where the drop was noticed
    np.testing.assert_allclose(w.arm_positions(), q, atol=2e-3)


def test_placing_what_is_not_held() -> None:
    error = failure(
        world(Mode.FAST_PREVIEW), "sim.place", sim_pb2.PlaceParams(object="box", place="target")
    )
    assert error.status.title == "not holding 'box'"


def test_a_place_needs_a_target() -> None:
    w = world(Mode.FAST_PREVIEW)
    run(call(w, "sim.pick", sim_pb2.PickParams(object="box")))
    error = failure(w, "sim.place", sim_pb2.PlaceParams(object="box"))
    assert "place needs a target" in error.status.title


def test_joint_targets_outside_the_limits_are_refused() -> None:
    params = sim_pb2.MoveJointsParams(positions=[0, 0, 0, 3.0, 0, 0, 0])
    error = failure(world(Mode.FAST_PREVIEW), "sim.move_joints", params)
    assert "outside the arm's limits" in error.status.title


def test_a_skill_without_a_world_says_so() -> None:
    skill = SKILLS["sim.locate"]
    with pytest.raises(SkillError) as caught:
        run(
            skill.execute(
                sim_pb2.LocateParams(object="box"), SkillContext(call_id="c", skill_id=skill.id)
            )
        )
    assert caught.value.status.title == "sim.locate needs a simulated world"
