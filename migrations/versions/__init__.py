"""Alembic revision scripts (a package only so that it is installed with ``migrations``)."""
