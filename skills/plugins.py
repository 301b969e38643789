"""Skills from outside this repository: installed packages and `module:attribute` references.

A package declares skills under the entry-point group `executive.skills`; each entry point, like
each `--skills module:attribute`, names a Skill subclass, a Skill instance, or a factory (any other
callable) returning one skill or several. A plug-in that cannot be loaded or is malformed raises
`PluginError` naming it: an executive does not start with half of its skills.
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Iterable
from importlib.metadata import entry_points

from google.protobuf.message import Message

from skills.base import Skill
from skills.registry import SkillRegistry

ENTRY_POINT_GROUP = "executive.skills"


class PluginError(Exception):
    """A skill plug-in cannot be used; the message names it and says why."""


def load_reference(reference: str) -> object:
    """The object `module:attribute` (attribute may be dotted) names."""
    module_name, sep, attribute = reference.partition(":")
    if not sep or not module_name or not attribute:
        raise PluginError(f"skill plug-in {reference!r}: expected module:attribute")
    try:
        target: object = importlib.import_module(module_name)
    except Exception as exc:  # any error of the plug-in's own import is the plug-in's fault
        raise PluginError(
            f"skill plug-in {reference!r}: cannot import {module_name}: {type(exc).__name__}: {exc}"
        ) from exc
    for part in attribute.split("."):
        try:
            target = getattr(target, part)
        except AttributeError:
            raise PluginError(
                f"skill plug-in {reference!r}: {module_name} has no attribute {attribute}"
            ) from None
    return target


def skills_of(target: object, origin: str) -> list[Skill]:
    """The skills `target` stands for: a Skill class (instantiated), an instance, or a factory."""
    try:
        if inspect.isclass(target):
            if not issubclass(target, Skill):
                raise PluginError(f"skill plug-in {origin}: {target.__name__} is not a Skill")
            found: object = target()
        elif isinstance(target, Skill) or not callable(target):
            found = target
        else:
            found = target()
    except PluginError:
        raise
    except Exception as exc:
        raise PluginError(
            f"skill plug-in {origin}: creating its skills raised {type(exc).__name__}: {exc}"
        ) from exc
    items = [found] if isinstance(found, Skill) else found
    if not isinstance(items, Iterable):
        raise PluginError(f"skill plug-in {origin}: gives {type(found).__name__}, not skills")
    skills = list(items)
    for skill in skills:
        check_skill(skill, origin)
    return skills


def check_skill(skill: object, origin: str) -> None:
    """Refuse what the executive could not call: no id, parameter or return types not messages."""
    if not isinstance(skill, Skill):
        raise PluginError(f"skill plug-in {origin}: {skill!r} is not a Skill")
    name = type(skill).__name__
    skill_id = getattr(skill, "id", None)
    if not isinstance(skill_id, str) or not skill_id:
        raise PluginError(f"skill plug-in {origin}: {name} has no id")
    for what in ("parameter_type", "return_type"):
        declared = getattr(skill, what)
        if declared is not None and not (
            inspect.isclass(declared) and issubclass(declared, Message)
        ):
            raise PluginError(
                f"skill plug-in {origin}: skill {skill_id} has a {what} that is not a protobuf "
                f"message class: {declared!r}"
            )


def entry_point_skills() -> list[tuple[str, list[Skill]]]:
    """(origin, skills) of every installed entry point of the group `executive.skills`."""
    found: list[tuple[str, list[Skill]]] = []
    for point in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda p: p.name):
        dist = point.dist.name if point.dist is not None else "?"
        origin = f"{point.name} = {point.value} (entry point of {dist})"
        try:
            target = point.load()
        except Exception as exc:
            raise PluginError(
                f"skill plug-in {origin}: cannot load: {type(exc).__name__}: {exc}"
            ) from exc
        found.append((origin, skills_of(target, origin)))
    return found


def reference_skills(reference: str) -> list[Skill]:
    return skills_of(load_reference(reference), repr(reference))


def register_plugins(
    registry: SkillRegistry, references: Iterable[str] = (), *, installed: bool = True
) -> None:
    """Add the installed plug-ins (unless `installed` is false) and each reference's skills."""
    groups = entry_point_skills() if installed else []
    groups += [(repr(reference), reference_skills(reference)) for reference in references]
    for origin, skills in groups:
        for skill in skills:
            if skill.id in registry:
                raise PluginError(
                    f"skill plug-in {origin}: skill id {skill.id!r} is already registered"
                )
            registry.register(skill)
