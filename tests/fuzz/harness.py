"""The fuzz client: every RPC the server offers (listed by its reflection), sent as raw bytes,
each answer judged; the vocabulary of live names; the final checks of the log."""

from __future__ import annotations

import asyncio
import dataclasses
import logging
import os
import shutil
import sqlite3
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import grpc
from executive_pb.executive.v1 import audit_pb2, skill_catalog_pb2, skill_catalog_pb2_grpc
from executive_pb.intrinsic.executive import (
    blackboard_service_pb2,
    blackboard_service_pb2_grpc,
)
from google.protobuf import descriptor, descriptor_pool, message_factory, text_format
from google.protobuf.message import Message
from grpc_health.v1 import health_pb2, health_pb2_grpc
from grpc_reflection.v1alpha.proto_reflection_descriptor_database import (
    ProtoReflectionDescriptorDatabase,
)

from bt.model import TreeIndex
from eventstore import verify
from executive import codec, lifecycle
from executive.client import metadata_of, state_of
from executive.runtime import ServeConfig
from migrations import open_sqlite
from sim.scene import SCENES_DIR
from tests.conftest import Cell
from tests.executive.test_lifecycle_properties import LogReader, assert_walk, decode_all
from tests.fuzz.messages import Vocabulary

Code = grpc.StatusCode

# Never an answer to a client's request, however wrong the request: these mean a bug.
FORBIDDEN = frozenset({Code.INTERNAL, Code.UNKNOWN, Code.DATA_LOSS, Code.UNAVAILABLE})
# Calls that wait for something (a terminal state, new events, a health change) by design.
WAITING_METHODS = frozenset(
    {
        "/google.longrunning.Operations/WaitOperation",
        "/intrinsic_proto.executive.ExecutiveService/WaitOperation",
        "/executive.v1.Audit/StreamEvents",
        "/grpc.health.v1.Health/Watch",
    }
)
WAIT_DEADLINE_S = 0.3
DEADLINE_S = 30.0  # a command slower than this is a hang (the largest trees take ~2 s)
STREAM_READ_LIMIT = 20  # responses read from a server stream before the client cancels it
REFLECTION = "grpc.reflection.v1alpha.ServerReflection"


class FuzzCell(Cell):
    """A Cell with test skills, room for a few operations and a scenes folder of its own
    (SaveScene writes there, not into sim/scenes)."""

    def __init__(self, db: Path) -> None:
        self.scenes = db.parent / "scenes"
        if not self.scenes.exists():
            shutil.copytree(SCENES_DIR, self.scenes)
        super().__init__(db, max_operations=3)

    def _config(self) -> ServeConfig:
        return dataclasses.replace(super()._config(), scenes_dir=self.scenes)


@dataclass(frozen=True)
class Method:
    path: str  # /package.Service/Method
    input: descriptor.Descriptor
    server_streaming: bool
    client_streaming: bool

    @property
    def service(self) -> str:
        return self.path.split("/")[1]


def served_methods(channel: grpc.Channel) -> list[Method]:
    """Every method of every service the server lists by reflection (reflection itself
    included), with descriptors from the generated modules the server is built from."""
    names = ProtoReflectionDescriptorDatabase(channel).get_services()
    pool = descriptor_pool.Default()
    methods = []
    for name in sorted(names):
        service = pool.FindServiceByName(name)  # KeyError: served without a generated module
        for m in service.methods:
            methods.append(
                Method(f"/{name}/{m.name}", m.input_type, m.server_streaming, m.client_streaming)
            )
    return methods


class Verdict(Exception):
    """The server answered a request in a way that is a bug."""


# FUZZ_COLLECT=1: note every distinct bug and go on (a hunt), instead of failing at the first.
COLLECT = os.environ.get("FUZZ_COLLECT") == "1"


def describe(method: Method, payload: bytes, request: Message | None) -> str:
    if request is not None:
        try:
            text = text_format.MessageToString(request, as_one_line=True)
        except Exception:
            text = f"(serialized) {request.SerializeToString()[:300]!r}"
        if len(text) > 3000:
            text = text[:3000] + f"... ({len(text)} characters)"
        return f"{method.path} with {request.DESCRIPTOR.full_name} {{ {text} }}"
    return f"{method.path} with raw bytes {payload[:300]!r} ({len(payload)} bytes)"


class FuzzClient:
    """Sends requests as bytes (identity serializers) and judges the answers."""

    def __init__(self, cell: FuzzCell) -> None:
        self.cell = cell
        self.channel = grpc.insecure_channel(
            cell.embedded.address,
            options=[
                ("grpc.max_send_message_length", 64 * 1024 * 1024),
                ("grpc.max_receive_message_length", 64 * 1024 * 1024),
            ],
        )
        self.methods = served_methods(self.channel)
        self.by_path = {m.path: m for m in self.methods}
        self.vocab = Vocabulary()
        self.codes: dict[str, int] = {}
        self.samples: dict[str, str] = {}  # an answer's first message, to read after a hunt
        self.found: dict[str, str] = {}  # under FUZZ_COLLECT: a bug's kind -> its first case
        self.errors: list[logging.LogRecord] = []
        self._handler = _Collect(self.errors)
        for name in ("asyncio", "executive", "grpc"):
            logging.getLogger(name).addHandler(self._handler)
        self.health = health_pb2_grpc.HealthStub(self.channel)
        catalog = skill_catalog_pb2_grpc.SkillCatalogStub(self.channel)
        skills = catalog.ListSkills(skill_catalog_pb2.ListSkillsRequest(), timeout=10)
        self.vocab.strings["skill"] = [s.id for s in skills.skills] + ["no.such.skill"]
        self.vocab.strings["scene"] = sorted(p.stem for p in cell.scenes.glob("*.yaml"))
        self.vocab.strings["scope"] = ["", "global", "operation", "no-such-scope"]
        self.refresh()

    def close(self) -> None:
        for name in ("asyncio", "executive", "grpc"):
            logging.getLogger(name).removeHandler(self._handler)
        self.channel.close()

    # -- sending ------------------------------------------------------------------------------

    def send(self, method: Method, payload: bytes, request: Message | None = None) -> Code:
        """Send `payload` to `method`; the status code, after checking it is a fine answer."""
        self.errors.clear()
        waiting = method.path in WAITING_METHODS
        timeout = WAIT_DEADLINE_S if waiting else DEADLINE_S
        code = Code.OK
        details = ""
        try:
            if method.client_streaming and method.server_streaming:
                call = self.channel.stream_stream(method.path)(iter([payload]), timeout=timeout)
                code = self._drain(call)
            elif method.server_streaming:
                call = self.channel.unary_stream(method.path)(payload, timeout=timeout)
                code = self._drain(call)
            else:
                self.channel.unary_unary(method.path)(payload, timeout=timeout)
        except grpc.RpcError as exc:
            code, details = exc.code(), exc.details() or ""  # type: ignore[attr-defined]
        answer = f"{method.path} {code.name}"
        self.codes[answer] = self.codes.get(answer, 0) + 1
        self.samples.setdefault(answer, details)
        what = describe(method, payload, request)
        if code in FORBIDDEN:
            self._bug(
                f"{method.path} {code.name} {details[:60]}", f"{code.name} ({details!r}) for {what}"
            )
        elif code == Code.DEADLINE_EXCEEDED and not waiting:
            self._bug(f"{method.path} hang", f"no answer within {DEADLINE_S} s for {what}")
        elif code not in (Code.OK, Code.DEADLINE_EXCEEDED, Code.CANCELLED) and not details.strip():
            self._bug(
                f"{method.path} {code.name} silent", f"{code.name} without a message for {what}"
            )
        self._check_log(what)
        return code

    def _bug(self, kind: str, message: str) -> None:
        if not COLLECT:
            raise Verdict(message)
        self.found.setdefault(kind, message)

    def _check_log(self, after: str) -> None:
        if self.errors:
            record = self.errors[0]
            self.errors.clear()
            self._bug(
                f"logged {record.getMessage()[:60]}",
                f"the server logged {record.getMessage()!r} after {after}",
            )

    def _drain(self, call: Iterator[bytes]) -> Code:
        try:
            for n, _ in enumerate(call, 1):
                if n >= STREAM_READ_LIMIT:
                    call.cancel()  # type: ignore[attr-defined]
                    return Code.CANCELLED
        except grpc.RpcError as exc:
            if exc.code() == Code.CANCELLED and call.cancelled():  # type: ignore[attr-defined]
                return Code.CANCELLED
            raise
        return Code.OK

    def send_message(self, method: Method, request: Message) -> Code | None:
        """Serialize and send; None if the client cannot even serialize it (too deep)."""
        try:
            payload = request.SerializeToString()
        except Exception:
            return None
        return self.send(method, payload, request)

    def assert_serving(self, after: str) -> None:
        answer = self.health.Check(health_pb2.HealthCheckRequest(service=""), timeout=10)
        if answer.status != health_pb2.HealthCheckResponse.SERVING:
            raise Verdict(f"health is {answer.status} after {after}")
        self._check_log(after)

    # -- the vocabulary ---------------------------------------------------------------------

    def refresh(self) -> None:
        """Learn the names the server knows now: operations, tree and node ids, keys..."""
        ops = self.cell.client.list()
        self.vocab.strings["operation"] = [op.name for op in ops]
        trees: list[str] = []
        ints: list[int] = [0, -1]
        for op in ops[:1]:
            for tree_id, node_id in TreeIndex(metadata_of(op).behavior_tree).nodes:
                trees.append(tree_id)
                ints.append(node_id)
        self.vocab.strings["tree"] = [*sorted(set(trees)), "no-such-tree"]
        keys: list[str] = []
        bb = blackboard_service_pb2_grpc.ExecutiveBlackboardStub(self.channel)
        for op in ops[:1]:
            values = bb.ListBlackboardValues(
                blackboard_service_pb2.ListBlackboardValuesRequest(operation_name=op.name),
                timeout=10,
            )
            keys = [v.key for v in values.values]
        self.vocab.strings["key"] = [*keys, "no_such_key"]
        snapshots = bb.ListBlackboardSnapshots(
            blackboard_service_pb2.ListBlackboardSnapshotsRequest(), timeout=10
        )
        self.vocab.strings["snapshot"] = [s.handle for s in snapshots.snapshots]
        with sqlite3.connect(self.cell.db) as conn:
            top = int(conn.execute("SELECT coalesce(max(seq), 0) FROM events").fetchone()[0])
            gone = [
                row[0][len("operation-") :]
                for row in conn.execute(
                    "SELECT DISTINCT stream FROM events WHERE stream LIKE 'operation-%' "
                    "ORDER BY seq DESC LIMIT 5"
                )
            ]
        self.vocab.strings["gone"] = gone
        ints += [top, top + 1, max(top - 5, 1), 1]
        self.vocab.ints = ints

    # -- making room ------------------------------------------------------------------------

    def make_room(self, timeout: float = 20.0) -> None:
        """Bring every operation to rest and delete it (cancel, abandon if it will not stop)."""
        client = self.cell.client
        started = time.monotonic()
        while ops := client.list():
            if time.monotonic() - started > timeout:
                states = {op.name: state_of(op) for op in ops}
                raise Verdict(f"operations do not come to rest to be deleted: {states}")
            for op in ops:
                state = state_of(op)
                try:
                    if state in lifecycle.WAITING:
                        client.delete(op.name)
                    elif state == lifecycle.S.CANCELING and time.monotonic() - started > 3:
                        client.force_abandon(op.name)
                    elif state != lifecycle.S.CANCELING:
                        client.cancel(op.name)
                except grpc.RpcError as exc:
                    if exc.code() in FORBIDDEN:  # type: ignore[attr-defined]
                        raise Verdict(f"making room: {exc}") from exc
            time.sleep(0.02)


class _Collect(logging.Handler):
    """Errors the server logs (a task that died, an unexpected exception): each is a crash."""

    def __init__(self, into: list[logging.LogRecord]) -> None:
        super().__init__(logging.ERROR)
        self.into = into

    def emit(self, record: logging.LogRecord) -> None:
        self.into.append(record)


# -- the log at the end -------------------------------------------------------------------------


def assert_log_is_legal_and_verifies(db: Path) -> int:
    """The hash chain verifies and every operation stream is a legal lifecycle walk; the
    number of events."""

    async def check() -> int:
        async with await open_sqlite(db) as store:
            report = await verify(store)
            assert report.ok, f"the log fails verification: {report}"
            return report.checked

    checked = asyncio.run(check())
    reader = LogReader(db)
    try:
        for stream, records in reader.operation_streams().items():
            events = decode_all(records)
            assert_walk(stream, events)
            assert all(codec.decode(r) is not None for r in records)
    finally:
        reader.close()
    return checked


__all__ = [
    "FORBIDDEN",
    "REFLECTION",
    "FuzzCell",
    "FuzzClient",
    "Method",
    "Verdict",
    "assert_log_is_legal_and_verifies",
    "audit_pb2",
    "message_factory",
]
