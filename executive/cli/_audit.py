"""What the audit commands share: one interface over a log file (`--db`) or a server
(`--server`), paging long output, and progress while the log is read.

Both sources answer with the same messages (the Audit service's), because the servicer and
`FileLog` call the same functions of `executive.audit`, `runs`, `timetravel` and `integrity`.
"""

from __future__ import annotations

import argparse
import contextlib
import time
from collections.abc import Coroutine, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, TypeVar

from rich.markup import escape

from executive.cli._common import DEFAULT_LISTEN, console, errors, is_whole_name, pick_name

if TYPE_CHECKING:
    from executive_pb.executive.v1 import audit_pb2 as pb
    from rich.console import RenderableType

    from eventstore import StoredEvent

T = TypeVar("T")
POLL_S = 0.2  # how often `--db --follow` looks for new events (another process writes them)
RECONNECT_S = 0.5


class Log(Protocol):
    def events(
        self,
        *,
        from_seq: int = 0,
        streams: tuple[str, ...] = (),
        prefix: str = "",
        follow: bool = False,
    ) -> Iterator[StoredEvent]: ...
    def list_runs(self, request: pb.ListRunsRequest) -> pb.ListRunsResponse: ...
    def run_at(self, name: str, seq: int) -> pb.RunAt: ...
    def verify(self, request: pb.VerifyLogRequest) -> pb.VerifyLogResponse: ...
    def close(self) -> None: ...


def add_source(p: argparse.ArgumentParser, *, db_default: str | None = None) -> None:
    p.add_argument(
        "--db",
        default=db_default,
        help="read this log file directly" + (" (default %(default)s)" if db_default else ""),
    )
    p.add_argument("--server", help=f"HOST:PORT of a running executive (default {DEFAULT_LISTEN})")


@contextlib.contextmanager
def open_log(args: argparse.Namespace) -> Iterator[Log]:
    log: Log = (
        ServerLog(args.server or DEFAULT_LISTEN)
        if args.server or not args.db
        else FileLog(Path(args.db))
    )
    try:
        yield log
    finally:
        log.close()


class ServerLog:
    def __init__(self, address: str) -> None:
        import grpc
        from executive_pb.executive.v1 import audit_pb2_grpc

        self._channel = grpc.insecure_channel(address)
        self.stub = audit_pb2_grpc.AuditStub(self._channel)

    def events(
        self,
        *,
        from_seq: int = 0,
        streams: tuple[str, ...] = (),
        prefix: str = "",
        follow: bool = False,
    ) -> Iterator[StoredEvent]:
        import grpc
        from executive_pb.executive.v1 import audit_pb2 as pb

        from executive import audit

        last = max(from_seq - 1, 0)
        while True:
            request = pb.StreamEventsRequest(
                from_seq=last + 1, streams=streams, stream_prefix=prefix, follow=follow
            )
            call = self.stub.StreamEvents(request)
            try:
                for event in call:
                    last = event.seq
                    yield audit.stored_event(event)
                if not follow:
                    return
            except grpc.RpcError as exc:
                # A server that stops (or is gone) ends its live streams with UNAVAILABLE; a
                # reconnection that reaches it while it is still stopping may instead be
                # cancelled when its grace runs out (CANCELLED: this client cancels only on
                # its way out). Either way the server is going: follow its successor.
                going = (grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.CANCELLED)
                if not follow or exc.code() not in going:  # type: ignore[attr-defined]
                    raise
            finally:
                call.cancel()
            # Following, and the server went away: go on from the last seq seen, once it is back.
            errors.print(f"[yellow]reconnecting[/] after seq {last}…")
            time.sleep(RECONNECT_S)

    def list_runs(self, request: pb.ListRunsRequest) -> pb.ListRunsResponse:
        return self.stub.ListRuns(request)

    def run_at(self, name: str, seq: int) -> pb.RunAt:
        from executive_pb.executive.v1 import audit_pb2 as pb

        return self.stub.GetRunAt(pb.GetRunAtRequest(name=name, seq=seq))

    def verify(self, request: pb.VerifyLogRequest) -> pb.VerifyLogResponse:
        return self.stub.VerifyLog(request)

    def close(self) -> None:
        self._channel.close()


class FileLog:
    """The log file itself, on a private event loop (the CLI is synchronous)."""

    def __init__(self, path: Path) -> None:
        import asyncio

        from migrations import open_sqlite

        if not path.exists():  # open_sqlite would create an empty one
            raise SystemExit(f"no event log at {path}")
        self._loop = asyncio.new_event_loop()
        self._store = self._loop.run_until_complete(open_sqlite(path))

    def _run(self, work: Coroutine[Any, Any, T]) -> T:
        from google.rpc import code_pb2

        from executive.errors import ExecutiveError

        try:
            return self._loop.run_until_complete(work)
        except ExecutiveError as exc:  # said as a server would say it
            errors.print(f"[red]{code_pb2.Code.Name(exc.grpc_code)}[/]: {escape(exc.message)}")
            raise SystemExit(2) from exc

    def events(
        self,
        *,
        from_seq: int = 0,
        streams: tuple[str, ...] = (),
        prefix: str = "",
        follow: bool = False,
    ) -> Iterator[StoredEvent]:
        from executive import audit

        last = self._run(audit.check_from_seq(self._store, from_seq))
        keep = audit.StreamFilter(frozenset(streams), prefix)
        while True:
            page = self._run(self._store.read_all(after_seq=last, limit=audit.PAGE))
            for record in page:
                last = record.seq
                if keep(record):
                    yield record
            if len(page) < audit.PAGE:
                if not follow:
                    return
                time.sleep(POLL_S)  # seqs are gap-free: the next read starts where this ended

    def list_runs(self, request: pb.ListRunsRequest) -> pb.ListRunsResponse:
        from executive import runs

        return self._run(runs.list_runs(self._store, request))

    def run_at(self, name: str, seq: int) -> pb.RunAt:
        from executive import timetravel

        return self._run(timetravel.get_run_at(self._store, name, seq))

    def verify(self, request: pb.VerifyLogRequest) -> pb.VerifyLogResponse:
        from executive import integrity

        return self._run(integrity.verify(self._store, request))

    def close(self) -> None:
        self._loop.run_until_complete(self._store.close())
        self._loop.close()


def list_all_runs(log: Log, request: pb.ListRunsRequest, limit: int = 0) -> list[pb.Run]:
    """Every page (or the first `limit` runs), counting on stderr as pages come."""
    found: list[pb.Run] = []
    with errors.status("listing runs…") as status:
        while True:
            page = log.list_runs(request)
            found += page.runs
            status.update(f"listing runs… {len(found)}")
            if not page.next_page_token or (limit and len(found) >= limit):
                return found[:limit] if limit else found
            request.page_token = page.next_page_token


def run_named(log: Log, given: str) -> str:
    """The run `given` names, whole or by a unique prefix; deleted runs count too."""
    from executive_pb.executive.v1 import audit_pb2 as pb

    if is_whole_name(given):
        return given
    runs = list_all_runs(log, pb.ListRunsRequest(page_size=500))
    return pick_name(given, (run.name for run in runs), what="run")


# -- output -----------------------------------------------------------------------------------


def show(renderable: RenderableType) -> None:
    """Print, through a pager when a person reads more than a screenful."""
    if console.is_terminal:
        lines = console.render_lines(renderable, pad=False)
        if len(lines) > console.height:
            with console.pager(styles=True):
                console.print(renderable)
            return
    console.print(renderable)


def read_with_progress(feed: Iterator[StoredEvent], what: str) -> list[StoredEvent]:
    """All of `feed`, counting on stderr as it comes (when stderr is a terminal)."""
    out: list[StoredEvent] = []
    with errors.status(f"reading {what}…") as status:
        for record in feed:
            out.append(record)
            if len(out) % 500 == 0:
                status.update(f"reading {what}… {len(out)} events")
    return out


def run_in_file(db: Path, given: str) -> str:
    """`run_named` in the log file `db` (for the commands that read only a file)."""
    if is_whole_name(given):
        if not db.exists():
            raise SystemExit(f"no event log at {db}")
        return given
    log = FileLog(db)
    try:
        return run_named(log, given)
    finally:
        log.close()
