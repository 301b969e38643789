"""What both ends of the Intrinsic skill protocol share (wire contract §8): skill ids and
id_versions, call names, a skill's `Skill` description, and message types built from one.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

from executive_pb.intrinsic.skills import skills_pb2

# The well-known types, in the default pool for `_well_known` (imported for that effect).
from google.protobuf import (  # noqa: F401
    any_pb2,
    descriptor_pb2,
    descriptor_pool,
    duration_pb2,
    empty_pb2,
    field_mask_pb2,
    message_factory,
    struct_pb2,
    timestamp_pb2,
    wrappers_pb2,
)
from google.protobuf.descriptor import FileDescriptor
from google.protobuf.message import Message

from skills.base import Skill

_PART = r"[A-Za-z_][A-Za-z0-9_]*"
_ID = re.compile(rf"^{_PART}(\.{_PART})+$")
# semver: MAJOR.MINOR.PATCH, optional -prerelease and +build.
_VERSION = re.compile(r"\.(\d+)\.(\d+)\.(\d+)(-[0-9A-Za-z.-]+)?(\+[0-9A-Za-z.-]+)?$")
DEFAULT_VERSION = "0.0.0"


def skill_id_of(id_version: str) -> str:
    """The id (`<package>.<name>`) of an id or an id_version; ValueError if it is neither."""
    match = _VERSION.search(id_version)
    skill_id = id_version[: match.start()] if match else id_version
    if not _ID.match(skill_id):
        raise ValueError(f"{id_version!r} is neither a skill id nor an id_version")
    return skill_id


def call_name(operation: str, call_id: str) -> str:
    """The skill server's operation name of one call (§8.6): derived from the log alone, so an
    executive finds the call again after a restart."""
    return f"executive/{operation}/{call_id}"


def file_set(files: Iterable[FileDescriptor]) -> descriptor_pb2.FileDescriptorSet:
    """The files and everything they import, transitively, each after the files it imports."""
    out = descriptor_pb2.FileDescriptorSet()
    seen: set[str] = set()

    def add(fd: FileDescriptor) -> None:
        if fd.name in seen:
            return
        seen.add(fd.name)
        for dep in fd.dependencies:
            add(dep)
        fd.CopyToProto(out.file.add())

    for fd in files:
        add(fd)
    return out


def describe(skill: Skill) -> skills_pb2.Skill:
    """The `Skill` message a skill server sends from GetSkillInfo (§8.8)."""
    package, _, name = skill.id.rpartition(".")
    version = skill.version or DEFAULT_VERSION
    out = skills_pb2.Skill(
        skill_name=name,
        package_name=package,
        id=skill.id,
        id_version=f"{skill.id}.{version}",
        display_name=skill.display_name or name,
        description=skill.description,
    )
    out.execution_options.supports_cancellation = skill.supports_cancellation
    if skill.parameter_type is not None:
        params = out.parameter_description
        params.parameter_message_full_name = skill.parameter_type.DESCRIPTOR.full_name
        params.parameter_descriptor_fileset.CopyFrom(
            file_set([skill.parameter_type.DESCRIPTOR.file])
        )
    if skill.return_type is not None:
        returns = out.return_value_description
        returns.return_value_message_full_name = skill.return_type.DESCRIPTOR.full_name
        returns.descriptor_fileset.CopyFrom(file_set([skill.return_type.DESCRIPTOR.file]))
    return out


def build_message_type(files: descriptor_pb2.FileDescriptorSet, full_name: str) -> type[Message]:
    """The class of message `full_name`, built from `files` in a descriptor pool of its own
    (never the default pool: a server's files may clash with ours, §8.8). The protobuf
    well-known types are there even when the set leaves them out. ValueError if it cannot be
    built."""
    by_name: dict[str, descriptor_pb2.FileDescriptorProto] = {}
    for file in files.file:
        by_name.setdefault(file.name, file)
    pool = descriptor_pool.DescriptorPool()
    added: set[str] = set()

    def add(name: str, path: tuple[str, ...]) -> None:
        if name in added:
            return
        if name in path:
            raise ValueError(f"the descriptor files import each other in a cycle: {name}")
        proto = by_name.get(name)
        if proto is None:
            proto = _well_known(name)
        for dep in proto.dependency:
            add(dep, (*path, name))
        pool.Add(proto)
        added.add(name)

    try:
        for name in by_name:
            add(name, ())
        return message_factory.GetMessageClass(pool.FindMessageTypeByName(full_name))
    except ValueError:
        raise
    except Exception as exc:  # the pool's errors have no common type across implementations
        raise ValueError(f"cannot build {full_name}: {type(exc).__name__}: {exc}") from exc


def _well_known(name: str) -> descriptor_pb2.FileDescriptorProto:
    if not name.startswith("google/protobuf/"):
        raise ValueError(f"the descriptor set lacks {name}")
    proto = descriptor_pb2.FileDescriptorProto()
    try:
        descriptor_pool.Default().FindFileByName(name).CopyToProto(proto)
    except KeyError:
        raise ValueError(f"the descriptor set lacks {name}") from None
    return proto
