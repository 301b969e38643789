"""Stepping: cancellation, the worker-thread option, the event loop staying responsive."""

from __future__ import annotations

import asyncio
import time

import numpy as np
import pytest
from executive_pb.executive.v1 import sim_pb2

from sim.station import Mode
from skills import SkillCanceled
from tests.sim.conftest import call, context, digest, pick_and_place, run, world


async def cancel_after(ticks: int, w, skill_id: str, params) -> int:
    """Run the skill, request cancellation once `ticks` ticks have passed; the tick then."""
    ctx = context(w, skill_id)
    task = asyncio.create_task(call(w, skill_id, params, ctx))
    while w.tick < ticks:  # noqa: ASYNC110 - polling the world, which has no event to wait on
        await asyncio.sleep(0)
    ctx.cancel_requested.set()
    asked_at = w.tick
    with pytest.raises(SkillCanceled):
        await task
    return asked_at


@pytest.mark.parametrize("mode", [Mode.REALITY, Mode.PREVIEW], ids=lambda m: m.name)
def test_cancel_mid_motion_stops_the_arm_within_a_tick(mode: Mode) -> None:
    # PREVIEW paced (as when watched) steps tick by tick; unpaced it jumps to a motion's end.
    w = world(mode, realtime_rate=20.0) if mode.kinematic else world(mode)
    params = sim_pb2.MoveJointsParams(positions=[0.8, 0.6, 0.0, 1.2, 0.0, 1.0, 0.0])
    asked_at = run(cancel_after(30, w, "sim.move_joints", params))
    assert w.tick - asked_at <= 1
    moving = np.abs(w.arm_velocities()).max()
    q_stop = w.arm_positions()
    assert np.abs(q_stop - np.array(w.scene.arm_home)).max() > 0.05  # it was under way
    w.step(50)
    assert np.abs(w.arm_velocities()).max() < 1e-3  # still
    assert np.abs(w.arm_positions() - q_stop).max() < 0.01  # where it stopped (PD settles)
    if mode.kinematic:
        np.testing.assert_array_equal(w.arm_positions(), q_stop)
    else:
        assert moving > 0.05  # the stop was mid-motion, not after it


@pytest.mark.parametrize("run_in_thread", [False, True], ids=["inline", "thread"])
def test_fast_preview_computes_each_motion_at_once_and_cancels_between_motions(
    run_in_thread: bool,
) -> None:
    w = world(Mode.FAST_PREVIEW, run_in_thread=run_in_thread)
    ctx = context(w, "sim.pick")
    stepped: list[int] = []
    original = w.step

    def step(ticks: int = 1) -> None:
        stepped.append(ticks)
        original(ticks)
        ctx.cancel_requested.set()  # asked during the first motion

    w.step = step  # type: ignore[method-assign]
    with pytest.raises(SkillCanceled):
        run(call(w, "sim.pick", sim_pb2.PickParams(object="box"), ctx))
    # The open-gripper motion (0.65 s) was computed in one step, then the pick stopped.
    assert stepped == [65] and w.tick == 65


def test_stepping_in_a_worker_thread_gives_the_same_result() -> None:
    inline, threaded = world(Mode.FAST_PREVIEW), world(Mode.FAST_PREVIEW, run_in_thread=True)
    run(pick_and_place(inline))
    run(pick_and_place(threaded))
    assert digest(threaded) == digest(inline)


@pytest.mark.parametrize("run_in_thread", [False, True], ids=["inline", "thread"])
def test_the_event_loop_is_never_stalled_for_long(run_in_thread: bool) -> None:
    w = world(Mode.REALITY, run_in_thread=run_in_thread)

    async def main() -> float:
        gaps: list[float] = []
        stop = asyncio.Event()

        async def heartbeat() -> None:
            last = time.perf_counter()
            while not stop.is_set():
                await asyncio.sleep(0.001)
                now = time.perf_counter()
                gaps.append(now - last)
                last = now

        beat = asyncio.create_task(heartbeat())
        await call(w, "sim.pick", sim_pb2.PickParams(object="box"))
        stop.set()
        await beat
        return max(gaps)

    # Measured on the 2-core machine: longest gap 17 ms inline (one IK plan, ~15 ms, is the
    # longest synchronous stretch, not a motion), 10-11 ms with stepping and planning in a thread.
    assert run(main()) < (0.05 if run_in_thread else 0.1)
    assert w.holding == "box"


def test_realtime_pacing_slows_the_wall_clock_not_the_result() -> None:
    paced, free = world(Mode.FAST_PREVIEW, realtime_rate=4.0), world(Mode.FAST_PREVIEW)
    params = sim_pb2.MoveJointsParams(positions=[0.3, 0.3, 0.0, 1.5, 0.0, 1.3, 0.0])
    started = time.perf_counter()
    run(call(paced, "sim.move_joints", params))
    wall = time.perf_counter() - started
    run(call(free, "sim.move_joints", params))
    assert wall >= paced.time / 4.0 * 0.9
    assert digest(paced) == digest(free)
