"""The one place where SQLAlchemy/driver errors become :class:`EventStoreError` subclasses.

Every database call of the store runs inside :func:`translate_errors`, so callers only
ever see the store's own error types, with the driver's exception chained as
``__cause__``.
"""

from __future__ import annotations

import copy
from collections.abc import Iterator
from contextlib import contextmanager

from sqlalchemy.exc import SQLAlchemyError

from .recorder import EventStoreError, StorageError

__all__ = ["copy_error", "translate_errors"]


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


def copy_error(error: EventStoreError) -> EventStoreError:
    """Return a fresh copy of ``error`` with the same cause.

    One failed commit is reported to every append of its batch; each waiting task gets
    its own exception object so that raising it in one task does not grow the
    traceback seen by another.
    """
    duplicate = copy.copy(error)
    duplicate.__cause__ = error.__cause__  # Not part of the copied state.
    return duplicate
