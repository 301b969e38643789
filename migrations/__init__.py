"""The event store's schema history (Alembic revisions in ``versions/``) and its runner.

:func:`open_sqlite` is :func:`eventstore.open_sqlite` with this code's migrations: the way the
executive, its tools and tests open a log file. The arrow runs one way: ``migrations`` imports
``eventstore``, never the reverse.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from .runner import HEAD, upgrade_to_head

if TYPE_CHECKING:
    from eventstore import SQLiteRecorder

__all__ = ["HEAD", "open_sqlite", "upgrade_to_head"]


async def open_sqlite(path: str | Path, **options: Any) -> SQLiteRecorder:
    """Open (creating if needed) the event store in a SQLite file, upgrading its schema to
    :data:`HEAD` first; ``options`` are those of :func:`eventstore.open_sqlite`."""
    import eventstore

    return await eventstore.open_sqlite(path, migrate=upgrade_to_head, **options)
