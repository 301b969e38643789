"""The migration runner (``migrations.runner``): its head, and Alembic loaded only when needed."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from migrations import HEAD
from migrations.runner import head_revision

OPEN_AND_REPORT = """
import asyncio, sys
from migrations import open_sqlite

async def main() -> None:
    store = await open_sqlite(sys.argv[1])
    await store.close()

asyncio.run(main())
print("alembic" in sys.modules)
"""


def _opens_with_alembic(db: Path) -> bool:
    done = subprocess.run(
        [sys.executable, "-c", OPEN_AND_REPORT, str(db)],
        capture_output=True,
        text=True,
        check=True,
        timeout=60,
    )
    return done.stdout.strip() == "True"


def test_head_is_the_newest_revision_alembic_finds() -> None:
    assert head_revision() == HEAD


def test_alembic_is_imported_only_for_a_file_that_needs_upgrading(tmp_path: Path) -> None:
    db = tmp_path / "log.db"
    assert _opens_with_alembic(db)  # a new file: created by the migrations
    assert not _opens_with_alembic(db)  # at the head: one query says so
