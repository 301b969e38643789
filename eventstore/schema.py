"""Backend-neutral table definitions of the event log, and the encoding of its columns.

The tables here describe the schema at the head migration; the schema itself is created
and upgraded only by the Alembic migrations in the top-level ``migrations`` package (a
test checks that the two agree).

``recorded_at`` is stored as integer microseconds since the Unix epoch (UTC): exact,
cheap to write in bulk, and portable between SQLite and PostgreSQL (``BIGINT``).
"""

from __future__ import annotations

from datetime import UTC, datetime, timedelta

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

__all__ = ["events", "from_micros", "metadata", "to_micros"]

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

_EPOCH = datetime(1970, 1, 1, tzinfo=UTC)


def to_micros(moment: datetime) -> int:
    """Encode a timezone-aware datetime as integer microseconds since the epoch.

    Args:
        moment: A timezone-aware datetime.

    Returns:
        Microseconds since 1970-01-01T00:00:00Z.
    """
    # Integer arithmetic on the timedelta keeps the value exact (no float rounding).
    delta = moment - _EPOCH
    return (delta.days * 86_400 + delta.seconds) * 1_000_000 + delta.microseconds


def from_micros(micros: int) -> datetime:
    """Decode integer microseconds since the epoch into a UTC datetime.

    Args:
        micros: Microseconds since 1970-01-01T00:00:00Z.

    Returns:
        The moment as a timezone-aware datetime in UTC.
    """
    return _EPOCH + timedelta(microseconds=micros)
