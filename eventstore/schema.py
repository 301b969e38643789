"""Backend-neutral table definitions of the event log.

The tables here describe the schema at the head migration; the schema itself is created
and upgraded only by the Alembic migrations in the top-level ``migrations`` package (a
test checks that the two agree).

``recorded_at`` is stored as integer microseconds since the Unix epoch (UTC); see
:mod:`eventstore.timestamps`.
"""

from __future__ import annotations

from sqlalchemy import (
    BigInteger,
    Column,
    Integer,
    LargeBinary,
    MetaData,
    String,
    Table,
    UniqueConstraint,
)

__all__ = ["events", "leases", "metadata"]

# Deterministic constraint names so migrations can refer to them on every backend.
metadata = MetaData(
    naming_convention={
        "ix": "ix_%(table_name)s_%(column_0_N_name)s",
        "uq": "uq_%(table_name)s_%(column_0_N_name)s",
        "pk": "pk_%(table_name)s",
    }
)

events = Table(
    "events",
    metadata,
    # Assigned by the store's single writer in commit order; never autoincremented, so
    # that the writer knows every seq before the insert and needs no RETURNING.
    Column("seq", BigInteger().with_variant(Integer(), "sqlite"), primary_key=True),
    Column("stream", String, nullable=False),
    Column("version", Integer, nullable=False),
    Column("type", String, nullable=False),
    Column("data", LargeBinary, nullable=False),
    Column("recorded_at", BigInteger, nullable=False),
    # SHA-256 linking the event to the previous one of the log and of its stream (see
    # eventstore.chain), computed by the writer as it commits.
    Column("hash", LargeBinary, nullable=False),
    # The unique index on (stream, version) is also the index on stream: its leading
    # column serves every per-stream lookup, so a separate index on stream alone would
    # only cost one more B-tree write per event.
    UniqueConstraint("stream", "version"),
)

leases = Table(
    "leases",
    metadata,
    # What the lease is for (e.g. "executive": the right to append to this log).
    Column("name", String, primary_key=True),
    Column("owner", String, nullable=False),
    # The fencing token: raised by every takeover, checked inside every fenced append's
    # transaction (eventstore.postgres_lease).
    Column("epoch", BigInteger, nullable=False),
    # Microseconds since the epoch, on the database server's clock.
    Column("expires_at", BigInteger, nullable=False),
)
