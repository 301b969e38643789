"""The executive's simulated cell: scenes from StartOperation, world checkpoints in the log,
recovery that puts the world back before an interrupted skill runs again."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import grpc
import numpy as np
import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.executive.v1 import skill_catalog_pb2, skill_catalog_pb2_grpc
from google.protobuf import text_format

from executive.client import metadata_of, state_of
from sim.station import Mode
from tests.conftest import BehaviorTree, Cell
from tests.executive.test_operator_controls import assert_legal_walk, stream_events
from tests.sim.conftest import TARGET
from tests.trees import TIMEOUT, S, node, state

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
REALITY = int(Mode.REALITY)


def pick_and_place() -> BehaviorTree:
    text = (EXAMPLES / "pick_and_place.textproto").read_text()
    return text_format.Parse(text, BehaviorTree())


@pytest.fixture
def sim_cell(tmp_path: Path) -> Iterator[Cell]:
    cell = Cell(tmp_path / "executive.db")
    yield cell
    cell.close()


def world_of(cell: Cell):  # type: ignore[no-untyped-def]
    return cell.app.world.current()


def checkpoints(cell: Cell, name: str) -> list[ev.WorldCheckpointed]:
    return [e for e in stream_events(cell, name) if isinstance(e, ev.WorldCheckpointed)]


def test_a_run_checkpoints_the_world_at_start_and_after_every_sim_skill(sim_cell: Cell) -> None:
    op = sim_cell.client.create(pick_and_place())
    sim_cell.client.start(op.name, scene_id="pick_and_place", simulation_mode=REALITY)
    done = sim_cell.client.wait_for(op.name, lambda o: o.done, timeout=60)
    assert state_of(done) == S.SUCCEEDED
    events = stream_events(sim_cell, op.name)
    sim_calls = {
        e.call_id
        for e in events
        if isinstance(e, ev.SkillCallStarted) and e.skill_id.startswith("sim.")
    }
    calls = [
        e.call_id for e in events if isinstance(e, ev.SkillCallFinished) and e.call_id in sim_calls
    ]
    assert len(calls) == 3  # pick, place, locate; the noop does not touch the world
    marks = checkpoints(sim_cell, op.name)
    assert marks[0].reason == ev.WorldCheckpointed.REASON_START and marks[0].snapshot.tick == 0
    assert [m.call_id for m in marks[1:]] == calls
    assert all(m.reason == ev.WorldCheckpointed.REASON_SKILL_FINISHED for m in marks[1:])
    # The last checkpoint is the world as it is now, and the box is on the target.
    assert marks[-1].snapshot == world_of(sim_cell).snapshot()
    box = world_of(sim_cell).object_pose("box").translation()
    assert np.linalg.norm(box[:2] - TARGET[:2]) < 0.01
    assert metadata_of(done).scene_id == "pick_and_place"


def test_an_unknown_scene_is_invalid_and_recorded(sim_cell: Cell) -> None:
    op = sim_cell.client.create(pick_and_place())
    with pytest.raises(grpc.RpcError) as info:
        sim_cell.client.start(op.name, scene_id="atlantis")
    assert info.value.code() == grpc.StatusCode.INVALID_ARGUMENT
    assert "atlantis" in info.value.details() and "pick_and_place" in info.value.details()
    assert state_of(sim_cell.client.get(op.name)) == S.ACCEPTED
    rejected = [
        e
        for e in stream_events(sim_cell, op.name)
        if isinstance(e, ev.CommandRecorded) and not e.accepted
    ]
    assert [r.command for r in rejected] == ["StartOperation"]


def test_suspending_checkpoints_the_world(sim_cell: Cell) -> None:
    op = sim_cell.client.create(pick_and_place())
    sim_cell.client.start(op.name, scene_id="pick_and_place", simulation_mode=REALITY)
    sim_cell.client.wait_for(op.name, lambda o: state(metadata_of(o), "pick the box") == "RUNNING")
    sim_cell.client.suspend(op.name)
    sim_cell.client.wait_stopped(op.name, timeout=60)
    marks = checkpoints(sim_cell, op.name)
    assert marks[-1].reason == ev.WorldCheckpointed.REASON_SUSPENDED
    assert marks[-1].snapshot == world_of(sim_cell).snapshot()
    sim_cell.client.resume(op.name)
    assert state_of(sim_cell.client.wait_for(op.name, lambda o: o.done, timeout=60)) == S.SUCCEEDED


def test_recovery_restores_the_world_before_the_interrupted_skill_runs_again(
    sim_cell: Cell,
) -> None:
    # The uninterrupted run, for comparison.
    first = sim_cell.client.create(pick_and_place())
    sim_cell.client.start(first.name, scene_id="pick_and_place", simulation_mode=REALITY)
    sim_cell.client.wait_for(first.name, lambda o: o.done, timeout=60)
    expected = world_of(sim_cell).snapshot()
    sim_cell.client.delete(first.name)

    op = sim_cell.client.create(pick_and_place())
    sim_cell.client.start(op.name, scene_id="pick_and_place", simulation_mode=REALITY)
    placing = "place it on the target"
    sim_cell.client.wait_for(
        op.name, lambda o: state(metadata_of(o), placing) == "RUNNING", timeout=60
    )
    sim_cell.restart()  # the world of the old process is gone with it
    md = metadata_of(sim_cell.client.get(op.name))
    assert md.operation_state == S.SUSPENDED
    assert node(md, "pick the box").recovered
    sim_cell.client.resume(op.name)
    done = sim_cell.client.wait_for(op.name, lambda o: o.done, timeout=TIMEOUT * 6)
    assert state_of(done) == S.SUCCEEDED
    marks = checkpoints(sim_cell, op.name)
    restored = [m for m in marks if m.reason == ev.WorldCheckpointed.REASON_RESTORED]
    assert len(restored) == 1
    # Put back to the state after the pick, the place runs again from there: the same world.
    after_pick = next(m for m in marks if m.reason == ev.WorldCheckpointed.REASON_SKILL_FINISHED)
    assert restored[0].snapshot == after_pick.snapshot
    assert world_of(sim_cell).snapshot() == expected
    assert_legal_walk(sim_cell, op.name)


def test_the_catalog_lists_the_sim_skills_with_their_parameters(sim_cell: Cell) -> None:
    stub = skill_catalog_pb2_grpc.SkillCatalogStub(sim_cell.client.channel)
    listed = stub.ListSkills(skill_catalog_pb2.ListSkillsRequest())
    by_id = {s.id: s for s in listed.skills}
    for skill_id in (
        "sim.move_to_pose",
        "sim.move_joints",
        "sim.open_gripper",
        "sim.close_gripper",
        "sim.locate",
        "sim.pick",
        "sim.place",
    ):
        assert skill_id in by_id, sorted(by_id)
    assert by_id["sim.pick"].parameter_type == "executive.v1.PickParams"
    files = {f.name for f in by_id["sim.pick"].descriptors.file}
    assert any(name.endswith("sim.proto") for name in files), files


def test_a_recording_of_a_past_run_is_made_from_the_log_alone(sim_cell: Cell) -> None:
    from executive.recording import record_run

    op = sim_cell.client.create(pick_and_place())
    sim_cell.client.start(op.name, scene_id="pick_and_place", simulation_mode=REALITY)
    sim_cell.client.wait_for(op.name, lambda o: o.done, timeout=60)
    sim_cell.client.delete(op.name)  # deleting keeps the history the recording is made from
    events = stream_events(sim_cell, op.name)
    marks = checkpoints(sim_cell, op.name)
    recording = record_run(events, operation=op.name)
    assert recording.calls == 3
    assert recording.ticks == marks[-1].snapshot.tick - marks[0].snapshot.tick
    assert recording.html.lstrip().lower().startswith("<!doctype html") or "<html" in recording.html
    assert len(recording.html) > 100_000  # the scene and its animation are embedded
    assert "http://" not in recording.html.split("<script", 1)[0]


def test_a_non_sim_run_has_no_recording(sim_cell: Cell) -> None:
    from executive.errors import PreconditionError
    from executive.recording import record_run

    with pytest.raises(PreconditionError, match="no simulated run"):
        record_run([ev.OperationStarted()], operation="x")


def test_serve_with_meshcat_serves_the_live_view(tmp_path: Path) -> None:
    import socket
    import subprocess
    import sys
    import urllib.request

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "executive.cli",
            "serve",
            "--db",
            str(tmp_path / "m.db"),
            "--listen",
            f"127.0.0.1:{port}",
            "--meshcat",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    try:
        url = ""
        for line in server.stdout:  # type: ignore[union-attr]
            if line.startswith("meshcat: "):
                url = line.split(" ", 1)[1].strip()
            if "serving on" in line:
                break
        assert url.startswith("http://localhost:")
        with urllib.request.urlopen(url, timeout=10) as page:
            assert page.status == 200 and b"meshcat" in page.read().lower()
    finally:
        server.terminate()
        server.wait(timeout=20)
        server.stdout.close()  # type: ignore[union-attr]


def test_a_fork_after_the_pick_resumes_to_the_same_world(sim_cell: Cell) -> None:
    import asyncio

    from executive_pb.executive.v1 import audit_pb2, audit_pb2_grpc

    from executive import codec
    from executive.streams import stream_name
    from migrations import open_sqlite

    op = sim_cell.client.create(pick_and_place())
    sim_cell.client.start(op.name, scene_id="pick_and_place", simulation_mode=REALITY)
    sim_cell.client.wait_for(op.name, lambda o: o.done, timeout=60)
    final = world_of(sim_cell).snapshot()
    sim_cell.client.delete(op.name)  # a deleted run can still be forked

    async def records():  # type: ignore[no-untyped-def]
        async with await open_sqlite(sim_cell.db) as store:
            return await store.read_stream(stream_name(op.name))

    after_pick = next(
        r.seq
        for r in asyncio.run(records())
        if r.type == "WorldCheckpointed"
        and codec.decode(r).reason == ev.WorldCheckpointed.REASON_SKILL_FINISHED
    )
    stub = audit_pb2_grpc.AuditStub(sim_cell.client.channel)
    fork = stub.ForkRun(audit_pb2.ForkRunRequest(name=op.name, seq=after_pick))
    md = metadata_of(sim_cell.client.get(fork.name))
    assert md.operation_state == S.SUSPENDED
    # The pick's call had returned (its node finishes on resume, without running it again).
    assert state(md, "place it on the target") == "ACCEPTED"
    # Whatever the cell holds now (the end of the original), resuming the fork puts it back
    # to the checkpoint after the pick: the place runs from there, to the same end.
    sim_cell.client.resume(fork.name)
    done = sim_cell.client.wait_for(fork.name, lambda o: o.done, timeout=60)
    assert state_of(done) == S.SUCCEEDED
    assert world_of(sim_cell).snapshot() == final
    restored = [
        m
        for m in checkpoints(sim_cell, fork.name)
        if m.reason == ev.WorldCheckpointed.REASON_RESTORED
    ]
    assert len(restored) == 1
    events = stream_events(sim_cell, fork.name)
    forked_at = next(i for i, e in enumerate(events) if type(e).__name__ == "OperationForked")
    again = [
        e
        for e in events[forked_at:]
        if isinstance(e, ev.SkillCallStarted) and e.skill_id == "sim.pick"
    ]
    assert len(again) == 1  # the copied history's own call; the fork did not pick again
