"""Alembic revision scripts (a package only so that it is installed with ``migrations``)."""

__all__: list[str] = []  # revision scripts, loaded by Alembic from this folder
