"""A self-contained Meshcat HTML recording of a past sim run, from its log alone.

The world is built from the run's start checkpoint and its sim skill calls are performed again,
in the order the log has them, with the parameters the log recorded; after each call the world
is put to that call's checkpoint, so what is shown is what the log says happened even where a
re-execution would drift. Meshcat must live on the thread that creates it, so this runs
synchronously on the caller's thread.
"""

from __future__ import annotations

import asyncio
import contextlib
import gc
from dataclasses import dataclass

from executive_pb.executive.v1 import events_pb2 as ev

from executive.errors import PreconditionError


@dataclass(frozen=True)
class Recording:
    html: str
    calls: int  # sim skill calls shown
    ticks: int  # simulated ticks in the recording


def record_run(events: list[object], *, operation: str) -> Recording:
    """The recording of the operation whose stream is `events` (decoded, in order)."""
    from sim.scene import load_scene
    from sim.station import Mode
    from sim.view import start_meshcat
    from sim.world import World
    from skills.sim import sim_skills

    start = next(
        (
            e
            for e in events
            if isinstance(e, ev.WorldCheckpointed) and e.reason == ev.WorldCheckpointed.REASON_START
        ),
        None,
    )
    if start is None:
        raise PreconditionError(f"operation {operation} has no simulated run in the log")
    snapshot = start.snapshot
    mode = Mode(snapshot.mode)
    if mode is Mode.FAST_PREVIEW:
        mode = Mode.PREVIEW  # the same kinematic motion, with a view
    world = World(load_scene(snapshot.scene), mode, meshcat=start_meshcat())
    try:
        return _replay(world, snapshot, events, sim_skills(world))
    finally:
        # Meshcat aborts the process if it is destroyed on another thread: drop it here, now.
        del world
        gc.collect()


def _replay(world, snapshot, events: list[object], skill_list) -> Recording:  # type: ignore[no-untyped-def]
    from sim.station import Mode
    from skills import SkillContext

    if world.mode == Mode(snapshot.mode):
        world.restore(snapshot)
    skills = {skill.id: skill for skill in skill_list}
    started = {e.call_id: e for e in events if isinstance(e, ev.SkillCallStarted)}
    world.start_recording()
    shown = 0
    first_tick = world.tick
    for event in events:
        if not (
            isinstance(event, ev.WorldCheckpointed)
            and event.reason == ev.WorldCheckpointed.REASON_SKILL_FINISHED
        ):
            continue
        call = started.get(event.call_id)
        skill = skills.get(call.skill_id) if call is not None else None
        if call is None or skill is None:
            continue
        params = skill.parameter_type() if skill.parameter_type is not None else None
        if params is not None and call.parameters.type_url:
            call.parameters.Unpack(params)
        context = SkillContext(call_id=call.call_id, skill_id=call.skill_id, world=world)
        asyncio.run(_perform(skill.execute(params, context)))
        if world.mode == Mode(event.snapshot.mode):
            world.restore(event.snapshot)
        shown += 1
        del context
    return Recording(html=world.recording_html(), calls=shown, ticks=world.tick - first_tick)


async def _perform(execution: object) -> None:
    from skills import SkillError

    # A call that failed in the run fails again here; its checkpoint shows the result.
    with contextlib.suppress(SkillError):
        await execution  # type: ignore[misc]


__all__ = ["Recording", "record_run"]
