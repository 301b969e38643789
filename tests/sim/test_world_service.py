"""The World gRPC service and `executive world`, over a real server on 127.0.0.1."""

from __future__ import annotations

import argparse
import asyncio
import shutil
import threading
from collections.abc import Iterator
from pathlib import Path

import grpc
import pytest
from executive_pb.executive.v1 import sim_pb2 as pb
from executive_pb.executive.v1 import sim_pb2_grpc as pb_grpc

from executive.cli import world as world_cli
from executive.service.world_servicer import WorldServicer
from executive.world import WorldHost
from sim.scene import SCENES_DIR, load_scene
from sim.station import Mode
from tests.sim.conftest import call, run


class Served:
    """A WorldServicer on its own event loop in a thread."""

    def __init__(self, host: WorldHost) -> None:
        self.loop = asyncio.new_event_loop()
        self.thread = threading.Thread(target=self.loop.run_forever, daemon=True)
        self.thread.start()
        started = asyncio.run_coroutine_threadsafe(self._start(host), self.loop)
        self.server, self.port = started.result(10)
        self.address = f"127.0.0.1:{self.port}"
        self.channel = grpc.insecure_channel(self.address)
        self.stub = pb_grpc.WorldStub(self.channel)

    async def _start(self, host: WorldHost) -> tuple[grpc.aio.Server, int]:
        server = grpc.aio.server()
        pb_grpc.add_WorldServicer_to_server(WorldServicer(host), server)
        port = server.add_insecure_port("127.0.0.1:0")
        await server.start()
        return server, port

    def close(self) -> None:
        self.channel.close()
        asyncio.run_coroutine_threadsafe(self.server.stop(0), self.loop).result(10)
        self.loop.call_soon_threadsafe(self.loop.stop)
        self.thread.join(5)
        self.loop.close()


@pytest.fixture
def scenes(tmp_path: Path) -> Path:
    folder = tmp_path / "scenes"
    shutil.copytree(SCENES_DIR, folder)
    return folder


@pytest.fixture
def served(scenes: Path) -> Iterator[tuple[Served, WorldHost]]:
    host = WorldHost("pick_and_place", Mode.FAST_PREVIEW, scenes_dir=scenes)
    s = Served(host)
    yield s, host
    s.close()


def test_get_world_shows_objects_robot_and_gripper(served) -> None:
    s, host = served
    run(call(host.current(), "sim.pick", pb.PickParams(object="box")))
    state = s.stub.GetWorld(pb.GetWorldRequest())
    assert state.scene == "pick_and_place" and state.mode == pb.WORLD_MODE_FAST_PREVIEW
    assert state.tick == host.current().tick > 0
    assert state.holding == "box" and state.gripper_opening == pytest.approx(0.05, abs=0.002)
    (box,) = state.objects
    assert box.name == "box" and box.held and box.size == 0.05
    assert box.pose.position.z > 0.1  # lifted
    assert len(state.arm_positions) == 7 and list(state.places) == ["target"]
    snap = s.stub.GetWorldSnapshot(pb.GetWorldSnapshotRequest())
    assert snap.tick == state.tick and snap.grasp.object == "box"


def test_scenes_are_listed_and_the_world_saved_as_a_new_one(served, scenes: Path) -> None:
    s, host = served
    listed = {scene.name: scene for scene in s.stub.ListScenes(pb.ListScenesRequest()).scenes}
    assert set(listed) == {"pick_and_place", "sort_boxes"}
    assert list(listed["sort_boxes"].objects) == ["red", "green", "blue"]
    run(call(host.current(), "sim.pick", pb.PickParams(object="box")))
    run(call(host.current(), "sim.place", pb.PlaceParams(object="box", place="target")))
    saved = s.stub.SaveScene(pb.SaveSceneRequest(name="after_demo"))
    assert Path(saved.path) == scenes / "after_demo.yaml"
    box = load_scene(saved.path).object("box")
    assert box.position[:2] == pytest.approx([0.45, 0.30], abs=0.01)
    with pytest.raises(grpc.RpcError) as exists:
        s.stub.SaveScene(pb.SaveSceneRequest(name="after_demo"))
    assert exists.value.code() == grpc.StatusCode.ALREADY_EXISTS
    with pytest.raises(grpc.RpcError) as bad:
        s.stub.SaveScene(pb.SaveSceneRequest(name="../escape"))
    assert bad.value.code() == grpc.StatusCode.INVALID_ARGUMENT


def test_cli_world_show(served, capsys: pytest.CaptureFixture[str]) -> None:
    s, _ = served
    parser = argparse.ArgumentParser()
    world_cli.register(parser.add_subparsers())
    args = parser.parse_args(["world", "show", "--server", s.address])
    assert args.handler(args) == 0
    out = capsys.readouterr().out
    assert "scene pick_and_place in FAST_PREVIEW" in out
    assert "holding nothing" in out and "box" in out and "0.550" in out
