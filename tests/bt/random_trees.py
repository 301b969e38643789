"""hypothesis strategies for random behavior trees of every node type, decorator and condition.

Every tree ends: retries have max_tries, loops max_times (for_each loops a short item list),
and the skills are the built-in ones (tests/bt/harness.py `builtin_script` answers them the way
they run in the server). Blackboard keys are few (`x`, `y`) so that conditions, data nodes and
loops read what other nodes wrote, and expressions over a missing key fail at run time.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

from executive_pb.intrinsic.executive import any_list_pb2
from google.protobuf import duration_pb2, wrappers_pb2
from hypothesis import strategies as st

from bt.model import BehaviorTree, Condition, Node

Disabled = Node.ExecutionSettings
Breakpoint = BehaviorTree.Breakpoint

CEL_CONDITIONS = ("true", "false", "x >= 1", "x == 2", "y < x", "x + y > 3")
CEL_VALUES = ("1", "2", "3", "x + 1", "y - 1")
KEYS = ("x", "y")
COMPOSITES = ("sequence", "parallel", "fallback", "selector", "retry", "loop", "branch", "sub_tree")
LEAVES = ("task", "data", "debug", "fail")


@dataclass(frozen=True)
class Shape:
    """What the trees may contain (a differential run leaves out what real timing decides)."""

    max_depth: int = 4
    max_children: int = 4
    parallel: bool = True  # parallel nodes (their children's finishing order is timing)
    waits: bool = True  # executive.wait (several steps in flight)
    condition_trees: bool = True


# Strategies are built once (building one is most of hypothesis' cost per draw).
BOOLS = st.booleans()
KEY = st.sampled_from(KEYS)
CEL_CONDITION = st.sampled_from(CEL_CONDITIONS)
CEL_VALUE = st.sampled_from(CEL_VALUES)
ONE_TO_THREE = st.integers(1, 3)
BREAKPOINT = st.sampled_from([None, None, None, None, Breakpoint.BEFORE, Breakpoint.AFTER])
DISABLED_RESULT = st.sampled_from(
    [None, Disabled.DISABLED_RESULT_STATE_UNSPECIFIED, Disabled.SUCCEEDED, Disabled.FAILED]
)


@functools.cache
def conditions(shape: Shape, depth: int = 0) -> st.SearchStrategy[Condition]:
    return _conditions(shape, depth)


@functools.cache
def nodes(shape: Shape, depth: int = 0) -> st.SearchStrategy[Node]:
    return _nodes(shape, depth)


@functools.cache
def children(shape: Shape, depth: int, min_size: int) -> st.SearchStrategy[list[Node]]:
    return st.lists(nodes(shape, depth), min_size=min_size, max_size=shape.max_children)


@functools.cache
def _parts(shape: Shape, depth: int) -> st.SearchStrategy[list[Condition]]:
    return st.lists(conditions(shape, depth), min_size=1, max_size=3)


@functools.cache
def _sampled(options: tuple[object, ...]) -> st.SearchStrategy[object]:
    return st.sampled_from(options)


@functools.cache
def _ints(low: int, high: int) -> st.SearchStrategy[int]:
    return st.integers(low, high)


@st.composite
def _conditions(draw: st.DrawFn, shape: Shape, depth: int) -> Condition:
    kinds = ["blackboard"] * 3
    if depth < 2:
        kinds += ["all_of", "any_of", "not"]
        if shape.condition_trees and depth == 0:
            kinds.append("behavior_tree")
    kind = draw(_sampled(tuple(kinds)))
    cond = Condition()
    if kind == "blackboard":
        cond.blackboard.cel_expression = draw(CEL_CONDITION)
    elif kind in ("all_of", "any_of"):
        parts = draw(_parts(shape, depth + 1))
        getattr(cond, kind).conditions.extend(parts)
    elif kind == "not":
        getattr(cond, "not").CopyFrom(draw(conditions(shape, depth + 1)))
    else:
        cond.behavior_tree.root.CopyFrom(draw(nodes(shape, shape.max_depth - 1)))
    return cond


@functools.cache
def tasks(shape: Shape) -> st.SearchStrategy[Node]:
    return _tasks(shape)


@st.composite
def _tasks(draw: st.DrawFn, shape: Shape) -> Node:
    node = Node()
    call = node.task.call_behavior
    skills = ["executive.noop", "executive.fail", "executive.log"]
    if shape.waits:
        skills.append("executive.wait")
    call.skill_id = draw(_sampled(tuple(skills)))
    if call.skill_id == "executive.fail":
        call.parameters.Pack(wrappers_pb2.StringValue(value=draw(_sampled(tuple("abc")))))
    elif call.skill_id == "executive.log":
        call.parameters.Pack(wrappers_pb2.StringValue(value="logged"))
        if draw(BOOLS):
            call.return_value_name = "said"
    elif call.skill_id == "executive.wait":
        steps = draw(ONE_TO_THREE)
        call.parameters.Pack(duration_pb2.Duration(nanos=steps * 50_000_000))
    return node


@st.composite
def _nodes(draw: st.DrawFn, shape: Shape, depth: int) -> Node:
    composites = [k for k in COMPOSITES if shape.parallel or k != "parallel"]
    # Composites first: hypothesis leans towards the start of a sampled list.
    kinds = LEAVES if depth >= shape.max_depth else (*composites, *LEAVES)
    kind = draw(_sampled(tuple(kinds)))
    node = draw(tasks(shape)) if kind == "task" else Node()

    def kids(min_size: int = 0) -> list[Node]:
        return draw(children(shape, depth + 1, min_size))

    def unguarded(child: Node) -> Node:
        child.decorators.ClearField("condition")  # the loader forbids it inside tries/branches
        return child

    if kind in ("sequence", "parallel"):
        getattr(node, kind).children.extend(kids(1))
    elif kind == "fallback":
        for child in kids(1):
            attempt = node.fallback.tries.add()
            attempt.node.CopyFrom(unguarded(child))
            if draw(BOOLS):
                attempt.condition.CopyFrom(draw(conditions(shape)))
    elif kind == "selector":
        for child in kids(1):
            branch = node.selector.branches.add()
            branch.node.CopyFrom(unguarded(child))
            if draw(BOOLS):
                branch.condition.CopyFrom(draw(conditions(shape)))
    elif kind == "retry":
        node.retry.max_tries = draw(ONE_TO_THREE)
        node.retry.child.CopyFrom(draw(nodes(shape, depth + 1)))
        if draw(BOOLS):
            node.retry.recovery.CopyFrom(draw(nodes(shape, depth + 1)))
        if draw(BOOLS):
            node.retry.retry_counter_blackboard_key = draw(KEY)
    elif kind == "loop":
        _loop(draw, node, shape, depth)
    elif kind == "branch":
        getattr(node.branch, "if").CopyFrom(draw(conditions(shape)))
        for part in ("then", "else"):
            if draw(BOOLS):
                getattr(node.branch, part).CopyFrom(draw(nodes(shape, depth + 1)))
    elif kind == "sub_tree":
        node.sub_tree.tree.root.CopyFrom(draw(nodes(shape, depth + 1)))
    elif kind == "data":
        key = draw(KEY)
        if draw(_ints(0, 4)) == 4:
            node.data.remove.blackboard_key = key
        else:
            node.data.create_or_update.blackboard_key = key
            node.data.create_or_update.cel_expression = draw(CEL_VALUE)
    elif kind == "debug":
        if draw(BOOLS):
            node.debug.suspend.fail_on_resume = draw(BOOLS)
        else:
            node.debug.SetInParent()
    elif kind == "fail":
        node.fail.SetInParent()
    _decorate(draw, node, shape)
    return node


def _loop(draw: st.DrawFn, node: Node, shape: Shape, depth: int) -> None:
    loop = node.loop
    loop.do.CopyFrom(draw(nodes(shape, depth + 1)))
    kind = draw(_sampled(("times", "while", "for_each_protos", "for_each_cel")))
    if kind.startswith("for_each"):
        if kind == "for_each_protos":
            items = any_list_pb2.AnyList()
            for i in range(draw(_ints(0, 3))):
                items.items.add().Pack(wrappers_pb2.Int64Value(value=i))
            loop.for_each.protos.CopyFrom(items)
        else:
            loop.for_each.generator_cel_expression = draw(_sampled(("[1, 2]", "[x]", "[]")))
        loop.for_each.value_blackboard_key = draw(KEY)
    else:
        loop.max_times = draw(ONE_TO_THREE)
        if kind == "while":
            getattr(loop, "while").CopyFrom(draw(conditions(shape)))
    if draw(BOOLS):
        loop.loop_counter_blackboard_key = draw(KEY)


def _decorate(draw: st.DrawFn, node: Node, shape: Shape) -> None:
    decorators = node.decorators
    if draw(_ints(0, 3)) == 3:
        decorators.condition.CopyFrom(draw(conditions(shape)))
    breakpoint_ = draw(BREAKPOINT)
    if breakpoint_ is not None:
        decorators.breakpoint = breakpoint_
    if draw(_ints(0, 7)) == 7:
        decorators.execution_settings.mode = Disabled.DISABLED
        result = draw(DISABLED_RESULT)
        if result is not None:
            decorators.execution_settings.disabled_result_state = result
    if draw(_ints(0, 5)) == 5:
        decorators.on_failure.emit_extended_status.to_blackboard_key = "why"
    if not decorators.ListFields():
        node.ClearField("decorators")


@st.composite
def trees(draw: st.DrawFn, shape: Shape = Shape()) -> BehaviorTree:
    tree = BehaviorTree(name="random")
    tree.root.CopyFrom(draw(nodes(shape)))
    _name_nodes(tree)
    return tree


def _name_nodes(tree: BehaviorTree) -> None:
    """Unique names n1, n2, ... in depth-first order (for reading failures)."""
    counter = 0

    def visit(message: object) -> None:
        nonlocal counter
        if isinstance(message, Node):
            counter += 1
            message.name = f"n{counter}"
        for fd, value in message.ListFields():  # type: ignore[attr-defined]
            if fd.type != fd.TYPE_MESSAGE or fd.message_type.full_name == "google.protobuf.Any":
                continue
            for item in value if fd.is_repeated else [value]:
                visit(item)

    visit(tree)
