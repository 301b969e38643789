"""``recorded_at`` as the log keeps it: integer microseconds since the Unix epoch (UTC).

Exact, cheap to write in bulk, what the hash chain covers, and portable between SQLite
and PostgreSQL (``BIGINT``). A :class:`~eventstore.StoredEvent` carries this integer and
makes a datetime of it only when asked.
"""

from __future__ import annotations

from datetime import UTC, datetime, timedelta
from typing import Final

__all__ = ["EPOCH", "from_micros"]

EPOCH: Final = datetime(1970, 1, 1, tzinfo=UTC)


def from_micros(micros: int) -> datetime:
    """Decode integer microseconds since the epoch into a UTC datetime."""
    return EPOCH + timedelta(microseconds=micros)
