"""The one place a client channel to an executive is made: plaintext, TLS or mutual TLS, with
an optional bearer token (`executive --tls-ca --tls-cert --tls-key --token`, EXECUTIVE_TOKEN).

The CLI sets the process-wide `ClientSecurity` from its global options once (`use`); every
command's channel then follows it.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import grpc

TOKEN_ENV = "EXECUTIVE_TOKEN"


@dataclass(frozen=True)
class ClientSecurity:
    tls_ca: Path | None = None  # PEM CA that signed the server's certificate (TLS)
    tls_cert: Path | None = None  # PEM client certificate (mTLS) ...
    tls_key: Path | None = None  # ... and its key
    token: str | None = None  # bearer token sent as `authorization` metadata

    @property
    def tls(self) -> bool:
        return self.tls_ca is not None or self.tls_cert is not None


_default = ClientSecurity()


def use(security: ClientSecurity) -> None:
    """Make `security` the default of every channel this process opens."""
    global _default
    _default = security


def default_security() -> ClientSecurity:
    token = _default.token or os.environ.get(TOKEN_ENV) or None
    return ClientSecurity(_default.tls_ca, _default.tls_cert, _default.tls_key, token)


def open_channel(address: str, security: ClientSecurity | None = None) -> grpc.Channel:
    security = security or default_security()
    if security.tls:
        if (security.tls_cert is None) != (security.tls_key is None):
            raise ValueError("give both --tls-cert and --tls-key (a client certificate)")
        credentials = grpc.ssl_channel_credentials(
            root_certificates=_read(security.tls_ca),
            private_key=_read(security.tls_key),
            certificate_chain=_read(security.tls_cert),
        )
        channel = grpc.secure_channel(address, credentials)
    else:
        channel = grpc.insecure_channel(address)
    if security.token:
        channel = grpc.intercept_channel(channel, _BearerToken(security.token))
    return channel


def _read(path: Path | None) -> bytes | None:
    return path.read_bytes() if path is not None else None


class _ClientCallDetails(grpc.ClientCallDetails):
    def __init__(self, details: grpc.ClientCallDetails, metadata: list[tuple[str, str]]) -> None:
        self.method = details.method
        self.timeout = details.timeout
        self.metadata = metadata
        self.credentials = details.credentials
        self.wait_for_ready = getattr(details, "wait_for_ready", None)
        self.compression = getattr(details, "compression", None)


class _BearerToken(
    grpc.UnaryUnaryClientInterceptor,
    grpc.UnaryStreamClientInterceptor,
    grpc.StreamUnaryClientInterceptor,
    grpc.StreamStreamClientInterceptor,
):
    """Adds `authorization: Bearer <token>` to every call (also over plaintext on loopback,
    where gRPC's call credentials would not be sent)."""

    def __init__(self, token: str) -> None:
        self._header = ("authorization", f"Bearer {token}")

    def _with_token(self, details: grpc.ClientCallDetails) -> grpc.ClientCallDetails:
        return _ClientCallDetails(details, [*(details.metadata or ()), self._header])

    def _call(self, continuation: Callable[..., Any], details: Any, request: Any) -> Any:
        return continuation(self._with_token(details), request)

    intercept_unary_unary = _call
    intercept_unary_stream = _call
    intercept_stream_unary = _call
    intercept_stream_stream = _call
