"""The PostgreSQL backend itself: its schema is the migrations', upgraders wait for each
other, URLs are checked."""

from __future__ import annotations

import asyncio
from collections.abc import Iterator

import pytest
from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext
from sqlalchemy.ext.asyncio import create_async_engine

from eventstore.postgres import is_postgres_url, postgres_url
from eventstore.schema import metadata
from migrations import open_postgres
from migrations.runner import head_revision
from tests import pg


@pytest.fixture
def url() -> Iterator[str]:
    with pg.temporary_database() as database:
        yield database


async def test_stores_opening_at_once_migrate_once_to_the_tables_of_schema(url: str) -> None:
    stores = await asyncio.gather(*(open_postgres(url) for _ in range(4)))
    for store in stores:
        await store.close()
    rows = await pg.fetch(url, "SELECT version_num FROM alembic_version")
    assert rows == [(head_revision(),)]
    engine = create_async_engine(url)
    try:
        async with engine.connect() as connection:
            differences = await connection.run_sync(
                lambda sync: compare_metadata(MigrationContext.configure(sync), metadata)
            )
        assert differences == []
    finally:
        await engine.dispose()


def test_urls() -> None:
    assert is_postgres_url("postgresql+asyncpg://u@h/db") and is_postgres_url("postgres://h/db")
    assert not is_postgres_url("executive.db") and not is_postgres_url("sqlite:///x.db")
    assert postgres_url("postgres://u@h:5/db").drivername == "postgresql+asyncpg"
    with pytest.raises(ValueError, match="no database"):
        postgres_url("postgresql://u@h")
    with pytest.raises(ValueError, match="not a PostgreSQL URL"):
        postgres_url("sqlite:///x.db")
