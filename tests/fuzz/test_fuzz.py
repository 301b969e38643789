"""Fuzz: random and malformed requests to every RPC of every service the executive serves.

A real executive (gRPC on 127.0.0.1, a SQLite log in tmp_path, the simulated cell, test skills)
gets random messages built from each method's request descriptor, random and corrupted bytes as
the serialized request, hand-made monsters (huge and deeply nested trees, bad Any payloads,
wrong blackboard types, bad field masks) and valid-ish runs: a real tree created and started,
then random commands aimed at it. The server must never answer INTERNAL or UNKNOWN (nor
DATA_LOSS or UNAVAILABLE: the log is fine and the server up), nor log an error, nor hang; it
must stay SERVING; at the end its log must verify and every operation stream be a legal walk of
the lifecycle. A failure names the request that caused it.

FUZZ_EXAMPLES (default 800) is the number of examples over all tests;
`FUZZ_EXAMPLES=10000 .venv/bin/python -m pytest tests/fuzz` is the long run.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest
from executive_pb.executive.v1 import audit_pb2
from executive_pb.intrinsic.executive import (
    behavior_tree_pb2,
    blackboard_service_pb2,
    executive_execution_mode_pb2,
    executive_service_pb2,
)
from google.longrunning import operations_pb2
from google.protobuf import any_pb2, field_mask_pb2, wrappers_pb2
from google.protobuf.message import Message
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st

from tests.conftest import NOOP, fail, log, task, tree, wait
from tests.executive.test_lifecycle_properties import trees as lifecycle_trees
from tests.fuzz.harness import (
    REFLECTION,
    FuzzCell,
    FuzzClient,
    Method,
    assert_log_is_legal_and_verifies,
    describe,
)
from tests.fuzz.messages import MessageStrategies, mutated
from tests.trees import branch, cel, data, loop, seq

EXAMPLES = int(os.environ.get("FUZZ_EXAMPLES", "800"))
SHARES = {"messages": 0.6, "bytes": 0.25, "runs": 0.15}
RUN_COMMANDS = 6  # random commands aimed at each valid-ish run
# pytest's 120 s per test is for the default count; the long run needs more.
long_enough = pytest.mark.timeout(max(120, EXAMPLES // 4))

EXECUTIVE = "intrinsic_proto.executive.ExecutiveService"
BLACKBOARD = "intrinsic_proto.executive.ExecutiveBlackboard"
SERVICES = {
    EXECUTIVE,
    BLACKBOARD,
    "executive.v1.SkillCatalog",
    "executive.v1.World",
    "executive.v1.Audit",
    "grpc.health.v1.Health",
    REFLECTION,
}
# Commands and queries a run meets in the valid-ish sequences.
AIMED = (EXECUTIVE, BLACKBOARD, "executive.v1.Audit")

BehaviorTree = behavior_tree_pb2.BehaviorTree
SimulationMode = executive_execution_mode_pb2.SimulationMode


def fuzz_settings(share: str) -> settings:
    return settings(
        max_examples=max(int(EXAMPLES * SHARES[share]), 10),
        deadline=None,
        database=None,
        derandomize=os.environ.get("FUZZ_RANDOM") != "1",
        suppress_health_check=list(HealthCheck),
    )


@pytest.fixture
def fuzz(tmp_path: Path) -> Iterator[FuzzClient]:
    cell = FuzzCell(tmp_path / "executive.db")
    client = FuzzClient(cell)
    try:
        yield client
        client.assert_serving("the last request")
        checked = assert_log_is_legal_and_verifies(cell.db)
        assert not client.found, "bugs found:\n" + "\n".join(client.found.values())
        print(f"\n{checked} events verified; answers:")
        for answer, count in sorted(client.codes.items()):
            print(f"  {count:5} {answer}: {client.samples[answer][:150]}")
    finally:
        client.close()
        cell.close()


def _method(fuzz: FuzzClient, *services: str) -> st.SearchStrategy[Method]:
    return st.sampled_from([m for m in fuzz.methods if not services or m.service in services])


def _judge(
    fuzz: FuzzClient, method: Method, request: Message | None, payload: bytes, *, noted: bool = True
) -> None:
    if noted:  # inside a hypothesis test: the falsifying example shows the requests
        note(describe(method, payload, request))
    if request is not None:
        fuzz.send_message(method, request)
    else:
        fuzz.send(method, payload)
    fuzz.assert_serving(describe(method, payload, request))


SIM_PICK = task(
    "sim.pick", params='[type.googleapis.com/executive.v1.PickParams] { object: "box" }'
)
COUNTING = seq(
    loop(seq(wait(0.02), data("seen", "i")), max_times=4, counter="i"),
    branch(cel("seen + 1 > 2"), NOOP, fail("few")),
)
RUN_TREES = st.one_of(
    lifecycle_trees,
    st.just(f"root {COUNTING}"),
    st.just(f"root {seq(log('a', into='a'), wait(0.05), log('b', into='b'))}"),
    st.just(f"root {SIM_PICK}"),
)


# -- every RPC is there -------------------------------------------------------------------------


def test_reflection_lists_every_service_and_all_are_fuzzed(fuzz: FuzzClient) -> None:
    assert {m.service for m in fuzz.methods} == SERVICES
    assert len(fuzz.methods) >= 40, [m.path for m in fuzz.methods]


# -- random messages ----------------------------------------------------------------------------


@long_enough
def test_random_messages_to_every_rpc(fuzz: FuzzClient) -> None:
    strategies = MessageStrategies(fuzz.vocab)

    @fuzz_settings("messages")
    @given(data=st.data())
    def one(data: st.DataObject) -> None:
        # A live operation (new ones if the last was deleted), so names reach real code.
        text, start = data.draw(RUN_TREES, label="tree"), data.draw(st.booleans(), label="start")
        if not fuzz.cell.client.list():
            op = fuzz.cell.client.create(tree(text))
            note(f"created {op.name}: {text}")
            if start and "sim." not in text:
                fuzz.cell.client.start(op.name)
        fuzz.refresh()
        method = data.draw(_method(fuzz), label="method")
        request = data.draw(strategies.of(method.input), label="request")
        mode, index = data.draw(st.integers(0, 2)), data.draw(st.integers(0, 20))
        live = fuzz.vocab.string("operation", index)
        _judge(fuzz, method, blend(request, live, mode, index), b"")

    one()


# -- random bytes -------------------------------------------------------------------------------


@long_enough
def test_random_bytes_as_the_serialized_request(fuzz: FuzzClient) -> None:
    strategies = MessageStrategies(fuzz.vocab, depth=3)

    @fuzz_settings("bytes")
    @given(data=st.data())
    def one(data: st.DataObject) -> None:
        method = data.draw(_method(fuzz), label="method")
        valid = strategies.of(method.input).map(lambda m: m.SerializeToString())
        payload = data.draw(st.one_of(st.binary(max_size=200), mutated(valid)), label="bytes")
        _judge(fuzz, method, None, payload)

    one()


# -- valid-ish runs: a real tree, then random commands aimed at it -------------------------------


def aim(request: Message, name: str) -> Message:
    """The request with its operation name fields (top level, and one level down) set."""
    for field in request.DESCRIPTOR.fields:
        if field.is_repeated:
            continue
        if field.name in ("name", "operation_name") and field.type == field.TYPE_STRING:
            setattr(request, field.name, name)
        elif field.type == field.TYPE_MESSAGE and request.HasField(field.name):
            inner = getattr(request, field.name)
            if "operation_name" in inner.DESCRIPTOR.fields_by_name:
                inner.operation_name = name
    return request


def blend(random: Message, name: str, mode: int, index: int) -> Message:
    """What a valid-ish step sends: the random request as it is (mode 0), aimed at the run
    (1), or a request aimed at the run with one field taken from the random one (2: one wrong
    field in an otherwise fine request reaches deeper than many)."""
    if mode == 0:
        return random
    if mode == 1:
        return aim(random, name)
    base = aim(type(random)(), name)
    present = [f for f, _ in random.ListFields() if f.name not in ("name", "operation_name")]
    if present:
        field = present[index % len(present)]
        if field.message_type is not None and field.message_type.GetOptions().map_entry:
            getattr(base, field.name).MergeFrom(getattr(random, field.name))
        elif field.is_repeated:
            getattr(base, field.name).extend(getattr(random, field.name))
        elif field.type == field.TYPE_MESSAGE:
            getattr(base, field.name).CopyFrom(getattr(random, field.name))
            aim(base, name)  # a copied message with an operation_name is aimed again
        else:
            setattr(base, field.name, getattr(random, field.name))
    return base


def _nodes(node: BehaviorTree.Node) -> Iterator[BehaviorTree.Node]:
    """`node` and every node below it, through any field (children, tries, do, then...)."""
    yield node
    for field, value in node.ListFields():
        if field.type != field.TYPE_MESSAGE:
            continue
        for item in value if field.is_repeated else [value]:
            if isinstance(item, BehaviorTree.Node):
                yield from _nodes(item)
            else:
                for inner, inner_value in item.ListFields():
                    if inner.message_type is BehaviorTree.Node.DESCRIPTOR:
                        for child in inner_value if inner.is_repeated else [inner_value]:
                            yield from _nodes(child)


@long_enough
def test_valid_ish_runs_with_random_commands(fuzz: FuzzClient) -> None:
    strategies = MessageStrategies(fuzz.vocab, depth=3)
    commands = _method(fuzz, *AIMED).flatmap(
        lambda m: st.tuples(
            st.just(m), strategies.of(m.input), st.integers(0, 2), st.integers(0, 20)
        )
    )
    start = fuzz.by_path[f"/{EXECUTIVE}/StartOperation"]
    create = fuzz.by_path[f"/{EXECUTIVE}/CreateOperation"]

    @fuzz_settings("runs")
    @given(
        text=RUN_TREES,
        mutation=st.one_of(st.none(), strategies.of(BehaviorTree.Node.DESCRIPTOR, depth=2)),
        where=st.integers(0, 20),
        start_mode=st.integers(0, 2),
        start_request=strategies.of(start.input),
        steps=st.lists(commands, max_size=RUN_COMMANDS),
    )
    def one(
        text: str,
        mutation: Message | None,
        where: int,
        start_mode: int,
        start_request: Message,
        steps: list[tuple],
    ) -> None:
        fuzz.make_room()
        behavior_tree = tree(text)
        if mutation is not None:  # a random node merged into one of the tree's nodes
            nodes = list(_nodes(behavior_tree.root))
            nodes[where % len(nodes)].MergeFrom(mutation)
        request = executive_service_pb2.CreateOperationRequest(behavior_tree=behavior_tree)
        _judge(fuzz, create, request, b"")
        created = fuzz.cell.client.list()
        name = created[0].name if created else "no-operation"
        request = blend(start_request, name, start_mode, where)
        if start_mode == 0:  # a plain start instead: the run must run
            request = executive_service_pb2.StartOperationRequest(name=name)
            if "sim." in text:
                request.simulation_mode = SimulationMode.SIMULATION_MODE_FAST_PREVIEW
        _judge(fuzz, start, request, b"")
        for method, command, mode, index in steps:
            fuzz.refresh()
            _judge(fuzz, method, blend(command, name, mode, index), b"")

    one()


# -- hand-made monsters -------------------------------------------------------------------------


def _deep_tree_bytes(depth: int) -> bytes:
    """A serialized CreateOperationRequest whose tree nests `depth` sequences (built by hand:
    the client library refuses to build what the server must refuse to parse)."""

    def field(number: int, payload: bytes) -> bytes:
        return _varint(number << 3 | 2) + _varint(len(payload)) + payload

    node = BehaviorTree.Node.DESCRIPTOR
    sequence = node.fields_by_name["sequence"].number
    children = node.fields_by_name["sequence"].message_type.fields_by_name["children"].number
    inner = b""
    for _ in range(depth):
        inner = field(sequence, field(children, inner))
    behavior_tree = field(BehaviorTree.DESCRIPTOR.fields_by_name["root"].number, inner)
    request = executive_service_pb2.CreateOperationRequest.DESCRIPTOR
    return field(request.fields_by_name["behavior_tree"].number, behavior_tree)


def _varint(value: int) -> bytes:
    out = bytearray()
    while True:
        byte, value = value & 0x7F, value >> 7
        out.append(byte | (0x80 if value else 0))
        if not value:
            return bytes(out)


def _nested(depth: int) -> str:
    text = NOOP
    for _ in range(depth):
        text = f"{{ sequence {{ children {text} }} }}"
    return f'tree_id: "deep" root {text}'


def _wide(n: int) -> BehaviorTree:
    wide = tree(f'tree_id: "wide" root {{ sequence {{ children {NOOP} }} }}')
    children = wide.root.sequence.children
    for _ in range(n - 1):
        children.add().CopyFrom(children[0])
    return wide


def _any(type_url: str, value: bytes) -> any_pb2.Any:
    return any_pb2.Any(type_url=type_url, value=value)


BAD_ANYS = [
    _any("type.googleapis.com/google.protobuf.Duration", b"\xff\xff\xff"),
    _any(
        "type.googleapis.com/google.protobuf.Duration",
        b"\x08\xff\xff\xff\xff\xff\xff\xff\xff\xff\x01",
    ),
    _any("type.googleapis.com/no.such.Type", b"\x08\x01"),
    _any("", b""),
    _any("no-slash", b"x"),
    _any("type.googleapis.com/executive.v1.PickParams", b"\x0a\x02\xc3\x28"),  # bad UTF-8
]


def test_monsters(fuzz: FuzzClient) -> None:
    """Huge and deep trees, bad Any payloads, wrong blackboard types, bad field masks."""
    create = fuzz.by_path[f"/{EXECUTIVE}/CreateOperation"]
    rpc = fuzz.by_path
    E = executive_service_pb2

    def send(path: str, request: Message) -> None:
        _judge(fuzz, rpc[path], request, b"", noted=False)

    # Deep trees: around protobuf's nesting limit and far beyond it, as bytes.
    for depth in (30, 60, 99, 100, 101, 200, 5_000, 100_000):
        fuzz.send(create, _deep_tree_bytes(depth))
        fuzz.make_room()
    for depth in (20, 45):  # protobuf parses 100 levels: a node level is two
        fuzz.send_message(create, E.CreateOperationRequest(behavior_tree=tree(_nested(depth))))
        fuzz.make_room()
    # Huge trees: at the node limit, over it; a request over the message size limit.
    for n in (10_000, 10_001):
        fuzz.send_message(create, E.CreateOperationRequest(behavior_tree=_wide(n)))
        fuzz.make_room()
    fuzz.send(create, b"\x0a" + _varint(17 << 20) + bytes(17 << 20))
    # Bad Any payloads: as skill parameters, start parameters, blackboard values.
    op = fuzz.cell.client.create(tree(f'tree_id: "t" root {wait(0.5)}')).name
    start = f"/{EXECUTIVE}/StartOperation"
    for bad in BAD_ANYS:
        params = task("executive.wait")
        node = tree(f'tree_id: "p" root {params}')
        node.root.task.call_behavior.parameters.CopyFrom(bad)
        send(f"/{EXECUTIVE}/CreateOperation", E.CreateOperationRequest(behavior_tree=node))
        send(start, E.StartOperationRequest(name=op, parameters=bad))
        update = blackboard_service_pb2.UpdateBlackboardValueRequest()
        update.value.operation_name, update.value.key = op, "k"
        update.value.value.CopyFrom(bad)
        send(f"/{BLACKBOARD}/UpdateBlackboardValue", update)
    # Bad field masks, on a real operation.
    for paths in (
        ["no_such"],
        ["behavior_tree.root.nope"],
        [""],
        ["a..b"],
        ["*"],
        ["behavior_tree"],
    ):
        send(
            f"/{EXECUTIVE}/GetOperationView",
            E.GetOperationViewRequest(
                name=op, metadata_fieldmask=field_mask_pb2.FieldMask(paths=paths)
            ),
        )
    fuzz.make_room()
    # Wrong types in the blackboard, under a running loop whose condition reads them.
    op = fuzz.cell.client.create(tree(f"root {COUNTING}")).name
    send(start, E.StartOperationRequest(name=op))
    for key, value in (
        ("i", wrappers_pb2.StringValue(value="x")),
        ("seen", wrappers_pb2.BytesValue(value=b"\xff")),
        ("seen", BehaviorTree()),
        ("i", wrappers_pb2.DoubleValue(value=float("nan"))),
    ):
        update = blackboard_service_pb2.UpdateBlackboardValueRequest()
        update.value.operation_name, update.value.key = op, key
        update.value.value.Pack(value)
        send(f"/{BLACKBOARD}/UpdateBlackboardValue", update)
    fuzz.cell.client.wait_for(op, lambda o: o.done, timeout=20)
    # Queries over everything that happened, with edge numbers.
    for seq_ in (0, 1, -1, 2**63 - 1):
        send("/executive.v1.Audit/GetRunAt", audit_pb2.GetRunAtRequest(name=op, seq=seq_))
        send("/executive.v1.Audit/ForkRun", audit_pb2.ForkRunRequest(name=op, seq=seq_))
        send("/executive.v1.Audit/StreamEvents", audit_pb2.StreamEventsRequest(from_seq=seq_))
    send(f"/{EXECUTIVE}/WaitOperation", operations_pb2.WaitOperationRequest(name=op))
