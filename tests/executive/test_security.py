"""Who may move the robot: TLS and mutual TLS, bearer tokens, roles, limits (issue 14).

Every test talks to a real executive on 127.0.0.1 over TLS with certificates generated here.
"""

from __future__ import annotations

import asyncio
import json
import os
import signal
import stat
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import grpc
import pytest
from executive_pb.executive.v1 import (
    audit_pb2,
    audit_pb2_grpc,
    sim_pb2,
    skill_catalog_pb2,
)
from executive_pb.executive.v1 import events_pb2 as ev
from executive_pb.intrinsic.executive import (
    blackboard_service_pb2,
    blackboard_service_pb2_grpc,
    executive_service_pb2,
)
from google.longrunning import operations_pb2
from google.protobuf import any_pb2, descriptor_pool, message_factory, wrappers_pb2
from grpc_health.v1 import health_pb2, health_pb2_grpc

from executive import codec
from executive.application import EXECUTIVE_STREAM
from executive.channel import ClientSecurity, open_channel
from executive.cli.token import ROLES
from executive.client import ExecutiveClient
from executive.runtime import EmbeddedExecutive, ServeConfig, start_executive
from executive.service.auth import TokenFileError, token_hash
from executive.service.limits import Limits
from executive.service.roles import REQUIRED_ROLE, Role
from executive.service.server import SERVICE_NAMES
from executive.service.tls import InsecureListenError, ServerSecurity
from migrations import open_sqlite
from tests.conftest import NOOP, tree
from tests.executive.pki import CertificateAuthority, Issued

PRINCIPAL_OF_ROLE = {Role.VIEWER: "vera", Role.OPERATOR: "olga", Role.ADMIN: "adam"}
TOKEN_OF = {name: f"token-of-{name}" for name in (*PRINCIPAL_OF_ROLE.values(), "eddie")}
ALL_SERVICES = (*SERVICE_NAMES, sim_pb2.DESCRIPTOR.services_by_name["World"].full_name)
assert {skill_catalog_pb2, blackboard_service_pb2, executive_service_pb2, audit_pb2}


def write_token_file(path: Path, certificates: dict[str, dict[str, str]] | None = None) -> Path:
    tokens = {
        token_hash(TOKEN_OF[name]): {"principal": name, "role": role.label}
        for role, name in PRINCIPAL_OF_ROLE.items()
    }
    tokens[token_hash(TOKEN_OF["eddie"])] = {
        "principal": "eddie",
        "role": "admin",
        "expires": "2020-01-01T00:00:00+00:00",
    }
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w") as out:
        json.dump({"tokens": tokens, "certificates": certificates or {}}, out)
    return path


class Pki:
    def __init__(self, directory: Path) -> None:
        self.ca = CertificateAuthority(directory)
        self.server = self.ca.issue("executive-server", server=True)
        self.cell = self.ca.issue("cell-3")
        self.stranger = self.ca.issue("stranger")
        self.rogue = CertificateAuthority(directory, "rogue-ca").issue("cell-3-forged")

    def client(self, token: str | None = None, cert: Issued | None = None) -> ClientSecurity:
        return ClientSecurity(
            tls_ca=self.ca.pem,
            tls_cert=cert.cert if cert else None,
            tls_key=cert.key if cert else None,
            token=token,
        )


def config(tmp: Path, pki: Pki, *, mtls: bool = False, **options: object) -> ServeConfig:
    certificates = {"cell-3": {"principal": "cell-3", "role": "operator"}} if mtls else None
    security = ServerSecurity(
        tls_cert=pki.server.cert,
        tls_key=pki.server.key,
        client_ca=pki.ca.pem if mtls else None,
        token_file=write_token_file(tmp / "tokens.json", certificates),
    )
    base: dict[str, object] = {
        "db": tmp / "executive.db",
        "listen": "127.0.0.1:0",
        "sim": False,
        "test_skills": True,
        "security": security,
    }
    return ServeConfig(**{**base, **options})  # type: ignore[arg-type]


@pytest.fixture
def pki(tmp_path: Path) -> Pki:
    return Pki(tmp_path)


@pytest.fixture
def server(tmp_path: Path, pki: Pki) -> Iterator[EmbeddedExecutive]:
    with EmbeddedExecutive(config(tmp_path, pki)) as running:
        yield running


def client_as(server: EmbeddedExecutive, pki: Pki, name: str) -> ExecutiveClient:
    return ExecutiveClient(server.address, pki.client(TOKEN_OF[name]))


def records(db: Path, stream: str = EXECUTIVE_STREAM) -> list[ev.CommandRecorded]:
    async def read() -> list[ev.CommandRecorded]:
        async with await open_sqlite(db) as store:
            found = [codec.decode(r) for r in await store.read_stream(stream)]
        return [e for e in found if isinstance(e, ev.CommandRecorded)]

    return asyncio.run(read())


# -- the role table -----------------------------------------------------------------------------


def _methods(service: str) -> list[str]:
    found = descriptor_pool.Default().FindServiceByName(service)
    return [f"/{service}/{m.name}" for m in found.methods]


def test_the_role_table_names_every_method_of_every_service() -> None:
    every = {path for service in ALL_SERVICES for path in _methods(service)}
    assert set(REQUIRED_ROLE) == every
    assert set(REQUIRED_ROLE.values()) == {Role.VIEWER, Role.OPERATOR, Role.ADMIN}
    assert tuple(r.label for r in Role if r is not Role.NONE) == ROLES  # the CLI's choices


def _call(channel: grpc.Channel, path: str, token: str) -> grpc.StatusCode:
    service, name = path[1:].split("/")
    method = descriptor_pool.Default().FindServiceByName(service).FindMethodByName(name)
    request = message_factory.GetMessageClass(method.input_type)
    response = message_factory.GetMessageClass(method.output_type)
    kind = channel.unary_stream if method.server_streaming else channel.unary_unary
    rpc = kind(path, request.SerializeToString, response.FromString)
    metadata = [("authorization", f"Bearer {token}")]
    try:
        answer = rpc(request(), metadata=metadata, timeout=20)
        if method.server_streaming:
            list(answer)
    except grpc.RpcError as err:
        if err.code() == grpc.StatusCode.PERMISSION_DENIED:
            return err.code()
        assert err.code() != grpc.StatusCode.UNAUTHENTICATED, err.details()
        return err.code()
    return grpc.StatusCode.OK


@pytest.fixture(scope="module")
def cell_over_tls(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[str, Pki, Path]]:
    tmp = tmp_path_factory.mktemp("tls-cell")
    pki = Pki(tmp)
    scenes = tmp / "scenes"
    scenes.mkdir()
    # With the simulated cell: the World service is served too.
    with EmbeddedExecutive(config(tmp, pki, sim=True, scenes_dir=scenes)) as running:
        yield running.address, pki, tmp / "executive.db"


@pytest.mark.parametrize("role", [Role.VIEWER, Role.OPERATOR, Role.ADMIN], ids=lambda r: r.label)
@pytest.mark.parametrize("path", sorted(REQUIRED_ROLE))
def test_every_rpc_for_every_role(
    cell_over_tls: tuple[str, Pki, Path], path: str, role: Role
) -> None:
    address, pki, _ = cell_over_tls
    principal = PRINCIPAL_OF_ROLE[role]
    needed = REQUIRED_ROLE[path]
    with open_channel(address, pki.client()) as channel:
        try:
            code = _call(channel, path, TOKEN_OF[principal])
        except grpc.RpcError as err:  # pragma: no cover - the message says what happened
            raise AssertionError(err) from None
    if role >= needed:
        assert code != grpc.StatusCode.PERMISSION_DENIED, f"{principal} may call {path}"
        assert code != grpc.StatusCode.UNIMPLEMENTED, path
    else:
        assert code == grpc.StatusCode.PERMISSION_DENIED, f"{principal} may not call {path}"


def test_a_refusal_names_the_role_needed_and_the_principal(server: EmbeddedExecutive, pki: Pki):  # type: ignore[no-untyped-def]
    with client_as(server, pki, "vera") as vera, pytest.raises(grpc.RpcError) as err:
        vera.create(tree(f'tree_id: "t" root {NOOP}'))
    assert err.value.code() == grpc.StatusCode.PERMISSION_DENIED
    assert err.value.details() == "CreateOperation needs the operator role; vera has viewer"


def test_refused_and_accepted_commands_are_logged_with_their_principal(
    server: EmbeddedExecutive, pki: Pki, tmp_path: Path
) -> None:
    with client_as(server, pki, "olga") as olga, client_as(server, pki, "vera") as vera:
        op = olga.create(tree(f'tree_id: "t" root {NOOP}'))
        with pytest.raises(grpc.RpcError):
            vera.start(op.name)
        olga.start(op.name)
        olga.wait_stopped(op.name)
        with pytest.raises(grpc.RpcError) as err:
            olga.delete(op.name)
        assert err.value.code() == grpc.StatusCode.PERMISSION_DENIED
    refused = [r for r in records(tmp_path / "executive.db") if not r.accepted]
    assert [(r.command, r.actor.principal, r.code) for r in refused] == [
        ("StartOperation", "vera", grpc.StatusCode.PERMISSION_DENIED.value[0]),
        ("DeleteOperation", "olga", grpc.StatusCode.PERMISSION_DENIED.value[0]),
    ]
    assert refused[0].reason == "StartOperation needs the operator role; vera has viewer"
    assert refused[0].request.Is(executive_service_pb2.StartOperationRequest.DESCRIPTOR)
    accepted = records(tmp_path / "executive.db", f"operation-{op.name}")
    assert [(r.command, r.actor.principal) for r in accepted] == [
        ("CreateOperation", "olga"),
        ("StartOperation", "olga"),
    ]
    assert "authorization" not in accepted[0].actor.metadata  # the token is never logged

    # The command line shows the principal as the actor, over TLS with a token.
    cli = [sys.executable, "-m", "executive.cli", "--tls-ca", str(pki.ca.pem)]
    env = {**os.environ, "COLUMNS": "250", "EXECUTIVE_TOKEN": TOKEN_OF["vera"]}
    shown = subprocess.run(
        [*cli, "log", "show", op.name, "--server", server.address],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )
    assert shown.returncode == 0, shown.stderr
    (start_line,) = [x for x in shown.stdout.splitlines() if "StartOperation" in x]
    assert "olga" in start_line and "127.0.0.1" not in start_line
    runs = subprocess.run(
        [*cli, "--token", TOKEN_OF["adam"], "runs", "--server", server.address],
        capture_output=True,
        text=True,
        env={**env, "EXECUTIVE_TOKEN": ""},
        timeout=60,
    )
    assert runs.returncode == 0, runs.stderr
    (row,) = [x for x in runs.stdout.splitlines() if op.name in x]
    assert "olga" in row


# -- authentication -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("token", "said"),
    [
        (None, "no credentials"),
        ("not-a-token-anyone-has", "unknown bearer token"),
        (TOKEN_OF["eddie"], "the token of eddie expired at 2020-01-01"),
    ],
    ids=["none", "unknown", "expired"],
)
def test_no_unknown_or_expired_token_is_unauthenticated(
    server: EmbeddedExecutive, pki: Pki, tmp_path: Path, token: str | None, said: str
) -> None:
    with ExecutiveClient(server.address, pki.client(token)) as anyone:
        with pytest.raises(grpc.RpcError) as err:
            anyone.list()
        assert err.value.code() == grpc.StatusCode.UNAUTHENTICATED
        assert said in err.value.details()
        with pytest.raises(grpc.RpcError) as err:
            anyone.create(tree(f'tree_id: "t" root {NOOP}'))
        assert err.value.code() == grpc.StatusCode.UNAUTHENTICATED
        health = health_pb2_grpc.HealthStub(anyone.channel)  # health stays open
        answer = health.Check(health_pb2.HealthCheckRequest())
        assert answer.status == health_pb2.HealthCheckResponse.SERVING
    assert records(tmp_path / "executive.db") == []  # anyone may send these: not logged


def test_mutual_tls_maps_the_certificate_subject_to_a_principal(tmp_path: Path, pki: Pki) -> None:
    with EmbeddedExecutive(config(tmp_path, pki, mtls=True)) as running:
        with ExecutiveClient(running.address, pki.client(cert=pki.cell)) as cell:
            op = cell.create(tree(f'tree_id: "t" root {NOOP}'))
            with pytest.raises(grpc.RpcError) as err:
                cell.delete(op.name)
            assert (
                err.value.details() == "DeleteOperation needs the admin role; cell-3 has operator"
            )
        # A token, when given, names the principal (over the same mTLS connection).
        with ExecutiveClient(running.address, pki.client(TOKEN_OF["adam"], pki.cell)) as adam:
            adam.delete(op.name)
        # A certificate the CA signed but the token file omits: authenticated, with no role.
        with ExecutiveClient(running.address, pki.client(cert=pki.stranger)) as stranger:
            with pytest.raises(grpc.RpcError) as err:
                stranger.list()
            assert err.value.code() == grpc.StatusCode.PERMISSION_DENIED
            assert (
                err.value.details() == "ListOperations needs the viewer role; stranger has no role"
            )
        # Without a client certificate, or with one of another CA, there is no connection.
        forged = ClientSecurity(pki.ca.pem, pki.rogue.cert, pki.rogue.key)
        for security in (pki.client(TOKEN_OF["adam"]), forged):
            with ExecutiveClient(running.address, security) as refused:
                with pytest.raises(grpc.RpcError) as err:
                    refused.stub.ListOperations(operations_pb2.ListOperationsRequest(), timeout=5)
                assert err.value.code() == grpc.StatusCode.UNAVAILABLE
    created = records(tmp_path / "executive.db", f"operation-{op.name}")
    assert [(r.command, r.actor.principal) for r in created] == [
        ("CreateOperation", "cell-3"),
        ("DeleteOperation", "adam"),
    ]


def test_a_plaintext_client_cannot_talk_to_a_tls_server(server: EmbeddedExecutive) -> None:
    with ExecutiveClient(server.address, ClientSecurity(token=TOKEN_OF["adam"])) as plain:
        with pytest.raises(grpc.RpcError) as err:
            plain.stub.ListOperations(operations_pb2.ListOperationsRequest(), timeout=5)
        assert err.value.code() == grpc.StatusCode.UNAVAILABLE


def test_the_token_file_is_reloaded_on_sighup(tmp_path: Path, pki: Pki) -> None:
    tokens = write_token_file(tmp_path / "tokens.json")
    serving = subprocess.Popen(
        [
            sys.executable, "-m", "executive.cli", "serve", "--no-sim",
            "--db", str(tmp_path / "executive.db"), "--listen", "127.0.0.1:0",
            "--tls-cert", str(pki.server.cert), "--tls-key", str(pki.server.key),
            "--token-file", str(tokens),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    try:
        assert serving.stdout is not None
        line = serving.stdout.readline()
        address = line.split("serving on ", 1)[1].split()[0]
        with ExecutiveClient(address, pki.client("a-new-token")) as newcomer:
            with pytest.raises(grpc.RpcError) as err:
                newcomer.list()
            assert err.value.code() == grpc.StatusCode.UNAUTHENTICATED
            data = json.loads(tokens.read_text())
            data["tokens"][token_hash("a-new-token")] = {"principal": "nina", "role": "viewer"}
            tokens.write_text(json.dumps(data))
            serving.send_signal(signal.SIGHUP)
            deadline = time.monotonic() + 20
            while True:
                try:
                    assert newcomer.list() == []
                    break
                except grpc.RpcError as exc:
                    if time.monotonic() > deadline:
                        raise AssertionError("the token file was not reloaded") from exc
                    time.sleep(0.05)
    finally:
        serving.terminate()
        serving.wait(30)
        if serving.stdout is not None:
            serving.stdout.close()


def test_a_token_file_others_can_read_is_refused(tmp_path: Path, pki: Pki) -> None:
    cfg = config(tmp_path, pki)
    assert cfg.security.token_file is not None
    cfg.security.token_file.chmod(0o640)
    with pytest.raises(TokenFileError, match="chmod 600"):
        asyncio.run(start_executive(cfg))


def test_token_add_creates_an_owner_only_file_whose_token_works(tmp_path: Path, pki: Pki):  # type: ignore[no-untyped-def]
    path = tmp_path / "new-tokens.json"
    made = subprocess.run(
        [sys.executable, "-m", "executive.cli", "token", "add", "--token-file", str(path),
         "--principal", "olive", "--role", "operator"],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert made.returncode == 0, made.stderr
    token = made.stdout.strip()
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert token not in path.read_text()  # only its hash is kept
    security = ServerSecurity(pki.server.cert, pki.server.key, token_file=path)
    cfg = ServeConfig(db=tmp_path / "e.db", listen="127.0.0.1:0", sim=False, security=security)
    with (
        EmbeddedExecutive(cfg) as running,
        ExecutiveClient(running.address, pki.client(token)) as olive,
    ):
        olive.create(tree(f'tree_id: "t" root {NOOP}'))
    assert stat.S_IMODE((tmp_path / "e.db").stat().st_mode) == 0o600  # the log too


# -- where plaintext is allowed -----------------------------------------------------------------


def test_a_non_loopback_plaintext_listen_is_refused_before_anything_opens(tmp_path: Path):  # type: ignore[no-untyped-def]
    db = tmp_path / "executive.db"
    plain = ServeConfig(db=db, listen="0.0.0.0:0", sim=False)
    with pytest.raises(InsecureListenError, match="--tls-cert and --tls-key"):
        asyncio.run(start_executive(plain))
    assert not db.exists()
    refused = subprocess.run(
        [sys.executable, "-m", "executive.cli", "serve", "--no-sim", "--db", str(db),
         "--listen", "0.0.0.0:0"],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert refused.returncode == 1
    assert "refusing to serve plaintext on 0.0.0.0:0" in refused.stderr
    assert "--insecure" in refused.stderr and "Traceback" not in refused.stderr


def test_tls_without_authentication_beyond_loopback_is_refused(tmp_path: Path, pki: Pki):  # type: ignore[no-untyped-def]
    security = ServerSecurity(pki.server.cert, pki.server.key)
    cfg = ServeConfig(db=tmp_path / "e.db", listen="0.0.0.0:0", sim=False, security=security)
    with pytest.raises(InsecureListenError, match="everyone would be admin"):
        asyncio.run(start_executive(cfg))


def test_loopback_without_credentials_is_the_anonymous_admin(tmp_path: Path) -> None:
    cfg = ServeConfig(db=tmp_path / "e.db", listen="127.0.0.1:0", sim=False, test_skills=True)
    with EmbeddedExecutive(cfg) as running, ExecutiveClient(running.address) as anyone:
        op = anyone.create(tree(f'tree_id: "t" root {NOOP}'))
        anyone.delete(op.name)
    created = records(tmp_path / "e.db", f"operation-{op.name}")
    assert [r.actor.principal for r in created] == ["anonymous", "anonymous"]


# -- limits -------------------------------------------------------------------------------------


def test_a_tree_too_deep_is_refused_and_logged(tmp_path: Path, pki: Pki) -> None:
    cfg = config(tmp_path, pki, limits=Limits(max_tree_depth=3))
    deep = NOOP
    for _ in range(3):
        deep = f"{{ sequence {{ children {deep} }} }}"
    with EmbeddedExecutive(cfg) as running, client_as(running, pki, "olga") as olga:
        with pytest.raises(grpc.RpcError) as err:
            olga.create(tree(f'tree_id: "t" root {deep}'))
        assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
        assert err.value.details() == (
            "behavior_tree: nested 4 nodes deep, beyond the limit of 3 (max_tree_depth)"
        )
        olga.create(tree(f'tree_id: "t" root {{ sequence {{ children {NOOP} }} }}'))
    (refused,) = records(tmp_path / "executive.db")
    assert (refused.command, refused.actor.principal) == ("CreateOperation", "olga")
    assert "max_tree_depth" in refused.reason


def test_a_blackboard_value_too_big_is_refused(tmp_path: Path, pki: Pki) -> None:
    cfg = config(tmp_path, pki, limits=Limits(max_blackboard_value_bytes=64))
    with EmbeddedExecutive(cfg) as running, client_as(running, pki, "adam") as adam:
        op = adam.create(tree(f'tree_id: "t" root {NOOP}'))
        blackboard = blackboard_service_pb2_grpc.ExecutiveBlackboardStub(adam.channel)
        value = any_pb2.Any()
        value.Pack(wrappers_pb2.StringValue(value="x" * 100))
        request = blackboard_service_pb2.UpdateBlackboardValueRequest(
            value=blackboard_service_pb2.BlackboardValue(
                key="k", scope="PROCESS_TREE", value=value, operation_name=op.name
            )
        )
        with pytest.raises(grpc.RpcError) as err:
            blackboard.UpdateBlackboardValue(request)
        assert err.value.code() == grpc.StatusCode.INVALID_ARGUMENT
        assert err.value.details() == (
            f"value: {value.ByteSize()} bytes exceed the limit of 64 (max_blackboard_value_bytes)"
        )


def test_streams_per_principal_are_limited(tmp_path: Path, pki: Pki) -> None:
    cfg = config(tmp_path, pki, limits=Limits(max_streams_per_principal=1))
    with EmbeddedExecutive(cfg) as running, client_as(running, pki, "vera") as vera:
        with client_as(running, pki, "olga") as olga:
            olga.create(tree(f'tree_id: "t" root {NOOP}'))  # an event to follow
        audit = audit_pb2_grpc.AuditStub(vera.channel)
        follow = audit.StreamEvents(audit_pb2.StreamEventsRequest(follow=True))
        next(follow)  # the stream is open
        with pytest.raises(grpc.RpcError) as err:
            next(audit.StreamEvents(audit_pb2.StreamEventsRequest(follow=True)))
        assert err.value.code() == grpc.StatusCode.RESOURCE_EXHAUSTED
        assert "vera has 1 streams open" in err.value.details()
        assert "max_streams_per_principal" in err.value.details()
        with pytest.raises(grpc.RpcError) as err:
            vera.stub.WaitOperation(operations_pb2.WaitOperationRequest(name="x"))
        assert err.value.code() == grpc.StatusCode.RESOURCE_EXHAUSTED
        vera.list()  # other calls go on
        follow.cancel()
        deadline = time.monotonic() + 10
        while True:  # the slot is free once the server has seen the stream end
            try:
                next(audit.StreamEvents(audit_pb2.StreamEventsRequest()))
                break
            except grpc.RpcError as exc:
                assert exc.code() == grpc.StatusCode.RESOURCE_EXHAUSTED
                assert time.monotonic() < deadline, "the stream's slot was not freed"
                time.sleep(0.05)


def test_the_request_rate_per_principal_is_limited(tmp_path: Path, pki: Pki) -> None:
    cfg = config(tmp_path, pki, limits=Limits(requests_per_second=0.01, request_burst=3))
    with (
        EmbeddedExecutive(cfg) as running,
        client_as(running, pki, "vera") as vera,
        client_as(running, pki, "olga") as olga,
    ):
        for _ in range(3):
            vera.list()
        with pytest.raises(grpc.RpcError) as err:
            vera.list()
        assert err.value.code() == grpc.StatusCode.RESOURCE_EXHAUSTED
        assert err.value.details() == (
            "ListOperations: vera exceeds the request rate limit (0.01/s, bursts of 3)"
        )
        assert olga.list() == []  # a bucket per principal


def test_expiry_needs_a_time_zone(tmp_path: Path, pki: Pki) -> None:
    path = tmp_path / "t.json"
    fd = os.open(path, os.O_WRONLY | os.O_CREAT, 0o600)
    entry = {"principal": "x", "role": "viewer", "expires": "2030-01-01T00:00:00"}
    with os.fdopen(fd, "w") as out:
        json.dump({"tokens": {token_hash("t"): entry}}, out)
    security = ServerSecurity(pki.server.cert, pki.server.key, token_file=path)
    with pytest.raises(TokenFileError, match="time zone"):
        security.authenticator()


def test_a_message_beyond_the_size_limit_is_refused(server: EmbeddedExecutive, pki: Pki) -> None:
    from executive.service.server import MAX_MESSAGE_BYTES

    huge = tree(f'tree_id: "t" root {NOOP}')
    huge.name = "x" * (MAX_MESSAGE_BYTES + 1)
    with client_as(server, pki, "olga") as olga:
        with pytest.raises(grpc.RpcError) as err:
            olga.create(huge)
        assert err.value.code() == grpc.StatusCode.RESOURCE_EXHAUSTED
        assert str(MAX_MESSAGE_BYTES) in err.value.details()
        assert olga.list() == []
