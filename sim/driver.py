"""Running a motion from asyncio, one tick per step, yielding to the event loop between ticks.

A tick is a short synchronous step (about 1 ms of wall time in REALITY at 10 ms ticks, far less
in the kinematic modes), so the loop is never held longer than that. With
`world.run_in_thread` each tick runs in a worker thread instead (`asyncio.to_thread`); the
REALITY diagram has no Python systems and `AdvanceTo(..., interruptible=False)` does not take
the GIL, so the loop thread keeps running meanwhile.
"""

from __future__ import annotations

import asyncio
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
    start_tick, start_wall = world.tick, time.monotonic()
    while not world.finished(motion):
        if should_stop():
            world.halt()
            raise MotionStopped(f"stopped at tick {world.tick}")
        if world.run_in_thread:
            await asyncio.to_thread(world.step)
        else:
            world.step()
            await asyncio.sleep(0)
        if watch_grasp:
            world.check_grasp()
        if world.realtime_rate > 0:
            simulated = (world.tick - start_tick) * world.tick_seconds
            ahead = simulated / world.realtime_rate - (time.monotonic() - start_wall)
            if ahead > 0:
                await asyncio.sleep(ahead)
