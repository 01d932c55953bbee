"""The durable execution engine under the runs: DBOS Transact, a library inside this process.

A run is to become a DBOS workflow (id: the run id), each robot action a step keeping its
idempotency key, a question an event (``QUESTION``) and the person's answer a message on the
question's topic (``answer_topic``), sent once per question (the question id is the message's
idempotency key). This module owns the engine's life in a process and those names: where DBOS
keeps its state, which executor a process is, starting and stopping it, asking a dead executor's
workflows back, and a client for the processes that only answer or read (``errandbot runs
answer``), which must not run anyone's workflow.

Design decision: DBOS keeps its own system database beside errandbot's, a second SQLite file
next to a SQLite database (``<name>.dbos.sqlite3``) and the schema ``dbos`` inside the same
PostgreSQL database, migrated by DBOS on launch while Alembic keeps errandbot's tables: the
embedded default stays one command with no server, a fleet shares one PostgreSQL URL. Every
process that runs workflows has an executor id of its own (``executor_id``): DBOS recovers a
launching executor's pending workflows, so a shared id would let ``errandbot runs list`` pick
up a server's runs. Rejected alternative: a workflow server (Temporal and the like), a second
service beside every laptop demo.
"""

from __future__ import annotations

import os
import socket
import time
from pathlib import Path
from typing import Any

from errandbot import __version__
from errandbot.errors import ErrandError, InputError
from errandbot.store import database_url

APP_NAME = "errandbot"
"""The DBOS application name the runs are registered under."""

QUESTION = "question"
"""The event key a run publishes its open question under."""

_INSTALL = "DBOS Transact is missing: pip install 'dbos>=3.7,<4'"


def answer_topic(question_id: str) -> str:
    """The message topic the answer to question ``question_id`` is sent on."""
    return f"answer:{question_id}"


def system_database_url(target: str | Path) -> str:
    """Where DBOS keeps its state for errandbot's database ``target`` (a path or URL): a
    SQLite file beside a SQLite file, the same database for PostgreSQL."""
    url = database_url(target)
    if url.startswith("postgresql+psycopg://"):
        return url
    path = url.removeprefix("sqlite:///")
    if url == path or not path or path == ":memory:":
        raise InputError(f"database {str(target)!r}: durable runs need a file or a "
                         "postgresql:// URL, not an in-memory database")
    file = Path(path)
    return "sqlite:///" + str(file.with_name(file.stem + ".dbos.sqlite3"))


def executor_id(port: int | None = None) -> str:
    """This process's executor id: ``host:port`` for a server (stable across its restarts, so
    a restarted server recovers its own runs), else ``host:pid<pid>`` (one process)."""
    host = socket.gethostname()
    return f"{host}:{port}" if port is not None else f"{host}:pid{os.getpid()}"


def _dbos() -> Any:
    try:
        import dbos
    except ImportError as exc:
        raise ErrandError(_INSTALL) from exc
    return dbos


class Engine:
    """DBOS in this process, as executor ``executor``, with its state beside ``target``."""

    def __init__(self, target: str | Path, executor: str | None = None,
                 poll_s: float = 0.05) -> None:
        """Configure only; ``start()`` connects. ``poll_s``: how often DBOS looks for messages
        and events where it cannot be notified (SQLite)."""
        self.url = system_database_url(target)
        self.executor = executor or executor_id()
        self.poll_s = poll_s
        self.launch_s: float | None = None
        """How long ``start()`` took (seconds), once started."""

    def start(self) -> Engine:
        """Create or migrate DBOS's schema, then launch: this executor's pending workflows
        (those of a crashed process with the same id) start recovering at once."""
        dbos = _dbos()
        began = time.perf_counter()
        dbos.DBOS(config={
            "name": APP_NAME, "system_database_url": self.url, "executor_id": self.executor,
            "application_version": __version__, "log_level": "WARNING",
            "notification_listener_polling_interval_sec": self.poll_s,
        })
        dbos.DBOS.launch()
        self.launch_s = time.perf_counter() - began
        return self

    def stop(self) -> None:
        """Shut DBOS down without waiting: a workflow in flight stays pending, for recovery."""
        _dbos().DBOS.destroy()

    def recover(self, executors: list[str]) -> list[str]:
        """Take over the pending workflows of ``executors`` (processes known to be gone);
        DBOS re-enqueues each, so that one executor runs it even if several ask. Their ids."""
        handles = _dbos().DBOS.recover_workflows(executors)
        return [str(h.workflow_id) for h in handles]


class Client:
    """DBOS from a process that runs no workflow: sends answers, reads questions and states."""

    def __init__(self, target: str | Path) -> None:
        """Configure only; ``start()`` connects."""
        self.url = system_database_url(target)
        self._client: Any = None

    def start(self) -> Client:
        """Connect to DBOS's system database (it must exist: a run created it)."""
        self._client = _dbos().DBOSClient(system_database_url=self.url,
                                           application_name=APP_NAME)
        return self

    def _started(self) -> Any:
        if self._client is None:
            raise ErrandError("the DBOS client is not started (Client.start())")
        return self._client

    def answer(self, run_id: str, question_id: str, item: str) -> None:
        """Send the person's (already checked and stored) answer to run ``run_id``; a second
        send for the same question is dropped by DBOS."""
        self._started().send(run_id, item, answer_topic(question_id), question_id)

    def question(self, run_id: str, timeout: float = 0.0) -> Any:
        """The question run ``run_id`` published last, waiting up to ``timeout`` seconds."""
        return self._started().get_event(run_id, QUESTION, timeout)

    def status(self, run_id: str) -> str | None:
        """DBOS's status of the run's workflow (PENDING, SUCCESS, ERROR, ...), None if none."""
        found = self._started().list_workflows(workflow_ids=[run_id])
        return str(found[0].status) if found else None

    def steps(self, run_id: str) -> list[str]:
        """The names of the operations the run's workflow has recorded, in order (its robot
        actions, ``DBOS.setEvent``, ``DBOS.sleep`` once a wait's deadline is stored, ...)."""
        found = self._started().list_workflow_steps(run_id, load_output=False)
        return [str(step["function_name"]) for step in found]

    def stop(self) -> None:
        """Close the connections."""
        if self._client is not None:
            self._client.destroy()
            self._client = None
