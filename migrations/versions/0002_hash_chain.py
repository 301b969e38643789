"""Hash-chain every event: add ``events.hash`` and fill it for the existing rows.

The hashes are those of :mod:`eventstore.chain`, computed in seq order exactly as the
store's writer computes them at commit time, so an upgraded log verifies like one that
was written with hashes from the start.

Revision ID: 0002
Revises: 0001
Create Date: 2025-12-15
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

from eventstore.chain import GENESIS, link

# Revision identifiers, used by Alembic.
revision: str = "0002"
down_revision: str | Sequence[str] | None = "0001"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

_PAGE = 1000

_events = sa.table(
    "events",
    sa.column("seq", sa.Integer()),
    sa.column("stream", sa.String()),
    sa.column("version", sa.Integer()),
    sa.column("type", sa.String()),
    sa.column("data", sa.LargeBinary()),
    sa.column("recorded_at", sa.BigInteger()),
    sa.column("hash", sa.LargeBinary()),
)


def upgrade() -> None:
    """Add the column (nullable), hash every row, then make it NOT NULL."""
    if op.get_context().as_sql:
        raise NotImplementedError("0002 computes hashes from the rows: run it online")
    with op.batch_alter_table("events") as batch:
        batch.add_column(sa.Column("hash", sa.LargeBinary(), nullable=True))
    _hash_rows(op.get_bind())
    # On SQLite this copies the table (it cannot ALTER a column's nullability).
    with op.batch_alter_table("events") as batch:
        batch.alter_column("hash", existing_type=sa.LargeBinary(), nullable=False)


def downgrade() -> None:
    """Drop the hash column."""
    with op.batch_alter_table("events") as batch:
        batch.drop_column("hash")


def _hash_rows(connection: sa.Connection) -> None:
    """Fill the chain page by page in seq order (memory: one hash per stream)."""
    t = _events.c
    page_query = (
        sa.select(t.seq, t.stream, t.version, t.type, t.data, t.recorded_at)
        .where(t.seq > sa.bindparam("after"))
        .order_by(t.seq)
        .limit(_PAGE)
    )
    update = (
        sa.update(_events).where(t.seq == sa.bindparam("b_seq")).values(hash=sa.bindparam("b_hash"))
    )
    previous = GENESIS
    streams: dict[str, bytes] = {}
    after = 0
    while True:
        rows = connection.execute(page_query, {"after": after}).all()
        if not rows:
            return
        updates = []
        for seq, stream, version, type_, data, recorded_at in rows:
            previous = link(
                previous,
                streams.get(stream, GENESIS),
                seq,
                stream.encode(),
                version,
                type_.encode(),
                recorded_at,
                bytes(data),
            )
            streams[stream] = previous
            updates.append({"b_seq": seq, "b_hash": previous})
        connection.execute(update, updates)
        after = rows[-1][0]
