"""Re-runs of past runs: every example is identical in simulation, operator commands are given
again at the same points, the re-run is linked to its original, and a difference is found."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import executive_execution_mode_pb2
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from google.protobuf import text_format

from executive.client import ExecutiveClient, metadata_of
from executive.history import read_operation_events
from executive.rerun import RERUN_OF, comparable, rerun
from executive.runtime import EmbeddedExecutive, ServeConfig
from sim.station import Mode
from tests.conftest import BehaviorTree

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def events_of(db: Path, name: str) -> list:
    return read_operation_events(db, name)


def record(db: Path, example: str, scene: str, mode: Mode, **options: object) -> str:
    """Run an example to its end on a fresh executive; the operation name."""
    config = ServeConfig(db=db, listen="127.0.0.1:0", scene=scene)
    text = (EXAMPLES / f"{example}.textproto").read_text()
    with EmbeddedExecutive(config) as embedded, ExecutiveClient(embedded.address) as client:
        op = client.create(text_format.Parse(text, BehaviorTree()))
        client.start(op.name, scene_id=scene, simulation_mode=int(mode), **options)
        while not client.get(op.name).done:
            op_now = client.wait_stopped(op.name, timeout=120)
            if not op_now.done:  # step-wise: keep stepping
                client.resume(op.name, pb.ResumeOperationRequest.STEP)
        return op.name


@pytest.mark.parametrize(
    ("example", "scene", "mode"),
    [
        ("pick_and_place", "pick_and_place", Mode.REALITY),
        ("sort_boxes", "sort_boxes", Mode.FAST_PREVIEW),
        ("retry_grasp", "pick_and_place", Mode.FAST_PREVIEW),
    ],
)
def test_a_rerun_of_each_example_is_identical(
    tmp_path: Path, example: str, scene: str, mode: Mode
) -> None:
    db = tmp_path / "x.db"
    source = record(db, example, scene, mode)
    config = ServeConfig(db=db, listen="127.0.0.1:0", max_operations=10)
    with EmbeddedExecutive(config) as embedded:
        report = rerun(embedded, source, events_of(db, source))
    assert report.identical, report
    assert report.world_identical is True and report.steps > 10
    created = next(
        e
        for e in events_of(db, report.rerun)
        if isinstance(e, ev.CommandRecorded) and e.command == "CreateOperation"
    )
    assert created.actor.metadata[RERUN_OF] == source  # the new run is linked to its original


def test_a_step_wise_run_is_rerun_with_the_same_resumes(tmp_path: Path) -> None:
    db = tmp_path / "x.db"
    step_wise = executive_execution_mode_pb2.EXECUTION_MODE_STEP_WISE
    source = record(
        db, "pick_and_place", "pick_and_place", Mode.FAST_PREVIEW, execution_mode=step_wise
    )
    with EmbeddedExecutive(ServeConfig(db=db, listen="127.0.0.1:0", max_operations=10)) as e:
        report = rerun(e, source, events_of(db, source))
        with ExecutiveClient(e.address) as client:
            md = metadata_of(client.get(report.rerun))
    assert report.identical, report
    assert md.execution_mode == step_wise
    resumes = [
        x
        for x in events_of(db, report.rerun)
        if isinstance(x, ev.CommandRecorded) and x.command == "ResumeOperation"
    ]
    assert len(resumes) >= 3


def test_a_difference_is_reported_at_the_first_step_that_differs(tmp_path: Path) -> None:
    db = tmp_path / "x.db"
    source = record(db, "pick_and_place", "pick_and_place", Mode.FAST_PREVIEW)
    events = events_of(db, source)
    steps = comparable(events)
    # Pretend the recorded run had another outcome for its second skill call.
    finished = [e for e in events if isinstance(e, ev.SkillCallFinished)]
    finished[1].result.value = b"\x08\x01"
    with EmbeddedExecutive(ServeConfig(db=db, listen="127.0.0.1:0", max_operations=10)) as e:
        report = rerun(e, source, events)
    assert not report.identical
    assert report.first_difference is not None and report.first_difference < len(steps)
    assert report.expected.startswith("skill ") and report.expected != report.got


def test_rerun_from_the_cli_prints_the_fidelity_report(tmp_path: Path) -> None:
    db = tmp_path / "x.db"
    source = record(db, "pick_and_place", "pick_and_place", Mode.FAST_PREVIEW)
    out = subprocess.run(
        [sys.executable, "-m", "executive.cli", "rerun", source, "--db", str(db)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert out.returncode == 0, out.stdout + out.stderr
    assert "identical node transitions and skill results" in out.stdout
    assert "final world state: identical" in out.stdout
