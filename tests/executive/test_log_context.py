"""Log context (§5.24), ErrorReports in a failed operation's error (§5.22), and the snapshot
restore code (§5.20), over the wire."""

from __future__ import annotations

import asyncio

from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import blackboard_service_pb2 as bb
from executive_pb.intrinsic.executive import blackboard_service_pb2_grpc as bb_grpc
from executive_pb.intrinsic.executive import executive_service_pb2 as pb
from executive_pb.intrinsic.logging import context_pb2, error_report_pb2
from google.protobuf import field_mask_pb2
from google.rpc import code_pb2

from executive import codec
from executive.client import metadata_of
from executive.streams import AT_REST_STREAM
from migrations import open_sqlite
from tests.conftest import NOOP, Cell, fail, tree
from tests.executive.test_operator_controls import stream_events
from tests.trees import ExtendedStatus, RunMetadata, decorate, noop, par, root, run, seq

Context = context_pb2.Context
ErrorReports = error_report_pb2.ErrorReports


def context(md: RunMetadata) -> Context:
    assert md.HasField("log_context")
    return md.log_context


def only_ids(ctx: Context) -> tuple[int, int]:
    """(session id, plan id), after checking that no other field is set."""
    rest = Context()
    rest.CopyFrom(ctx)
    rest.ClearField("executive_session_id")
    rest.ClearField("executive_plan_id")
    assert rest == Context(), rest
    return ctx.executive_session_id, ctx.executive_plan_id


def every_view(cell: Cell, name: str) -> list[RunMetadata]:
    """The metadata as each reading RPC returns it."""
    stub = cell.client.stub
    listed = [metadata_of(o) for o in cell.client.list() if o.name == name]
    view = stub.GetOperationView(pb.GetOperationViewRequest(name=name))
    state_only = stub.GetOperationView(
        pb.GetOperationViewRequest(name=name, view=pb.GetOperationViewRequest.VIEW_STATE_ONLY)
    )
    return [
        metadata_of(cell.client.get(name)),
        stub.GetOperationMetadata(pb.GetOperationMetadataRequest(name=name)),
        metadata_of(view),
        metadata_of(state_only),
        *listed,
    ]


def test_every_view_carries_the_session_and_once_started_the_plan(cell: Cell) -> None:
    op = cell.client.create(tree(f"root {NOOP}"))
    before = {only_ids(context(md)) for md in every_view(cell, op.name)}
    ((session, plan),) = before
    assert session != 0 and plan == 0
    cell.client.start(op.name)
    cell.client.wait_stopped(op.name, timeout=10)
    ((session_after, plan),) = {only_ids(context(md)) for md in every_view(cell, op.name)}
    assert session_after == session and plan != 0
    # What the recorded start holds is what is shown.
    (started,) = [e for e in stream_events(cell, op.name) if isinstance(e, ev.OperationStarted)]
    assert started.plan_id == plan


def test_a_field_mask_decides_whether_the_context_is_shown(cell: Cell) -> None:
    op = cell.client.create(tree(f"root {NOOP}"))

    def masked(*paths: str) -> RunMetadata:
        request = pb.GetOperationViewRequest(
            name=op.name, metadata_fieldmask=field_mask_pb2.FieldMask(paths=list(paths))
        )
        return metadata_of(cell.client.stub.GetOperationView(request))

    assert masked("log_context").log_context.executive_session_id != 0
    assert not masked("operation_state").HasField("log_context")


def test_each_start_has_its_plan_and_reset_ends_it(cell: Cell) -> None:
    op = cell.client.create(tree(f"root {NOOP}"))
    plans = []
    for _ in range(3):
        cell.client.start(op.name)
        done = cell.client.wait_stopped(op.name, timeout=10)
        plans.append(context(metadata_of(done)).executive_plan_id)
        cell.client.reset(op.name)
        assert context(metadata_of(cell.client.get(op.name))).executive_plan_id == 0
    assert len(set(plans)) == 3 and 0 not in plans


def test_a_restart_draws_a_new_session_and_keeps_the_plan(cell: Cell) -> None:
    op = cell.client.create(tree(f"root {NOOP}"))
    cell.client.start(op.name)
    session, plan = only_ids(context(metadata_of(cell.client.wait_stopped(op.name, timeout=10))))
    cell.restart()
    session_after, plan_after = only_ids(context(metadata_of(cell.client.get(op.name))))
    assert plan_after == plan
    assert session_after not in (0, session)


async def _at_rest(cell: Cell) -> list[ev.OperationAtRest]:
    async with await open_sqlite(cell.db) as store:
        return [codec.decode(e) for e in await store.read_stream(AT_REST_STREAM)]  # type: ignore[misc]


def test_the_log_keeps_no_log_context(cell: Cell) -> None:
    op = cell.client.create(tree(f"root {NOOP}"))
    cell.client.start(op.name)
    cell.client.wait_stopped(op.name, timeout=10)
    cell.client.list()  # the first view of a finished operation records its summary
    summaries = [s for s in asyncio.run(_at_rest(cell)) if s.name == op.name]
    assert summaries and not any(s.metadata.HasField("log_context") for s in summaries)


# --- failures: the ExtendedStatus, then ErrorReports ---------------------------------------------


def details(op) -> tuple[ExtendedStatus, ErrorReports]:  # type: ignore[no-untyped-def]
    assert len(op.error.details) == 2, op.error
    first, second = op.error.details
    status, reports = ExtendedStatus(), ErrorReports()
    assert first.Unpack(status) and second.Unpack(reports)
    return status, reports


def test_a_failure_carries_one_report_per_leaf_cause(cell: Cell) -> None:
    op, _md = run(cell, root(par(fail("arm blocked", "a"), fail("gripper jammed", "b"))))
    status, reports = details(op)
    assert op.error.code == code_pb2.UNKNOWN
    leaves = [c for c in status.context if not c.context] or [status]
    assert len(reports.error_reports) == len(leaves) >= 1
    for report, cause in zip(reports.error_reports, leaves, strict=True):
        assert report.description.human_readable_summary == cause.title
        assert report.description.status.code == op.error.code
        assert report.description.status.message == (cause.user_report.message or cause.title)
        assert report.description.category == error_report_pb2.ErrorReport.Description.UNKNOWN
        assert not report.HasField("data")
    summaries = " ".join(r.description.human_readable_summary for r in reports.error_reports)
    assert "arm blocked" in summaries


def test_our_statuses_carry_the_run_context_and_uploaded_ones_keep_theirs(cell: Cell) -> None:
    uploaded = decorate(
        '{ name: "stop" fail {} }',
        'on_failure { emit_extended_status { extended_status { title: "custom failure" '
        'status_code { component: "my.app" code: 42 } '
        "related_to { log_context { executive_plan_id: 7 } } } } }",
    )
    op, md = run(cell, root(seq(noop("before"), uploaded, name="main")))
    status, reports = details(op)
    assert status.status_code.component == "my.app"
    assert status.related_to.log_context == Context(executive_plan_id=7)
    assert [r.description.human_readable_summary for r in reports.error_reports] == [
        "custom failure"
    ]
    cell.client.delete(op.name)

    op, md = run(cell, root(fail("arm blocked", "a")))
    status, _ = details(op)
    assert status.status_code.component.startswith("executive")
    assert status.related_to.log_context == md.log_context
    assert md.log_context.executive_plan_id != 0


def test_instructions_become_recovery_instructions(cell: Cell) -> None:
    uploaded = decorate(
        '{ name: "stop" fail {} }',
        'on_failure { emit_extended_status { extended_status { title: "door open" '
        'user_report { message: "the cell door is open" instructions: "close the door" } } } }',
    )
    op, _ = run(cell, root(uploaded))
    _, reports = details(op)
    (report,) = reports.error_reports
    assert report.description.status.message == "the cell door is open"
    assert [i.human_readable for i in report.instructions.items] == ["close the door"]


# --- snapshots --------------------------------------------------------------------------------


def test_restoring_a_snapshot_reports_the_upstream_success_code(cell: Cell) -> None:
    stub = bb_grpc.ExecutiveBlackboardStub(cell.client.channel)
    op, _ = run(cell, root(seq(noop("a"), name="main")))
    value = bb.BlackboardValue(key="k", operation_name=op.name)
    value.value.Pack(ExtendedStatus(title="x"))
    stub.UpdateBlackboardValue(bb.UpdateBlackboardValueRequest(value=value))
    snap = stub.CreateBlackboardSnapshot(
        bb.CreateBlackboardSnapshotRequest(operation_name=op.name)
    ).snapshot
    loaded = stub.LoadBlackboardSnapshot(
        bb.LoadBlackboardSnapshotRequest(operation_name=op.name, handle=snap.handle)
    )
    diagnostics = loaded.diagnostics
    assert diagnostics.status_code.code == 80114
    assert diagnostics.severity == ExtendedStatus.INFO
    assert diagnostics.title == "Snapshot restored"
    assert not diagnostics.context
    assert diagnostics.status_code.component.startswith("executive")
