"""PostgreSQL for tests: a database of its own for each test, dropped after it.

The server is the machine's (``EXECUTIVE_TEST_POSTGRES``, by default
``postgresql://postgres@127.0.0.1:5432/test``; ``.ci/run`` starts it). A developer
without one sees the PostgreSQL tests skipped; under ``CI=true`` they fail instead, so
that CI cannot pass without having run them.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import functools
import os
import secrets
from collections.abc import Coroutine, Iterator
from typing import Any, TypeVar

import asyncpg
import pytest
from sqlalchemy import make_url

T = TypeVar("T")

ADMIN_URL = os.environ.get("EXECUTIVE_TEST_POSTGRES", "postgresql://postgres@127.0.0.1:5432/test")


def run_blocking(work: Coroutine[Any, Any, T]) -> T:
    """Run ``work`` on an event loop of its own in another thread (callable from a test
    whose own loop is running) and return its result."""
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        return pool.submit(asyncio.run, work).result()


def _dsn(database: str) -> str:
    return (
        make_url(ADMIN_URL)
        .set(drivername="postgresql", database=database)
        .render_as_string(hide_password=False)
    )


@functools.cache
def _unreachable() -> str | None:
    async def probe() -> None:
        connection = await asyncpg.connect(ADMIN_URL, timeout=5)
        await connection.close()

    try:
        run_blocking(probe())
    except (OSError, asyncpg.PostgresError, TimeoutError) as exc:
        return f"PostgreSQL at {ADMIN_URL} is unreachable: {exc!r}"
    return None


def require_postgres() -> None:
    """Skip the test without a server; under CI=true fail it instead."""
    problem = _unreachable()
    if problem is None:
        return
    if os.environ.get("CI") == "true":
        pytest.fail(f"{problem} (CI must run the PostgreSQL tests: .ci/run starts it)")
    pytest.skip(problem)


async def _admin(statement: str) -> None:
    connection = await asyncpg.connect(ADMIN_URL)
    try:
        await connection.execute(statement)
    finally:
        await connection.close()


@contextlib.contextmanager
def temporary_database() -> Iterator[str]:
    """Create a database with a unique name; yield its ``postgresql+asyncpg`` URL; drop it
    (with whatever is still connected to it)."""
    require_postgres()
    name = f"executive_test_{os.getpid()}_{secrets.token_hex(4)}"
    run_blocking(_admin(f'CREATE DATABASE "{name}"'))
    try:
        yield (
            make_url(ADMIN_URL)
            .set(drivername="postgresql+asyncpg", database=name)
            .render_as_string(hide_password=False)
        )
    finally:
        run_blocking(_admin(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)'))


def plain_dsn(url: str) -> str:
    """``url`` as asyncpg's own ``connect`` takes it (no ``+asyncpg``)."""
    return _dsn(make_url(url).database or "")


async def fetch(url: str, sql: str, *args: Any) -> list[tuple[Any, ...]]:
    """Rows of ``sql`` on an independent connection."""
    connection = await asyncpg.connect(plain_dsn(url))
    try:
        return [tuple(r) for r in await connection.fetch(sql, *args)]
    finally:
        await connection.close()


async def execute(url: str, sql: str, *args: Any) -> None:
    """Run ``sql`` on an independent connection (autocommit)."""
    connection = await asyncpg.connect(plain_dsn(url))
    try:
        await connection.execute(sql, *args)
    finally:
        await connection.close()
