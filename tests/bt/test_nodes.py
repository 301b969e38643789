"""Every node type and decorator, success and failure path, driven by the engine harness.

Each test runs a tree in text format with tests/bt/harness.py (the engine alone, the built-in
skills answered by script, no gRPC, no SQL) and checks the RunMetadata a client would see (the
tree with each node's state), the error or result and the blackboard. The end-to-end checks
through the real server are in test_nodes_end_to_end.py; conditions are in test_conditions.py.
"""

from __future__ import annotations

import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from google.protobuf import wrappers_pb2

from tests.bt.harness import (
    Phase,
    blackboard,
    blackboard_value,
    drive,
    error_status,
    op_state,
    result,
    run,
)
from tests.conftest import fail, log, task, wait
from tests.trees import (
    BehaviorTree,
    ExtendedStatus,
    branch,
    cel,
    condition,
    data,
    decorate,
    fallback,
    loop,
    node,
    noop,
    par,
    py,
    reason,
    retry,
    root,
    selector,
    seq,
    states,
    store,
    string_item,
    task_state,
)


def test_sequence_runs_all_children_in_order() -> None:
    op, md = run(
        root(
            seq(
                log("first", name="a", into="a"),
                data("b", "a + ' then second'", name="b"),
                noop("c"),
                name="main",
            )
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"main": "SUCCEEDED", "a": "SUCCEEDED", "b": "SUCCEEDED", "c": "SUCCEEDED"}
    assert blackboard(op) == {"a": "first", "b": "first then second"}


def test_sequence_stops_at_the_first_failure() -> None:
    op, md = run(
        root(
            seq(
                noop("a"),
                fail("b broke", name="b"),
                noop("c"),
                log("never", name="d", into="d"),
                name="main",
            )
        ),
    )
    assert op_state(op) == "FAILED"
    assert states(md) == {
        "main": "FAILED",
        "a": "SUCCEEDED",
        "b": "FAILED",
        "c": "ACCEPTED",
        "d": "ACCEPTED",
    }
    assert reason(md, "main") == reason(md, "b") == "FAILED_EXECUTION"
    assert op.error.title == "b broke"
    assert "d" not in blackboard(op)


def test_empty_sequence_succeeds() -> None:
    op, md = run(root('{ name: "empty" sequence {} }'))
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"empty": "SUCCEEDED"}


def test_parallel_succeeds_when_every_child_succeeds() -> None:
    op, md = run(
        root(
            par(
                wait(0.1, name="slow"),
                wait(0.05, name="fast"),
                log("x", name="log", into="x"),
                seq(noop("inner"), name="branch"),
                name="all",
            )
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {
        "all": "SUCCEEDED",
        "slow": "SUCCEEDED",
        "fast": "SUCCEEDED",
        "log": "SUCCEEDED",
        "branch": "SUCCEEDED",
        "inner": "SUCCEEDED",
    }
    assert blackboard(op) == {"x": "x"}


def test_parallel_failure_cancels_running_siblings_then_fails() -> None:
    # `long` would succeed after 1 s if it were not canceled; `boom` fails at once.
    op, md = run(root(par(wait(1.0, name="long"), fail("boom", name="boom"), name="both")))
    assert op_state(op) == "FAILED"
    assert states(md) == {"both": "FAILED", "long": "CANCELED", "boom": "FAILED"}
    assert task_state(md, "long") == "CANCELED"
    assert reason(md, "both") == "FAILED_EXECUTION"
    assert op.error.title == "boom"
    assert error_status(op).title == "boom"


def test_empty_parallel_succeeds() -> None:
    op, md = run(root('{ name: "empty" parallel {} }'))
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"empty": "SUCCEEDED"}


def test_selector_runs_the_first_branch_whose_condition_holds() -> None:
    op, md = run(
        root(
            seq(
                data("x", "2", name="set"),
                selector(
                    (cel("x == 1"), log("one", name="one", into="took")),
                    (cel("x == 2"), log("two", name="two", into="took")),
                    (cel("x > 0"), log("positive", name="positive", into="took")),
                    (None, noop("default")),
                ),
                name="main",
            )
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {
        "main": "SUCCEEDED",
        "set": "SUCCEEDED",
        "pick": "SUCCEEDED",
        "one": "ACCEPTED",
        "two": "SUCCEEDED",
        "positive": "ACCEPTED",
        "default": "ACCEPTED",
    }
    branches = node(md, "pick").selector.branches
    assert condition(branches[0].condition) == ("FINISHED", False)
    assert condition(branches[1].condition) == ("FINISHED", True)
    assert condition(branches[2].condition) == ("ACCEPTED", None)  # never evaluated
    assert blackboard(op)["took"] == "two"


def test_selector_branch_without_condition_is_taken() -> None:
    op, md = run(root(selector((cel("false"), noop("no")), (None, noop("yes")))))
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"pick": "SUCCEEDED", "no": "ACCEPTED", "yes": "SUCCEEDED"}


def test_selector_result_is_the_chosen_branch_result() -> None:
    op, md = run(
        root(selector((cel("true"), fail("chosen failed", name="chosen")), (None, noop("other")))),
    )
    assert op_state(op) == "FAILED"
    assert states(md) == {"pick": "FAILED", "chosen": "FAILED", "other": "ACCEPTED"}
    assert op.error.title == "chosen failed"


def test_selector_fails_when_no_condition_holds() -> None:
    op, md = run(root(selector((cel("false"), noop("a")), (cel("1 > 2"), noop("b")))))
    assert op_state(op) == "FAILED"
    assert states(md) == {"pick": "FAILED", "a": "ACCEPTED", "b": "ACCEPTED"}
    assert reason(md, "pick") == "FAILED_EXECUTION"
    branches = node(md, "pick").selector.branches
    assert [condition(b.condition) for b in branches] == [("FINISHED", False)] * 2
    status = error_status(op)
    assert "no branch" in status.title
    assert status.related_to.behavior_tree_node.node_id == node(md, "pick").id


def test_selector_deprecated_children_are_guarded_by_their_decorator_conditions() -> None:
    guarded = [
        decorate(noop("a"), f"condition {{ {cel('false')} }}"),
        decorate(log("b", name="b", into="took"), f"condition {{ {cel('true')} }}"),
        noop("c"),
    ]
    kids = " ".join(f"children {c}" for c in guarded)
    op, md = run(root(f'{{ name: "pick" selector {{ {kids} }} }}'))
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"pick": "SUCCEEDED", "a": "ACCEPTED", "b": "SUCCEEDED", "c": "ACCEPTED"}
    assert condition(node(md, "a").decorators.condition) == ("FINISHED", False)
    assert condition(node(md, "b").decorators.condition) == ("FINISHED", True)
    assert blackboard(op) == {"took": "b"}


def test_selector_deprecated_children_without_satisfied_guard_fail() -> None:
    guarded = [decorate(noop(n), f"condition {{ {cel('false')} }}") for n in ("a", "b")]
    kids = " ".join(f"children {c}" for c in guarded)
    op, md = run(root(f'{{ name: "pick" selector {{ {kids} }} }}'))
    assert op_state(op) == "FAILED"
    assert states(md) == {"pick": "FAILED", "a": "ACCEPTED", "b": "ACCEPTED"}


def test_fallback_first_success_wins() -> None:
    op, md = run(
        root(
            fallback(
                (None, fail("first try failed", name="t1")),
                (None, log("second", name="t2", into="took")),
                (None, log("third", name="t3", into="took")),
            )
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"fb": "SUCCEEDED", "t1": "FAILED", "t2": "SUCCEEDED", "t3": "ACCEPTED"}
    assert blackboard(op) == {"took": "second"}


def test_fallback_fails_when_every_try_fails() -> None:
    op, md = run(
        root(fallback((None, fail("first", name="t1")), (None, fail("second", name="t2"))))
    )
    assert op_state(op) == "FAILED"
    assert states(md) == {"fb": "FAILED", "t1": "FAILED", "t2": "FAILED"}
    assert reason(md, "fb") == "FAILED_EXECUTION"
    status = error_status(op)
    assert "every try" in status.title
    assert status.related_to.behavior_tree_node.node_id == node(md, "fb").id
    assert [c.title for c in status.context] == ["first", "second"]


def test_fallback_skips_a_try_whose_condition_is_unsatisfied() -> None:
    op, md = run(
        root(
            fallback(
                (cel("false"), log("skipped", name="t1", into="took")),
                (cel("true"), log("ran", name="t2", into="took")),
            )
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"fb": "SUCCEEDED", "t1": "ACCEPTED", "t2": "SUCCEEDED"}
    tries = node(md, "fb").fallback.tries
    assert condition(tries[0].condition) == ("FINISHED", False)
    assert condition(tries[1].condition) == ("FINISHED", True)
    assert blackboard(op) == {"took": "ran"}


def test_fallback_with_only_unsatisfied_tries_fails() -> None:
    op, md = run(root(fallback((cel("false"), noop("t1")))))
    assert op_state(op) == "FAILED"
    assert states(md) == {"fb": "FAILED", "t1": "ACCEPTED"}


def test_fallback_deprecated_children_form() -> None:
    kids = " ".join(f"children {c}" for c in (fail("nope", name="c1"), noop("c2"), noop("c3")))
    op, md = run(root(f'{{ name: "fb" fallback {{ {kids} }} }}'))
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"fb": "SUCCEEDED", "c1": "FAILED", "c2": "SUCCEEDED", "c3": "ACCEPTED"}


def test_empty_fallback_fails() -> None:
    op, md = run(root('{ name: "fb" fallback {} }'))
    assert op_state(op) == "FAILED"
    assert states(md) == {"fb": "FAILED"}
    assert reason(md, "fb") == "FAILED_EXECUTION"


@pytest.mark.parametrize(
    ("flag", "taken", "skipped"), [("true", "then", "else"), ("false", "else", "then")]
)
def test_branch_runs_then_or_else(flag: str, taken: str, skipped: str) -> None:
    op, md = run(
        root(
            seq(
                data("flag", flag, name="set"),
                branch(
                    cel("flag"),
                    log("then", name="then", into="took"),
                    log("else", name="else", into="took"),
                ),
                name="main",
            )
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {
        "main": "SUCCEEDED",
        "set": "SUCCEEDED",
        "br": "SUCCEEDED",
        taken: "SUCCEEDED",
        skipped: "ACCEPTED",
    }
    assert condition(getattr(node(md, "br").branch, "if")) == ("FINISHED", flag == "true")
    assert blackboard(op)["took"] == taken


def test_branch_result_is_the_child_result() -> None:
    op, md = run(root(branch(cel("true"), fail("then failed", name="then"), noop("else"))))
    assert op_state(op) == "FAILED"
    assert states(md) == {"br": "FAILED", "then": "FAILED", "else": "ACCEPTED"}
    assert op.error.title == "then failed"


@pytest.mark.parametrize(
    ("flag", "then", "otherwise", "present"),
    [
        ("true", None, "else", "else"),  # holds, no `then`
        ("false", "then", None, "then"),  # does not hold, no `else`
    ],
)
def test_branch_missing_child_counts_as_success(
    flag: str, then: str | None, otherwise: str | None, present: str
) -> None:
    op, md = run(
        root(
            branch(
                cel(flag),
                fail("must not run", name=then) if then else None,
                fail("must not run", name=otherwise) if otherwise else None,
            )
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"br": "SUCCEEDED", present: "ACCEPTED"}


def test_retry_succeeds_after_failures_with_recovery() -> None:
    attempt = seq(
        data("seen", "seen + [n]", name="record"),
        branch(
            cel("n < 2"),
            fail("not yet", name="not_yet"),
            log("made it", name="made_it", into="result"),
        ),
        name="attempt",
    )
    op, md = run(
        root(
            seq(
                data("seen", "[]", name="init_seen"),
                data("recoveries", "0", name="init_recoveries"),
                retry(
                    attempt,
                    max_tries=5,
                    recovery=data("recoveries", "recoveries + 1", name="recover"),
                ),
                name="main",
            )
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {
        "main": "SUCCEEDED",
        "init_seen": "SUCCEEDED",
        "init_recoveries": "SUCCEEDED",
        "retry": "SUCCEEDED",
        "attempt": "SUCCEEDED",
        "record": "SUCCEEDED",
        "br": "SUCCEEDED",
        "not_yet": "ACCEPTED",
        "made_it": "SUCCEEDED",
        "recover": "ACCEPTED",  # ran after tries 1 and 2, then reset with the child
    }
    assert node(md, "retry").retry.num_tries == 3
    values = blackboard(op)
    assert values["seen"] == [0, 1, 2]  # the counter is 0 for the first try
    assert values["recoveries"] == 2
    assert values["n"] == 2
    assert values["result"] == "made it"


def test_retry_fails_when_max_tries_is_reached() -> None:
    attempt = seq(
        data("seen", "seen + [n]", name="record"), fail("always", name="always"), name="attempt"
    )
    op, md = run(
        root(
            seq(
                data("seen", "[]", name="init_seen"),
                data("recoveries", "0", name="init_recoveries"),
                retry(
                    attempt,
                    max_tries=3,
                    recovery=data("recoveries", "recoveries + 1", name="recover"),
                ),
                name="main",
            )
        ),
    )
    assert op_state(op) == "FAILED"
    assert states(md) == {
        "main": "FAILED",
        "init_seen": "SUCCEEDED",
        "init_recoveries": "SUCCEEDED",
        "retry": "FAILED",
        "attempt": "FAILED",
        "record": "SUCCEEDED",
        "always": "FAILED",
        "recover": "ACCEPTED",  # not run after the last try
    }
    assert reason(md, "retry") == "FAILED_EXECUTION"
    assert node(md, "retry").retry.num_tries == 3
    values = blackboard(op)
    assert values["seen"] == [0, 1, 2]
    assert values["recoveries"] == 2
    assert op.error.title == "always"


def test_retry_without_recovery_reruns_the_child() -> None:
    attempt = seq(
        data("seen", "seen + [n]", name="record"),
        branch(cel("n == 0"), fail("first fails", name="first_fails"), None),
        name="attempt",
    )
    op, md = run(
        root(seq(data("seen", "[]", name="init"), retry(attempt, max_tries=2), name="main"))
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {
        "main": "SUCCEEDED",
        "init": "SUCCEEDED",
        "retry": "SUCCEEDED",
        "attempt": "SUCCEEDED",
        "record": "SUCCEEDED",
        "br": "SUCCEEDED",
        "first_fails": "ACCEPTED",
    }
    assert node(md, "retry").retry.num_tries == 2
    assert blackboard(op)["seen"] == [0, 1]


def test_retry_fails_when_recovery_fails() -> None:
    op, md = run(
        root(
            retry(
                fail("child failed", name="child"),
                max_tries=5,
                recovery=fail("recovery failed", name="recover"),
            )
        ),
    )
    assert op_state(op) == "FAILED"
    assert states(md) == {"retry": "FAILED", "child": "FAILED", "recover": "FAILED"}
    assert node(md, "retry").retry.num_tries == 1
    assert op.error.title == "recovery failed"
    assert blackboard(op) == {"n": 0}


def test_loop_runs_max_times() -> None:
    op, md = run(
        root(
            seq(
                data("seen", "[]", name="init"),
                loop(data("seen", "seen + [i]", name="body"), max_times=3),
                name="main",
            )
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {
        "main": "SUCCEEDED",
        "init": "SUCCEEDED",
        "loop": "SUCCEEDED",
        "body": "SUCCEEDED",
    }
    assert node(md, "loop").loop.num_times == 3
    values = blackboard(op)
    assert values["seen"] == [0, 1, 2]
    assert values["i"] == 2


def test_loop_while_condition_over_the_counter() -> None:
    op, md = run(
        root(
            seq(
                data("seen", "[]", name="init"),
                loop(data("seen", "seen + [i]", name="body"), extra=f"while {{ {cel('i < 2')} }}"),
                name="main",
            )
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {
        "main": "SUCCEEDED",
        "init": "SUCCEEDED",
        "loop": "SUCCEEDED",
        "body": "ACCEPTED",
    }  # reset before the check that ended the loop
    assert node(md, "loop").loop.num_times == 2
    assert condition(getattr(node(md, "loop").loop, "while")) == ("FINISHED", False)
    assert blackboard(op)["seen"] == [0, 1]


def test_loop_while_unsatisfied_at_once_runs_zero_iterations() -> None:
    op, md = run(
        root(loop(log("never", name="body", into="ran"), extra=f"while {{ {cel('false')} }}")),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"loop": "SUCCEEDED", "body": "ACCEPTED"}
    assert node(md, "loop").loop.num_times == 0
    assert "ran" not in blackboard(op)


def test_loop_fails_when_do_fails() -> None:
    # No while and no max_times: the loop repeats until its body fails.
    body = seq(
        data("seen", "seen + [i]", name="record"),
        branch(cel("i == 2"), fail("third iteration failed", name="boom"), None),
        name="body",
    )
    op, md = run(root(seq(data("seen", "[]", name="init"), loop(body), name="main")))
    assert op_state(op) == "FAILED"
    assert states(md) == {
        "main": "FAILED",
        "init": "SUCCEEDED",
        "loop": "FAILED",
        "body": "FAILED",
        "record": "SUCCEEDED",
        "br": "FAILED",
        "boom": "FAILED",
    }
    assert reason(md, "loop") == "FAILED_EXECUTION"
    assert node(md, "loop").loop.num_times == 2
    assert blackboard(op)["seen"] == [0, 1, 2]
    assert op.error.title == "third iteration failed"


def test_loop_for_each_over_protos() -> None:
    items = " ".join(
        f"items {{ [type.googleapis.com/intrinsic_proto.status.ExtendedStatus] "
        f'{{ title: "{t}" }} }}'
        for t in ("a", "b", "c")
    )
    for_each = f'for_each {{ protos {{ {items} }} value_blackboard_key: "item" }}'
    op, md = run(
        root(
            seq(
                data("seen", "[]", name="init"),
                loop(
                    data("seen", "seen + [string(i) + ':' + item.title]", name="body"),
                    extra=for_each,
                ),
                name="main",
            )
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {
        "main": "SUCCEEDED",
        "init": "SUCCEEDED",
        "loop": "SUCCEEDED",
        "body": "ACCEPTED",
    }
    assert node(md, "loop").loop.num_times == 3
    values = blackboard(op)
    assert values["seen"] == ["0:a", "1:b", "2:c"]
    assert values["item"].title == "c"


def test_loop_for_each_over_a_generator_expression() -> None:
    for_each = (
        'for_each { generator_cel_expression: "xs.map(x, x * 10)" value_blackboard_key: "item" }'
    )
    op, _md = run(
        root(
            seq(
                data("xs", "[1, 2, 3]", name="init_xs"),
                data("total", "0", name="init_total"),
                loop(data("total", "total + item", name="body"), counter="", extra=for_each),
                name="main",
            ),
            returns="total",
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    _, md = op, op.md
    assert states(md) == {
        "main": "SUCCEEDED",
        "init_xs": "SUCCEEDED",
        "init_total": "SUCCEEDED",
        "loop": "SUCCEEDED",
        "body": "ACCEPTED",
    }
    assert node(md, "loop").loop.num_times == 3
    assert result(op) == 60


def test_loop_for_each_generator_error_fails_theloop() -> None:
    for_each = 'for_each { generator_cel_expression: "missing_list" value_blackboard_key: "x" }'
    op, md = run(root(loop(noop("body"), counter="", extra=for_each)))
    assert op_state(op) == "FAILED"
    assert states(md) == {"loop": "FAILED", "body": "ACCEPTED"}
    assert "missing_list" in error_status(op).title


def test_data_create_or_update_with_proto() -> None:
    proto = (
        "proto { [type.googleapis.com/intrinsic_proto.status.ExtendedStatus] "
        '{ title: "hello" status_code { component: "app" code: 3 } } }'
    )
    op, md = run(
        root(
            seq(
                store("s", proto, name="store"),
                name="main",
            ),
            returns="s.title + '/' + string(s.status_code.code)",
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"main": "SUCCEEDED", "store": "SUCCEEDED"}
    assert result(op) == "hello/3"
    stored = py(blackboard_value(op, "s"))
    assert stored.title == "hello"
    assert (stored.status_code.component, stored.status_code.code) == ("app", 3)


def test_data_create_or_update_with_unknown_proto_type_fails() -> None:
    proto = 'proto { type_url: "type.googleapis.com/no.such.Message" value: "" }'
    op, md = run(
        root(store("s", proto, name="store")),
    )
    assert op_state(op) == "FAILED"
    assert states(md) == {"store": "FAILED"}
    assert "no.such.Message" in error_status(op).title
    assert "s" not in blackboard(op)


def test_data_create_or_update_with_cel_expression() -> None:
    op, md = run(
        root(
            seq(
                data("x", "1 + 2", name="x"),
                data("x", "x * 2", name="again"),
                data("y", "'v' + string(x)", name="y"),
                name="main",
            ),
            returns="y",
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {
        "main": "SUCCEEDED",
        "x": "SUCCEEDED",
        "again": "SUCCEEDED",
        "y": "SUCCEEDED",
    }
    assert blackboard(op) == {"x": 6, "y": "v6"}
    assert blackboard_value(op, "x").TypeName() == "google.protobuf.Int64Value"
    assert result(op) == "v6"


def test_data_create_or_update_with_protos() -> None:
    items = (
        "items { [type.googleapis.com/google.protobuf.Int64Value] { value: 1 } } "
        + string_item("two")
    )
    op, md = run(
        root(
            seq(
                store("list", f"protos {{ {items} }}", name="store"),
                name="main",
            ),
            returns="list[1] + '/' + string(list[0] + 1)",
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"main": "SUCCEEDED", "store": "SUCCEEDED"}
    assert blackboard_value(op, "list").TypeName() == "intrinsic_proto.executive.AnyList"
    assert blackboard(op) == {"list": [1, "two"]}
    assert result(op) == "two/2"


def test_data_remove_of_a_missing_key_succeeds() -> None:
    op, md = run(root('{ name: "rm" data { remove { blackboard_key: "nothing" } } }'))
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"rm": "SUCCEEDED"}
    assert blackboard(op) == {}


def test_data_cel_evaluation_error_fails_the_node() -> None:
    op, md = run(root(seq(data("y", "nope + 1", name="compute"), noop("after"), name="main")))
    assert op_state(op) == "FAILED"
    assert states(md) == {"main": "FAILED", "compute": "FAILED", "after": "ACCEPTED"}
    assert reason(md, "compute") == "FAILED_EXECUTION"
    status = error_status(op)
    assert "'y'" in status.title and "nope" in status.title, status.title
    assert status.severity == ExtendedStatus.ERROR
    ref = status.related_to.behavior_tree_node
    assert (ref.tree_id, ref.node_id) == (md.behavior_tree.tree_id, node(md, "compute").id)
    assert op.error.title == status.title
    assert blackboard(op) == {}


def test_fail_node_fails_with_its_extended_status() -> None:
    fail_node = decorate(
        '{ name: "stop" fail {} }',
        (
            'on_failure { emit_extended_status { extended_status { title: "custom failure" '
            'status_code { component: "my.app" code: 42 } } } }'
        ),
    )
    op, md = run(root(seq(noop("before"), fail_node, noop("after"), name="main")))
    assert op_state(op) == "FAILED"
    assert states(md) == {
        "main": "FAILED",
        "before": "SUCCEEDED",
        "stop": "FAILED",
        "after": "ACCEPTED",
    }
    assert reason(md, "stop") == "FAILED_EXECUTION"
    assert op.error.title == "custom failure"
    status = error_status(op)
    assert status.title == "custom failure"
    assert (status.status_code.component, status.status_code.code) == ("my.app", 42)
    ref = status.related_to.behavior_tree_node
    assert (ref.tree_id, ref.node_id) == (md.behavior_tree.tree_id, node(md, "stop").id)


def test_fail_node_without_status_still_fails() -> None:
    op, md = run(root('{ name: "stop" fail {} }'))
    assert op_state(op) == "FAILED"
    assert states(md) == {"stop": "FAILED"}
    assert reason(md, "stop") == "FAILED_EXECUTION"
    status = error_status(op)
    assert status.title
    assert status.related_to.behavior_tree_node.node_id == node(md, "stop").id


def test_sub_tree_runs_its_tree_with_its_own_ids() -> None:
    inner = (
        'tree { tree_id: "inner" root { name: "inner_root" sequence { '
        f"children {log('from inner', name='inner_log', into='x')} }} }} }}"
    )
    op, md = run(
        root(
            seq(
                f'{{ name: "call" sub_tree {{ {inner} }} }}',
                data("y", "x + '!'", name="after"),
                name="main",
            ),
            returns="y",
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {
        "main": "SUCCEEDED",
        "call": "SUCCEEDED",
        "inner_root": "SUCCEEDED",
        "inner_log": "SUCCEEDED",
        "after": "SUCCEEDED",
    }
    sub = node(md, "call").sub_tree.tree
    assert sub.tree_id == "inner" != md.behavior_tree.tree_id
    assert BehaviorTree.State.Name(sub.state) == "SUCCEEDED"
    # Its own id space: numbering starts again at 1, like the process tree's.
    assert (node(md, "inner_root").id, node(md, "inner_log").id) == (1, 2)
    assert node(md, "main").id == 1
    assert result(op) == "from inner!"


def test_sub_tree_fails_when_its_tree_fails() -> None:
    stop = decorate(
        '{ name: "inner_fail" fail {} }',
        'on_failure { emit_extended_status { extended_status { title: "inner" } } }',
    )
    op, md = run(
        root(
            seq(
                f'{{ name: "call" sub_tree {{ tree {{ root {stop} }} }} }}',
                noop("after"),
                name="main",
            )
        ),
    )
    assert op_state(op) == "FAILED"
    assert states(md) == {
        "main": "FAILED",
        "call": "FAILED",
        "inner_fail": "FAILED",
        "after": "ACCEPTED",
    }
    sub = node(md, "call").sub_tree.tree
    assert sub.tree_id and sub.tree_id != md.behavior_tree.tree_id  # assigned on load
    assert BehaviorTree.State.Name(sub.state) == "FAILED"
    status = error_status(op)
    assert status.title == "inner"
    ref = status.related_to.behavior_tree_node
    assert (ref.tree_id, ref.node_id) == (sub.tree_id, node(md, "inner_fail").id)


def test_debug_without_suspend_succeeds() -> None:
    op, md = run(root(seq('{ name: "dbg" debug {} }', noop("after"), name="main")))
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"main": "SUCCEEDED", "dbg": "SUCCEEDED", "after": "SUCCEEDED"}


def test_task_success_stores_the_return_value() -> None:
    op, md = run(
        root(
            seq(
                log("hello", name="greet", into="greeting"),
                log("unstored", name="quiet"),
                noop("noop"),
                name="main",
            )
        ),
    )
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {
        "main": "SUCCEEDED",
        "greet": "SUCCEEDED",
        "quiet": "SUCCEEDED",
        "noop": "SUCCEEDED",
    }
    assert [task_state(md, n) for n in ("greet", "quiet", "noop")] == ["SUCCEEDED"] * 3
    value = blackboard_value(op, "greeting")
    assert value.TypeName() == "google.protobuf.StringValue"
    assert blackboard(op) == {"greeting": "hello"}  # no return_value_name: not stored


def test_task_parameter_assignments_change_the_effective_parameters() -> None:
    greet = task(
        "executive.log",
        name="greet",
        params=('[type.googleapis.com/google.protobuf.StringValue] { value: "static" }'),
        extra=(
            'assignments { parameter_path: "value" cel_expression: "\'hello \' + who" } '
            'return_value_name: "out"'
        ),
    )
    op, md = run(root(seq(data("who", "'world'", name="set"), greet, name="main")))
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"main": "SUCCEEDED", "set": "SUCCEEDED", "greet": "SUCCEEDED"}
    assert blackboard(op)["out"] == "hello world"
    # The uploaded parameters are never modified.
    shown = wrappers_pb2.StringValue()
    assert node(md, "greet").task.call_behavior.parameters.Unpack(shown)
    assert shown.value == "static"


def test_task_parameter_assignment_error_fails_the_node() -> None:
    greet = task(
        "executive.log",
        name="greet",
        params=('[type.googleapis.com/google.protobuf.StringValue] { value: "static" }'),
        extra=(
            'assignments { parameter_path: "value" cel_expression: "nobody + 1" } '
            'return_value_name: "out"'
        ),
    )
    op, md = run(root(greet))
    assert op_state(op) == "FAILED"
    assert states(md) == {"greet": "FAILED"}
    assert task_state(md, "greet") == "ACCEPTED"  # the skill never started
    status = error_status(op)
    assert "nobody" in status.title
    assert status.related_to.behavior_tree_node.node_id == node(md, "greet").id
    assert blackboard(op) == {}


def test_decorator_condition_unsatisfied_fails_without_running() -> None:
    guarded = decorate(
        seq(log("ran", name="inner", into="ran"), name="guarded"), f"condition {{ {cel('x > 5')} }}"
    )
    op, md = run(root(seq(data("x", "1", name="set"), guarded, noop("after"), name="main")))
    assert op_state(op) == "FAILED"
    assert states(md) == {
        "main": "FAILED",
        "set": "SUCCEEDED",
        "guarded": "FAILED",
        "inner": "ACCEPTED",
        "after": "ACCEPTED",
    }
    assert reason(md, "guarded") == "FAILED_CONDITION"
    assert reason(md, "main") == "FAILED_EXECUTION"
    assert condition(node(md, "guarded").decorators.condition) == ("FINISHED", False)
    assert task_state(md, "inner") == "ACCEPTED"
    assert blackboard(op) == {"x": 1}
    status = error_status(op)
    assert status.related_to.behavior_tree_node.node_id == node(md, "guarded").id


def test_decorator_condition_satisfied_runs_the_node() -> None:
    guarded = decorate(log("ran", name="guarded", into="ran"), f"condition {{ {cel('x > 0')} }}")
    op, md = run(root(seq(data("x", "1", name="set"), guarded, name="main")))
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"main": "SUCCEEDED", "set": "SUCCEEDED", "guarded": "SUCCEEDED"}
    assert condition(node(md, "guarded").decorators.condition) == ("FINISHED", True)
    assert blackboard(op) == {"x": 1, "ran": "ran"}


def test_on_failure_writes_the_given_extended_status_with_context() -> None:
    pick = decorate(
        fail("gripper jammed", name="pick"),
        (
            'on_failure { emit_extended_status { to_blackboard_key: "why" extended_status { '
            'title: "pick failed" status_code { component: "app" code: 7 } } } }'
        ),
    )
    ok = decorate(noop("ok"), 'on_failure { emit_extended_status { to_blackboard_key: "ok_why" } }')
    op, md = run(root(fallback((None, pick), (None, ok))))
    assert op_state(op) == "SUCCEEDED"
    assert states(md) == {"fb": "SUCCEEDED", "pick": "FAILED", "ok": "SUCCEEDED"}
    values = blackboard(op)
    assert set(values) == {"why"}  # a node that succeeds leaves its key untouched
    why = values["why"]
    assert why.title == "pick failed"
    assert (why.status_code.component, why.status_code.code) == ("app", 7)
    assert [c.title for c in why.context] == ["gripper jammed"]


def test_on_failure_without_extended_status_writes_the_propagated_status() -> None:
    pick = decorate(
        seq(noop("before"), fail("gripper jammed", name="skill"), name="pick"),
        'on_failure { emit_extended_status { to_blackboard_key: "why" } }',
    )
    op, md = run(root(pick))
    assert op_state(op) == "FAILED"
    assert states(md) == {"pick": "FAILED", "before": "SUCCEEDED", "skill": "FAILED"}
    why = blackboard(op)["why"]
    assert why.title == "gripper jammed"
    assert (why.status_code.component, why.status_code.code) == ("executive.skills", 1)
    assert error_status(op).title == "gripper jammed"


# --- suspensions: step-wise, breakpoints, disabled nodes (over gRPC: test_operator_controls) ---


def stops(tree_text: str, **options: object) -> list[str]:
    """The names of the nodes the run suspended at, in order, then its outcome."""
    done = drive(tree_text, **options)  # type: ignore[arg-type]
    names = [done.index.info((s.tree_id, s.node_id)).node.name for s in done.suspensions]
    return [*names, done.outcome.value]


def test_step_wise_suspends_after_each_node_that_finishes() -> None:
    assert stops(root(seq(noop("a"), noop("b"), name="s")), step_wise=True) == [
        "a",
        "b",
        "SUCCEEDED",
    ]
    assert stops(root(loop(noop("body"), max_times=3)), step_wise=True) == [
        "body",
        "body",
        "body",
        "SUCCEEDED",
    ]
    attempt = seq(
        data("k", "n", name="d"),
        branch(cel("n < 1"), fail("first try", name="f"), None),
        name="att",
    )
    assert stops(root(retry(attempt, max_tries=3)), step_wise=True) == [
        *("d", "f", "br", "att"),
        *("d", "br", "att"),
        "SUCCEEDED",
    ]


def test_breakpoints_suspend_before_and_after_their_node() -> None:
    before = decorate(data("k", "1", name="d"), "breakpoint: BEFORE")
    after = decorate(seq(noop("b1"), noop("b2"), name="inner"), "breakpoint: AFTER")
    assert stops(root(seq(noop("a"), before, after, noop("c"), name="s"))) == [
        "d",
        "inner",
        "SUCCEEDED",
    ]
    check = decorate(noop("probe"), "breakpoint: BEFORE")
    in_condition = branch(f"behavior_tree {{ root {check} }}", noop("then"), None)
    assert stops(root(in_condition)) == ["probe", "SUCCEEDED"]


def test_disabled_nodes_start_no_skill() -> None:
    off = decorate(fail("must not run", name="off"), "execution_settings { mode: DISABLED }")
    in_fallback = decorate(noop("skipped"), "execution_settings { mode: DISABLED }")
    done = drive(root(seq(off, fallback((None, in_fallback), (None, noop("next"))), name="s")))
    assert done.outcome is Phase.SUCCEEDED
    assert states(done.md)["off"] == "SUCCEEDED" and states(done.md)["skipped"] == "FAILED"
    started = [e for e in done.events if isinstance(e, ev.SkillCallStarted)]
    assert [done.index.info((e.tree_id, e.node_id)).node.name for e in started] == ["next"]
