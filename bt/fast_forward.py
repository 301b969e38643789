"""Fast-forward a tree to given nodes (StartOperationRequest.recovery_nodes, contract §5.8).

The tree is moved on as if everything before the target nodes had already run: every ancestor
of a target is entered (SELECTED, RUNNING; loop and retry counters start at 0), earlier children
of a sequence are SUCCEEDED, earlier tries of a fallback FAILED, and parallel branches without a
target are skipped as SUCCEEDED. Fast-forwarded nodes are marked `recovered`. The targets
themselves are left ACCEPTED, so the engine runs them next. Branch conditions are evaluated at
run time, so a path through a branch node is refused rather than guessed.
"""

from __future__ import annotations

import copy

from executive_pb.executive.v1 import events_pb2 as ev
from google.protobuf import timestamp_pb2
from google.protobuf.message import Message

from bt.engine import Engine, TickOptions
from bt.model import NodeInfo, NodeKey, TreeIndex
from bt.state import NodeState, TreeState

# Composite kinds a fast-forward may pass through.
PASSABLE = frozenset({"sequence", "parallel", "fallback", "selector", "sub_tree", "retry", "loop"})


class FastForwardError(ValueError):
    """The recovery nodes cannot be fast-forwarded to; the message names the node."""


def _path(index: TreeIndex, root: NodeKey, target: NodeKey) -> list[NodeKey]:
    """Root … target, through parent links; only through children, never condition trees."""
    path = [target]
    key = target
    while key != root:
        parent = index.info(key).parent
        if parent is None:
            raise FastForwardError(f"node {target[0]}:{target[1]} is not below the root")
        if key not in index.info(parent).children:
            raise FastForwardError(
                f"node {target[0]}:{target[1]} is inside a condition tree; recovery nodes "
                "must be in the process tree or its sub-trees"
            )
        path.append(parent)
        key = parent
    return path[::-1]


def fast_forward_events(
    index: TreeIndex,
    run: TreeState,
    root: NodeKey,
    targets: list[NodeKey],
    now: timestamp_pb2.Timestamp,
) -> list[Message]:
    """The events that fast-forward `run` (not changed: a copy is used) to `targets`."""
    paths = [_path(index, root, t) for t in targets]
    _check_independent(index, paths)
    engine = Engine(index, copy.deepcopy(run))
    engine._opts = TickOptions(now=now)
    engine._events = []
    on_path = {key for path in paths for key in path}
    entered: set[NodeKey] = set()
    for path in paths:
        for depth, key in enumerate(path[:-1]):
            info = index.info(key)
            if info.kind not in PASSABLE:
                raise FastForwardError(
                    f"cannot fast-forward through {info.kind} node {key[0]}:{key[1]} "
                    f"(only {', '.join(sorted(PASSABLE))})"
                )
            if key not in entered:
                _enter(engine, info)
                entered.add(key)
            child = path[depth + 1]
            _settle_before(engine, info, child, on_path)
    for key in entered:
        info = index.info(key)
        if info.kind == "parallel":
            for child in info.children:
                if child not in on_path:
                    _skip(engine, child, NodeState.SUCCEEDED)
    return engine._events


def _check_independent(index: TreeIndex, paths: list[list[NodeKey]]) -> None:
    """Targets may share ancestors only above a parallel, in different branches of it."""
    for i, a in enumerate(paths):
        for b in paths[i + 1 :]:
            depth = 0
            while depth < min(len(a), len(b)) and a[depth] == b[depth]:
                depth += 1
            if depth == min(len(a), len(b)):
                raise FastForwardError(
                    f"recovery nodes {a[-1][0]}:{a[-1][1]} and {b[-1][0]}:{b[-1][1]} are on one "
                    "path; give at most one node per parallel branch"
                )
            fork = index.info(a[depth - 1])
            if fork.kind != "parallel":
                raise FastForwardError(
                    f"recovery nodes {a[-1][0]}:{a[-1][1]} and {b[-1][0]}:{b[-1][1]} meet at "
                    f"{fork.kind} node {fork.key[0]}:{fork.key[1]}; they must be in different "
                    "branches of a parallel"
                )


def _enter(engine: Engine, info: NodeInfo) -> None:
    engine.emit(_changed(engine, info.key, NodeState.SELECTED, recovered=True))
    engine.emit(_changed(engine, info.key, NodeState.RUNNING, recovered=True))
    if info.kind == "retry":
        engine._set_counter(info, 0, info.node.retry.retry_counter_blackboard_key)
    elif info.kind == "loop":
        if info.node.loop.WhichOneof("loop_type") == "for_each":
            raise FastForwardError(
                f"cannot fast-forward into for_each loop {info.key[0]}:{info.key[1]}"
            )
        engine._set_counter(info, 0, "")


def _settle_before(engine: Engine, info: NodeInfo, child: NodeKey, on_path: set[NodeKey]) -> None:
    """The children a parent had finished before it reached `child`."""
    if info.kind not in ("sequence", "fallback"):
        return
    result = NodeState.SUCCEEDED if info.kind == "sequence" else NodeState.FAILED
    for earlier in info.children:
        if earlier == child:
            return
        if earlier not in on_path and engine.state.nodes[earlier].state == NodeState.ACCEPTED:
            _skip(engine, earlier, result)


def _skip(engine: Engine, key: NodeKey, to_state: int) -> None:
    engine.emit(_changed(engine, key, to_state, recovered=True))


def _changed(
    engine: Engine, key: NodeKey, to_state: int, *, recovered: bool
) -> ev.NodeStateChanged:
    event = ev.NodeStateChanged(
        tree_id=key[0],
        node_id=key[1],
        from_state=engine.state.nodes[key].state,
        to_state=to_state,
        at=engine._opts.now,
        recovered=recovered,
    )
    if to_state == NodeState.FAILED:
        event.failure_reason = NodeState.FAILED_EXECUTION
        event.status.title = "fast-forwarded as failed (recovery_nodes)"
    return event
