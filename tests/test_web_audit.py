"""The audit log (``errandbot.web.audit``) on a real SQLite database."""

from __future__ import annotations

from pathlib import Path

import pytest

from errandbot.store import Database
from errandbot.web.audit import AuditLog


def test_entries_per_person_and_run_newest_first(tmp_path: Path) -> None:
    log = AuditLog(Database(tmp_path / "a.sqlite3"))
    log.record("alice", "errand", "r1", instruction="Go to the Subway and buy @food@.")
    log.record("alice", "choose", "r1", outcome="applied", item="Egg", pose=None)
    log.record("bob", "errand", "r2", instruction="x")
    mine = log.entries(user="alice")
    assert [(e.action, e.outcome) for e in mine] == [("choose", "applied"), ("errand", "ok")]
    assert mine[0].detail == {"item": "Egg", "pose": None} and mine[0].at >= mine[1].at
    assert [e.user for e in log.entries(run_id="r2")] == ["bob"]
    assert len(log.entries(limit=1)) == 1


def test_unknown_actions_are_refused(tmp_path: Path) -> None:
    log = AuditLog(Database(tmp_path / "a.sqlite3"))
    with pytest.raises(ValueError, match="unknown audit action"):
        log.record("alice", "reboot")
    assert log.entries() == []
