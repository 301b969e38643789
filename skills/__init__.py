"""Skills: the interface task nodes call, the registry, and the built-in skills."""

from skills.base import Skill, SkillCanceled, SkillContext, SkillError, skill_status
from skills.builtin import builtin_skills
from skills.registry import SkillRegistry, UnknownSkillError

__all__ = [
    "Skill",
    "SkillCanceled",
    "SkillContext",
    "SkillError",
    "SkillRegistry",
    "UnknownSkillError",
    "builtin_skills",
    "skill_status",
]
