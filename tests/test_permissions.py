"""What errandbot keeps of people's errands is theirs alone: a new data folder 0700, the task
database and the camera's pictures 0600 (no OCR or model here: the fast tier)."""

from __future__ import annotations

import stat
from pathlib import Path

from sqlalchemy import text

from errandbot.store import Database


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def test_a_new_database_and_its_folder_are_the_owners_alone(tmp_path: Path) -> None:
    target = tmp_path / "new" / "errandbot.sqlite3"
    db = Database(target)
    try:
        with db.write() as conn:
            conn.execute(text("CREATE TABLE probe (x INTEGER)"))
    finally:
        db.close()
    assert _mode(target.parent) == 0o700
    for name in (target, target.with_name(target.name + "-wal")):
        if name.exists():
            assert _mode(name) == 0o600, name
    assert _mode(target) == 0o600
