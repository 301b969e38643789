"""How the server is reached: TLS or mutual TLS, and plaintext only where no one else can listen.

A server on a non-loopback address must use TLS and authenticate its callers (a token file or
client certificates), unless `insecure` says otherwise; it is refused before anything binds.
"""

from __future__ import annotations

import ipaddress
from dataclasses import dataclass
from pathlib import Path

import grpc

from executive.service.auth import Authenticator


@dataclass(frozen=True)
class ServerSecurity:
    tls_cert: Path | None = None  # PEM certificate chain of the server
    tls_key: Path | None = None  # PEM private key
    client_ca: Path | None = None  # PEM CA: require and verify client certificates (mTLS)
    token_file: Path | None = None  # bearer tokens and certificate subjects → principals, roles
    insecure: bool = False  # allow plaintext / no authentication beyond loopback

    def authenticator(self) -> Authenticator:
        return Authenticator(self.token_file, client_certificates=self.client_ca is not None)


class InsecureListenError(ValueError):
    """A listen address that would expose the robot to anyone on the network."""


def is_loopback(address: str) -> bool:
    host = address.rsplit(":", 1)[0].strip("[]")
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def check_listen(address: str, security: ServerSecurity, authenticator: Authenticator) -> None:
    """Refuse a non-loopback address without TLS or without authentication (unless insecure)."""
    if security.insecure or is_loopback(address):
        return
    if security.tls_cert is None:
        raise InsecureListenError(
            f"refusing to serve plaintext on {address}, which is not a loopback address: give "
            "--tls-cert and --tls-key (and --client-ca or --token-file to authenticate callers), "
            "listen on 127.0.0.1, or pass --insecure to serve plaintext anyway"
        )
    if authenticator.open:
        raise InsecureListenError(
            f"refusing to serve {address} without authentication (everyone would be admin): "
            "give --token-file or --client-ca, or pass --insecure"
        )


def server_credentials(security: ServerSecurity) -> grpc.ServerCredentials | None:
    """TLS credentials (None: plaintext); with a client CA, client certificates are required."""
    if security.tls_cert is None and security.tls_key is None:
        if security.client_ca is not None:
            raise ValueError("--client-ca needs --tls-cert and --tls-key")
        return None
    if security.tls_cert is None or security.tls_key is None:
        raise ValueError("give both --tls-cert and --tls-key")
    pair = (security.tls_key.read_bytes(), security.tls_cert.read_bytes())
    if security.client_ca is None:
        return grpc.ssl_server_credentials([pair])
    return grpc.ssl_server_credentials(
        [pair], root_certificates=security.client_ca.read_bytes(), require_client_auth=True
    )
