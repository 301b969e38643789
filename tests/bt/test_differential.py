"""The harness and the real server agree: a random tree run through gRPC (real SQLite log, real
skills) takes, node by node, the same sequence of states as the same tree driven by
tests/bt/harness.py.

The trees leave out what real timing decides (parallel nodes, whose children finish in the
order their skills happen to return, and waits); every other node type, decorator, condition,
breakpoint and disabled node is in. A suspension (breakpoint, debug node) is resumed as the
harness does.
"""

from __future__ import annotations

import os

from executive_pb.executive.v1 import events_pb2 as ev
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import tests.trees
from bt.model import TreeIndex
from executive.client import metadata_of, state_of
from executive.streams import stream_name
from tests.bt.harness import Phase, drive
from tests.bt.random_trees import Shape, trees
from tests.conftest import Cell
from tests.executive.test_service import records
from tests.trees import (
    BehaviorTree,
    S,
    branch,
    data,
    decorate,
    fallback,
    loop,
    noop,
    retry,
    root,
    selector,
    seq,
)

EXAMPLES = int(os.environ.get("DIFFERENTIAL_EXAMPLES", "12"))
TIMING_FREE = Shape(parallel=False, waits=False)


def by_name(tree: BehaviorTree, events: list[object]) -> dict[str, list[int]]:
    """Per node name, the to_states of its NodeStateChanged events."""
    names = {key: info.node.name for key, info in TreeIndex(tree).nodes.items()}
    out: dict[str, list[int]] = {}
    for e in events:
        if isinstance(e, ev.NodeStateChanged):
            out.setdefault(names[(e.tree_id, e.node_id)], []).append(e.to_state)
    return out


def run_on_server(cell: Cell, tree: BehaviorTree) -> tuple[int, BehaviorTree, list[object]]:
    op = cell.client.create(tree)
    cell.client.start(op.name)
    while True:
        op = cell.client.wait_stopped(op.name, timeout=30)
        if state_of(op) != S.SUSPENDED:
            break
        cell.client.resume(op.name)
    events = records(cell, stream_name(op.name))
    cell.client.delete(op.name)
    return state_of(op), metadata_of(op).behavior_tree, events


@settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(st.data())
def test_the_server_takes_the_harness_transitions(cell: Cell, data: st.DataObject) -> None:
    tree = data.draw(trees(TIMING_FREE))
    expected = drive(tree)
    outcome, shown, events = run_on_server(cell, tree)
    assert S.Name(outcome) == expected.outcome.value
    assert by_name(shown, events) == by_name(expected.tree, expected.events)


def test_a_tree_of_every_kind_takes_the_harness_transitions(cell: Cell) -> None:
    """One fixed tree with every node type but parallel, so the comparison never shrinks to
    trivial trees only."""
    cond = tests.trees.cel
    text = root(
        seq(
            data("x", "2", name="set"),
            selector((cond("x == 1"), noop("one")), (None, noop("other"))),
            fallback((None, '{ name: "broken" fail {} }'), (None, noop("fine"))),
            retry(
                seq(
                    data("x", "x + 1", name="count"),
                    '{ name: "flaky" branch { if { blackboard { cel_expression: "x >= 4" } }'
                    f' then {noop("ok")} else {{ name: "no" fail {{}} }} }} }}',
                    name="try",
                ),
                max_tries=3,
                recovery=noop("mend"),
            ),
            decorate(
                noop("off"),
                "execution_settings { mode: DISABLED disabled_result_state: SUCCEEDED }",
            ),
            loop(
                decorate(noop("body"), "breakpoint: AFTER"),
                counter="",
                extra='for_each { generator_cel_expression: "[1, 2]" value_blackboard_key: "y" }',
            ),
            branch(
                f"all_of {{ conditions {{ {cond('x == 2')} }}"
                f" conditions {{ not {{ {cond('false')} }} }} }}",
                noop("yes"),
                None,
            ),
            '{ name: "sub" sub_tree { tree { root { name: "inner" debug { suspend {} } } } } }',
            decorate(
                noop("guarded"),
                f"condition {{ behavior_tree {{ root {noop('check')} }} }} breakpoint: BEFORE",
            ),
            name="top",
        )
    )
    expected = drive(text)
    assert expected.outcome is Phase.SUCCEEDED
    seen = by_name(expected.tree, expected.events)
    State = BehaviorTree.Node
    assert State.FAILED in seen["no"] and State.SUCCEEDED in seen["mend"]  # the retry retried
    assert State.SUSPENDED in seen["inner"] and seen["off"] == [State.SELECTED, State.SUCCEEDED]
    assert len(seen["body"]) == 2 * 3 and "one" not in seen and "check" in seen
    outcome, shown, events = run_on_server(cell, expected.tree)
    assert outcome == S.SUCCEEDED
    assert by_name(shown, events) == by_name(expected.tree, expected.events)
