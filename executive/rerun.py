"""Re-run a past run in simulation and compare it with what the log recorded.

The new run gets the recorded tree (ids included), start options and starting world (the
run's start checkpoint), and the operator's commands again at the same points: each resume with
its mode at the same suspension, each suspend or cancel after the same number of finished skill
calls. Then the two runs are compared on what matters and ignoring timestamps and call ids: the
sequence of node transitions and skill outcomes (with results), and the final world state. The
new run is a run of its own in the log; its CreateOperation carries `x-rerun-of: SOURCE` in the
recorded caller metadata, which links it to the original.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.executive import run_metadata_pb2
from google.protobuf.message import Message

from executive.client import ExecutiveClient, state_of
from executive.errors import PreconditionError
from executive.history import operation_events
from executive.lifecycle import TERMINAL
from executive.runtime import EmbeddedExecutive

RERUN_OF = "x-rerun-of"
SUSPENDED = run_metadata_pb2.RunMetadata.SUSPENDED


@dataclass(frozen=True)
class Fidelity:
    """How a re-run compares with the recorded run."""

    source: str
    rerun: str
    steps: int  # comparable events in the recorded run
    first_difference: int | None  # index into the comparable events, None if identical
    expected: str = ""
    got: str = ""
    world_identical: bool | None = None  # None: not a sim run

    @property
    def identical(self) -> bool:
        return self.first_difference is None and self.world_identical is not False


def comparable(events: list[Message]) -> list[str]:
    """What a faithful re-run must repeat: node transitions and skill outcomes, in order."""
    out: list[str] = []
    skill_of = {e.call_id: e for e in events if isinstance(e, ev.SkillCallStarted)}
    for e in events:
        if isinstance(e, ev.NodeStateChanged):
            out.append(f"node {e.tree_id}:{e.node_id} -> {e.to_state}")
        elif isinstance(e, ev.SkillCallFinished):
            started = skill_of.get(e.call_id)
            where = f"{started.tree_id}:{started.node_id} {started.skill_id}" if started else "?"
            result = e.result.SerializeToString(deterministic=True).hex()
            out.append(f"skill {where} outcome {e.outcome} result {result} {e.status.title}")
    return out


def final_world(events: list[Message]) -> ev.WorldCheckpointed | None:
    marks = [e for e in events if isinstance(e, ev.WorldCheckpointed)]
    return marks[-1] if marks else None


def _start_request(started: ev.OperationStarted, name: str) -> pb.StartOperationRequest:
    request = pb.StartOperationRequest(
        name=name,
        execution_mode=started.execution_mode,
        simulation_mode=started.simulation_mode,
    )
    if started.HasField("start_tree_id"):
        request.start_tree_id = started.start_tree_id
        request.start_node_id = started.start_node_id
    request.recovery_nodes.extend(started.recovery_nodes)
    request.resources.update(started.resources)
    return request


@dataclass
class _Script:
    """The operator's commands of the recorded run, as they will be given again."""

    resumes: list[int | None]  # ResumeOperation modes, one per suspension, in order
    at_finished: list[tuple[int, str]]  # (skill calls finished before it, Suspend|Cancel)


def _script(events: list[Message]) -> _Script:
    resumes: list[int | None] = []
    timed: list[tuple[int, str]] = []
    finished = 0
    started = False
    for e in events:
        if isinstance(e, ev.SkillCallFinished):
            finished += 1
        if isinstance(e, ev.OperationStarted):
            started = True
        if not (isinstance(e, ev.CommandRecorded) and e.accepted and started):
            continue
        if e.command == "ResumeOperation":
            request = pb.ResumeOperationRequest()
            e.request.Unpack(request)
            resumes.append(request.mode if request.HasField("mode") else None)
        elif e.command in ("SuspendOperation", "CancelOperation"):
            timed.append((finished, e.command))
    return _Script(resumes, timed)


def rerun(
    embedded: EmbeddedExecutive, source: str, events: list[Message], timeout: float = 600.0
) -> Fidelity:
    """Run `source` (its stream decoded as `events`) again on `embedded`; compare."""
    created = next((e for e in events if isinstance(e, ev.OperationCreated)), None)
    started = next((e for e in events if isinstance(e, ev.OperationStarted)), None)
    if created is None or started is None:
        raise PreconditionError(f"run {source} never started: there is nothing to re-run")
    start_world = next(
        (
            e
            for e in events
            if isinstance(e, ev.WorldCheckpointed) and e.reason == ev.WorldCheckpointed.REASON_START
        ),
        None,
    )
    script = _script(events)
    world = embedded.app.world
    with ExecutiveClient(embedded.address) as client:
        op = client.create(created.behavior_tree, metadata=((RERUN_OF, source),))
        request = _start_request(started, op.name)
        if start_world is not None:
            if world is None:
                raise PreconditionError(f"run {source} used the simulated cell; this has none")
            # The same starting world, exactly: the recorded start checkpoint.
            embedded.call(lambda: world.restore(start_world.snapshot))
        client.stub.StartOperation(request)
        _drive(embedded, client, op.name, script, timeout)
        new_events = _events_of(embedded, op.name)
    expected, got = comparable(events), comparable(new_events)
    first = next(
        (i for i, (a, b) in enumerate(zip(expected, got, strict=False)) if a != b),
        None if len(expected) == len(got) else min(len(expected), len(got)),
    )
    world_same: bool | None = None
    if start_world is not None:
        a, b = final_world(events), final_world(new_events)
        world_same = a is not None and b is not None and a.snapshot == b.snapshot
    return Fidelity(
        source=source,
        rerun=op.name,
        steps=len(expected),
        first_difference=first,
        expected=expected[first] if first is not None and first < len(expected) else "",
        got=got[first] if first is not None and first < len(got) else "",
        world_identical=world_same,
    )


def _drive(
    embedded: EmbeddedExecutive, client: ExecutiveClient, name: str, script: _Script, timeout: float
) -> None:
    """Give the recorded commands again at the same points until the run ends."""
    deadline = time.monotonic() + timeout
    resumes = list(script.resumes)
    timed = list(script.at_finished)
    while time.monotonic() < deadline:
        state = state_of(client.get(name))
        if state in TERMINAL:
            return
        if timed:
            finished = embedded.call(lambda: _finished_calls(embedded, name))
            while timed and timed[0][0] <= finished:
                _, command = timed.pop(0)
                if command == "SuspendOperation":
                    client.suspend(name)
                else:
                    client.cancel(name)
            state = state_of(client.get(name))
        if state == SUSPENDED:
            if not resumes:
                return  # the recorded run stayed suspended here
            client.resume(name, resumes.pop(0))
        time.sleep(0.01)
    raise TimeoutError(f"re-run {name} did not finish in {timeout} s")


def _finished_calls(embedded: EmbeddedExecutive, name: str) -> int:
    """Skill calls of the re-run that have returned, from its committed state (on its loop)."""
    calls = embedded.app.get(name).committed_state().run.calls.values()
    return sum(not call.in_flight for call in calls)


def _events_of(embedded: EmbeddedExecutive, name: str) -> list[Message]:
    return embedded.submit(operation_events(embedded.app.store, name))
