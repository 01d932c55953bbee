"""A throw-away PostgreSQL server for the tests: ``initdb`` into a temporary folder and ``pg_ctl``
on a free loopback port, stopped (and its folder removed) when the test process exits.

The server refuses to run as root, so as root it runs as the ``postgres`` system user that
Debian's postgresql package creates. Each test asks for a fresh database (``new_database``), so
tests never see each other's rows. A missing PostgreSQL skips the test that needs it, with the
reason, and fails it under ``CI=true`` (``components.require``).
"""

from __future__ import annotations

import atexit
import glob
import os
import pwd
import shutil
import socket
import subprocess
import tempfile
import uuid
from pathlib import Path

from components import require

USER = "errandbot"


class Unavailable(RuntimeError):
    """PostgreSQL cannot be started here; the message says why."""


def _bin_dir() -> Path:
    env = os.environ.get("ERRANDBOT_PG_BIN")
    if env:
        return Path(env)
    found = sorted(glob.glob("/usr/lib/postgresql/*/bin/pg_ctl"),
                   key=lambda p: int(Path(p).parent.parent.name))
    if found:
        return Path(found[-1]).parent
    on_path = shutil.which("pg_ctl")
    if on_path:
        return Path(on_path).parent
    raise Unavailable("PostgreSQL is not installed (apt-get install postgresql)")


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


class PostgresServer:
    """One PostgreSQL server in a temporary folder, on 127.0.0.1 and a free port."""

    def __init__(self) -> None:
        self.bin = _bin_dir()
        self.port = _free_port()
        self.root = Path(tempfile.mkdtemp(prefix="errandbot-pg-"))
        self.data = self.root / "data"
        self._prefix: list[str] = []
        if os.geteuid() == 0:
            try:
                account = pwd.getpwnam("postgres")
            except KeyError:
                raise Unavailable("running as root and there is no 'postgres' user to run "
                                  "the server as (apt-get install postgresql creates it)") from None
            os.chown(self.root, account.pw_uid, account.pw_gid)
            self._prefix = ["runuser", "-u", "postgres", "--"]
        self.started = False

    def _run(self, *args: str) -> None:
        proc = subprocess.run([*self._prefix, *args], capture_output=True, text=True, timeout=120)
        if proc.returncode != 0:
            raise Unavailable(f"{Path(args[0]).name} failed: {(proc.stderr or proc.stdout)[-500:]}")

    def start(self) -> PostgresServer:
        """initdb and start the server; returns self."""
        self._run(str(self.bin / "initdb"), "-D", str(self.data), "-A", "trust", "-U", USER,
                  "-E", "UTF8", "--no-locale", "--no-sync")
        options = (f"-p {self.port} -h 127.0.0.1 -k {self.root} -c fsync=off "
                   "-c full_page_writes=off -c max_connections=60")
        self._run(str(self.bin / "pg_ctl"), "-D", str(self.data), "-o", options,
                  "-l", str(self.root / "server.log"), "-w", "-t", "60", "start")
        self.started = True
        return self

    def url(self, database: str = "postgres") -> str:
        """The URL of ``database`` on this server."""
        return f"postgresql://{USER}@127.0.0.1:{self.port}/{database}"

    def new_database(self) -> str:
        """Create an empty database and return its URL."""
        import psycopg

        name = "t_" + uuid.uuid4().hex[:12]
        with psycopg.connect(self.url(), autocommit=True) as conn:
            conn.execute(f'CREATE DATABASE "{name}"')
        return self.url(name)

    def stop(self) -> None:
        """Stop the server at once and remove its folder."""
        if self.started:
            subprocess.run([*self._prefix, str(self.bin / "pg_ctl"), "-D", str(self.data),
                            "-m", "immediate", "-w", "stop"], capture_output=True, timeout=60)
            self.started = False
        shutil.rmtree(self.root, ignore_errors=True)


_shared: PostgresServer | None = None
_failure: str | None = None


def shared_server() -> PostgresServer:
    """The one server of this test process, started on first use; ``Unavailable`` if it cannot."""
    global _shared, _failure
    if _failure is not None:
        raise Unavailable(_failure)
    if _shared is None:
        try:
            server = PostgresServer()
            atexit.register(server.stop)
            _shared = server.start()
        except Unavailable as exc:
            _failure = str(exc)
            raise
    return _shared


def require_server() -> PostgresServer:
    """The shared server, or skip the test (fail it under ``CI=true``) when there is none."""
    try:
        return shared_server()
    except Unavailable as exc:
        require("postgres", str(exc))
        raise


BACKENDS = ["sqlite", "postgresql"]
"""The database backends the library and runtime tests run against."""


def database_for(backend: str, tmp_path: Path) -> str:
    """A fresh, empty database of ``backend``: a SQLite file under ``tmp_path`` or a new
    PostgreSQL database on the shared server."""
    if backend == "sqlite":
        return str(tmp_path / "errandbot.sqlite3")
    return require_server().new_database()
