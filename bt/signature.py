"""Parameterisable trees (wire contract §5.23): a tree's `description` as its signature.

A tree whose `description` (an `intrinsic_proto.skills.Skill`) is set declares a parameter
message, a return value message and resource slots. The message types travel with it, as
descriptor sets; :func:`signature_of` builds them into the default descriptor pool (where CEL
and `Any` unpacking find every other type), so that the parameters on the blackboard (`params`)
and the result are real messages of the declared types. Building is idempotent: a file already
in the pool with the same content is taken as it is, the protobuf runtime's own well-known
files are always taken as they are, and a file that differs from one of the same name already
known is refused (it would redefine a type the executive knows). A restarted executive builds
them again when it folds the tree.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

from executive_pb.intrinsic.executive import behavior_tree_pb2
from executive_pb.intrinsic.skills import skills_pb2
from google.protobuf import any_pb2, descriptor_pb2, descriptor_pool, message_factory
from google.protobuf.message import DecodeError, Message

from bt.cel import CelEvaluationError, compile_expression

BehaviorTree = behavior_tree_pb2.BehaviorTree
WRAPPER_PREFIX = "google.protobuf."
PARAMS_KEY = "params"  # the blackboard key of a parameterised tree's parameters (§5.23)
_RUNTIME_FILES = "google/protobuf/"


class SignatureError(ValueError):
    """The description cannot be built, or a value does not match it."""


@dataclass(frozen=True, slots=True)
class TreeSignature:
    """What a parameterisable tree declares; "" for an undeclared message."""

    skill_id: str
    parameter_type: str
    return_type: str
    resource_slots: tuple[str, ...]
    description: skills_pb2.Skill


def signature_of(tree: BehaviorTree) -> TreeSignature | None:
    """The tree's signature (its types built), None when it has no `description`.

    Raises:
        SignatureError: a declared message cannot be built from its descriptor set.
    """
    if not tree.HasField("description"):
        return None
    return _signature(tree.description.SerializeToString(deterministic=True))


@functools.lru_cache(maxsize=256)
def _signature(serialized: bytes) -> TreeSignature:
    description = skills_pb2.Skill.FromString(serialized)
    params = description.parameter_description
    returns = description.return_value_description
    for name, files, what in (
        (params.parameter_message_full_name, params.parameter_descriptor_fileset, "parameter"),
        (returns.return_value_message_full_name, returns.descriptor_fileset, "return value"),
    ):
        if name:
            _build(files, name, what)
    return TreeSignature(
        skill_id=description.id,
        parameter_type=params.parameter_message_full_name,
        return_type=returns.return_value_message_full_name,
        resource_slots=tuple(sorted(description.resource_selectors)),
        description=description,
    )


def _build(files: descriptor_pb2.FileDescriptorSet, full_name: str, what: str) -> None:
    pool = descriptor_pool.Default()
    pending = {f.name: f for f in files.file}
    while pending:
        ready = [f for f in pending.values() if not any(d in pending for d in f.dependency)]
        progress = False
        for file in ready:
            missing = [d for d in file.dependency if not _known(d)]
            if missing:
                raise SignatureError(
                    f"{what} descriptor set: {file.name} imports {', '.join(missing)}, which "
                    "the set does not contain"
                )
            _add(pool, file, what)
            del pending[file.name]
            progress = True
        if not progress:
            raise SignatureError(f"{what} descriptor set: its files import each other in a cycle")
    try:
        pool.FindMessageTypeByName(full_name)
    except KeyError:
        raise SignatureError(
            f"{what} message {full_name} is not in the description's descriptor set"
        ) from None


def _known(file_name: str) -> bool:
    try:
        descriptor_pool.Default().FindFileByName(file_name)
    except KeyError:
        return False
    return True


def _add(
    pool: descriptor_pool.DescriptorPool, file: descriptor_pb2.FileDescriptorProto, what: str
) -> None:
    incoming = descriptor_pb2.FileDescriptorProto()
    incoming.CopyFrom(file)
    incoming.ClearField("source_code_info")
    if _known(file.name):
        if file.name.startswith(_RUNTIME_FILES):
            return  # the runtime's own copy of a well-known file stands for it
        present = descriptor_pb2.FileDescriptorProto()
        pool.FindFileByName(file.name).CopyToProto(present)
        if present != incoming:
            raise SignatureError(
                f"{what} descriptor set: {file.name} differs from the file of that name this "
                "executive knows"
            )
        return
    try:
        pool.Add(incoming)
    except TypeError as exc:  # a symbol defined elsewhere already
        raise SignatureError(f"{what} descriptor set: {file.name} cannot be built: {exc}") from None


def message_class(full_name: str) -> type[Message]:
    """The class of a message type built by :func:`signature_of` (or known anyway)."""
    return message_factory.GetMessageClass(
        descriptor_pool.Default().FindMessageTypeByName(full_name)
    )


def type_name(packed: any_pb2.Any) -> str:
    """An `Any`'s type: the text after the last `/` of its URL (§5.21)."""
    return packed.type_url.rsplit("/", 1)[-1]


def check_parameters(signature: TreeSignature | None, parameters: any_pb2.Any | None) -> None:
    """`StartOperationRequest.parameters` against the declaration (§5.8, §5.23).

    Raises:
        SignatureError: missing when declared, given when not, of another type, or bytes
            that do not parse as the declared message; the message names both types.
    """
    declared = signature.parameter_type if signature is not None else ""
    if not declared:
        if parameters is not None:
            raise SignatureError(
                f"the tree declares no parameter message, but parameters of type "
                f"{type_name(parameters)} were given"
            )
        return
    if parameters is None:
        raise SignatureError(f"the tree takes parameters of type {declared}; none were given")
    given = type_name(parameters)
    if given != declared:
        raise SignatureError(f"the tree takes parameters of type {declared}, not {given}")
    try:
        message_class(declared).FromString(parameters.value)
    except DecodeError as exc:
        raise SignatureError(
            f"the parameters do not parse as {declared} (type given: {given}): {exc}"
        ) from None


def tree_result(tree: BehaviorTree, variables: dict[str, any_pb2.Any]) -> any_pb2.Any:
    """The value of the tree's `return_value_expression`, of the declared type if any (§5.23).

    A plain CEL value is wrapped when the declared type is a `google.protobuf` wrapper.

    Raises:
        CelError: evaluation failed, or the value is not of the declared type (the message
            names both types).
    """
    program = compile_expression(tree.return_value_expression)
    result = program.evaluate_any(variables)
    signature = signature_of(tree)
    declared = signature.return_type if signature is not None else ""
    if not declared or type_name(result) == declared:
        return result
    if declared.startswith(WRAPPER_PREFIX) and type_name(result).startswith(WRAPPER_PREFIX):
        wrapped = _rewrap(result, declared)
        if wrapped is not None:
            return wrapped
    detail = f"the return value is a {type_name(result)}, the tree declares {declared}"
    raise CelEvaluationError(detail, source=program.source, detail=detail)


def _rewrap(result: any_pb2.Any, declared: str) -> any_pb2.Any | None:
    """A wrapped plain value in the declared wrapper (int → Int32Value, ...), if it fits."""
    cls = message_class(declared)
    source = message_class(type_name(result)).FromString(result.value)
    plain = getattr(source, "value", None)
    try:
        wrapped = cls(value=plain)
    except (TypeError, ValueError):
        return None
    packed = any_pb2.Any()
    packed.Pack(wrapped)
    return packed
