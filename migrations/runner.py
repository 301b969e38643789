"""Runs the event store's Alembic migrations, programmatically.

The Alembic configuration is built in code, with ``script_location`` this package's folder, so
that nothing depends on the working directory or on an ``alembic.ini``. The store's backends
take :func:`upgrade_to_head` from their caller (``eventstore`` imports nothing of ours) and call
it on a synchronous connection, in a transaction that serialises concurrent upgraders.

A file already at :data:`HEAD` is recognised with one query: Alembic (about 0.2 s to import) is
loaded only when a file needs upgrading.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from sqlalchemy import Connection, inspect, text

from eventstore import SchemaTooNewError

if TYPE_CHECKING:
    from alembic.config import Config

__all__ = ["HEAD", "MIGRATIONS_DIR", "alembic_config", "current_revisions", "head_revision"]
__all__ += ["upgrade_to_head"]

MIGRATIONS_DIR = Path(__file__).resolve().parent

HEAD = "0002"
"""The newest revision in ``versions/`` (a test checks it is Alembic's head)."""


def alembic_config(url: str | None = None) -> Config:
    """Build the Alembic configuration of the event store.

    Args:
        url: Optional SQLAlchemy URL, for running migrations without a connection (for
            example ``command.revision`` from a developer's shell).

    Returns:
        A configuration whose ``script_location`` is the ``migrations`` package.
    """
    from alembic.config import Config

    config = Config()
    config.set_main_option("script_location", str(MIGRATIONS_DIR))
    config.set_main_option("path_separator", "os")
    if url is not None:
        config.set_main_option("sqlalchemy.url", url)
    return config


def head_revision() -> str:
    """Return the head revision of this code's migrations, as Alembic computes it."""
    from alembic.script import ScriptDirectory

    head = ScriptDirectory.from_config(alembic_config()).get_current_head()
    if head is None:  # Only possible if the versions folder were empty.
        raise RuntimeError(f"no migrations found in {MIGRATIONS_DIR}")
    return head


def current_revisions(connection: Connection) -> tuple[str, ...]:
    """Return the revisions the database is stamped with (empty if never migrated)."""
    if not inspect(connection).has_table("alembic_version"):
        return ()
    rows = connection.execute(text("SELECT version_num FROM alembic_version"))
    return tuple(row[0] for row in rows)


def upgrade_to_head(connection: Connection) -> None:
    """Upgrade the database behind ``connection`` to the head revision.

    The caller owns the transaction: the upgrade runs inside it and is committed (or
    rolled back) by the caller, so the check and the upgrade are one atomic step.

    Args:
        connection: A synchronous connection, inside a transaction.

    Raises:
        SchemaTooNewError: The database is stamped with a revision this code does not
            know, i.e. it was migrated by a newer version.
    """
    current = current_revisions(connection)
    if current == (HEAD,):
        return
    from alembic import command
    from alembic.script import ScriptDirectory

    config = alembic_config()
    scripts = ScriptDirectory.from_config(config)
    # Exact ids: Alembic's own lookup would also accept a unique prefix of a known id.
    known = {script.revision for script in scripts.walk_revisions()}
    for revision in current:
        if revision not in known:
            raise SchemaTooNewError(revision)
    config.attributes["connection"] = connection
    command.upgrade(config, "head")
