"""ErrorReports for a failed operation's `error.details` (wire contract §5.22).

Upstream's client reads the ExtendedStatus for its message and `get_errors()` reads the first
ErrorReports. We give one report per leaf cause: each status under the top-level one that has
no context of its own, or the top-level status itself when it has none.
"""

from __future__ import annotations

from collections.abc import Iterator

from executive_pb.intrinsic.logging import error_report_pb2
from executive_pb.intrinsic.status import extended_status_pb2
from google.rpc import status_pb2

ErrorReport = error_report_pb2.ErrorReport
ErrorReports = error_report_pb2.ErrorReports
ExtendedStatus = extended_status_pb2.ExtendedStatus


def leaf_causes(status: ExtendedStatus) -> Iterator[ExtendedStatus]:
    """The statuses without context under `status`, depth first, in order."""
    if not status.context:
        yield status
        return
    for cause in status.context:
        yield from leaf_causes(cause)


def error_reports(status: ExtendedStatus, code: int) -> ErrorReports:
    """One report per leaf cause of `status`; `code` is the operation's `error.code`."""
    reports = ErrorReports()
    for cause in leaf_causes(status):
        report = reports.error_reports.add()
        message = cause.user_report.message or cause.title
        report.description.status.CopyFrom(status_pb2.Status(code=code, message=message))
        report.description.human_readable_summary = cause.title
        report.description.category = ErrorReport.Description.UNKNOWN
        if cause.user_report.instructions:
            report.instructions.items.add(human_readable=cause.user_report.instructions)
    return reports
