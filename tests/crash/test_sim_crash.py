"""The sim demo survives SIGKILL: killed mid-motion at seeded moments, the restarted executive
suspends the run, puts the world back to the last checkpoint, and the resumed run places the
box exactly where an uninterrupted run does."""

from __future__ import annotations

import os
import random
import time
from pathlib import Path

import numpy as np
from executive_pb.executive.v1 import sim_pb2, sim_pb2_grpc
from google.protobuf import text_format

from executive import lifecycle
from executive.client import ExecutiveClient, metadata_of, state_of
from tests.conftest import BehaviorTree
from tests.crash.harness import Log, Server
from tests.sim.conftest import TARGET
from tests.trees import S

ROOT = Path(__file__).resolve().parents[2]
SEED = int(os.environ.get("CRASH_SEED", "1"))
KILLS = int(os.environ.get("SIM_CRASH_KILLS", "3"))
REALITY = 1


def demo() -> BehaviorTree:
    text = (ROOT / "examples" / "pick_and_place.textproto").read_text()
    return text_format.Parse(text, BehaviorTree())


def box_position(address: str) -> np.ndarray:
    import grpc

    with grpc.insecure_channel(address) as channel:
        state = sim_pb2_grpc.WorldStub(channel).GetWorld(sim_pb2.GetWorldRequest())
    box = next(o for o in state.objects if o.name == "box")
    p = box.pose.position
    return np.array([p.x, p.y, p.z])


def test_sigkill_mid_motion_resumes_to_the_same_world(tmp_path: Path) -> None:
    rng = random.Random(SEED)
    # The uninterrupted run.
    with Server(tmp_path / "reference.db") as server, ExecutiveClient(server.start()) as client:
        op = client.create(demo())
        client.start(op.name, scene_id="pick_and_place", simulation_mode=REALITY)
        client.wait_for(op.name, lambda o: o.done, timeout=120)
        expected = box_position(server.address)
    assert np.linalg.norm(expected[:2] - TARGET[:2]) < 0.01

    db = tmp_path / "killed.db"
    server = Server(db)
    try:
        with ExecutiveClient(server.start()) as client:
            op = client.create(demo())
            client.start(op.name, scene_id="pick_and_place", simulation_mode=REALITY)
            name = op.name
        kills = 0
        while True:
            time.sleep(rng.uniform(0.05, 0.5))  # the demo takes about 1 s of wall time
            server.kill()
            kills += 1
            with ExecutiveClient(server.start()) as client:
                op = client.get(name)
                if op.done:
                    break
                md = metadata_of(op)
                assert md.operation_state == S.SUSPENDED, S.Name(md.operation_state)
                if kills >= KILLS:
                    client.resume(name)
                    op = client.wait_for(name, lambda o: o.done, timeout=120)
                    break
                client.resume(name)
        assert state_of(op) == S.SUCCEEDED
        with ExecutiveClient(server.address) as client:
            got = box_position(server.address)
    finally:
        server.kill()
    assert np.linalg.norm(got[:2] - TARGET[:2]) < 0.01
    assert np.linalg.norm(got - expected) < 0.01  # within 1 cm of the uninterrupted run
    log = Log.read(db)
    [events] = log.operations().values()
    recovered = [e for e in events if e.DESCRIPTOR.name == "OperationRecovered"]
    assert any(c.skill_id.startswith("sim.") for r in recovered for c in r.interrupted)
    restored = [
        e
        for e in events
        if e.DESCRIPTOR.name == "WorldCheckpointed" and e.reason == e.REASON_RESTORED
    ]
    assert restored  # the world was put back before the interrupted motion ran again
    for stream, events in log.operations().items():
        walk = [e.to_state for e in events if e.DESCRIPTOR.name == "OperationStateChanged"]
        assert lifecycle.first_illegal_step(walk) is None, stream
