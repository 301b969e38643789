"""Remote skills: an executive calling skills in `executive skill-server` processes of their own,
through trees, as a client of the Executive API sees it; the server's own count is the truth."""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import grpc
import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.executive.v1 import skill_catalog_pb2 as cat
from executive_pb.executive.v1 import skill_catalog_pb2_grpc as cat_grpc
from executive_pb.intrinsic.executive import behavior_tree_pb2
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from google.protobuf import text_format
from google.protobuf.message import Message

from executive.client import ExecutiveClient, metadata_of
from executive.history import read_operation_events
from executive.runtime import EmbeddedExecutive, ServeConfig
from skills.remote import COMPONENT, SkillServerError
from tests.conftest import wait
from tests.skills.remote_skills import POOL, CountResult
from tests.skills.servers import COUNTING, UNCANCELLABLE, SkillServerProcess
from tests.trees import loop, op_state, par, retry, seq, state

Outcome = ev.SkillCallFinished
TIMEOUT = 30.0
UNAVAILABLE = grpc.StatusCode.UNAVAILABLE.value[0]


def counting(
    tag: str, *, name: str = "", sleep_ms: int = 0, skill: str = "counting", extra: str = ""
) -> str:
    label = f'name: "{name}"' if name else ""
    return (
        f'{{ {label} task {{ call_behavior {{ skill_id: "tests.remote.{skill}" parameters {{ '
        f'[type.googleapis.com/tests.remote.CountParams] {{ tag: "{tag}" sleep_ms: {sleep_ms} }}'
        f" }} {extra} }} }} }}"
    )


def tree(text: str) -> behavior_tree_pb2.BehaviorTree:
    return text_format.Parse(text, behavior_tree_pb2.BehaviorTree(), descriptor_pool=POOL)


class RemoteCell:
    """An executive serving the skills of the given skill servers."""

    def __init__(self, db: Path, *servers: SkillServerProcess) -> None:
        self.db = db
        config = ServeConfig(
            db=db,
            listen="127.0.0.1:0",
            sim=False,
            skill_servers=tuple(server.address for server in servers),
        )
        self.embedded = EmbeddedExecutive(config).start()
        self.client = ExecutiveClient(self.embedded.address)

    def start(self, text: str) -> str:
        op = self.client.create(tree(text))
        self.client.start(op.name)
        return op.name

    def run(self, text: str):  # type: ignore[no-untyped-def]
        name = self.start(text)
        return self.client.wait_stopped(name, timeout=TIMEOUT)

    def events(self, name: str) -> list[Message]:
        return read_operation_events(self.db, name)

    def close(self) -> None:
        self.client.close()
        self.embedded.stop()


@pytest.fixture
def server(tmp_path: Path) -> Iterator[SkillServerProcess]:
    (tmp_path / "counting").mkdir()
    process = SkillServerProcess(COUNTING, tmp_path / "counting")
    yield process
    process.stop()


@pytest.fixture
def cell(tmp_path: Path, server: SkillServerProcess) -> Iterator[RemoteCell]:
    c = RemoteCell(tmp_path / "executive.db", server)
    yield c
    c.close()


def calls(events: list[Message]) -> list[tuple[ev.SkillCallStarted, ev.SkillCallFinished | None]]:
    finished = {e.call_id: e for e in events if isinstance(e, ev.SkillCallFinished)}
    return [(e, finished.get(e.call_id)) for e in events if isinstance(e, ev.SkillCallStarted)]


def until(predicate, timeout: float = TIMEOUT) -> None:  # type: ignore[no-untyped-def]
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.02)


def test_the_remote_skill_is_in_the_catalog_and_trees_are_checked_against_its_types(
    cell: RemoteCell,
) -> None:
    stub = cat_grpc.SkillCatalogStub(cell.client.channel)
    remote = stub.GetSkill(cat.GetSkillRequest(id="tests.remote.counting"))
    assert remote.parameter_type == "tests.remote.CountParams"
    assert remote.return_type == "tests.remote.CountResult"
    assert "tests/remote/counting.proto" in [f.name for f in remote.descriptors.file]
    wrong = tree(
        'root { task { call_behavior { skill_id: "tests.remote.counting" parameters { '
        '[type.googleapis.com/google.protobuf.StringValue] { value: "x" } } } } }'
    )
    with pytest.raises(grpc.RpcError) as err:
        cell.client.create(wrong)
    assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "tests.remote.CountParams" in err.value.details()


def test_each_call_of_a_loop_and_a_parallel_runs_once_on_the_server(
    cell: RemoteCell, server: SkillServerProcess
) -> None:
    text = "root " + seq(
        loop(counting("loop", sleep_ms=20), max_times=3),
        par(counting("p1", sleep_ms=100), counting("p2", sleep_ms=100), counting("p3")),
    )
    op = cell.run(text)
    assert op_state(op) == "SUCCEEDED", op
    recorded = calls(cell.events(op.name))
    assert len(recorded) == 6
    # The server ran exactly the recorded calls, each under the name derived from the log.
    names = [f"executive/{op.name}/{started.call_id}" for started, _ in recorded]
    assert sorted(line.split()[0] for line in server.calls()) == sorted(names)
    assert sorted(line.split()[1] for line in server.calls()) == sorted(
        ["loop"] * 3 + ["p1", "p2", "p3"]
    )
    # Each result is unpacked with the server's descriptors and recorded as a local one is.
    for _, finished in recorded:
        assert finished is not None and finished.outcome == Outcome.OUTCOME_SUCCEEDED
        assert finished.result.type_url == "type.googleapis.com/tests.remote.CountResult"
        result = CountResult()
        result.ParseFromString(finished.result.value)
        assert result.count in range(1, 7)
    counts = sorted(CountResult.FromString(f.result.value).count for _, f in recorded if f)
    assert counts == [1, 2, 3, 4, 5, 6]


def test_a_failing_remote_skill_fails_its_node_with_the_skills_status(
    cell: RemoteCell,
) -> None:
    text = (
        'root { name: "bad" task { call_behavior { skill_id: "tests.remote.counting" '
        "parameters { [type.googleapis.com/tests.remote.CountParams] { fail_title: "
        '"gripper jammed" } } } } }'
    )
    op = cell.run(text)
    assert op_state(op) == "FAILED"
    ((_, finished),) = calls(cell.events(op.name))
    assert finished is not None and finished.outcome == Outcome.OUTCOME_FAILED
    assert finished.status.status_code.component == "tests.remote.counting"
    assert finished.status.title == "gripper jammed"


def test_an_unreachable_server_fails_the_node_naming_server_and_code(
    cell: RemoteCell, server: SkillServerProcess
) -> None:
    server.kill()
    op = cell.run("root " + counting("x", name="c"))
    assert op_state(op) == "FAILED"
    ((_, finished),) = calls(cell.events(op.name))
    assert finished is not None and finished.outcome == Outcome.OUTCOME_FAILED
    status = finished.status
    assert status.status_code.component == COMPONENT
    assert status.status_code.code == UNAVAILABLE
    assert server.address in status.title and "UNAVAILABLE" in status.title


def test_server_killed_mid_call_then_a_retry_succeeds_against_the_restarted_server(
    cell: RemoteCell, server: SkillServerProcess
) -> None:
    body = counting("r", name="c", sleep_ms=1500)
    # Between tries, a recovery wait in which the server is restarted (on a loaded machine a
    # try may still find it down: that one fails UNAVAILABLE too).
    name = cell.start("root " + retry(body, max_tries=5, recovery=wait(2.0)))
    until(lambda: len(server.calls()) == 1)  # the first call runs on the server
    server.kill()
    server.restart()
    op = cell.client.wait_stopped(name, timeout=TIMEOUT)
    assert op_state(op) == "SUCCEEDED", op
    attempts = [
        (s, f) for s, f in calls(cell.events(name)) if s.skill_id == "tests.remote.counting"
    ]
    assert len(attempts) >= 2
    for _, failed in attempts[:-1]:
        assert failed is not None and failed.outcome == Outcome.OUTCOME_FAILED
        assert failed.status.status_code.code == UNAVAILABLE
        assert server.address in failed.status.title
    last, succeeded = attempts[-1]
    assert succeeded is not None and succeeded.outcome == Outcome.OUTCOME_SUCCEEDED
    # Each attempt is a call of its own, under its own name; the server ran the first (killed
    # with it) and the last; the ones in between never reached a server.
    assert [line.split()[0] for line in server.calls()] == [
        f"executive/{name}/{attempts[0][0].call_id}",
        f"executive/{name}/{last.call_id}",
    ]


def test_cancel_reaches_the_server_and_the_node_ends_canceled(
    cell: RemoteCell, server: SkillServerProcess
) -> None:
    name = cell.start("root " + counting("c", name="long", sleep_ms=60_000))
    until(lambda: len(server.calls()) == 1)
    cell.client.cancel(name)
    op = cell.client.wait_stopped(name, timeout=TIMEOUT)
    assert op_state(op) == "CANCELED"
    assert state(metadata_of(op), "long") == "CANCELED"
    ((started, finished),) = calls(cell.events(name))
    assert finished is not None and finished.outcome == Outcome.OUTCOME_CANCELED
    assert server.cancelled() == [f"executive/{name}/{started.call_id}"]  # its handling ran


def test_a_skill_that_cannot_be_cancelled_is_waited_for_until_force_abandon(
    tmp_path: Path,
) -> None:
    (tmp_path / "u").mkdir()
    server = SkillServerProcess(UNCANCELLABLE, tmp_path / "u")
    cell = RemoteCell(tmp_path / "executive.db", server)
    try:
        name = cell.start(
            "root " + counting("u", name="stuck", sleep_ms=60_000, skill="uncancellable")
        )
        until(lambda: len(server.calls()) == 1)
        cell.client.cancel(name)
        time.sleep(1.0)  # CancelOperation answered UNIMPLEMENTED: the executive keeps waiting
        md = metadata_of(cell.client.get(name))
        assert md.operation_state == md.CANCELING
        assert state(md, "stuck") == "CANCELING"
        cell.client.stub.ForceAbandonOperation(pb.ForceAbandonOperationRequest(name=name))
        op = cell.client.wait_for(name, lambda o: o.done, timeout=TIMEOUT)
        assert op_state(op) == "FAILED"
        ((_, finished),) = calls(cell.events(name))
        assert finished is not None and finished.outcome == Outcome.OUTCOME_ABANDONED
        assert server.cancelled() == []
    finally:
        cell.close()
        server.stop()


def test_a_server_that_cannot_be_used_stops_start_up_naming_it(
    tmp_path: Path, server: SkillServerProcess
) -> None:
    address = server.address
    server.kill()
    config = ServeConfig(
        db=tmp_path / "e.db", listen="127.0.0.1:0", sim=False, skill_servers=(address,)
    )
    embedded = EmbeddedExecutive(config)
    with pytest.raises(SkillServerError) as err:
        embedded.start()
    embedded.stop()
    assert address in str(err.value) and "UNAVAILABLE" in str(err.value)


def _serve(tmp_path: Path, *extra: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "executive.cli", "serve", "--db", str(tmp_path / "cli.db"),
         "--listen", "127.0.0.1:0", "--no-sim", *extra],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


def test_serve_takes_skill_servers_from_a_file_and_refuses_a_dead_one(
    tmp_path: Path, server: SkillServerProcess
) -> None:
    listed = tmp_path / "servers.txt"
    listed.write_text(f"# the cell's skill servers\n{server.address}  # counting\n\n")
    process = _serve(tmp_path, "--skill-servers-file", str(listed))
    try:
        line = process.stdout.readline()  # type: ignore[union-attr]
        assert "serving on" in line, line + process.stderr.read()  # type: ignore[union-attr]
        address = line.split("serving on ")[1].split()[0]
        with ExecutiveClient(address) as client:
            stub = cat_grpc.SkillCatalogStub(client.channel)
            ids = [s.id for s in stub.ListSkills(cat.ListSkillsRequest()).skills]
        assert "tests.remote.counting" in ids
    finally:
        process.terminate()
        assert process.wait(timeout=20) == 0
        process.stdout.close()  # type: ignore[union-attr]
        process.stderr.close()  # type: ignore[union-attr]
    server.kill()
    refused = _serve(tmp_path, "--skill-server", server.address)
    out, err = refused.communicate(timeout=60)
    assert refused.returncode == 4, out + err
    err = " ".join(err.split())
    assert f"skill server {server.address}" in err and "UNAVAILABLE" in err


def test_two_servers_offering_one_skill_id_stop_start_up(
    tmp_path: Path, server: SkillServerProcess
) -> None:
    (tmp_path / "twin").mkdir()
    twin = SkillServerProcess(COUNTING, tmp_path / "twin")
    try:
        config = ServeConfig(
            db=tmp_path / "e.db",
            listen="127.0.0.1:0",
            sim=False,
            skill_servers=(server.address, twin.address),
        )
        embedded = EmbeddedExecutive(config)
        with pytest.raises(SkillServerError) as err:
            embedded.start()
        embedded.stop()
        assert twin.address in str(err.value) and "already registered" in str(err.value)
    finally:
        twin.stop()
