"""Running a motion from asyncio, one tick per step, yielding to the event loop between ticks.

A tick is a short synchronous step (about 1 ms of wall time in REALITY at 10 ms ticks, far less
in the kinematic modes), so the loop is never held longer than that. With
`world.run_in_thread` the whole motion runs in one worker-thread call instead, tick by tick
with the same checks between ticks (handing each tick to the thread pool and back cost about as
much as the physics); the REALITY diagram has no Python systems and `AdvanceTo(...,
interruptible=False)` does not take the GIL, so the loop thread keeps running meanwhile. A
kinematic world without a view jumps to a motion's end where that is exact
(`World.step_motion`).
"""

from __future__ import annotations

import asyncio
import threading
import time
from collections.abc import Callable

from sim.world import Motion, World


class MotionStopped(Exception):
    """The motion was stopped on request; the arm holds where it was."""


async def run_motion(
    world: World,
    motion: Motion,
    *,
    should_stop: Callable[[], bool] = lambda: False,
    watch_grasp: bool = False,
) -> None:
    """Step `world` until `motion` is finished.

    `should_stop` is asked before every tick; when it says yes the world halts (arm and fingers
    hold their positions from that tick) and MotionStopped is raised. With `watch_grasp` the
    held object is checked after every tick (ObjectDropped). Raises the world's SimErrors."""
    if world.run_in_thread and world.realtime_rate <= 0:
        await _run_in_thread(world, motion, should_stop, watch_grasp)
        return
    start_tick, start_wall = world.tick, time.monotonic()
    while not world.finished(motion):
        if should_stop():
            world.halt()
            raise MotionStopped(f"stopped at tick {world.tick}")
        if world.run_in_thread:
            await asyncio.to_thread(world.step)
        else:
            world.step_motion(motion)
            await asyncio.sleep(0)
        if watch_grasp:
            world.check_grasp()
        if world.realtime_rate > 0:
            simulated = (world.tick - start_tick) * world.tick_seconds
            ahead = simulated / world.realtime_rate - (time.monotonic() - start_wall)
            if ahead > 0:
                await asyncio.sleep(ahead)


async def _run_in_thread(
    world: World, motion: Motion, should_stop: Callable[[], bool], watch_grasp: bool
) -> None:
    abandoned = threading.Event()  # the awaiting task was cancelled: stop at the next tick

    def stop_requested() -> bool:
        return abandoned.is_set() or should_stop()

    try:
        await asyncio.to_thread(_step_until_finished, world, motion, stop_requested, watch_grasp)
    except asyncio.CancelledError:
        abandoned.set()
        raise


def _step_until_finished(
    world: World, motion: Motion, should_stop: Callable[[], bool], watch_grasp: bool
) -> None:
    """The loop of `run_motion`, run in a worker thread."""
    while not world.finished(motion):
        if should_stop():
            world.halt()
            raise MotionStopped(f"stopped at tick {world.tick}")
        world.step_motion(motion)
        if watch_grasp:
            world.check_grasp()
