"""The one place where SQLAlchemy/driver errors become :class:`EventStoreError` subclasses.

Every database call of the store runs inside :func:`translate_errors` (reads) or
:func:`transaction` (writes), so callers only ever see the store's own error types,
with the driver's exception chained as ``__cause__``.
"""

from __future__ import annotations

import asyncio
import copy
from collections.abc import AsyncIterator, Callable, Iterator
from contextlib import asynccontextmanager, contextmanager
from typing import Any

from sqlalchemy.exc import SQLAlchemyError
from sqlalchemy.ext.asyncio import AsyncConnection

from .recorder import EventStoreError, StorageError

__all__ = ["Transaction", "copy_error", "transaction", "translate_errors"]


@contextmanager
def translate_errors(action: str) -> Iterator[None]:
    """Re-raise SQLAlchemy and driver errors as :class:`StorageError`.

    Args:
        action: What was being done, for the message (e.g. ``"append"``).

    Raises:
        StorageError: A database error happened in the block.
    """
    try:
        yield
    except SQLAlchemyError as exc:
        # str(exc) of a DBAPIError already names the driver error and the statement.
        raise StorageError(f"{action} failed: {exc}") from exc


class Transaction:
    """An open transaction of :func:`transaction`.

    Attributes:
        connection: The connection the transaction runs on.
        while_committing: Optional CPU-only work (no awaits) to run while the database
            carries out the COMMIT, i.e. while the disk syncs; its result is
            :attr:`result`. It runs whether or not the commit then succeeds.
        result: What ``while_committing`` returned.
    """

    __slots__ = ("connection", "result", "while_committing")

    def __init__(self, connection: AsyncConnection) -> None:
        self.connection = connection
        self.while_committing: Callable[[], Any] | None = None
        self.result: Any = None


@asynccontextmanager
async def transaction(connection: AsyncConnection, action: str) -> AsyncIterator[Transaction]:
    """Run the block in one transaction, committed at the end and rolled back on error.

    Args:
        connection: The connection to run the transaction on (no transaction open).
        action: What is being done, for error messages.

    Yields:
        The transaction; set its ``while_committing`` to overlap work with the commit.

    Raises:
        StorageError: The database failed a statement of the block or the commit.
    """
    with translate_errors(action):
        handle = Transaction(connection)
        sa_transaction = await connection.begin()
        try:
            yield handle
        except BaseException:
            if sa_transaction.is_active:
                await sa_transaction.rollback()
            raise
        work = handle.while_committing
        if work is None:
            await sa_transaction.commit()
            return
        commit = asyncio.ensure_future(sa_transaction.commit())
        try:
            # One turn of the loop lets the commit task hand COMMIT to the driver; the
            # work then runs on this thread while the driver's thread waits for fsync.
            await asyncio.sleep(0)
            handle.result = work()
        finally:
            await commit


def copy_error(error: EventStoreError) -> EventStoreError:
    """Return a fresh copy of ``error`` with the same cause.

    One failed commit is reported to every append of its batch; each waiting task gets
    its own exception object so that raising it in one task does not grow the
    traceback seen by another.
    """
    duplicate = copy.copy(error)
    duplicate.__cause__ = error.__cause__  # Not part of the copied state.
    return duplicate
