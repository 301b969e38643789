"""The `sim.*` skills: they move the operation's simulated World (`SkillContext.world`).

`sim_skills()` gives one instance of each for registration. With `sim_skills(world)` the skills
fall back to that world when the context brings none; `world` may also be a callable returning
the world in use (`executive.world.WorldHost.current`), for an executive that rebuilds it.
"""

from __future__ import annotations

from skills.base import Skill
from skills.sim.arm import MoveJointsSkill, MoveToPoseSkill
from skills.sim.common import COMPONENT, SimSkill, WorldSource
from skills.sim.gripper import CloseGripperSkill, OpenGripperSkill
from skills.sim.objects import LocateSkill, PickSkill, PlaceSkill

SKILL_TYPES: tuple[type[SimSkill], ...] = (
    MoveToPoseSkill,
    MoveJointsSkill,
    OpenGripperSkill,
    CloseGripperSkill,
    LocateSkill,
    PickSkill,
    PlaceSkill,
)


def sim_skills(world: WorldSource | None = None) -> list[Skill]:
    return [skill_type(world) for skill_type in SKILL_TYPES]


__all__ = ["COMPONENT", "SKILL_TYPES", "WorldSource", "sim_skills"]
