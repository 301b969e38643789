"""Opening the log where a location points: a SQLite file or a PostgreSQL database.

What users pass as ``--db`` is either a path (a SQLite file, the embedded default) or a
``postgresql+asyncpg://USER@HOST:PORT/DATABASE`` URL; :func:`open_store` opens either.
"""

from __future__ import annotations

from pathlib import Path

from .postgres import is_postgres_url, open_postgres
from .sql import Migrate, SQLRecorder
from .sqlite import open_sqlite

__all__ = ["describe_location", "is_database_url", "open_store"]


def is_database_url(location: str | Path) -> bool:
    """Whether ``location`` names a database server's database rather than a file."""
    return is_postgres_url(location)


def describe_location(location: str | Path) -> str:
    """``location`` for messages: a URL without its password, a path as it is."""
    if is_database_url(location):
        from sqlalchemy import make_url

        return make_url(str(location)).render_as_string(hide_password=True)
    return str(location)


async def open_store(
    location: str | Path, *, migrate: Migrate, head_file: str | Path | None = None
) -> SQLRecorder:
    """Open (creating or upgrading its schema if needed) the log at ``location``.

    Args:
        location: A SQLite file's path, or a PostgreSQL URL (see
            :func:`eventstore.postgres.open_postgres`).
        migrate: Upgrades the schema to the caller's head (``migrations.upgrade_to_head``).
        head_file: Keep the log's head in this file (see :func:`eventstore.open_sqlite`).

    Raises:
        ValueError: A URL that names no database.
        EventStoreError: The log cannot be opened (see the backends' ``open_*``).
    """
    if is_database_url(location):
        return await open_postgres(str(location), migrate=migrate, head_file=head_file)
    return await open_sqlite(location, migrate=migrate, head_file=head_file)
