"""The audit log: who asked for what errand, approved or rejected which plan, chose which option,
cancelled which run, and which robot action was carried out on whose behalf, and when.

One append-only table in the errandbot database, written in its own short transaction after the
thing it records is committed (so an entry never claims an answer that was not stored). Robot
actions are audited from the run's durable action log (the robot backend's log, stored after
each action), one entry per logged action, marked by its place in the log: each step's are
written as the step ends, and whatever a crash left unaudited when the run is picked up again,
so every action the robot carried out is audited exactly once. A run's end is audited once
however many workers see it ended (``record_once``). Details
are plain JSON chosen by the caller; secrets never reach it: the server passes user names, run
ids, items and poses, never tokens or headers. Design decision: the database, not a log file,
because the audit must survive with the runs it describes and be queried per person (``GET
/api/audit``, ``errandbot users audit``). Rejected alternative: Python ``logging`` to a file,
which mixes with uvicorn's log, rotates away, and is not per-person queryable.
"""

from __future__ import annotations

import json
import re
import time
from dataclasses import dataclass
from typing import Any

from sqlalchemy import Connection, insert, select, text

from errandbot.store import Database
from errandbot.store.models import audit

ACTIONS = frozenset({"errand", "approve", "reject", "correct", "choose", "place", "cancel",
                     "robot", "run", "auth", "user"})
"""What an entry may record."""


@dataclass(frozen=True)
class AuditEntry:
    """One line of the audit log."""

    id: int
    at: float
    user: str | None
    action: str
    run_id: str | None
    outcome: str
    detail: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"id": self.id, "at": self.at, "user": self.user, "action": self.action,
                "run_id": self.run_id, "outcome": self.outcome, "detail": self.detail}


class AuditLog:
    """The audit table of one database."""

    def __init__(self, db: Database) -> None:
        """Use ``db``."""
        self.db = db

    def record(self, user: str | None, action: str, run_id: str | None = None,
               outcome: str = "ok", **detail: Any) -> None:
        """Append one entry (committed when this returns)."""
        with self.db.write() as conn:
            self.add(conn, user, action, run_id, outcome, **detail)

    @staticmethod
    def entry(user: str | None, action: str, run_id: str | None = None, outcome: str = "ok",
              at: float | None = None, **detail: Any) -> dict[str, Any]:
        """One entry as a row to insert (``at``: now unless given)."""
        if action not in ACTIONS:
            raise ValueError(f"unknown audit action {action!r}")
        return {"at": time.time() if at is None else at, "user": user, "action": action,
                "run_id": run_id, "outcome": outcome,
                "detail": json.dumps(detail, ensure_ascii=False, default=str)}

    def add(self, conn: Connection, user: str | None, action: str, run_id: str | None = None,
            outcome: str = "ok", **detail: Any) -> None:
        """Append one entry inside the caller's write transaction ``conn``."""
        conn.execute(insert(audit).values(**self.entry(user, action, run_id, outcome, **detail)))

    def _lock_run(self, conn: Connection, run_id: str) -> None:
        """Serialise the audit writes of one run (SQLite's write transactions already are)."""
        if self.db.dialect == "postgresql":
            conn.execute(text("SELECT pg_advisory_xact_lock(hashtext(:r))"),
                         {"r": f"audit:{run_id}"})

    def record_once(self, user: str | None, action: str, run_id: str, outcome: str = "ok",
                    **detail: Any) -> bool:
        """Append the entry unless the run has one of this action and outcome already;
        whether it was appended."""
        with self.db.write() as conn:
            self._lock_run(conn, run_id)
            found = conn.execute(select(audit.c.id).where(
                audit.c.run_id == run_id, audit.c.action == action,
                audit.c.outcome == outcome).limit(1)).first()
            if found is not None:
                return False
            self.add(conn, user, action, run_id, outcome, **detail)
        return True

    def robot_actions(self, user: str | None, run_id: str, log: list[dict[str, Any]],
                      calls: list[dict[str, Any]]) -> int:
        """Audit the entries of the run's robot action ``log`` not audited yet (``n``: the
        place in the log), with the skill of the step each was for (``calls``: the script's);
        how many were added."""
        with self.db.write() as conn:
            self._lock_run(conn, run_id)
            details = conn.execute(select(audit.c.detail).where(
                audit.c.run_id == run_id, audit.c.action == "robot")).scalars().all()
            seen = {json.loads(d).get("n") for d in details}
            rows = []
            for n, done in enumerate(log):
                if n in seen:
                    continue
                key = done.get("key")
                step = _step_of(key, run_id)
                skill = calls[step].get("skill") if step is not None and step < len(calls) \
                    else None
                rows.append(self.entry(user, "robot", run_id,
                                       outcome="done" if done.get("ok") else "failed",
                                       n=n, command=done.get("action"), skill=skill,
                                       step=step,
                                       key=key, attempt=done.get("attempt"),
                                       args=done.get("args"), error=done.get("error")))
            if rows:
                conn.execute(insert(audit), rows)
        return len(rows)

    def record_many(self, rows: list[dict[str, Any]]) -> None:
        """Append entries made with ``entry`` in one transaction."""
        if rows:
            with self.db.write() as conn:
                conn.execute(insert(audit), rows)

    def entries(self, user: str | None = None, run_id: str | None = None,
                limit: int = 200) -> list[AuditEntry]:
        """The newest entries first, of one user and/or one run if given."""
        query = select(audit)
        if user is not None:
            query = query.where(audit.c.user == user)
        if run_id is not None:
            query = query.where(audit.c.run_id == run_id)
        with self.db.read() as conn:
            rows = conn.execute(query.order_by(audit.c.id.desc()).limit(limit)).all()
        return [AuditEntry(r.id, r.at, r.user, r.action, r.run_id, r.outcome,
                           json.loads(r.detail)) for r in rows]


def _step_of(key: str | None, run_id: str) -> int | None:
    """The step index in an action key (``RUN:STEP[:...]``, or ``RUN-STEP[-...]`` for what a
    look does), or None (an action without a key, such as taking a picture)."""
    if not key or not key.startswith(run_id) or key[len(run_id):len(run_id) + 1] not in ":-":
        return None
    head = re.split(r"[:-]", key[len(run_id) + 1:], maxsplit=1)[0]
    return int(head) if head.isdigit() else None
