"""Alembic environment: migrations run on the connection that ``Database.open()`` hands over.

There is no ``alembic.ini`` and no URL here: the caller opens the write transaction (holding
SQLite's write lock or a PostgreSQL advisory lock) and passes its connection in
``config.attributes["connection"]``, so two processes opening a new database at once do not race.
Rejected alternative: alembic's usual env that builds its own engine from a URL in a file a user
would have to keep next to their database.
"""

from __future__ import annotations

from alembic import context

from errandbot.store.models import metadata

connection = context.config.attributes.get("connection")
if connection is None:
    raise RuntimeError("run errandbot migrations through errandbot.store.Database.open()")
context.configure(connection=connection, target_metadata=metadata, render_as_batch=True)
with context.begin_transaction():
    context.run_migrations()
