"""Validate an uploaded tree and make it addressable (wire contract §5.14).

`load_tree` returns a copy of the tree with every tree id and node id assigned and every
output-only field cleared, or raises `TreeValidationError` naming the tree and node at fault.
Everything that can be checked before running is checked here: structure, ids, every CEL
expression and parameter path, and every skill id with its parameter type.

A task node whose `skill_id` names no skill but a parameterisable tree (§5.23) that `trees`
knows (the executive's loaded operations) gets a copy of that tree as its
`called_tree_state`, its tree ids renamed to fresh ones (§5.14 allows it). The operation's own
loaded tree thus carries everything it runs, so its log stays complete when the called tree's
operation is deleted later.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Collection, Iterator
from dataclasses import dataclass
from typing import Protocol

from executive_pb.intrinsic.executive.behavior_call_pb2 import BehaviorCall
from google.protobuf.descriptor_pool import DescriptorPool
from google.protobuf.message import DecodeError
from google.protobuf.unknown_fields import UnknownFieldSet

from bt.cel import CelError, compile_condition, compile_expression
from bt.model import (
    BehaviorTree,
    Condition,
    Node,
    node_kind,
    own_conditions,
    slot_children,
    sub_conditions,
)
from bt.paths import PathError, parse_path
from bt.signature import SignatureError, signature_of
from bt.values import UnresolvableTypeError, duration_problem, unpack

TREE_ID_PATTERN = re.compile(r"[a-zA-Z0-9][a-zA-Z0-9_-]*")
MAX_NODES = 10_000

_SUB_CONDITIONS = ("all_of", "any_of")
_EXECUTE_CODE = 5  # TaskNode.execute_code, left out of the contract: we never run sent code


class SkillSignatures(Protocol):
    """What the loader needs to know about skills."""

    def parameter_type(self, skill_id: str) -> str | None:
        """The full name of the skill's parameter message, "" for none, None if unknown."""

    def parameter_pool(self, skill_id: str) -> DescriptorPool | None:
        """The descriptor pool of the skill's parameter message (a remote skill's types live in
        a pool of their own, §8.8); None for the default pool."""


TreeLookup = Callable[[str], BehaviorTree | None]
"""The loaded parameterisable tree whose `description.id` is the given id, None if none."""


def no_trees(skill_id: str) -> BehaviorTree | None:
    return None


class TreeValidationError(ValueError):
    """The tree cannot be loaded; names the tree and node at fault."""

    def __init__(self, message: str, *, tree_id: str = "", node_id: int | None = None) -> None:
        where = f"tree {tree_id!r}" if tree_id else "tree"
        if node_id is not None:
            where += f", node {node_id}"
        super().__init__(f"{where}: {message}")
        self.reason = message
        self.tree_id = tree_id
        self.node_id = node_id


@dataclass
class _Loader:
    skills: SkillSignatures
    new_tree_id: Callable[[], str]
    handles: tuple[str, ...] = ()  # the resource handles of the cell
    slots: tuple[str, ...] = ()  # the resource slots the operation's tree declares
    trees: TreeLookup = no_trees  # the parameterisable trees task nodes may call

    def __post_init__(self) -> None:
        self.tree_ids: set[str] = set()
        self.node_count = 0

    # -- trees and ids ---------------------------------------------------------------------

    def tree(self, tree: BehaviorTree) -> None:
        if tree.HasField("tree_id"):
            if not TREE_ID_PATTERN.fullmatch(tree.tree_id):
                raise TreeValidationError(
                    "tree_id must match [a-zA-Z0-9][a-zA-Z0-9_-]*", tree_id=tree.tree_id
                )
        else:
            tree.tree_id = self.new_tree_id()
        if tree.tree_id in self.tree_ids:
            raise TreeValidationError("tree_id is used by more than one tree", tree_id=tree.tree_id)
        self.tree_ids.add(tree.tree_id)
        tree.ClearField("state")
        tree.ClearField("blackboard_scope")
        if not tree.HasField("root"):
            raise TreeValidationError("the tree has no root node", tree_id=tree.tree_id)
        nodes = list(_nodes_of(tree.root))
        self._assign_node_ids(tree.tree_id, nodes)
        if tree.return_value_expression:
            self.cel(tree.return_value_expression, tree.tree_id, None, "return_value_expression")
        for node in nodes:
            self.node(tree.tree_id, node)

    def _assign_node_ids(self, tree_id: str, nodes: list[Node]) -> None:
        self.node_count += len(nodes)
        if self.node_count > MAX_NODES:
            raise TreeValidationError(f"the tree has more than {MAX_NODES} nodes", tree_id=tree_id)
        used: set[int] = set()
        for node in nodes:
            if node.HasField("id"):
                if node.id in used:
                    raise TreeValidationError("duplicate node id", tree_id=tree_id, node_id=node.id)
                used.add(node.id)
        next_id = 1
        for node in nodes:
            if not node.HasField("id"):
                while next_id in used:
                    next_id += 1
                node.id = next_id
                used.add(next_id)

    # -- nodes -----------------------------------------------------------------------------

    def node(self, tree_id: str, node: Node) -> None:
        for name in ("state", "failure_reason", "recovered"):
            node.ClearField(name)
        kind = node_kind(node)
        if not kind:
            raise TreeValidationError("the node has no node_type", tree_id=tree_id, node_id=node.id)
        check = getattr(self, f"_check_{kind}", None)
        if check is not None:
            check(tree_id, node)
        for path, cond in own_conditions(node).items():
            self.condition(cond, tree_id, node.id, path)

    def _check_selector(self, tree_id: str, node: Node) -> None:
        sel = node.selector
        if sel.children and sel.branches:
            raise self._error("a selector may not have both children and branches", tree_id, node)
        for branch in sel.branches:
            self._no_guard_on(branch.node, tree_id, "selector branch")

    def _check_fallback(self, tree_id: str, node: Node) -> None:
        fb = node.fallback
        if fb.children and fb.tries:
            raise self._error("a fallback may not have both children and tries", tree_id, node)
        for attempt in fb.tries:
            self._no_guard_on(attempt.node, tree_id, "fallback try")

    def _no_guard_on(self, child: Node, tree_id: str, where: str) -> None:
        if child.decorators.HasField("condition"):
            raise TreeValidationError(
                f"a node inside a {where} may not have a decorator condition",
                tree_id=tree_id,
                node_id=child.id,
            )

    def _check_branch(self, tree_id: str, node: Node) -> None:
        if not node.branch.HasField("if"):
            raise self._error("a branch node needs an `if` condition", tree_id, node)

    def _check_loop(self, tree_id: str, node: Node) -> None:
        loop = node.loop
        loop.ClearField("num_times")
        if not loop.HasField("do"):
            raise self._error("a loop node needs a `do` node", tree_id, node)
        if loop.WhichOneof("loop_type") == "for_each":
            if loop.HasField("max_times"):
                raise self._error("a for_each loop cannot have max_times", tree_id, node)
            gen = loop.for_each
            kind = gen.WhichOneof("for_each_generator_type")
            if kind is None:
                raise self._error(
                    "for_each needs protos or a generator_cel_expression", tree_id, node
                )
            if kind == "generator_cel_expression":
                self.cel(
                    gen.generator_cel_expression,
                    tree_id,
                    node.id,
                    "for_each.generator_cel_expression",
                )

    def _check_retry(self, tree_id: str, node: Node) -> None:
        node.retry.ClearField("num_tries")
        if not node.retry.HasField("child"):
            raise self._error("a retry node needs a child", tree_id, node)

    def _check_sub_tree(self, tree_id: str, node: Node) -> None:
        if not node.sub_tree.HasField("tree"):
            raise self._error("a sub_tree node needs a tree", tree_id, node)
        self.tree(node.sub_tree.tree)

    def _check_data(self, tree_id: str, node: Node) -> None:
        kind = node.data.WhichOneof("operation_type")
        if kind is None:
            raise self._error("a data node needs create_or_update or remove", tree_id, node)
        if kind == "remove":
            if not node.data.remove.blackboard_key:
                raise self._error("data remove needs a blackboard_key", tree_id, node)
            return
        update = node.data.create_or_update
        if not update.blackboard_key:
            raise self._error("data create_or_update needs a blackboard_key", tree_id, node)
        source = update.WhichOneof("input_type")
        if source is None:
            raise self._error(
                "data create_or_update has no input (world queries, field 11, are not supported)",
                tree_id,
                node,
            )
        if source == "cel_expression":
            self.cel(update.cel_expression, tree_id, node.id, "data.cel_expression")

    def _check_task(self, tree_id: str, node: Node) -> None:
        task = node.task
        task.ClearField("state")
        if task.HasField("called_tree_state"):
            raise self._error(
                "called_tree_state is output only and may not be uploaded", tree_id, node
            )
        if any(f.field_number == _EXECUTE_CODE for f in UnknownFieldSet(task)):
            raise self._error(
                "code execution (TaskNode.execute_code) is not supported by this executive; "
                "call a skill instead",
                tree_id,
                node,
            )
        if task.WhichOneof("task_type") is None:
            raise self._error("the task node has no task (call_behavior)", tree_id, node)
        call = task.call_behavior
        call.ClearField("resources_current")
        problem = _resource_problem(call, self.slots, self.handles)
        if problem:
            raise self._error(problem, tree_id, node)
        wanted = self.skills.parameter_type(call.skill_id)
        called = self.trees(call.skill_id) if wanted is None else None
        if called is not None:
            if problem := _slots_problem(call, called, self.handles):
                raise self._error(problem, tree_id, node)
            wanted = called.description.parameter_description.parameter_message_full_name
            task.called_tree_state.CopyFrom(called)
            self._rename_trees(task.called_tree_state)
        if wanted is None:
            raise self._error(f"unknown skill {call.skill_id!r}", tree_id, node)
        given = call.parameters.type_url.rsplit("/", 1)[-1] if call.HasField("parameters") else ""
        if given and given != wanted:
            expected = wanted or "no parameters"
            what = "parameterised tree" if called is not None else "skill"
            raise self._error(
                f"{what} {call.skill_id!r} takes {expected}, the parameters are {given}",
                tree_id,
                node,
            )
        if given:
            try:
                unpack(call.parameters, pool=self.skills.parameter_pool(call.skill_id))
            except (UnresolvableTypeError, DecodeError) as exc:
                raise self._error(
                    f"parameters: do not parse as {given}: {exc}", tree_id, node
                ) from exc
        timeout = call.skill_execution_options.execute_timeout
        if problem := duration_problem(timeout):  # unset is 0 s: valid
            raise self._error(
                f"skill_execution_options.execute_timeout: not a valid Duration: {problem}",
                tree_id,
                node,
            )
        for i, assignment in enumerate(call.assignments):
            where = f"call_behavior.assignments[{i}]"
            try:
                parse_path(assignment.parameter_path)
            except PathError as exc:
                raise self._error(f"{where}: {exc}", tree_id, node) from exc
            self.cel(assignment.cel_expression, tree_id, node.id, f"{where}.cel_expression")

    def _rename_trees(self, called: BehaviorTree) -> None:
        """Fresh tree ids for a called tree's instance and every tree nested in it."""
        for tree in _trees_in(called):
            tree.tree_id = self.new_tree_id()
            if tree.tree_id in self.tree_ids:
                raise TreeValidationError("tree_id is used twice", tree_id=tree.tree_id)
            self.tree_ids.add(tree.tree_id)

    # -- conditions and CEL ----------------------------------------------------------------

    def condition(self, cond: Condition, tree_id: str, node_id: int, path: str) -> None:
        cond.ClearField("state")
        cond.ClearField("satisfied")
        kind = cond.WhichOneof("condition_type")
        if kind is None:
            raise TreeValidationError(
                f"condition {path} has no condition_type", tree_id=tree_id, node_id=node_id
            )
        if kind == "blackboard":
            try:
                compile_condition(cond.blackboard)
            except CelError as exc:
                raise TreeValidationError(
                    f"condition {path}: {exc}", tree_id=tree_id, node_id=node_id
                ) from exc
        elif kind in _SUB_CONDITIONS:
            for i, part in enumerate(getattr(cond, kind).conditions):
                self.condition(part, tree_id, node_id, f"{path}.{kind}[{i}]")
        elif kind == "not":
            self.condition(getattr(cond, "not"), tree_id, node_id, f"{path}.not")
        elif kind == "behavior_tree":
            self.tree(cond.behavior_tree)

    def cel(self, source: str, tree_id: str, node_id: int | None, where: str) -> None:
        try:
            compile_expression(source)
        except CelError as exc:
            raise TreeValidationError(
                f"{where}: invalid CEL expression: {exc}", tree_id=tree_id, node_id=node_id
            ) from exc

    @staticmethod
    def _error(message: str, tree_id: str, node: Node) -> TreeValidationError:
        return TreeValidationError(message, tree_id=tree_id, node_id=node.id)


def _nodes_of(root: Node) -> Iterator[Node]:
    """The nodes of one tree's id space (sub-trees and condition trees excluded)."""
    yield root
    for child in slot_children(root):
        yield from _nodes_of(child)


def _trees_in(tree: BehaviorTree) -> Iterator[BehaviorTree]:
    """A loaded tree and every tree nested in it (sub-trees, condition trees, called trees)."""
    yield tree
    for node in _nodes_of(tree.root):
        if node_kind(node) == "sub_tree":
            yield from _trees_in(node.sub_tree.tree)
        elif node_kind(node) == "task" and node.task.HasField("called_tree_state"):
            yield from _trees_in(node.task.called_tree_state)
        for path, cond in own_conditions(node).items():
            for _, part in sub_conditions(cond, path):
                if part.WhichOneof("condition_type") == "behavior_tree":
                    yield from _trees_in(part.behavior_tree)


def _listed(names: Collection[str]) -> str:
    return ", ".join(names) if names else "none"


def _resource_problem(call: BehaviorCall, slots: tuple[str, ...], handles: tuple[str, ...]) -> str:
    """What is wrong with a task node's `resources` (§5.16), or "": a handle must be one of
    the cell's, a reference a slot the operation's tree declares."""
    for slot, spec in sorted(call.resources.items()):
        kind = spec.WhichOneof("resource_specification_type")
        where = f"call_behavior.resources[{slot!r}]"
        if kind == "handle" and spec.handle not in handles:
            return f"{where}: no resource {spec.handle!r} (available: {_listed(handles)})"
        if kind == "reference" and spec.reference not in slots:
            return (
                f"{where}: the tree declares no resource slot {spec.reference!r} "
                f"(slots: {_listed(slots)})"
            )
        if kind is None:
            return f"{where}: neither handle nor reference"
    return ""


def _slots_problem(call: BehaviorCall, called: BehaviorTree, handles: tuple[str, ...]) -> str:
    """What is wrong with the `resources` of a call of a parameterisable tree, or "": as on
    StartOperation (§5.23), every key must be a slot the tree declares, and a declared slot
    left out takes the cell's handle of its name, if there is one."""
    slots = sorted(called.description.resource_selectors)
    for slot in sorted(call.resources):
        if slot not in slots:
            return (
                f"call_behavior.resources[{slot!r}]: parameterised tree {call.skill_id!r} "
                f"declares no resource slot {slot!r} (slots: {_listed(slots)})"
            )
    for slot in slots:
        if slot not in call.resources and slot not in handles:
            return (
                f"call_behavior.resources: no resource for slot {slot!r} of parameterised tree "
                f"{call.skill_id!r}; bind it (available: {_listed(handles)})"
            )
    return ""


def load_tree(
    tree: BehaviorTree,
    *,
    skills: SkillSignatures,
    new_tree_id: Callable[[], str],
    handles: Collection[str] = (),
    trees: TreeLookup = no_trees,
) -> BehaviorTree:
    """Validate `tree` and return a copy with ids assigned and output-only fields cleared.

    Raises:
        TreeValidationError: the tree breaks a rule of the wire contract; the error names the
            tree and node.
    """
    loaded = BehaviorTree()
    loaded.CopyFrom(tree)
    slots = tuple(sorted(loaded.description.resource_selectors))
    _Loader(skills, new_tree_id, tuple(handles), slots, trees).tree(loaded)
    try:  # only the operation's own tree's description counts (§5.14)
        signature_of(loaded)
    except SignatureError as exc:
        raise TreeValidationError(f"description: {exc}", tree_id=loaded.tree_id) from exc
    return loaded
