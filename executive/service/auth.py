"""Who is calling: bearer tokens and client certificates, mapped to principals and roles.

The token file (JSON, owner-only) holds no token, only its SHA-256, so a leaked file lets no one
call the server:

    {"tokens": {"<sha256 hex of the token>":
                    {"principal": "alice", "role": "operator", "expires": "2027-01-01T00:00:00Z"}},
     "certificates": {"<client certificate subject CN>": {"principal": "cell-3", "role": "viewer"}}}

`expires` is optional. The file is read at start and again on SIGHUP (`Authenticator.reload`).
"""

from __future__ import annotations

import datetime as dt
import hashlib
import json
import logging
import os
import secrets
import stat
from dataclasses import dataclass
from pathlib import Path

from executive.service.roles import Role

log = logging.getLogger("executive.auth")

ANONYMOUS = "anonymous"


@dataclass(frozen=True)
class Principal:
    name: str
    role: Role


@dataclass(frozen=True)
class _Grant:
    principal: str
    role: Role
    expires: dt.datetime | None = None


class TokenFileError(ValueError):
    """A token file that cannot be used (unreadable, malformed, or readable by others)."""


def token_hash(token: str) -> str:
    return hashlib.sha256(token.encode()).hexdigest()


def check_owner_only(path: Path) -> None:
    mode = path.stat().st_mode
    if mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise TokenFileError(
            f"{path} is readable or writable by others (mode {stat.S_IMODE(mode):o}); "
            f"make it owner-only: chmod 600 {path}"
        )


def _grant(where: str, entry: object) -> _Grant:
    if not isinstance(entry, dict) or not isinstance(entry.get("principal"), str):
        raise TokenFileError(f"{where}: give an object with a 'principal' and a 'role'")
    try:
        role = Role.named(str(entry.get("role", "")))
    except ValueError as exc:
        raise TokenFileError(f"{where}: {exc}") from None
    expires = None
    if "expires" in entry:
        try:
            expires = dt.datetime.fromisoformat(str(entry["expires"]))
        except ValueError:
            raise TokenFileError(f"{where}: expires is not an ISO 8601 time") from None
        if expires.tzinfo is None:
            raise TokenFileError(f"{where}: expires needs a time zone (e.g. Z)")
    return _Grant(entry["principal"], role, expires)


def _read(path: Path) -> tuple[dict[str, _Grant], dict[str, _Grant]]:
    check_owner_only(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise TokenFileError(f"cannot read the token file {path}: {exc}") from None
    if not isinstance(data, dict):
        raise TokenFileError(f"{path}: expected an object with 'tokens' and 'certificates'")
    tokens = {
        digest.lower(): _grant(f"{path}: tokens[{digest[:8]}…]", entry)
        for digest, entry in dict(data.get("tokens", {})).items()
    }
    certificates = {
        cn: _grant(f"{path}: certificates[{cn!r}]", entry)
        for cn, entry in dict(data.get("certificates", {})).items()
    }
    return tokens, certificates


class Unauthenticated(Exception):
    """The caller is not who it needs to be (no, unknown or expired credentials)."""


class Authenticator:
    """Principals from credentials: a bearer token (in the token file) or a verified client
    certificate's subject CN. Without a token file and without mTLS everyone is an anonymous
    admin (the server allows that on loopback only)."""

    def __init__(self, token_file: Path | None = None, *, client_certificates: bool = False):
        self.token_file = token_file
        self.client_certificates = client_certificates
        self._tokens: dict[str, _Grant] = {}
        self._certificates: dict[str, _Grant] = {}
        if token_file is not None:
            self._tokens, self._certificates = _read(token_file)

    @property
    def open(self) -> bool:
        """True when nothing is checked (every caller is the anonymous admin)."""
        return self.token_file is None and not self.client_certificates

    def reload(self) -> None:
        """Read the token file again (SIGHUP); a file that does not read keeps the old one."""
        if self.token_file is None:
            return
        try:
            self._tokens, self._certificates = _read(self.token_file)
        except (TokenFileError, OSError) as exc:
            log.error("token file not reloaded, keeping the previous one: %s", exc)
            return
        log.info("token file %s reloaded", self.token_file)

    def principal(
        self, authorization: str | None, common_name: str | None, now: dt.datetime | None = None
    ) -> Principal:
        if self.open:
            return Principal(ANONYMOUS, Role.ADMIN)
        now = now or dt.datetime.now(dt.UTC)
        if authorization is not None:
            scheme, _, token = authorization.partition(" ")
            if scheme.lower() != "bearer" or not token:
                raise Unauthenticated("authorization metadata must be 'Bearer <token>'")
            grant = self._tokens.get(token_hash(token.strip()))
            if grant is None:
                raise Unauthenticated("unknown bearer token")
            if grant.expires is not None and grant.expires <= now:
                raise Unauthenticated(f"the token of {grant.principal} expired at {grant.expires}")
            return Principal(grant.principal, grant.role)
        if common_name is not None and self.client_certificates:
            grant = self._certificates.get(common_name)
            if grant is None:  # a certificate the CA vouches for, given no role here
                return Principal(common_name, Role.ADMIN if self.token_file is None else Role.NONE)
            return Principal(grant.principal, grant.role)
        raise Unauthenticated(
            "no credentials: send 'authorization: Bearer <token>' metadata "
            "(executive --token or EXECUTIVE_TOKEN)"
            + (" or a client certificate" if self.client_certificates else "")
        )


def add_token(path: Path, principal: str, role: Role, expires: dt.datetime | None = None) -> str:
    """Add a new random token for `principal` to the token file (created owner-only); returns
    the token, which is stored nowhere else."""
    data: dict[str, dict[str, object]] = {"tokens": {}, "certificates": {}}
    if path.exists():
        check_owner_only(path)
        data.update(json.loads(path.read_text()))
    token = secrets.token_urlsafe(32)
    entry: dict[str, object] = {"principal": principal, "role": role.label}
    if expires is not None:
        entry["expires"] = expires.isoformat()
    data.setdefault("tokens", {})[token_hash(token)] = entry
    write_owner_only(path, json.dumps(data, indent=2) + "\n")
    return token


def write_owner_only(path: Path, text: str) -> None:
    """Write `path` so that it is never, not even for a moment, readable by others."""
    tmp = path.with_name(path.name + ".tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w") as out:
        out.write(text)
    os.chmod(tmp, 0o600)
    os.replace(tmp, path)
