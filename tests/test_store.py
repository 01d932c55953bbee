"""The database layer (``errandbot.store``): SQLite writers of one process queue in turn, those
of normal CPU priority before background ones, and concurrent writers all commit."""

from __future__ import annotations

import os
import threading
import time
from pathlib import Path

import pytest
from sqlalchemy import text

from errandbot.store import Database, WriteQueue


def _wait_until(test: object, timeout: float = 5.0) -> None:
    deadline = time.monotonic() + timeout
    while not test():  # type: ignore[operator]
        if time.monotonic() > deadline:
            raise AssertionError("condition not reached")
        time.sleep(0.005)


def test_a_writer_of_normal_priority_goes_before_a_background_one() -> None:
    queue = WriteQueue()
    order: list[str] = []

    def writer(name: str, lowered: bool) -> None:
        if lowered:
            os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), 10)
        with queue:
            order.append(name)

    queue.acquire()
    background = threading.Thread(target=writer, args=("background", True))
    background.start()
    _wait_until(lambda: queue._later_waiting == 1)
    answer = threading.Thread(target=writer, args=("answer", False))
    answer.start()
    _wait_until(lambda: queue._urgent_waiting == 1)
    queue.release()
    background.join(5)
    answer.join(5)
    assert order == ["answer", "background"]


def test_the_write_queue_is_reentrant_and_only_its_holder_releases_it() -> None:
    queue = WriteQueue()
    with queue, queue:
        errors: list[Exception] = []

        def other() -> None:
            try:
                queue.release()
            except RuntimeError as exc:
                errors.append(exc)

        thread = threading.Thread(target=other)
        thread.start()
        thread.join(5)
        assert len(errors) == 1
    acquired = threading.Event()

    def take() -> None:
        with queue:
            acquired.set()

    thread = threading.Thread(target=take)
    thread.start()
    assert acquired.wait(5), "the lock was not free after two releases"
    thread.join(5)


def test_concurrent_writers_of_both_priorities_all_commit(tmp_path: Path) -> None:
    db = Database(tmp_path / "w.sqlite3")
    with db.write() as conn:
        conn.execute(text("CREATE TABLE t (writer INTEGER, n INTEGER)"))
    failures: list[BaseException] = []

    def writer(index: int) -> None:
        try:
            if index % 2:
                os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), 10)
            for n in range(15):
                with db.write() as conn:
                    conn.execute(text("INSERT INTO t VALUES (:w, :n)"), {"w": index, "n": n})
        except BaseException as exc:  # recorded for the assertion below
            failures.append(exc)

    threads = [threading.Thread(target=writer, args=(i,)) for i in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(60)
    assert not failures
    with db.read() as conn:
        assert conn.execute(text("SELECT count(*) FROM t")).scalar() == 8 * 15
    assert db.integrity_check() == "ok"
    db.close()


@pytest.mark.parametrize("target", [":memory:"])
def test_an_in_memory_database_still_takes_writes(target: str) -> None:
    db = Database(target)
    with db.write() as conn:
        conn.execute(text("CREATE TABLE t (x INTEGER)"))
        conn.execute(text("INSERT INTO t VALUES (1)"))
    with db.read() as conn:
        assert conn.execute(text("SELECT x FROM t")).scalar() == 1
