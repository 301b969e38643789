"""A task node calling a parameterisable tree (§5.16, §5.23), at the engine: the call's
effective parameters as `params` in the call's own scope, the tree's return value as the
task's result, failure and cancellation as for a sub-tree, and the instance in the rendered
`called_tree_state`."""

from __future__ import annotations

import pytest
from google.protobuf import wrappers_pb2

from bt.load import TreeValidationError
from bt.model import BehaviorTree, call_scope
from bt.state import PROCESS_SCOPE, NodeState
from tests.bt.harness import Answer, blackboard, drive, load, op_state

PBT = """
tree_id: "doubler"
description {
  id: "acme.double"
  parameter_description { parameter_message_full_name: "google.protobuf.Int64Value" }
  return_value_description { return_value_message_full_name: "google.protobuf.Int64Value" }
}
root { sequence { children { name: "inner" task { call_behavior { skill_id: "executive.noop" } } }
  children { data { create_or_update { blackboard_key: "local" cel_expression: "params * 2" } } }
} }
return_value_expression: "local"
"""


def pbt(text: str = PBT) -> BehaviorTree:
    return load(text)


INT_5 = "parameters { [type.googleapis.com/google.protobuf.Int64Value] { value: 5 } }"


def caller(params: str = INT_5, extra: str = "") -> str:
    return f"""
tree_id: "main"
root {{ sequence {{
  children {{ data {{ create_or_update {{ blackboard_key: "n" cel_expression: "20" }} }} }}
  children {{ name: "call" task {{ call_behavior {{ skill_id: "acme.double" {params}
    return_value_name: "doubled" {extra} }} }} }}
}} }}
"""


def test_the_call_runs_the_tree_with_its_parameters_in_its_own_scope() -> None:
    done = drive(caller(), pbts=[pbt()])
    assert op_state(done) == "SUCCEEDED"
    assert blackboard(done)["doubled"] == 10
    assert "local" not in blackboard(done) and "params" not in blackboard(done)
    called = done.tree.root.sequence.children[1].task.called_tree_state
    scope = done.state.scope(call_scope(called.tree_id))
    assert wrappers_pb2.Int64Value.FromString(scope["params"].value).value == 5
    assert called.tree_id != "doubler"  # an instance with a tree id of its own


def test_assignments_give_the_effective_parameters() -> None:
    extra = 'assignments { parameter_path: "value" cel_expression: "n + 1" }'
    done = drive(caller(extra=extra), pbts=[pbt()])
    assert blackboard(done)["doubled"] == 42


def test_called_tree_state_shows_the_instance_with_its_node_states() -> None:
    done = drive(caller(), pbts=[pbt()])
    task = done.md.behavior_tree.root.sequence.children[1].task
    shown = task.called_tree_state
    assert shown.root.state == NodeState.SUCCEEDED
    assert shown.root.sequence.children[0].state == NodeState.SUCCEEDED
    assert shown.state == BehaviorTree.SUCCEEDED
    assert shown.blackboard_scope == call_scope(shown.tree_id)
    assert done.md.behavior_tree.blackboard_scope == PROCESS_SCOPE
    assert task.state == task.SUCCEEDED


def test_missing_parameters_fail_the_node_naming_the_type() -> None:
    done = drive(caller(params=""), pbts=[pbt()])
    assert op_state(done) == "FAILED"
    assert "google.protobuf.Int64Value; none were given" in done.error.title
    assert "acme.double" in done.error.title


def test_parameters_of_another_type_are_refused_on_load_naming_both() -> None:
    params = 'parameters { [type.googleapis.com/google.protobuf.StringValue] { value: "x" } }'
    with pytest.raises(TreeValidationError) as err:
        load(caller(params=params), [pbt()])
    assert str(err.value) == (
        "tree 'main', node 3: parameterised tree 'acme.double' takes "
        "google.protobuf.Int64Value, the parameters are google.protobuf.StringValue"
    )


def test_an_unknown_id_is_refused_on_load() -> None:
    with pytest.raises(TreeValidationError) as err:
        load(caller())
    assert str(err.value) == "tree 'main', node 3: unknown skill 'acme.double'"


def test_a_return_value_of_another_type_fails_the_node_naming_both() -> None:
    wrong = pbt(PBT.replace('return_value_expression: "local"', "return_value_expression: \"'x'\""))
    done = drive(caller(), pbts=[wrong])
    assert op_state(done) == "FAILED"
    assert "google.protobuf.StringValue" in done.error.title
    assert "google.protobuf.Int64Value" in done.error.title


def test_a_failure_inside_the_called_tree_fails_the_task() -> None:
    done = drive(caller(), pbts=[pbt()], script={"inner": Answer.fail("gripper jammed")})
    assert op_state(done) == "FAILED"
    assert done.error.title == "gripper jammed"
    assert "doubled" not in blackboard(done)


def test_cancel_reaches_the_called_tree() -> None:
    done = drive(caller(), pbts=[pbt()], script={"inner": Answer.succeed(after=50)}, cancel_at=3)
    assert op_state(done) == "CANCELED"
    shown = done.md.behavior_tree.root.sequence.children[1]
    assert shown.state == NodeState.CANCELED
    assert shown.task.called_tree_state.root.state == NodeState.CANCELED


def test_an_uploaded_called_tree_state_is_refused() -> None:
    loaded = load(caller(), [pbt()])  # output only: a client sending it back is an error
    with pytest.raises(TreeValidationError, match="called_tree_state is output only"):
        load(loaded, [pbt()])


QUAD = """
tree_id: "quad"
description {
  id: "acme.quad"
  parameter_description { parameter_message_full_name: "google.protobuf.Int64Value" }
}
root { sequence {
  children { task { call_behavior { skill_id: "acme.double" return_value_name: "once"
    parameters { [type.googleapis.com/google.protobuf.Int64Value] { } }
    assignments { parameter_path: "value" cel_expression: "params" } } } }
  children { task { call_behavior { skill_id: "acme.double" return_value_name: "twice"
    parameters { [type.googleapis.com/google.protobuf.Int64Value] { } }
    assignments { parameter_path: "value" cel_expression: "once" } } } }
} }
return_value_expression: "twice"
"""


def test_a_called_tree_calls_another_each_call_in_a_scope_of_its_own() -> None:
    double = pbt()
    quad = load(QUAD, [double])
    text = caller().replace("acme.double", "acme.quad")
    done = drive(text, pbts=[double, quad])
    assert op_state(done) == "SUCCEEDED", done.error
    assert blackboard(done)["doubled"] == 20
    outer = done.tree.root.sequence.children[1].task.called_tree_state
    inner = [c.task.called_tree_state for c in outer.root.sequence.children]
    tree_ids = {outer.tree_id, *(t.tree_id for t in inner)}
    assert len(tree_ids) == 3 and not tree_ids & {"doubler", "quad", "main"}
    params = [
        wrappers_pb2.Int64Value.FromString(done.state.scope(call_scope(t))["params"].value).value
        for t in (outer.tree_id, inner[0].tree_id, inner[1].tree_id)
    ]
    assert params == [5, 5, 10]
