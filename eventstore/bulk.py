"""Bulk insertion of event rows: the hot path of group commit.

A batch's rows are inserted with one executemany of the INSERT that SQLAlchemy Core
compiles from :data:`eventstore.schema.events` for the connection's dialect, fed with
plain tuples through ``exec_driver_sql``. Core's per-row parameter processing (dict
lookups, bind processors) costs more than SQLite's insert itself at group-commit
rates, and the values need no processing (``int``, ``str``, ``bytes``).

A backend may supply a faster :data:`BulkInsertFactory` for its driver (the SQLite
backend does); the default here works on every dialect.
"""

from __future__ import annotations

from collections.abc import Awaitable, Callable
from typing import Any

from sqlalchemy import insert
from sqlalchemy.engine import Dialect
from sqlalchemy.ext.asyncio import AsyncConnection

from .schema import events

__all__ = [
    "ROW_KEYS",
    "BulkInsert",
    "BulkInsertFactory",
    "Row",
    "compile_insert",
    "core_bulk_insert",
]

ROW_KEYS = ("seq", "stream", "version", "type", "data", "recorded_at")
"""Column order of a :data:`Row`."""

Row = tuple[int, str, int, str, bytes, int]
"""One event as inserted: values in :data:`ROW_KEYS` order."""

BulkInsert = Callable[[list[Row]], Awaitable[None]]
"""Inserts rows with one executemany, inside the transaction the caller opened."""

BulkInsertFactory = Callable[[AsyncConnection], Awaitable[BulkInsert]]
"""Makes the :data:`BulkInsert` of a (write) connection."""


def compile_insert(dialect: Dialect) -> tuple[str, bool]:
    """Compile the events INSERT for a dialect.

    Args:
        dialect: The dialect of the connection that will run it.

    Returns:
        The SQL text, and whether it takes positional parameters in
        :data:`ROW_KEYS` order (else it takes a dict per row).

    Raises:
        RuntimeError: The dialect is positional but orders the parameters otherwise.
    """
    compiled = insert(events).compile(dialect=dialect)
    order = list(compiled.positiontup or ())
    if dialect.positional and order != list(ROW_KEYS):
        raise RuntimeError(f"unexpected parameter order {order!r} for {dialect.name}")
    return str(compiled), bool(dialect.positional)


async def core_bulk_insert(connection: AsyncConnection) -> BulkInsert:
    """Return a :data:`BulkInsert` that runs ``exec_driver_sql`` on ``connection``."""
    sql, positional = compile_insert(connection.dialect)

    async def insert_rows(rows: list[Row]) -> None:
        parameters: list[Any] = (
            rows if positional else [dict(zip(ROW_KEYS, row, strict=True)) for row in rows]
        )
        await connection.exec_driver_sql(sql, parameters)

    return insert_rows
