"""Building trees in text format, running them through the real server, reading results."""

from __future__ import annotations

from typing import Any as AnyType

from executive_pb.intrinsic.executive import (
    any_list_pb2,
    behavior_tree_pb2,
    blackboard_service_pb2,
    blackboard_service_pb2_grpc,
    run_metadata_pb2,
    run_response_pb2,
)
from executive_pb.intrinsic.status import extended_status_pb2
from google.longrunning import operations_pb2
from google.protobuf import any_pb2, wrappers_pb2

from executive.client import ExecutiveClient, metadata_of
from tests.conftest import Cell, task, tree

BehaviorTree = behavior_tree_pb2.BehaviorTree
Node = BehaviorTree.Node
TaskState = BehaviorTree.TaskNode
CondState = BehaviorTree.Condition
RunMetadata = run_metadata_pb2.RunMetadata
S = RunMetadata.State
ExtendedStatus = extended_status_pb2.ExtendedStatus
Operation = operations_pb2.Operation

TIMEOUT = 10.0  # seconds a single tree may take before a test gives up (they take ~0.1 s)


# --- running trees and reading the result -------------------------------------------------------


def run(cell: Cell, text: str, *, timeout: float = TIMEOUT) -> tuple[Operation, RunMetadata]:
    """Create and start the tree in `text`; poll until it has stopped; (operation, metadata)."""
    op = cell.client.create(tree(text))
    cell.client.start(op.name)
    op = cell.client.wait_stopped(op.name, timeout=timeout)
    return op, metadata_of(op)


def resume_until_done(client: ExecutiveClient, name: str) -> tuple[Operation, RunMetadata]:
    client.resume(name)
    op = client.wait_for(name, lambda o: o.done, timeout=TIMEOUT)
    return op, metadata_of(op)


def nodes(md: RunMetadata) -> dict[str, Node]:
    """Every named node of the rendered tree (process tree, sub-trees, condition trees)."""
    found: dict[str, Node] = {}

    def visit(message: AnyType) -> None:
        if isinstance(message, Node) and message.HasField("name"):
            assert message.name not in found, f"node name {message.name!r} used twice"
            found[message.name] = message
        for field, value in message.ListFields():
            if field.type != field.TYPE_MESSAGE or field.message_type.GetOptions().map_entry:
                continue
            if field.message_type.full_name == "google.protobuf.Any":
                continue
            for item in value if field.is_repeated else [value]:
                visit(item)

    visit(md.behavior_tree)
    return found


def node(md: RunMetadata, name: str) -> Node:
    return nodes(md)[name]


def states(md: RunMetadata) -> dict[str, str]:
    """The state of every named node, by name: {"greet": "SUCCEEDED", ...}."""
    return {name: Node.State.Name(n.state) for name, n in nodes(md).items()}


def state(md: RunMetadata, name: str) -> str:
    return Node.State.Name(node(md, name).state)


def reason(md: RunMetadata, name: str) -> str:
    n = node(md, name)
    return Node.FailureReason.Name(n.failure_reason) if n.HasField("failure_reason") else ""


def task_state(md: RunMetadata, name: str) -> str:
    return TaskState.State.Name(node(md, name).task.state)


def condition(c: CondState) -> tuple[str, bool | None]:
    """A condition's (state, satisfied); satisfied is None when the field is absent."""
    return CondState.State.Name(c.state), (c.satisfied if c.HasField("satisfied") else None)


def op_state(op: Operation) -> str:
    return S.Name(metadata_of(op).operation_state)


def error_status(op: Operation) -> ExtendedStatus:
    """The ExtendedStatus in the failed operation's error details."""
    assert op.done and op.HasField("error"), op
    found = [d for d in op.error.details if d.Is(ExtendedStatus.DESCRIPTOR)]
    assert found, f"no ExtendedStatus in {op.error}"
    status = ExtendedStatus()
    found[0].Unpack(status)
    return status


def result(op: Operation) -> AnyType:
    """RunResponse.result of a succeeded operation, as a Python value."""
    assert op.done and op.HasField("response"), op
    response = run_response_pb2.RunResponse()
    assert op.response.Unpack(response)
    assert response.HasField("result"), "the operation has no result"
    return py(response.result)


_WRAPPERS = {
    w.DESCRIPTOR.full_name: w
    for w in (
        wrappers_pb2.Int64Value,
        wrappers_pb2.StringValue,
        wrappers_pb2.BoolValue,
        wrappers_pb2.DoubleValue,
        wrappers_pb2.UInt64Value,
    )
}


def py(value: any_pb2.Any) -> AnyType:
    """A blackboard value as plain Python: wrappers → scalars, AnyList → list, else message."""
    name = value.TypeName()
    if name == any_list_pb2.AnyList.DESCRIPTOR.full_name:
        items = any_list_pb2.AnyList()
        value.Unpack(items)
        return [py(item) for item in items.items]
    if name in _WRAPPERS:
        wrapper = _WRAPPERS[name]()
        value.Unpack(wrapper)
        return wrapper.value
    if name == ExtendedStatus.DESCRIPTOR.full_name:
        status = ExtendedStatus()
        value.Unpack(status)
        return status
    raise AssertionError(f"unexpected blackboard value type {name}")


def blackboard(cell: Cell, op: Operation) -> dict[str, AnyType]:
    """Every blackboard value of the operation (all scopes), decoded with `py`."""
    stub = blackboard_service_pb2_grpc.ExecutiveBlackboardStub(cell.client.channel)
    response = stub.ListBlackboardValues(
        blackboard_service_pb2.ListBlackboardValuesRequest(
            operation_name=op.name, view=blackboard_service_pb2.ListBlackboardValuesRequest.FULL
        )
    )
    return {v.key: py(v.value) for v in response.values}


def blackboard_value(cell: Cell, op: Operation, key: str) -> any_pb2.Any:
    stub = blackboard_service_pb2_grpc.ExecutiveBlackboardStub(cell.client.channel)
    return stub.GetBlackboardValue(
        blackboard_service_pb2.GetBlackboardValueRequest(key=key, operation_name=op.name)
    ).value


# --- building trees in text format --------------------------------------------------------------


def _label(name: str) -> str:
    return f'name: "{name}"' if name else ""


def seq(*children: str, name: str = "") -> str:
    kids = " ".join(f"children {c}" for c in children)
    return f"{{ {_label(name)} sequence {{ {kids} }} }}"


def par(*children: str, name: str = "") -> str:
    kids = " ".join(f"children {c}" for c in children)
    return f"{{ {_label(name)} parallel {{ {kids} }} }}"


def noop(name: str) -> str:
    return task("executive.noop", name=name)


def cel(expression: str) -> str:
    """A blackboard condition (text of a Condition message body)."""
    assert '"' not in expression
    return f'blackboard {{ cel_expression: "{expression}" }}'


def store(key: str, source: str, name: str = "") -> str:
    """A data node writing to `key` from `source` (text of the `input_type` field)."""
    return (
        f'{{ {_label(name)} data {{ create_or_update {{ blackboard_key: "{key}" {source} }} }} }}'
    )


def data(key: str, expression: str, name: str = "") -> str:
    """A data node writing the CEL `expression`'s value to `key`."""
    assert '"' not in expression
    return store(key, f'cel_expression: "{expression}"', name)


def decorate(node_text: str, decorators: str) -> str:
    """`node_text` (a `{ ... }` node) with `decorators { ... }` added."""
    assert node_text.rstrip().endswith("}")
    return node_text.rstrip()[:-1] + f" decorators {{ {decorators} }} }}"


def root(node_text: str, *, returns: str = "") -> str:
    ret = f'return_value_expression: "{returns}"' if returns else ""
    return f"root {node_text} {ret}"


def string_item(text: str) -> str:
    return f'items {{ [type.googleapis.com/google.protobuf.StringValue] {{ value: "{text}" }} }}'


def branch(cond: str, then: str | None, otherwise: str | None) -> str:
    parts = f"if {{ {cond} }}"
    if then is not None:
        parts += f" then {then}"
    if otherwise is not None:
        parts += f" else {otherwise}"
    return f'{{ name: "br" branch {{ {parts} }} }}'


def retry(child: str, *, max_tries: int = 0, recovery: str = "", counter: str = "n") -> str:
    parts = f"child {child}"
    if max_tries:
        parts += f" max_tries: {max_tries}"
    if recovery:
        parts += f" recovery {recovery}"
    if counter:
        parts += f' retry_counter_blackboard_key: "{counter}"'
    return f'{{ name: "retry" retry {{ {parts} }} }}'


def loop(body: str, *, max_times: int = 0, counter: str = "i", extra: str = "") -> str:
    parts = f"do {body} {extra}"
    if max_times:
        parts += f" max_times: {max_times}"
    if counter:
        parts += f' loop_counter_blackboard_key: "{counter}"'
    return f'{{ name: "loop" loop {{ {parts} }} }}'


def fallback(*tries: tuple[str | None, str], name: str = "fb") -> str:
    text = " ".join(f"tries {{ {f'condition {{ {c} }}' if c else ''} node {n} }}" for c, n in tries)
    return f'{{ name: "{name}" fallback {{ {text} }} }}'


def sessionless_metadata(md: RunMetadata) -> RunMetadata:
    """`md` without its log context's session id (see `sessionless`)."""
    out = RunMetadata()
    out.CopyFrom(md)
    out.log_context.ClearField("executive_session_id")
    if out.HasField("diagnostics"):
        _sessionless_status(out.diagnostics)
    return out


def sessionless(op: Operation) -> Operation:
    """`op` without the session id of its log context (§5.24), which a restart draws anew:
    what must be the same, byte for byte, across a restart."""
    out = Operation()
    out.CopyFrom(op)
    if out.HasField("metadata"):
        out.metadata.Pack(sessionless_metadata(metadata_of(out)))
    for detail in out.error.details:
        status = ExtendedStatus()
        if detail.Unpack(status):
            _sessionless_status(status)
            detail.Pack(status)
    return out


def _sessionless_status(status: ExtendedStatus) -> None:
    if status.related_to.HasField("log_context"):
        status.related_to.log_context.ClearField("executive_session_id")
    for cause in status.context:
        _sessionless_status(cause)


def selector(*branches: tuple[str | None, str], name: str = "pick") -> str:
    text = " ".join(
        f"branches {{ {f'condition {{ {c} }}' if c else ''} node {n} }}" for c, n in branches
    )
    return f'{{ name: "{name}" selector {{ {text} }} }}'
