"""Properties of the engine over random trees of every node type, decorator and condition.

For every tree (tests/bt/random_trees.py), run by the harness with or without a cancellation
and in normal or step-wise mode: folding the emitted events into a fresh TreeState gives the
engine's state after every step; the same tree gives the same events; and every
node transition is one of `bt.state.NODE_TRANSITIONS`, from the state the node was in.

`ENGINE_EXAMPLES` (default 1000) sets the number of trees per property;
`ENGINE_EXAMPLES=5000 pytest tests/bt/test_engine_properties.py` runs more.
"""

from __future__ import annotations

import dataclasses
import os

from executive_pb.executive.v1 import events_pb2 as ev
from google.protobuf.message import Message
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bt.model import BehaviorTree, TreeIndex
from bt.state import NODE_TRANSITIONS, NodeState, TreeState, apply
from tests.bt.harness import Answer, Phase, Run, drive
from tests.bt.random_trees import trees

EXAMPLES = int(os.environ.get("ENGINE_EXAMPLES", "1000"))
State = NodeState.State


def _runs() -> st.SearchStrategy[tuple[BehaviorTree, int | None, bool]]:
    return st.tuples(trees(), st.one_of(st.none(), st.integers(0, 6)), st.booleans())


def fold(run: Run) -> TreeState:
    state = TreeState.initial(TreeIndex(run.tree))
    index = TreeIndex(run.tree)
    for event in run.events:
        apply(state, index, event)
    return state


def comparable(state: TreeState) -> TreeState:
    """The state without empty blackboard scopes (reading a scope creates it)."""
    return dataclasses.replace(state, blackboard={k: v for k, v in state.blackboard.items() if v})


def check_transitions(run: Run) -> None:
    """Each NodeStateChanged leaves the state the node is in, along a legal edge."""
    index = TreeIndex(run.tree)
    state = TreeState.initial(index)
    for i, event in enumerate(run.events):
        if isinstance(event, ev.NodeStateChanged):
            key = (event.tree_id, event.node_id)
            now = state.nodes[key].state
            edge = (event.from_state, event.to_state)
            where = f"event {i}, node {index.info(key).node.name} {key}"
            assert event.from_state == now, (
                f"{where}: from {State.Name(event.from_state)}, but it is {State.Name(now)}"
            )
            assert edge in NODE_TRANSITIONS, (
                f"{where}: {State.Name(edge[0])} -> {State.Name(edge[1])} is not a legal edge"
            )
        apply(state, index, event)


@settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(_runs())
def test_random_trees_fold_repeat_and_move_legally(
    case: tuple[BehaviorTree, int | None, bool],
) -> None:
    tree, cancel_at, step_wise = case
    folded: list[TreeState] = []

    def fold_step(index: TreeIndex, live: TreeState, events: list[Message]) -> None:
        if not folded:
            folded.append(TreeState.initial(index))
        for event in events:
            apply(folded[0], index, event)
        assert comparable(folded[0]) == comparable(live)

    run = drive(tree, cancel_at=cancel_at, step_wise=step_wise, after_step=fold_step)
    # The fold of the events is the engine's state, after every step and at the end.
    assert comparable(fold(run)) == comparable(run.state)
    # The same inputs give the same events.
    again = drive(tree, cancel_at=cancel_at, step_wise=step_wise)
    assert again.events == run.events
    check_transitions(run)
    # The run ended as its root did; a node never reached is still ACCEPTED.
    root = run.state.nodes[run.root].state
    if run.outcome is Phase.CANCELED:
        assert root in (NodeState.CANCELED, NodeState.ACCEPTED)
    else:
        assert root == NodeState.State.Value(run.outcome.value)
    assert not run.state.calls_in_flight()
    moved = run.transitions()
    assert all(
        rt.state == NodeState.ACCEPTED for key, rt in run.state.nodes.items() if key not in moved
    )


def test_cancel_before_a_tree_condition_started_ends_canceled() -> None:
    # Found by the property above: a node held at a BEFORE breakpoint whose decorator condition
    # is a tree, canceled before the condition tree started, left the run CANCELING forever.
    tree = """root {
      name: "guarded" sequence { children { name: "body" task { call_behavior {
        skill_id: "executive.noop" } } } }
      decorators {
        breakpoint: BEFORE
        condition { behavior_tree { root { name: "check" task { call_behavior {
          skill_id: "executive.noop" } } } } }
      }
    }"""
    run = drive(tree, cancel_at=1)
    assert run.outcome is Phase.CANCELED
    assert node_transitions_by_name(run) == {
        "guarded": ["SELECTED", "EVALUATING_CONDITION", "CANCELED"]
    }


def node_transitions_by_name(run: Run) -> dict[str, list[str]]:
    return {
        run.index.info(key).node.name: [State.Name(s) for s in states]
        for key, states in run.transitions().items()
    }


def test_every_edge_of_the_transition_table_is_taken() -> None:
    """The table is no wider than the engine: each edge is taken by one of these runs."""
    noop = 'task { call_behavior { skill_id: "executive.noop" } }'
    wait = (
        'task { call_behavior { skill_id: "executive.wait" parameters {'
        " [type.googleapis.com/google.protobuf.Duration] { seconds: 1 } } } }"
    )
    fail = "fail {}"
    disabled = "decorators { execution_settings { mode: DISABLED disabled_result_state: %s } }"
    runs = [
        drive(
            f"root {{ sequence {{ children {{ {noop} {disabled % 'SUCCEEDED'} }}"
            f" children {{ {noop} {disabled % 'FAILED'} }} }} }}"
        ),
        drive(
            f"root {{ sequence {{ children {{ {noop} decorators {{ condition {{"
            f' blackboard {{ cel_expression: "true" }} }} }} }}'
            f" children {{ {noop} decorators {{ condition {{"
            f' blackboard {{ cel_expression: "false" }} }} }} }} }} }}'
        ),
        drive("root { debug { suspend {} } }"),
        drive(f"root {{ parallel {{ children {{ {wait} }} children {{ {fail} }} }} }}"),
        drive(
            f'root {{ parallel {{ children {{ name: "late" {noop} }}'
            f' children {{ name: "late_fail" {noop} }} children {{ {fail} }} }} }}',
            script={
                "late": Answer(after=2, stubborn=True),
                "late_fail": Answer(Answer.fail("x").outcome, after=2, stubborn=True),
            },
        ),
        drive(f'root {{ name: "gave_up" {noop} }}', script={"gave_up": Answer.cancel()}),
        drive(
            "root { sequence {} decorators { breakpoint: BEFORE condition {"
            f" behavior_tree {{ root {{ {noop} }} }} }} }} }}",
            cancel_at=1,
        ),
    ]
    taken = {
        (e.from_state, e.to_state)
        for run in runs
        for e in run.events
        if isinstance(e, ev.NodeStateChanged)
    }
    missing = [f"{State.Name(a)} -> {State.Name(b)}" for a, b in NODE_TRANSITIONS - taken]
    assert not missing, missing
    assert taken <= NODE_TRANSITIONS


def test_cancel_reaches_a_fallback_try_after_one_whose_condition_failed() -> None:
    # Found by the property above: the fallback stopped at the skipped (guarded, ACCEPTED)
    # first try under cancellation, so the running second try was never canceled and the run
    # stayed CANCELING forever.
    tree = """root { name: "fb" fallback {
      tries { condition { blackboard { cel_expression: "false" } }
              node { name: "skipped" task { call_behavior { skill_id: "executive.noop" } } } }
      tries { node { name: "running" task { call_behavior { skill_id: "executive.wait"
              parameters { [type.googleapis.com/google.protobuf.Duration] { seconds: 5 } } } } } }
    } }"""
    run = drive(tree, cancel_at=2)
    assert run.outcome is Phase.CANCELED
    assert node_transitions_by_name(run) == {
        "fb": ["SELECTED", "RUNNING", "CANCELING", "CANCELED"],
        "running": ["SELECTED", "RUNNING", "CANCELING", "CANCELED"],
    }
    assert any(isinstance(e, ev.SkillCallCancelRequested) for e in run.events)


WAIT = (
    'task { call_behavior { skill_id: "executive.wait" parameters {'
    " [type.googleapis.com/google.protobuf.Duration] { seconds: 5 } } } }"
)


def test_cancel_ends_a_running_condition_tree_of_every_composite() -> None:
    # Found by the property above: under cancellation a fallback, selector or while loop did
    # not go on with a condition tree it had begun, so the tree ran on and the run stayed
    # CANCELING forever.
    check = f'behavior_tree {{ root {{ name: "check" {WAIT} }} }}'
    guard = f"condition {{ {check} }}"
    body = '{ name: "body" task { call_behavior { skill_id: "executive.noop" } } }'
    for composite in (
        f"fallback {{ tries {{ {guard} node {body} }} }}",
        f"selector {{ branches {{ {guard} node {body} }} }}",
        f"loop {{ max_times: 2 while {{ {check} }} do {body} }}",
    ):
        run = drive(f'root {{ name: "top" {composite} }}', cancel_at=2)
        assert run.outcome is Phase.CANCELED, composite
        assert node_transitions_by_name(run) == {
            "top": ["SELECTED", "RUNNING", "CANCELING", "CANCELED"],
            "check": ["SELECTED", "RUNNING", "CANCELING", "CANCELED"],
        }, composite
