"""The behavior-tree engine alone, per node activation, next to py_trees on the same shapes.

    python -m bench.engine [--repeats 15]

Each shape (a deep sequence, a wide parallel, a loop, a retry, a fallback) is built twice: as a
BehaviorTree for `bt` and as a py_trees tree, and each is run to its end. A leaf takes two
ticks in both: `bt` starts a skill call and finishes the node once its SkillCallFinished (folded
by this driver, with no skill behind it) is in; the py_trees leaf answers RUNNING, then its
outcome. Flaky leaves fail their first calls in both (the retry and fallback shapes).

The figure is CPU time (the machine is shared) per node activation (a node selected and run to
its end; both counts are printed and must agree), the median of `--repeats` runs taken in
turns. The fold figure is the time to fold the run's events into a fresh TreeState (a rebuild
from the log) per event, next to the time the engine took to emit them (ticks, with their own
folding) per event, and the floor under both: copying each event alone (an activation of a
leaf is five protobuf events: SELECTED, RUNNING, SkillCallStarted, SkillCallFinished,
SUCCEEDED).
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass

import py_trees
from executive_pb.executive.v1 import events_pb2 as ev
from google.protobuf import timestamp_pb2
from google.protobuf.message import Message
from rich.console import Console
from rich.table import Table

from bt.engine import Engine, TickOptions
from bt.load import load_tree
from bt.model import BehaviorTree, Node, TreeIndex
from bt.state import TERMINAL_NODE_STATES, NodeState, Outcome, TreeState, apply

Status = py_trees.common.Status
SKILL = "bench.step"


# --- the shapes, described once and built for both libraries ------------------------------------


@dataclass(frozen=True)
class Leaf:
    failures: int = 0  # calls that fail before the leaf succeeds


@dataclass(frozen=True)
class Composite:
    kind: str  # sequence | parallel | fallback | loop | retry
    children: tuple[Shape, ...]
    times: int = 0  # loop: iterations; retry: tries


Shape = Leaf | Composite


def deep_sequence(depth: int) -> Shape:
    shape: Shape = Leaf()
    for _ in range(depth):
        shape = Composite("sequence", (Leaf(), shape))
    return shape


SHAPES: dict[str, Shape] = {
    "deep sequence (40 levels)": deep_sequence(40),
    "wide parallel (300 leaves)": Composite("parallel", tuple(Leaf() for _ in range(300))),
    "loop (40 x sequence of 5)": Composite(
        "loop", (Composite("sequence", tuple(Leaf() for _ in range(5))),), times=40
    ),
    "retry (30 tries of sequence of 3)": Composite(
        "retry", (Composite("sequence", (Leaf(), Leaf(), Leaf(failures=29))),), times=30
    ),
    "fallback (100 tries)": Composite(
        "fallback", tuple(Leaf(failures=0 if i == 99 else 1) for i in range(100))
    ),
}


# --- bt ------------------------------------------------------------------------------------------


def bt_node(shape: Shape, failures: dict[str, int]) -> Node:
    node = Node()
    if isinstance(shape, Leaf):
        node.name = f"leaf{len(failures)}"
        failures[node.name] = shape.failures
        node.task.call_behavior.skill_id = SKILL
        return node
    children = [bt_node(c, failures) for c in shape.children]
    if shape.kind in ("sequence", "parallel"):
        getattr(node, shape.kind).children.extend(children)
    elif shape.kind == "fallback":
        for child in children:
            node.fallback.tries.add().node.CopyFrom(child)
    elif shape.kind == "loop":
        node.loop.max_times = shape.times
        node.loop.do.CopyFrom(children[0])
    elif shape.kind == "retry":
        node.retry.max_tries = shape.times
        node.retry.child.CopyFrom(children[0])
    return node


class _Skills:
    def parameter_type(self, skill_id: str) -> str | None:
        return "" if skill_id == SKILL else None


def bt_tree(shape: Shape) -> tuple[TreeIndex, dict[str, int]]:
    failures: dict[str, int] = {}
    tree = BehaviorTree(tree_id="bench")
    tree.root.CopyFrom(bt_node(shape, failures))
    return TreeIndex(load_tree(tree, skills=_Skills(), new_tree_id=lambda: "t")), failures


@dataclass
class BtRun:
    seconds: float
    activations: int
    events: list[Message]


def run_bt(index: TreeIndex, failures: dict[str, int]) -> BtRun:
    """Tick to the end; every started call is answered before the next tick."""
    left = dict(failures)
    state = TreeState.initial(index)
    root = index.root(index.process_tree_id)
    opts = TickOptions(now=timestamp_pb2.Timestamp(seconds=1))
    events: list[Message] = []
    answers: list[Message] = []
    started = time.process_time()
    while state.nodes[root].state not in TERMINAL_NODE_STATES:
        for answer in answers:
            apply(state, index, answer)
        events.extend(answers)
        answers = []
        ticked = Engine(index, state).tick(root, opts)
        events.extend(ticked)
        for event in ticked:
            if type(event) is ev.SkillCallStarted:
                name = index.info((event.tree_id, event.node_id)).node.name
                failing = left[name] > 0
                left[name] -= failing
                outcome = Outcome.OUTCOME_FAILED if failing else Outcome.OUTCOME_SUCCEEDED
                answers.append(ev.SkillCallFinished(call_id=event.call_id, outcome=outcome))
    seconds = time.process_time() - started
    assert state.nodes[root].state == NodeState.SUCCEEDED
    activations = sum(
        1 for e in events if type(e) is ev.NodeStateChanged and e.to_state == NodeState.SELECTED
    )
    return BtRun(seconds, activations, events)


def copy_seconds(events: list[Message]) -> float:
    """The floor under emitting: making a copy of each event, nothing else."""
    started = time.process_time()
    for event in events:
        type(event)().CopyFrom(event)
    return time.process_time() - started


def fold_seconds(index: TreeIndex, events: list[Message]) -> float:
    state = TreeState.initial(index)
    started = time.process_time()
    for event in events:
        apply(state, index, event)
    return time.process_time() - started


# --- py_trees ----------------------------------------------------------------------------------


class _Count:
    activations = 0


class StepLeaf(py_trees.behaviour.Behaviour):
    """A leaf that is in flight for one tick, then fails its first `failures` times."""

    def __init__(self, name: str, failures: int) -> None:
        super().__init__(name)
        self.failures_left = failures
        self.in_flight = False

    def initialise(self) -> None:
        _Count.activations += 1
        self.in_flight = True

    def update(self) -> Status:
        if self.in_flight:
            self.in_flight = False
            return Status.RUNNING
        if self.failures_left:
            self.failures_left -= 1
            return Status.FAILURE
        return Status.SUCCESS


def _counted(
    cls: type[py_trees.behaviour.Behaviour],
) -> Callable[..., py_trees.behaviour.Behaviour]:
    class Counted(cls):  # type: ignore[misc, valid-type]
        def initialise(self) -> None:
            _Count.activations += 1
            super().initialise()

    return Counted


Sequence = _counted(py_trees.composites.Sequence)
Selector = _counted(py_trees.composites.Selector)
Parallel = _counted(py_trees.composites.Parallel)
Repeat = _counted(py_trees.decorators.Repeat)
Retry = _counted(py_trees.decorators.Retry)


def py_tree(shape: Shape, counter: list[int]) -> py_trees.behaviour.Behaviour:
    counter[0] += 1
    name = f"n{counter[0]}"
    if isinstance(shape, Leaf):
        return StepLeaf(name, shape.failures)
    children = [py_tree(c, counter) for c in shape.children]
    if shape.kind == "sequence":
        return Sequence(name, memory=True, children=children)
    if shape.kind == "fallback":
        return Selector(name, memory=True, children=children)
    if shape.kind == "parallel":
        return Parallel(
            name, policy=py_trees.common.ParallelPolicy.SuccessOnAll(), children=children
        )
    if shape.kind == "loop":
        return Repeat(name, child=children[0], num_success=shape.times)
    return Retry(name, child=children[0], num_failures=shape.times)


def run_py_trees(shape: Shape) -> tuple[float, int]:
    root = py_tree(shape, [0])
    root.setup_with_descendants()
    _Count.activations = 0
    started = time.process_time()
    while True:
        root.tick_once()
        if root.status in (Status.SUCCESS, Status.FAILURE):
            break
    seconds = time.process_time() - started
    assert root.status == Status.SUCCESS
    return seconds, _Count.activations


# --- the run -------------------------------------------------------------------------------------


@dataclass
class Figures:
    bt_us: float  # per node activation
    py_us: float
    bt_nodes: int
    py_nodes: int
    emit_us: float  # per event, ticking
    fold_us: float  # per event, folding alone
    copy_us: float  # per event, copying the events alone (the protobuf floor)
    events: int


def measure(shape: Shape, repeats: int) -> Figures:
    ours: list[float] = []
    theirs: list[float] = []
    emits: list[float] = []
    folds: list[float] = []
    copies: list[float] = []
    index, failures = bt_tree(shape)
    run = run_bt(TreeIndex(index.tree), failures)  # warm up both
    py_nodes = run_py_trees(shape)[1]
    for _ in range(repeats):
        run = run_bt(TreeIndex(index.tree), failures)
        ours.append(run.seconds / run.activations)
        emits.append(run.seconds / len(run.events))
        folds.append(fold_seconds(index, run.events) / len(run.events))
        copies.append(copy_seconds(run.events) / len(run.events))
        seconds, py_nodes = run_py_trees(shape)
        theirs.append(seconds / py_nodes)
    med = statistics.median
    return Figures(
        bt_us=med(ours) * 1e6,
        py_us=med(theirs) * 1e6,
        bt_nodes=run.activations,
        py_nodes=py_nodes,
        emit_us=med(emits) * 1e6,
        fold_us=med(folds) * 1e6,
        copy_us=med(copies) * 1e6,
        events=len(run.events),
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    table = Table(title="bt engine vs py_trees, per node activation (median)")
    for column in (
        "shape",
        "activations bt / py_trees",
        "bt µs/node",
        "py_trees µs/node",
        "py_trees / bt",
        "events",
        "emit µs/event",
        "fold µs/event",
        "fold / emit",
        "copy µs/event",
    ):
        table.add_column(column, justify="left" if column == "shape" else "right")
    ratios = []
    fold_ratios = []
    for name, shape in SHAPES.items():
        f = measure(shape, args.repeats)
        ratios.append(f.py_us / f.bt_us)
        fold_ratios.append(f.fold_us / f.emit_us)
        table.add_row(
            name,
            f"{f.bt_nodes} / {f.py_nodes}",
            f"{f.bt_us:.2f}",
            f"{f.py_us:.2f}",
            f"{f.py_us / f.bt_us:.2f}x",
            str(f.events),
            f"{f.emit_us:.2f}",
            f"{f.fold_us:.2f}",
            f"{f.fold_us / f.emit_us:.2f}",
            f"{f.copy_us:.2f}",
        )
    console = Console(width=160)
    console.print(table)
    console.print(
        f"py_trees / bt per node: {min(ratios):.2f}x to {max(ratios):.2f}x (goal >= 5x: "
        f"{'met' if min(ratios) >= 5 else 'not met'}); fold / emit per event: "
        f"{max(fold_ratios):.2f} at most (goal <= 1: "
        f"{'met' if max(fold_ratios) <= 1 else 'not met'})"
    )


if __name__ == "__main__":
    main()
