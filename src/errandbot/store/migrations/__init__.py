"""Alembic migrations of errandbot's database, run by ``errandbot.store.Database.open()``."""
