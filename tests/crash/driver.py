"""A gRPC client that sends seeded random commands and remembers every answer it got."""

from __future__ import annotations

import random
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import grpc
from executive_pb.intrinsic.executive import (
    behavior_tree_pb2,
    blackboard_service_pb2,
    blackboard_service_pb2_grpc,
    run_metadata_pb2,
)
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.executive import executive_service_pb2_grpc as pb_grpc
from google.longrunning import operations_pb2
from google.protobuf.message import Message

from executive.client import metadata_of
from tests.crash.oracle import Ack
from tests.crash.trees import TEXTS, build
from tests.trees import py

S = run_metadata_pb2.RunMetadata.State
BehaviorTree = behavior_tree_pb2.BehaviorTree
RPC_TIMEOUT = 10.0  # a live server answers in ms; this only keeps a hung one from hanging us
TERMINAL = frozenset({S.SUCCEEDED, S.FAILED, S.CANCELED})


class Killed(Exception):
    """The server went away under a call: the call has no answer."""


def blackboard_of(channel: grpc.Channel, name: str) -> dict[str, Any]:
    stub = blackboard_service_pb2_grpc.ExecutiveBlackboardStub(channel)
    response = stub.ListBlackboardValues(
        blackboard_service_pb2.ListBlackboardValuesRequest(
            operation_name=name, view=blackboard_service_pb2.ListBlackboardValuesRequest.FULL
        ),
        timeout=RPC_TIMEOUT,
    )
    return {v.key: py(v.value) for v in response.values}


@dataclass
class Driver:
    """Drives operations on whatever server `connect` was last given.

    `killed` is set (by whoever kills the server) before the kill, so an RPC error seen after
    it is the kill's doing and one seen before it is a bug.
    """

    rng: random.Random
    references: dict[str, dict[str, Any]]
    max_operations: int
    killed: threading.Event = field(default_factory=threading.Event)
    acks: list[Ack] = field(default_factory=list)
    verified: set[str] = field(default_factory=set)  # SUCCEEDED, blackboard as uninterrupted
    problems: list[str] = field(default_factory=list)
    channel: grpc.Channel | None = None
    stub: pb_grpc.ExecutiveServiceStub = field(init=False)

    def connect(self, address: str) -> None:
        self.close()
        self.channel = grpc.insecure_channel(address)
        self.stub = pb_grpc.ExecutiveServiceStub(self.channel)
        self.killed.clear()

    def close(self) -> None:
        if self.channel is not None:
            self.channel.close()
            self.channel = None

    # -- one RPC ---------------------------------------------------------------------------

    @contextmanager
    def _answered(self) -> Iterator[None]:
        """Turn an RPC error caused by the kill into `Killed`."""
        try:
            yield
        except grpc.RpcError:
            if self.killed.is_set():
                raise Killed from None
            raise

    def _rpc(self, method: Callable[..., Any], request: Message) -> Any:
        with self._answered():
            return method(request, timeout=RPC_TIMEOUT)

    def command(self, name: str, command: str, request: Message) -> bool:
        """Send a lifecycle command; record the answer; whether it was accepted."""
        try:
            self._rpc(getattr(self.stub, command), request)
        except grpc.RpcError as exc:
            if exc.code() != grpc.StatusCode.FAILED_PRECONDITION:  # type: ignore[attr-defined]
                raise
            self.acks.append(Ack(name, command, accepted=False))
            return False
        self.acks.append(Ack(name, command, accepted=True))
        return True

    def create(self, template: str | BehaviorTree) -> str:
        """Create an operation running `template` (a name of `TEXTS`, or a tree)."""
        bt = build(template) if isinstance(template, str) else template
        op = self._rpc(self.stub.CreateOperation, pb.CreateOperationRequest(behavior_tree=bt))
        self.acks.append(Ack(op.name, "CreateOperation", accepted=True))
        return str(op.name)

    def start(self, name: str) -> bool:
        return self.command(name, "StartOperation", pb.StartOperationRequest(name=name))

    def suspend(self, name: str) -> bool:
        return self.command(name, "SuspendOperation", pb.SuspendOperationRequest(name=name))

    def resume(self, name: str) -> bool:
        return self.command(name, "ResumeOperation", pb.ResumeOperationRequest(name=name))

    def cancel(self, name: str) -> bool:
        return self.command(
            name, "CancelOperation", operations_pb2.CancelOperationRequest(name=name)
        )

    def delete(self, name: str) -> bool:
        return self.command(
            name, "DeleteOperation", operations_pb2.DeleteOperationRequest(name=name)
        )

    def operations(self) -> dict[str, run_metadata_pb2.RunMetadata]:
        ops = self._rpc(self.stub.ListOperations, operations_pb2.ListOperationsRequest())
        return {op.name: metadata_of(op) for op in ops.operations}

    # -- what to do next -------------------------------------------------------------------

    def settle_finished(self, ops: dict[str, run_metadata_pb2.RunMetadata]) -> None:
        """Check each finished operation against its uninterrupted run, then delete it."""
        for name, md in ops.items():
            if md.operation_state not in TERMINAL:
                continue
            if md.operation_state == S.SUCCEEDED and name not in self.verified:
                template = md.behavior_tree.name
                with self._answered():
                    got = blackboard_of(self.channel, name)  # type: ignore[arg-type]
                if got != self.references[template]:
                    self.problems.append(
                        f"{name} ({template}): blackboard {got} != uninterrupted "
                        f"{self.references[template]}"
                    )
                self.verified.add(name)
            elif md.operation_state == S.FAILED:
                # Every tree succeeds when run to its end: a failure is a bug.
                self.problems.append(f"{name} FAILED: {md.diagnostics}")
            self.delete(name)

    def step(self) -> None:
        """One round: settle what finished, maybe create, one command on a random operation."""
        ops = self.operations()
        self.settle_finished(ops)
        live = {
            n: md.operation_state for n, md in ops.items() if md.operation_state not in TERMINAL
        }
        rng = self.rng
        if len(live) < self.max_operations and rng.random() < 0.5:
            name = self.create(rng.choice(sorted(TEXTS)))
            live[name] = S.ACCEPTED
            if rng.random() < 0.8:
                self.start(name)
                return
        if not live:
            return
        name = rng.choice(sorted(live))
        state, r = live[name], rng.random()
        if state == S.ACCEPTED:
            self.start(name)
        elif state == S.RUNNING and r < 0.2:
            self.suspend(name)
        elif state in (S.RUNNING, S.SUSPENDED) and r > 0.97:
            self.cancel(name)
        elif state == S.SUSPENDED and r < 0.7:
            self.resume(name)
        elif r < 0.1:
            self.resume(name)  # in a state that does not take it: a recorded rejection

    def run_until_killed(self, pause: float = 0.01) -> int:
        """Drive until the server is killed; the number of rounds."""
        rounds = 0
        while not self.killed.is_set():
            try:
                self.step()
            except Killed:
                break
            rounds += 1
            time.sleep(self.rng.uniform(0, pause))
        return rounds

    def drain(self, timeout: float = 60.0) -> None:
        """Without kills: start and resume everything until every operation has finished."""
        deadline = time.monotonic() + timeout
        while True:
            ops = self.operations()
            self.settle_finished(ops)
            live = {n: md.operation_state for n, md in ops.items()}
            live = {n: s for n, s in live.items() if s not in TERMINAL}
            if not live:
                return
            for name, state in live.items():
                if state == S.ACCEPTED:
                    self.start(name)
                elif state == S.SUSPENDED:
                    self.resume(name)
            if time.monotonic() > deadline:
                raise AssertionError(f"still running after {timeout} s: {live}")
            time.sleep(0.02)
