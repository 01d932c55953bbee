"""The database behind the task library and the durable runs: a SQLite file or PostgreSQL.

``Database`` turns what the person gave (``--db PATH``, ``--db postgresql://...``, the
configuration) into a SQLAlchemy engine, migrates it to the current schema with the Alembic
scripts shipped in this package, and hands out transactions: ``read()`` and ``write()``. On
SQLite the file runs in WAL mode with ``synchronous=FULL`` and a busy timeout, and every write
transaction starts with ``BEGIN IMMEDIATE``, so a writer takes the lock before it reads what it
is about to change and a commit is on disk when it returns. On PostgreSQL writes that decide on
what they read lock the rows they read (``SELECT ... FOR UPDATE``). Within one process, SQLite
writers also queue in ``WriteQueue`` before ``BEGIN IMMEDIATE``: the next one starts the moment
the last commits, where SQLite's busy handler would have each of them sleep and retry (for up to
100 ms a try), so a busy server's answers waited seconds for the write lock; and a thread running
at a lowered CPU priority (background work) lets those at normal priority (a person's answer)
write first.

Design decision: migrations run at open, on the caller's own write transaction, and are skipped
without importing Alembic when the stored revision is already the head. Rejected alternative: a
separate ``errandbot db upgrade`` step, which every user would have to remember after an update.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from sqlalchemy import Connection, Engine, create_engine, event, text
from sqlalchemy.exc import DBAPIError, OperationalError, SQLAlchemyError
from sqlalchemy.pool import StaticPool

from errandbot.errors import InputError
from errandbot.redact import redacted

HEAD = "0005_approval_script"
"""The newest migration revision; ``tests/test_store.py`` checks it against the scripts."""

BUSY_TIMEOUT_S = 30.0
"""How long a SQLite writer waits for another one to finish before giving up."""

_MIGRATION_LOCK = 7_272_201
"""PostgreSQL advisory lock key held while migrating."""

__all__ = ["BUSY_TIMEOUT_S", "Database", "HEAD", "WriteQueue", "database_url"]


def _background() -> bool:
    """Whether the calling thread runs at a lowered CPU priority (a positive nice value)."""
    try:
        return os.getpriority(os.PRIO_PROCESS, threading.get_native_id()) > 0
    except (AttributeError, OSError):
        return False


class WriteQueue:
    """A re-entrant lock for the writers of one process, granted in turn: a waiting thread of
    normal CPU priority before any of lowered priority; one waiter is woken per release."""

    def __init__(self) -> None:
        """A free lock."""
        self._lock = threading.Lock()
        self._urgent = threading.Condition(self._lock)
        self._later = threading.Condition(self._lock)
        self._owner: int | None = None
        self._depth = 0
        self._urgent_waiting = 0
        self._later_waiting = 0

    def acquire(self) -> None:
        """Wait for the lock (a thread that holds it takes it again at once)."""
        me = threading.get_ident()
        with self._lock:
            if self._owner == me:
                self._depth += 1
                return
            if self._owner is not None or self._urgent_waiting:
                if _background():
                    self._later_waiting += 1
                    while self._owner is not None or self._urgent_waiting:
                        self._later.wait()
                    self._later_waiting -= 1
                else:
                    self._urgent_waiting += 1
                    while self._owner is not None:
                        self._urgent.wait()
                    self._urgent_waiting -= 1
            self._owner, self._depth = me, 1

    def release(self) -> None:
        """Let the lock go once; on the last release, wake the next waiter."""
        with self._lock:
            if self._owner != threading.get_ident():
                raise RuntimeError("release of a write lock this thread does not hold")
            self._depth -= 1
            if self._depth:
                return
            self._owner = None
            if self._urgent_waiting:
                self._urgent.notify()
            elif self._later_waiting:
                self._later.notify()

    def __enter__(self) -> WriteQueue:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def database_url(target: str | Path) -> str:
    """The SQLAlchemy URL for a file path, ``:memory:``, or a ``sqlite://``/``postgresql://`` URL.

    ``postgresql://`` and ``postgres://`` select the psycopg 3 driver.
    """
    raw = str(target)
    if raw == ":memory:":
        return "sqlite://"
    for prefix in ("postgresql+psycopg://", "postgresql://", "postgres://"):
        if raw.startswith(prefix):
            return "postgresql+psycopg://" + raw[len(prefix):]
    if raw.startswith("sqlite:"):
        return raw
    if "://" in raw:
        scheme = raw.split("://", 1)[0]
        raise InputError(
            f"database URL scheme {scheme!r} is not supported (use a file path or postgresql://)"
        )
    return "sqlite:///" + str(Path(raw).expanduser())


def _owner_only(path: Path) -> None:
    """The SQLite file and its WAL files readable and writable by their owner alone (0600):
    tasks, runs and the audit are the people's errands."""
    for name in (path, path.with_name(path.name + "-wal"), path.with_name(path.name + "-shm")):
        try:
            if name.exists() and name.stat().st_mode & 0o077:
                os.chmod(name, 0o600)
        except OSError:
            pass  # not ours to change (a shared file): leave it as it is


class Database:
    """One errandbot database, opened and migrated on ``open()``; nothing connects before."""

    def __init__(self, target: str | Path, busy_timeout: float = BUSY_TIMEOUT_S) -> None:
        """Remember the target (a path or URL); nothing is opened yet."""
        self.target = str(target)
        self.url = database_url(target)
        self.busy_timeout = busy_timeout
        self._engine: Engine | None = None
        self._writers = WriteQueue()

    @property
    def dialect(self) -> str:
        """``sqlite`` or ``postgresql``."""
        return "postgresql" if self.url.startswith("postgresql") else "sqlite"

    @property
    def path(self) -> Path | None:
        """The SQLite file, or None for PostgreSQL and in-memory databases."""
        prefix = "sqlite:///"
        if self.url.startswith(prefix) and len(self.url) > len(prefix):
            said = self.url[len(prefix):].split("?", 1)[0]
            # "sqlite:///file:/x.db?mode=ro&uri=true": SQLite's own URI form names /x.db
            return Path(said[len("file:"):] if said.startswith("file:") else said)
        return None

    @property
    def engine(self) -> Engine:
        """The engine, opening the database first if needed."""
        self.open()
        assert self._engine is not None
        return self._engine

    def open(self) -> None:
        """Connect, configure and migrate; a second call does nothing."""
        if self._engine is not None:
            return
        engine = self._sqlite_engine() if self.dialect == "sqlite" else self._pg_engine()
        try:
            self._migrate(engine)
        except (SQLAlchemyError, OSError) as exc:
            engine.dispose()
            reason = exc.orig if isinstance(exc, DBAPIError) else exc
            raise InputError(
                f"cannot open task library {redacted(self.target)}: {reason}".splitlines()[0]
            ) from exc
        self._engine = engine

    def close(self) -> None:
        """Close every pooled connection; the database can be opened again."""
        if self._engine is not None:
            self._engine.dispose()
            self._engine = None

    def _sqlite_engine(self) -> Engine:
        path = self.path
        if path is not None:
            path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)  # a new folder: owner only
        # Room for every thread of a busy server (its workers and request lanes) to hold a
        # connection, so none waits for another to give one back.
        kwargs: dict[str, Any] = {"pool_size": 8, "max_overflow": 120}
        if path is None:
            kwargs = {"poolclass": StaticPool}
        engine = create_engine(
            self.url,
            connect_args={"timeout": self.busy_timeout, "check_same_thread": False},
            **kwargs,
        )
        busy_ms = int(self.busy_timeout * 1000)
        file_backed = path is not None

        @event.listens_for(engine, "connect")
        def _connect(dbapi_connection: Any, _record: Any) -> None:
            dbapi_connection.isolation_level = None
            cursor = dbapi_connection.cursor()
            try:
                cursor.execute(f"PRAGMA busy_timeout = {busy_ms}")
                if file_backed:
                    cursor.execute("PRAGMA journal_mode = WAL")
                cursor.execute("PRAGMA synchronous = FULL")
                cursor.execute("PRAGMA foreign_keys = ON")
            finally:
                cursor.close()
            if path is not None:
                _owner_only(path)

        @event.listens_for(engine, "begin")
        def _begin(conn: Connection) -> None:
            write = conn.get_execution_options().get("errandbot_write", False)
            conn.exec_driver_sql("BEGIN IMMEDIATE" if write else "BEGIN")

        return engine

    def _pg_engine(self) -> Engine:
        return create_engine(
            self.url,
            pool_pre_ping=True,
            connect_args={"connect_timeout": max(1, int(self.busy_timeout))},
        )

    def _current_revision(self, conn: Connection) -> str | None:
        try:
            with conn.begin():
                row = conn.execute(text("SELECT version_num FROM alembic_version")).first()
        except SQLAlchemyError:
            return None
        return str(row[0]) if row else None

    def _migrate(self, engine: Engine) -> None:
        with engine.connect() as conn:
            if self._current_revision(conn) == HEAD:
                return
        from alembic import command
        from alembic.config import Config

        config = Config()
        config.set_main_option("script_location", str(Path(__file__).parent / "migrations"))
        with engine.connect() as conn:
            conn.execution_options(errandbot_write=True)
            with conn.begin():
                if self.dialect == "postgresql":
                    conn.execute(text("SELECT pg_advisory_xact_lock(:k)"), {"k": _MIGRATION_LOCK})
                config.attributes["connection"] = conn
                command.upgrade(config, "head")

    @contextmanager
    def read(self) -> Iterator[Connection]:
        """A read transaction (SQLite: a deferred ``BEGIN``; readers do not block writers)."""
        with self.engine.connect() as conn, conn.begin():
            yield conn

    @contextmanager
    def write(self) -> Iterator[Connection]:
        """A write transaction, committed on leaving the block (SQLite: ``BEGIN IMMEDIATE``).

        Code after the block may tell the person that what it wrote is stored.
        """
        if self.dialect == "sqlite":
            with self._writers, self._write() as conn:
                yield conn
        else:
            with self._write() as conn:
                yield conn

    @contextmanager
    def _write(self) -> Iterator[Connection]:
        try:
            with self.engine.connect() as conn:
                conn.execution_options(errandbot_write=True)
                with conn.begin():
                    yield conn
        except OperationalError as exc:  # read-only, full, locked past the busy timeout
            raise InputError(f"cannot write to the database {redacted(self.target)}: "
                             f"{exc.orig}".splitlines()[0]) from exc

    def integrity_check(self) -> str:
        """``ok``, or what SQLite's ``PRAGMA integrity_check`` found (PostgreSQL: ``ok``)."""
        if self.dialect != "sqlite":
            with self.read() as conn:
                conn.execute(text("SELECT 1"))
            return "ok"
        with self.read() as conn:
            rows = conn.exec_driver_sql("PRAGMA integrity_check").fetchall()
        return "; ".join(str(r[0]) for r in rows)


def owner_id() -> str:
    """Who runs a run: ``host:pid`` of this process."""
    return f"{os.uname().nodename}:{os.getpid()}"
