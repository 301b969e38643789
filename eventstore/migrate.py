"""Programmatic Alembic migrations of the event store's schema.

The Alembic configuration is built in code, with ``script_location`` found from the
installed top-level ``migrations`` package, so that nothing depends on the working
directory or on an ``alembic.ini``. Backend modules open a synchronous connection (in
a transaction that serialises concurrent upgraders) and call :func:`upgrade_to_head`.
"""

from __future__ import annotations

from pathlib import Path

from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy import Connection

import migrations

from .recorder import SchemaTooNewError

__all__ = ["alembic_config", "current_revisions", "head_revision", "upgrade_to_head"]

MIGRATIONS_DIR = Path(migrations.__file__).resolve().parent


def alembic_config(url: str | None = None) -> Config:
    """Build the Alembic configuration of the event store.

    Args:
        url: Optional SQLAlchemy URL, for running migrations without a connection (for
            example ``command.revision`` from a developer's shell).

    Returns:
        A configuration whose ``script_location`` is the ``migrations`` package.
    """
    config = Config()
    config.set_main_option("script_location", str(MIGRATIONS_DIR))
    config.set_main_option("path_separator", "os")
    if url is not None:
        config.set_main_option("sqlalchemy.url", url)
    return config


def head_revision() -> str:
    """Return the head revision of this code's migrations."""
    head = ScriptDirectory.from_config(alembic_config()).get_current_head()
    if head is None:  # Only possible if the versions folder were empty.
        raise RuntimeError(f"no migrations found in {MIGRATIONS_DIR}")
    return head


def current_revisions(connection: Connection) -> tuple[str, ...]:
    """Return the revisions the database is stamped with (empty if never migrated)."""
    return MigrationContext.configure(connection).get_current_heads()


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
    config = alembic_config()
    scripts = ScriptDirectory.from_config(config)
    # Exact ids: Alembic's own lookup would also accept a unique prefix of a known id.
    known = {script.revision for script in scripts.walk_revisions()}
    for revision in current_revisions(connection):
        if revision not in known:
            raise SchemaTooNewError(revision)
    config.attributes["connection"] = connection
    command.upgrade(config, "head")
