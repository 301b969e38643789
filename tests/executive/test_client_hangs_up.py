"""A client that hangs up (or whose deadline passes) mid-command loses only the answer."""

from __future__ import annotations

import threading

import grpc
import pytest
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.executive import run_metadata_pb2

from executive.client import state_of
from tests.conftest import Cell, tree, wait
from tests.trees import sessionless

S = run_metadata_pb2.RunMetadata.State


def test_a_start_whose_deadline_passes_mid_commit_still_runs_to_its_end(cell: Cell) -> None:
    op = cell.client.create(tree(f"root {{ sequence {{ children {wait(0.01, 'quick')} }} }}"))
    # Hold the next commit on the writer's thread after its batch was taken: the client's
    # deadline passes while its StartOperation's events are on their way to the disk.
    driver = cell.app.store._writer._driver
    commit, entered, release = driver.commit_now, threading.Event(), threading.Event()

    def held_commit(rows: list) -> None:  # type: ignore[type-arg]
        entered.set()
        assert release.wait(30)
        commit(rows)

    driver.commit_now = held_commit
    try:
        with pytest.raises(grpc.RpcError) as caught:
            cell.client.stub.StartOperation(pb.StartOperationRequest(name=op.name), timeout=1.0)
        assert caught.value.code() == grpc.StatusCode.DEADLINE_EXCEEDED
        assert entered.wait(10)  # (on a slow machine the commit may come after the deadline)
    finally:
        driver.commit_now = commit
        release.set()

    # The start committed, so it also took effect: the tree ran, and what the service shows
    # is what the log holds (the next command is decided against the right version).
    done = cell.client.wait_for(op.name, lambda o: o.done)
    assert state_of(done) == S.SUCCEEDED
    cell.client.reset(op.name)
    shown = cell.client.get(op.name)
    cell.restart()
    assert sessionless(cell.client.get(op.name)) == sessionless(shown)
    assert state_of(shown) == S.ACCEPTED


def test_a_wait_whose_client_hangs_up_ends_with_it(cell: Cell) -> None:
    import time

    from google.longrunning import operations_pb2
    from google.protobuf import duration_pb2

    from executive.service import errors

    op = cell.client.create(tree(f"root {{ sequence {{ children {wait(0.01, 'quick')} }} }}"))
    request = operations_pb2.WaitOperationRequest(
        name=op.name, timeout=duration_pb2.Duration(seconds=600)
    )
    waiting = cell.client.stub.WaitOperation.future(request)
    with pytest.raises(grpc.FutureTimeoutError):  # it would answer at once if the wait ended
        waiting.result(timeout=0.5)  # an operation that never starts: the wait goes on
    waiting.cancel()
    # A query has nothing to finish: nothing of it stays running on the server once the
    # cancellation has reached it (well within the 1.5 s watched here).
    watched_until = time.monotonic() + 1.5
    while time.monotonic() < watched_until:
        assert not errors._unfinished
        time.sleep(0.05)
    # Whereas commands run to their end (the test above); the operation is unchanged.
    assert state_of(cell.client.get(op.name)) == S.ACCEPTED
