"""The registry of skills an executive can call, and their catalog descriptions."""

from __future__ import annotations

from collections.abc import Iterable

from executive_pb.executive.v1 import skill_catalog_pb2
from google.protobuf.descriptor import FileDescriptor
from google.protobuf.descriptor_pool import DescriptorPool

from skills.base import Skill
from skills.protocol import file_set


class UnknownSkillError(KeyError):
    def __init__(self, skill_id: str) -> None:
        super().__init__(skill_id)
        self.skill_id = skill_id

    def __str__(self) -> str:
        return f"unknown skill {self.skill_id!r}"


class SkillRegistry:
    """Skills by id. Implements the loader's `SkillSignatures` protocol."""

    def __init__(self, skills: Iterable[Skill] = ()) -> None:
        self._skills: dict[str, Skill] = {}
        for skill in skills:
            self.register(skill)

    def register(self, skill: Skill) -> None:
        if skill.id in self._skills:
            raise ValueError(f"skill {skill.id!r} is registered twice")
        self._skills[skill.id] = skill

    def get(self, skill_id: str) -> Skill:
        try:
            return self._skills[skill_id]
        except KeyError:
            raise UnknownSkillError(skill_id) from None

    def find(self, skill_id: str) -> Skill | None:
        """The skill, or None if no skill has that id."""
        return self._skills.get(skill_id)

    def __contains__(self, skill_id: object) -> bool:
        return skill_id in self._skills

    def ids(self) -> list[str]:
        return sorted(self._skills)

    def parameter_type(self, skill_id: str) -> str | None:
        skill = self._skills.get(skill_id)
        if skill is None:
            return None
        return skill.parameter_type.DESCRIPTOR.full_name if skill.parameter_type else ""

    def parameter_pool(self, skill_id: str) -> DescriptorPool | None:
        skill = self._skills.get(skill_id)
        if skill is None or skill.parameter_type is None:
            return None
        return skill.parameter_type.DESCRIPTOR.file.pool

    def describe(self, skill_id: str) -> skill_catalog_pb2.SkillDescription:
        skill = self.get(skill_id)
        desc = skill_catalog_pb2.SkillDescription(
            id=skill.id,
            description=skill.description,
            safely_repeatable=skill.safely_repeatable,
        )
        files: list[FileDescriptor] = []
        for message in (skill.parameter_type, skill.return_type):
            if message is not None:
                files.append(message.DESCRIPTOR.file)
        desc.parameter_type = (
            skill.parameter_type.DESCRIPTOR.full_name if skill.parameter_type else ""
        )
        desc.return_type = skill.return_type.DESCRIPTOR.full_name if skill.return_type else ""
        desc.descriptors.CopyFrom(file_set(files))
        return desc

    def catalog(self) -> list[skill_catalog_pb2.SkillDescription]:
        return [self.describe(skill_id) for skill_id in self.ids()]
