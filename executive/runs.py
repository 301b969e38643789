"""Every run the log has ever seen (ListRuns): one summary per operation stream, deleted included.

A summary is a fold of the stream, like the operation state, but keeps what the live state
forgets: who created and started the run, when it ended, whether it was deleted or forked.
"""

from __future__ import annotations

import base64
import hashlib
import json
from collections.abc import Iterable

from executive_pb.executive.v1 import audit_pb2
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import run_metadata_pb2
from google.protobuf import timestamp_pb2

from bt.values import timestamp_problem
from eventstore import Recorder, StoredEvent
from executive import codec
from executive.errors import InvalidRequestError
from executive.lifecycle import TERMINAL
from executive.streams import OPERATION_PREFIX

S = run_metadata_pb2.RunMetadata.State
Run = audit_pb2.Run
DEFAULT_PAGE_SIZE = 50
MAX_PAGE_SIZE = 500
CREATING_COMMANDS = frozenset({"CreateOperation", "ForkRun"})


def summarize(records: Iterable[StoredEvent]) -> Run:
    """The summary of one operation stream (its records in version order)."""
    run = Run()
    for record in records:
        if not run.first_seq:
            run.first_seq = record.seq
        run.last_seq = record.seq
        run.events += 1
        _evolve(run, codec.decode(record))
    return run


def _evolve(run: Run, e: object) -> None:
    if isinstance(e, ev.CommandRecorded):
        if e.accepted and e.command in CREATING_COMMANDS and not run.HasField("created_by"):
            run.created_by.CopyFrom(e.actor)
        elif e.accepted and e.command == "StartOperation":
            run.started_by.CopyFrom(e.actor)
    elif isinstance(e, ev.OperationCreated):
        run.name = e.name
        run.tree_name = e.behavior_tree.name
        if not run.forked_from:  # a fork's copy of the source's creation keeps its time
            run.created_at.CopyFrom(e.at)
    elif isinstance(e, audit_pb2.OperationForked):
        run.forked_from = e.source_operation
        run.forked_at_seq = e.source_seq
        run.created_at.CopyFrom(e.at)
    elif isinstance(e, ev.OperationStateChanged):
        run.state = e.to_state
        if e.to_state == S.RUNNING and not run.HasField("start_time"):
            run.start_time.CopyFrom(e.at)
        if e.to_state in TERMINAL:
            run.end_time.CopyFrom(e.at)
    elif isinstance(e, ev.OperationReset):
        # A reset run starts over: its next start is the run's start.
        for name in ("start_time", "end_time", "started_by"):
            run.ClearField(name)
    elif isinstance(e, ev.OperationDeleted):
        run.deleted = True
        run.deleted_at.CopyFrom(e.at)


async def all_runs(store: Recorder) -> list[Run]:
    """Every operation stream's summary, in order of creation."""
    runs = []
    for stream, _version in await store.list_streams():
        if stream.startswith(OPERATION_PREFIX):
            records = await store.read_stream(stream)
            if records:
                runs.append(summarize(records))
    return sorted(runs, key=lambda r: r.first_seq)


# -- filtering and paging ---------------------------------------------------------------------


def _nanos(t: timestamp_pb2.Timestamp) -> int:
    return t.ToNanoseconds()


def _check(request: audit_pb2.ListRunsRequest) -> None:
    for state in request.states:
        if state not in S.values():
            raise InvalidRequestError(f"states: {state} is not a RunMetadata.State")
    if request.page_size < 0:
        raise InvalidRequestError(f"page_size must be >= 0, not {request.page_size}")
    for bound in ("since", "until"):
        problem = timestamp_problem(getattr(request, bound))
        if problem:
            raise InvalidRequestError(f"{bound}: not a valid Timestamp: {problem}")
    if (
        request.HasField("since")
        and request.HasField("until")
        and _nanos(request.since) >= _nanos(request.until)
    ):
        raise InvalidRequestError("since must be before until")


def matches(run: Run, request: audit_pb2.ListRunsRequest) -> bool:
    if request.states and run.state not in request.states:
        return False
    if request.HasField("until") and _nanos(run.created_at) >= _nanos(request.until):
        return False
    if request.HasField("since"):
        ends = [_nanos(t) for t in (run.end_time, run.deleted_at) if t.ByteSize()]
        if ends and min(ends) < _nanos(request.since):
            return False
    return True


def _fingerprint(request: audit_pb2.ListRunsRequest) -> str:
    # A token only continues the listing it came from: it carries a digest of the filter.
    bare = audit_pb2.ListRunsRequest()
    bare.CopyFrom(request)
    bare.ClearField("page_size")
    bare.ClearField("page_token")
    return hashlib.sha256(bare.SerializeToString(deterministic=True)).hexdigest()[:16]


def _token(after_seq: int, request: audit_pb2.ListRunsRequest) -> str:
    data = json.dumps({"after": after_seq, "filter": _fingerprint(request)})
    return base64.urlsafe_b64encode(data.encode()).decode()


def _after(request: audit_pb2.ListRunsRequest) -> int:
    """The first_seq of the last run of the previous page (0 for the first page)."""
    if not request.page_token:
        return 0
    try:
        data = json.loads(base64.urlsafe_b64decode(request.page_token.encode()))
        after, fingerprint = int(data["after"]), str(data["filter"])
    except (ValueError, TypeError, KeyError) as exc:
        raise InvalidRequestError(
            f"page_token {request.page_token!r} is not a token ListRuns issued"
        ) from exc
    if fingerprint != _fingerprint(request):
        raise InvalidRequestError(
            "page_token was issued for a different filter (states, since, until); "
            "repeat the first request's filter or start without a token"
        )
    return after


def page(runs: list[Run], request: audit_pb2.ListRunsRequest) -> audit_pb2.ListRunsResponse:
    """One page of the runs that match, after the token's run, in order of creation."""
    _check(request)
    after = _after(request)
    size = min(request.page_size or DEFAULT_PAGE_SIZE, MAX_PAGE_SIZE)
    # Keyed by first_seq, not by offset: runs created between pages do not shift a page.
    matching = [r for r in runs if r.first_seq > after and matches(r, request)]
    response = audit_pb2.ListRunsResponse(runs=matching[:size])
    if len(matching) > size:
        response.next_page_token = _token(matching[size - 1].first_seq, request)
    return response


async def list_runs(
    store: Recorder, request: audit_pb2.ListRunsRequest
) -> audit_pb2.ListRunsResponse:
    _check(request)
    _after(request)  # a bad token is refused before the log is read
    return page(await all_runs(store), request)
