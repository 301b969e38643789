"""The event store's schema history (Alembic revisions in ``versions/``) and its runner.

:func:`open_sqlite`, :func:`open_postgres` and :func:`open_store` are their
:mod:`eventstore` namesakes with this code's migrations: the way the executive, its tools
and tests open a log (a SQLite file, a PostgreSQL database, or either from a path or URL).
The arrow runs one way: ``migrations`` imports ``eventstore``, never the reverse.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from .runner import HEAD, upgrade_to_head

if TYPE_CHECKING:
    from eventstore import PostgresRecorder, SQLiteRecorder, SQLRecorder

__all__ = ["HEAD", "open_postgres", "open_sqlite", "open_store", "upgrade_to_head"]


async def open_sqlite(path: str | Path, **options: Any) -> SQLiteRecorder:
    """Open (creating if needed) the event store in a SQLite file, upgrading its schema to
    :data:`HEAD` first; ``options`` are those of :func:`eventstore.open_sqlite`."""
    import eventstore

    return await eventstore.open_sqlite(path, migrate=upgrade_to_head, **options)


async def open_postgres(url: str, **options: Any) -> PostgresRecorder:
    """Open the event store in a PostgreSQL database, upgrading its schema to :data:`HEAD`
    first; ``options`` are those of :func:`eventstore.open_postgres`."""
    import eventstore

    return await eventstore.open_postgres(url, migrate=upgrade_to_head, **options)


async def open_store(location: str | Path, **options: Any) -> SQLRecorder:
    """Open the log at ``location`` (a SQLite file's path or a PostgreSQL URL), upgrading its
    schema to :data:`HEAD` first; ``options`` are those of :func:`eventstore.open_store`."""
    import eventstore

    return await eventstore.open_store(location, migrate=upgrade_to_head, **options)
