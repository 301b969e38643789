"""Exactly-once re-attach (wire contract §8.6) against a real skill server: what `RemoteSkill`
gives recovery (`reattach`, `follow`, `result_of`), StartExecute's ALREADY_EXISTS as re-attach,
and an executive killed with SIGKILL mid-call (at set and at seeded random moments;
REMOTE_CRASH_ROUNDS=20 CRASH_SEED=7 for more) whose calls each run once on the server."""

from __future__ import annotations

import asyncio
import os
import random
import time
from collections.abc import AsyncIterator, Callable, Iterator
from pathlib import Path

import grpc
import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive.behavior_tree_pb2 import BehaviorTree
from executive_pb.intrinsic.skills import skill_service_pb2, skill_service_pb2_grpc
from google.longrunning import operations_pb2
from google.protobuf import text_format
from google.protobuf.message import Message
from google.rpc import code_pb2

from executive.client import ExecutiveClient, metadata_of
from executive.history import read_operation_events
from executive.skill_server.servicer import SkillService, _Abort
from skills import SkillCanceled, SkillContext, SkillError
from skills.protocol import call_name
from skills.remote import COMPONENT, CallState, RemoteSkill, connect
from tests.crash.harness import Server
from tests.skills.remote_skills import (
    CANCEL_FILE,
    COUNT_FILE,
    POOL,
    CountingSkill,
    CountParams,
    CountResult,
)
from tests.skills.servers import COUNTING, SkillServerProcess
from tests.skills.test_remote_skills import RemoteCell, calls, counting, until
from tests.trees import loop, op_state, par, seq

UNAVAILABLE = grpc.StatusCode.UNAVAILABLE.value[0]


@pytest.fixture
def server(tmp_path: Path) -> Iterator[SkillServerProcess]:
    process = SkillServerProcess(COUNTING, tmp_path)
    yield process
    process.stop()


@pytest.fixture
async def skill(server: SkillServerProcess) -> AsyncIterator[RemoteSkill]:
    remote = await connect(server.address)
    yield remote
    await remote.close()


def context(name: str) -> SkillContext:
    return SkillContext(call_id="call-1", skill_id="tests.remote.counting", call_name=name)


def _count(result: Message | None) -> CountResult:
    """A result of the type the executive built from the server's descriptors, as ours."""
    assert result is not None and result.DESCRIPTOR.full_name == "tests.remote.CountResult"
    assert type(result) is not CountResult  # built from descriptors, not imported
    return CountResult.FromString(result.SerializeToString())


def start_elsewhere(server: SkillServerProcess, name: str, **params: object) -> None:
    """StartExecute from another client: an executive that died before recording the answer."""
    request = skill_service_pb2.ExecuteRequest(world_id="world")
    request.instance.instance_name = name
    request.instance.id_version = "tests.remote.counting"
    request.parameters.Pack(CountParams(**params))
    with grpc.insecure_channel(server.address) as channel:
        skill_service_pb2_grpc.ExecutorStub(channel).StartExecute(request, timeout=10)


async def test_a_running_call_is_followed_not_started_again(
    skill: RemoteSkill, server: SkillServerProcess
) -> None:
    name = call_name("op", "call-1")
    start_elsewhere(server, name, tag="once", sleep_ms=2000)
    found = await skill.reattach(name)
    assert found.state is CallState.RUNNING and found.operation is not None
    result = await skill.follow(name, context(name), found.operation)
    assert (_count(result).count, _count(result).tag) == (1, "once")
    assert server.calls() == [f"{name} once"]


async def test_a_finished_call_gives_its_result_or_its_error(
    skill: RemoteSkill, server: SkillServerProcess
) -> None:
    ok, bad = call_name("op", "call-1"), call_name("op", "call-2")
    start_elsewhere(server, ok, tag="done")
    start_elsewhere(server, bad, fail_title="gripper jammed")
    assert _count(skill.result_of(await _finished(skill, ok))).tag == "done"
    failed = await _finished(skill, bad)
    with pytest.raises(SkillError) as err:
        skill.result_of(failed)
    assert err.value.status.title == "gripper jammed"
    assert err.value.status.status_code.component == "tests.remote.counting"
    assert len(server.calls()) == 2  # asking ran nothing


async def _finished(skill: RemoteSkill, name: str) -> operations_pb2.Operation:
    """The call's operation once `reattach` reports it finished."""
    deadline = time.monotonic() + 10
    while True:
        found = await skill.reattach(name)
        if found.state is CallState.FINISHED:
            assert found.operation is not None and found.operation.done
            return found.operation
        assert found.state is CallState.RUNNING and time.monotonic() < deadline
        await asyncio.sleep(0.05)


async def test_a_cancelled_call_reads_as_canceled(
    skill: RemoteSkill, server: SkillServerProcess
) -> None:
    name = call_name("op", "call-1")
    start_elsewhere(server, name, sleep_ms=60_000)
    until(lambda: len(server.calls()) == 1)
    ctx = context(name)
    ctx.cancel_requested.set()  # the cancel was requested before the restart
    with pytest.raises(SkillCanceled):
        await skill.follow(name, ctx)
    assert server.cancelled() == [name]
    found = await skill.reattach(name)
    with pytest.raises(SkillCanceled):
        skill.result_of(found.operation)  # type: ignore[arg-type]


async def test_an_unknown_call_is_reported_unknown_then_runs_once_under_the_same_name(
    skill: RemoteSkill, server: SkillServerProcess
) -> None:
    name = call_name("op", "call-7")
    assert (await skill.reattach(name)).state is CallState.UNKNOWN
    result = await skill.execute(CountParams(tag="late"), context(name))
    assert _count(result).count == 1
    # Executed again (a retry at least once): ALREADY_EXISTS re-attaches, no second run.
    again = await skill.execute(CountParams(tag="late"), context(name))
    assert again == result
    assert server.calls() == [f"{name} late"]


async def test_start_execute_answering_already_exists_re_attaches(
    skill: RemoteSkill, server: SkillServerProcess
) -> None:
    name = call_name("op", "call-3")
    start_elsewhere(server, name, tag="first", sleep_ms=300)
    result = await skill.execute(CountParams(tag="second"), context(name))
    assert _count(result).tag == "first"  # the first one's result
    assert server.calls() == [f"{name} first"]


async def test_a_genuine_invalid_argument_is_not_taken_for_a_kept_call(
    skill: RemoteSkill, server: SkillServerProcess
) -> None:
    with pytest.raises(SkillError) as err:
        await skill.start("", CountParams(), context(""))
    assert err.value.status.status_code.code == grpc.StatusCode.INVALID_ARGUMENT.value[0]
    assert server.calls() == []


async def test_an_unreachable_server_during_reattach_raises_naming_it(
    skill: RemoteSkill, server: SkillServerProcess
) -> None:
    server.kill()
    with pytest.raises(SkillError) as err:
        await skill.reattach(call_name("op", "call-1"))
    status = err.value.status
    assert status.status_code.component == COMPONENT and status.status_code.code == UNAVAILABLE
    assert server.address in status.title


async def test_complete_carries_on_from_each_state(
    skill: RemoteSkill, server: SkillServerProcess
) -> None:
    running, finished, unknown = (call_name("op", f"call-{n}") for n in (1, 2, 3))
    start_elsewhere(server, running, tag="running", sleep_ms=2000)
    start_elsewhere(server, finished, tag="finished")
    await _finished(skill, finished)
    found = {name: await skill.reattach(name) for name in (running, finished, unknown)}
    assert [f.state for f in found.values()] == [
        CallState.RUNNING,
        CallState.FINISHED,
        CallState.UNKNOWN,
    ]
    tags = [
        _count(await skill.complete(f, CountParams(tag="again"), context(name))).tag
        for name, f in found.items()
    ]
    assert tags == ["running", "finished", "again"]
    assert sorted(server.calls()) == sorted(
        [f"{running} running", f"{finished} finished", f"{unknown} again"]
    )


def test_a_reset_run_calls_the_skill_again(tmp_path: Path, server: SkillServerProcess) -> None:
    """Call ids are unique for the stream's life, so a reset run's calls get new names: the
    server runs them, it does not re-attach them to the first run's finished calls."""
    cell = RemoteCell(tmp_path / "executive.db", server)
    try:
        name = cell.start("root " + counting("a"))
        assert op_state(cell.client.wait_stopped(name, timeout=30)) == "SUCCEEDED"
        cell.client.reset(name)
        cell.client.start(name)
        assert op_state(cell.client.wait_stopped(name, timeout=30)) == "SUCCEEDED"
        assert len(server.calls()) == 2
    finally:
        cell.close()


# -- the executive killed with SIGKILL mid-call ----------------------------------------------

TREE = "root " + seq(
    loop(counting("loop", sleep_ms=300), max_times=3),
    par(counting("p1", sleep_ms=400), counting("p2", sleep_ms=400)),
)
CALLS_IN_TREE = 5
ROUNDS = int(os.environ.get("REMOTE_CRASH_ROUNDS", "4"))
SEED = int(os.environ.get("CRASH_SEED", "12"))


def _executive(tmp_path: Path, server: SkillServerProcess) -> Server:
    """`executive serve` (the crash harness's), resuming interrupted runs when it starts."""
    return Server(
        tmp_path / "executive.db",
        max_operations=ROUNDS + 1,
        args=["--no-sim", "--on-recovery", "resume", "--skill-server", server.address],
    )


def _round(executive: Server, server: SkillServerProcess, kill: Callable[[], None]) -> None:
    """One run of TREE, the executive SIGKILLed when `kill` returns, restarted, run to its end:
    the server ran each call of the run exactly once."""
    before = len(server.calls())
    with ExecutiveClient(executive.start()) as client:
        op = client.create(text_format.Parse(TREE, BehaviorTree(), descriptor_pool=POOL))
        client.start(op.name)
        kill()
    executive.kill()
    with ExecutiveClient(executive.start()) as client:
        done = client.wait_for(op.name, lambda o: o.done, timeout=60)
    executive.stop()
    assert metadata_of(done).operation_state == metadata_of(done).SUCCEEDED, done
    recorded = calls(read_operation_events(executive.db, op.name))
    assert len(recorded) == CALLS_IN_TREE
    assert all(f is not None and f.outcome == ev.SkillCallFinished.OUTCOME_SUCCEEDED
               for _, f in recorded)  # fmt: skip
    names = sorted(f"executive/{op.name}/{s.call_id}" for s, _ in recorded)
    # The server's own count: each call of the tree ran once, the interrupted one included.
    assert sorted(line.split()[0] for line in server.calls()[before:]) == names


@pytest.mark.parametrize("kill_after", [1, 4])
def test_sigkill_mid_call_then_restart_runs_every_remote_call_exactly_once(
    tmp_path: Path, server: SkillServerProcess, kill_after: int
) -> None:
    """Killed while the kill_after-th call (in the loop; in the parallel) runs on the server."""
    with _executive(tmp_path, server) as executive:
        _round(executive, server, lambda: until(lambda: len(server.calls()) >= kill_after))


def test_sigkill_at_random_moments_every_round_runs_each_call_once(
    tmp_path: Path, server: SkillServerProcess
) -> None:
    chance = random.Random(SEED)
    with _executive(tmp_path, server) as executive:
        for _ in range(ROUNDS):
            moment = chance.uniform(0.0, 1.8)  # the tree takes about 1.5 s
            _round(executive, server, lambda moment=moment: time.sleep(moment))


class _CppStyleService(SkillService):
    """Our server answering a kept name as the SDK's C++ server does (§8.1): INVALID_ARGUMENT."""

    def _start(self, request, step):  # type: ignore[no-untyped-def]
        if self.table.get(request.instance.instance_name) is not None:
            raise _Abort(code_pb2.INVALID_ARGUMENT, "an operation with that name exists")
        return super()._start(request, step)


async def test_invalid_argument_for_a_kept_name_re_attaches_as_with_a_cpp_server(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv(COUNT_FILE, str(tmp_path / "count.txt"))
    monkeypatch.setenv(CANCEL_FILE, str(tmp_path / "cancel.txt"))
    server = grpc.aio.server()
    service = _CppStyleService(CountingSkill())
    skill_service_pb2_grpc.add_ExecutorServicer_to_server(service, server)
    skill_service_pb2_grpc.add_SkillInformationServicer_to_server(service, server)
    port = server.add_insecure_port("127.0.0.1:0")
    await server.start()
    try:
        skill = await connect(f"127.0.0.1:{port}")
        try:
            name = call_name("op", "call-1")
            first = await skill.execute(CountParams(tag="one"), context(name))
            again = await skill.execute(CountParams(tag="two"), context(name))
            assert _count(again) == _count(first) and _count(first).tag == "one"
            assert (tmp_path / "count.txt").read_text().splitlines() == [f"{name} one"]
        finally:
            await skill.close()
    finally:
        await server.stop(0)
