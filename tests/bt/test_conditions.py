"""Every condition kind, satisfied, unsatisfied and in error, driven by the engine harness.

Most tests evaluate the condition as the `if` of a branch node "br" whose `then` and `else`
write which way they went to the blackboard key "took" (helpers: tests/trees.py).
"""

from __future__ import annotations

import pytest

from tests.bt.harness import (
    blackboard,
    error_status,
    op_state,
    run,
)
from tests.conftest import fail, log, wait
from tests.trees import (
    ExtendedStatus,
    branch,
    cel,
    condition,
    data,
    decorate,
    fallback,
    node,
    reason,
    root,
    seq,
    states,
    task_state,
)

ERR = "nope > 0"  # an expression that fails to evaluate: `nope` is not on the blackboard


SETUP = (data("x", "5", name="set_x"), data("name", "'five'", name="set_name"))


SETUP_STATES = {"set_x": "SUCCEEDED", "set_name": "SUCCEEDED"}


def judge(cond: str, *setup: str):  # type: ignore[no-untyped-def]
    """Run `setup` then a branch on `cond`; (operation, metadata, the branch's `if`)."""
    br = branch(cond, log("then", name="then", into="took"), log("else", name="else", into="took"))
    op, md = run(root(seq(*setup, br, name="main")))
    return op, md, getattr(node(md, "br").branch, "if")


def took(md_states: dict[str, str], way: str) -> dict[str, str]:
    other = "else" if way == "then" else "then"
    return {
        **md_states,
        "main": "SUCCEEDED",
        "br": "SUCCEEDED",
        way: "SUCCEEDED",
        other: "ACCEPTED",
    }


def assert_condition_error(op, md, if_cond, *, mentions: str) -> None:  # type: ignore[no-untyped-def]
    """The branch failed on a condition in ERROR, and neither child ran."""
    assert op_state(op) == "FAILED"
    assert condition(if_cond) == ("ERROR", None)
    assert {k: v for k, v in states(md).items() if k in ("main", "br", "then", "else")} == {
        "main": "FAILED",
        "br": "FAILED",
        "then": "ACCEPTED",
        "else": "ACCEPTED",
    }
    status = error_status(op)
    assert mentions in status.title, status.title
    assert status.related_to.behavior_tree_node.node_id == node(md, "br").id


@pytest.mark.parametrize(
    ("expression", "expected"),
    [
        ("x > 3", True),
        ("x < 3", False),
        ("x == 5 && name == 'five'", True),
        ("size(name) == 3 || x != 5", False),
        ("true", True),
        ("false", False),
    ],
)
def test_blackboard_condition(expression: str, expected: bool) -> None:
    op, md, if_cond = judge(cel(expression), *SETUP)
    assert op_state(op) == "SUCCEEDED"
    way = "then" if expected else "else"
    assert states(md) == took(SETUP_STATES, way)
    assert condition(if_cond) == ("FINISHED", expected)
    assert blackboard(op)["took"] == way


def test_blackboard_condition_with_a_non_bool_result_is_an_error() -> None:
    op, md, if_cond = judge(cel("x + 1"), *SETUP)
    assert_condition_error(op, md, if_cond, mentions="bool")
    assert "took" not in blackboard(op)


def test_blackboard_condition_evaluation_error() -> None:
    op, md, if_cond = judge(cel(ERR), *SETUP)
    assert_condition_error(op, md, if_cond, mentions="nope")


def test_decorator_condition_error_fails_the_node_without_running_it() -> None:
    guarded = decorate(log("ran", name="guarded", into="ran"), f"condition {{ {cel(ERR)} }}")
    op, md = run(root(seq(guarded, log("after", name="after", into="after"), name="main")))
    assert op_state(op) == "FAILED"
    assert states(md) == {"main": "FAILED", "guarded": "FAILED", "after": "ACCEPTED"}
    assert condition(node(md, "guarded").decorators.condition) == ("ERROR", None)
    assert task_state(md, "guarded") == "ACCEPTED"
    assert "nope" in error_status(op).title
    assert blackboard(op) == {}


F, A, E = "FINISHED", "ACCEPTED", "ERROR"


@pytest.mark.parametrize(
    ("kind", "parts", "expected", "part_states"),
    [
        ("all_of", ["true", "x == 5"], True, [(F, True), (F, True)]),
        (
            "all_of",
            ["true", "false", ERR],
            False,
            [(F, True), (F, False), (A, None)],
        ),  # short-circuit
        ("all_of", ["x > 9", ERR], False, [(F, False), (A, None)]),
        ("all_of", [], True, []),
        ("any_of", ["false", "x == 5", ERR], True, [(F, False), (F, True), (A, None)]),
        ("any_of", ["false", "x > 9"], False, [(F, False), (F, False)]),
        ("any_of", [], False, []),
    ],
    ids=[
        "all-true",
        "all-short-circuit",
        "all-first-false",
        "all-empty",
        "any-short-circuit",
        "any-all-false",
        "any-empty",
    ],
)
def test_compound_condition(
    kind: str,
    parts: list[str],
    expected: bool,
    part_states: list[tuple[str, bool | None]],
) -> None:
    inner = " ".join(f"conditions {{ {cel(p)} }}" for p in parts)
    op, md, if_cond = judge(f"{kind} {{ {inner} }}", *SETUP)
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == took(SETUP_STATES, "then" if expected else "else")
    assert condition(if_cond) == ("FINISHED", expected)
    assert [condition(c) for c in getattr(if_cond, kind).conditions] == part_states


@pytest.mark.parametrize(
    ("kind", "parts"), [("all_of", ["true", ERR, "true"]), ("any_of", ["false", ERR, "true"])]
)
def test_compound_condition_with_a_failing_part_is_an_error(kind: str, parts: list[str]) -> None:
    inner = " ".join(f"conditions {{ {cel(p)} }}" for p in parts)
    op, md, if_cond = judge(f"{kind} {{ {inner} }}", *SETUP)
    assert_condition_error(op, md, if_cond, mentions="condition")
    assert [condition(c) for c in getattr(if_cond, kind).conditions] == [
        (F, parts[0] == "true"),
        (E, None),
        (A, None),
    ]


@pytest.mark.parametrize(
    ("inner", "expected"),
    [
        (cel("true"), False),
        (cel("x > 9"), True),
        ("all_of {}", False),
        (f"not {{ {cel('x == 5')} }}", True),
    ],
)
def test_not_condition(inner: str, expected: bool) -> None:
    op, md, if_cond = judge(f"not {{ {inner} }}", *SETUP)
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == took(SETUP_STATES, "then" if expected else "else")
    assert condition(if_cond) == ("FINISHED", expected)
    assert condition(getattr(if_cond, "not")) == ("FINISHED", not expected)


def test_not_of_an_error_is_an_error() -> None:
    op, md, if_cond = judge(f"not {{ {cel(ERR)} }}", *SETUP)
    assert_condition_error(op, md, if_cond, mentions="condition")
    assert condition(getattr(if_cond, "not")) == ("ERROR", None)


def test_behavior_tree_condition_that_succeeds_is_satisfied() -> None:
    check = seq(wait(0.05, name="check_wait"), log("checked", name="check_log"), name="check")
    op, md, if_cond = judge(f"behavior_tree {{ root {check} }}")
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == took(
        {"check": "SUCCEEDED", "check_wait": "SUCCEEDED", "check_log": "SUCCEEDED"}, "then"
    )
    assert condition(if_cond) == ("FINISHED", True)
    cond_tree = if_cond.behavior_tree
    assert cond_tree.tree_id and cond_tree.tree_id != md.behavior_tree.tree_id
    assert cond_tree.State.Name(cond_tree.state) == "SUCCEEDED"


def test_behavior_tree_condition_that_fails_is_unsatisfied() -> None:
    check = seq(
        wait(0.05, name="check_wait"),
        fail("not ready", name="check_fail"),
        log("never", name="check_never"),
        name="check",
    )
    op, md, if_cond = judge(f'behavior_tree {{ tree_id: "probe" root {check} }}')
    assert op_state(op) == "SUCCEEDED"  # an unsatisfied condition does not fail the operation
    assert states(md) == took(
        {
            "check": "FAILED",
            "check_wait": "SUCCEEDED",
            "check_fail": "FAILED",
            "check_never": "ACCEPTED",
        },
        "else",
    )
    assert condition(if_cond) == ("FINISHED", False)
    assert if_cond.behavior_tree.tree_id == "probe"
    assert blackboard(op)["took"] == "else"


STATUS = (
    '{ name: "store" data { create_or_update { blackboard_key: "s" proto { '
    '[type.googleapis.com/intrinsic_proto.status.ExtendedStatus] { title: "jammed" '
    'status_code { component: "app" code: 7 } } } } } }'
)


@pytest.mark.parametrize(
    ("match", "expected"),
    [
        ('blackboard_key: "s" status_code { component: "app" code: 7 }', True),
        ('blackboard_key: "s" status_code { component: "app" }', True),  # code 0: any code
        ('blackboard_key: "s" status_code { code: 7 }', True),  # no component: any
        ('blackboard_key: "s" status_code { component: "app" code: 8 }', False),
        ('blackboard_key: "s" status_code { component: "other" code: 7 }', False),
        ('blackboard_key: "missing" status_code { component: "app" code: 7 }', False),
    ],
    ids=["exact", "any-code", "any-component", "other-code", "other-component", "missing-key"],
)
def test_status_match_condition(match: str, expected: bool) -> None:
    op, md, if_cond = judge(f"status_match {{ {match} }}", STATUS)
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == took({"store": "SUCCEEDED"}, "then" if expected else "else")
    assert condition(if_cond) == ("FINISHED", expected)


def test_status_match_on_a_status_written_by_on_failure() -> None:
    pick = decorate(
        fail("gripper jammed", name="pick"),
        (
            'on_failure { emit_extended_status { to_blackboard_key: "why" extended_status { '
            'title: "pick failed" status_code { component: "app" code: 7 } } } }'
        ),
    )
    recover = branch(
        'status_match { blackboard_key: "why" status_code { component: "app" code: 7 } }',
        log("recovered", name="then", into="took"),
        fail("other", name="else"),
    )
    op, md = run(root(fallback((None, pick), (None, recover))))
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {
        "fb": "SUCCEEDED",
        "pick": "FAILED",
        "br": "SUCCEEDED",
        "then": "SUCCEEDED",
        "else": "ACCEPTED",
    }
    assert reason(md, "pick") == "FAILED_EXECUTION"
    assert condition(getattr(node(md, "br").branch, "if")) == ("FINISHED", True)
    values = blackboard(op)
    assert isinstance(values["why"], ExtendedStatus)
    assert values["took"] == "recovered"
