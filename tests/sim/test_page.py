"""The 3D pages show the cell, in a real browser: the recorded pages (`make demo`, `executive run
--recording`, `executive recording`) at their animation's start and end, and the live view of
`executive serve --meshcat` while a run goes on. Screenshots: test-artifacts/sim-page/."""

from __future__ import annotations

import re
import subprocess
import sys
import time
from pathlib import Path

import grpc
import numpy as np
import pytest
from executive_pb.executive.v1 import sim_pb2, sim_pb2_grpc
from google.longrunning.operations_pb2 import Operation
from google.protobuf import text_format

from bt.model import TreeIndex
from executive.client import ExecutiveClient, metadata_of, state_of
from tests.conftest import BehaviorTree
from tests.crash.harness import Server
from tests.sim.browser import (
    MOVED_PX,
    Colours,
    browser_page,
    empty_page_colours,
    open_recording,
    require_browser,
    screenshot,
    seek,
)
from tests.trees import S

NodeState = BehaviorTree.Node.State

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "examples" / "pick_and_place.textproto"
CELL = ["arm", "box", "table"]
REALITY = 1


@pytest.fixture(autouse=True)
def _browser() -> None:
    require_browser()


def executive(*args: str, cwd: Path) -> str:
    done = subprocess.run(
        [sys.executable, "-m", "executive.cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=110,
        stdin=subprocess.DEVNULL,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout


def check_recording(page, html: Path, name: str, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """The page draws the cell at the animation's start and end, the box elsewhere at the end,
    which an empty Meshcat page does not."""
    empty = empty_page_colours(page, tmp_path)
    assert empty.drawn() == [], empty.counts
    duration = open_recording(page, html)
    assert duration > 5.0  # the demo's simulated seconds
    seek(page, 0.0)
    start_png, start = screenshot(page, f"{name}-start")
    seek(page, duration)
    end_png, end = screenshot(page, f"{name}-end")
    assert start.drawn() == CELL, (start_png, start.counts)
    assert end.drawn() == CELL, (end_png, end.counts)
    assert end.box_moved_from(start) > MOVED_PX, (start.centres, end.centres)


def test_the_demo_page_shows_the_cell(tmp_path: Path) -> None:
    # What `make demo` does: a REALITY run, its page written from the log.
    html = tmp_path / "demo.html"
    executive("run", str(DEMO), "--db", str(tmp_path / "demo.db"), "--scene", "pick_and_place",
              "--recording", str(html), cwd=tmp_path)  # fmt: skip
    with browser_page() as page:
        check_recording(page, html, "demo", tmp_path)


def test_the_recording_of_a_past_kinematic_run_shows_the_cell(tmp_path: Path) -> None:
    db, html = str(tmp_path / "preview.db"), tmp_path / "preview.html"
    out = executive("run", str(DEMO), "--db", db, "--scene", "pick_and_place",
                    "--sim-mode", "fast-preview", cwd=tmp_path)  # fmt: skip
    operation = re.search(r"SUCCEEDED (\S+)", out)
    assert operation is not None, out
    executive("recording", operation.group(1), "--db", db, "-o", str(html), cwd=tmp_path)
    with browser_page() as page:
        check_recording(page, html, "recording-fast-preview", tmp_path)


def test_the_live_view_of_a_served_cell_shows_the_run(tmp_path: Path) -> None:
    with Server(tmp_path / "live.db", args=["--meshcat"]) as server:
        address = server.start()
        url = next(
            (m.group(1) for line in server.output if (m := re.search(r"meshcat: (\S+)", line))),
            None,
        )
        assert url is not None and url.startswith("http://localhost:"), server.output
        with ExecutiveClient(address) as client, browser_page() as page:
            page.goto(url)
            page.wait_for_function("() => window.viewer !== undefined", timeout=60_000)
            # Asking for the world builds it, and the view draws it as the run will find it.
            box_at_start = box_position(address)
            start_png, start = wait_until_drawn(page, "live-start")
            assert start.drawn() == CELL, (start_png, start.counts)
            op = client.create(text_format.Parse(DEMO.read_text(), BehaviorTree()))
            client.start(op.name, scene_id="pick_and_place", simulation_mode=REALITY)
            # Paced at real time, the demo takes about 8 s: look while the box is carried.
            client.wait_for(op.name, lambda o: node_running(o, "place it on the target"))
            running_png, running = wait_until_drawn(page, "live-running")
            assert not client.get(op.name).done
            assert running.drawn() == CELL, (running_png, running.counts)
            done = client.wait_for(op.name, lambda o: o.done, timeout=90)
            assert state_of(done) == S.SUCCEEDED
            assert np.linalg.norm(box_position(address) - box_at_start) > 0.1
            page.wait_for_timeout(500)
            end_png, end = screenshot(page, "live-end")
            assert end.drawn() == CELL, (end_png, end.counts)
            assert end.box_moved_from(start) > MOVED_PX, (start.centres, end.centres)


def wait_until_drawn(page, name: str, timeout: float = 30.0) -> tuple[Path, Colours]:  # type: ignore[no-untyped-def]
    """Screenshots until the cell is drawn (the live page gets it over its websocket)."""
    deadline = time.monotonic() + timeout
    while True:
        png, seen = screenshot(page, name)
        if seen.drawn() == CELL or time.monotonic() > deadline:
            return png, seen
        page.wait_for_timeout(200)


def node_running(op: Operation, name: str) -> bool:
    tree = metadata_of(op).behavior_tree
    return any(
        info.node.name == name and info.node.state == NodeState.RUNNING
        for info in TreeIndex(tree).nodes.values()
    )


def box_position(address: str) -> np.ndarray:
    with grpc.insecure_channel(address) as channel:
        state = sim_pb2_grpc.WorldStub(channel).GetWorld(sim_pb2.GetWorldRequest())
    p = next(o for o in state.objects if o.name == "box").pose.position
    return np.array([p.x, p.y, p.z])
