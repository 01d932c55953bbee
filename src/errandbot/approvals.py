"""Standing approvals: a person approves a stored task once for later runs, within limits.

An approval names the person, the stored task, the skills and places of its script (taken
from the task when it is given), the hash of that script's calls (every skill and literal
argument: who is handed the item, which fixed item is bought) and, optionally, a price ceiling
for what it buys. A recalled errand of that person whose stored script hashes the same (so a
task id reused after ``library forget``, or a task edited since, is not covered) runs without
the plan question (``errands.errand``); at each approval-level step (buy, pass) the runtime asks
``guard`` again before the robot acts, and a price read above the ceiling, no price at all
under a ceiling, or an approval revoked meanwhile puts the question to the person as before.
Every use is written to the audit log. Only the person gives one (``errandbot approvals add``,
never an assistant over MCP or a camera's text).

Design decision: the limits are the task's own skills and places, fixed when the person
approves, plus one number; the check is a subset test. Rejected alternative: free-form rules
("anything under ¥800 anywhere"), which a person cannot see the reach of on a phone.
"""

from __future__ import annotations

import builtins
import hashlib
import json
import re
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from sqlalchemy import insert, select, update

from errandbot.errors import InputError
from errandbot.store import Database
from errandbot.store.models import audit, standing_approvals, tasks

_NUMBER = re.compile(r"\d[\d,]*(?:\.\d+)?")


def price_value(text: str | None) -> float | None:
    """The number in a price as read (``¥580`` -> 580.0, ``$4.50`` -> 4.5), else None."""
    if not text:
        return None
    found = _NUMBER.search(str(text))
    return float(found.group().replace(",", "")) if found else None


@dataclass(frozen=True)
class StandingApproval:
    """One person's approval of one stored task for later runs."""

    id: int
    person: str
    task_id: int
    skills: tuple[str, ...]
    places: tuple[str, ...]
    max_price: float | None
    created_at: float
    revoked_at: float | None = None
    script_hash: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"id": self.id, "person": self.person, "task_id": self.task_id,
                "skills": list(self.skills), "places": list(self.places),
                "max_price": self.max_price, "created_at": self.created_at,
                "revoked_at": self.revoked_at}

    def covers(self, skills: Iterable[str], places: Iterable[str]) -> bool:
        """Whether a script with these skills and places is within the approval."""
        return set(skills) <= set(self.skills) and set(places) <= set(self.places)


def script_reach(script: dict[str, Any], place_skills: Callable[[str, str], bool]
                 ) -> tuple[list[str], list[str]]:
    """The skills and the places (literal place arguments) of a stored script's calls;
    ``place_skills(skill, param)`` says whether a parameter is a place."""
    skills: list[str] = []
    places: list[str] = []
    for call in script.get("calls", []):
        skill = str(call["skill"])
        if skill not in skills:
            skills.append(skill)
        for name, value in dict(call.get("args", {})).items():
            if place_skills(skill, name) and not str(value).startswith("@") \
                    and value not in places:
                places.append(str(value))
    return skills, places


def script_hash(script: dict[str, Any]) -> str:
    """The SHA-256 of a stored script's calls in order: each skill with all its arguments
    (literal values and ``@variables@`` alike)."""
    calls = [{"skill": str(c["skill"]), "args": {str(k): str(v) for k, v in
                                                 dict(c.get("args", {})).items()}}
             for c in script.get("calls", [])]
    return hashlib.sha256(json.dumps(calls, sort_keys=True, ensure_ascii=False)
                          .encode("utf-8")).hexdigest()


def _approval(row: Any) -> StandingApproval:
    return StandingApproval(int(row.id), row.person, int(row.task_id),
                            tuple(json.loads(row.skills)), tuple(json.loads(row.places)),
                            row.max_price, float(row.created_at), row.revoked_at,
                            row.script_hash)


class Approvals:
    """The standing approvals in one database, and their audit."""

    def __init__(self, db: Database, clock: Callable[[], float] = time.time) -> None:
        """Use ``db``; ``clock`` stamps approvals and audit entries."""
        self.db = db
        self.clock = clock

    def grant(self, person: str, task_id: int, skills: list[str], places: list[str],
              max_price: float | None = None) -> StandingApproval:
        """Store the person's approval of task ``task_id`` within ``skills``, ``places`` and
        the price ceiling, and audit it."""
        if not person.strip():
            raise InputError("a standing approval needs the person who gives it")
        if max_price is not None and not max_price > 0:
            raise InputError(f"price limit {max_price!r}: must be more than 0")
        now = self.clock()
        with self.db.write() as conn:
            stored = conn.execute(select(tasks.c.script).where(tasks.c.id == task_id)).scalar()
            if stored is None:
                raise InputError(f"no task with id {task_id} (errandbot library list shows "
                                 "them)")
            new_id = conn.execute(insert(standing_approvals).values(
                person=person, task_id=task_id, skills=json.dumps(skills),
                places=json.dumps(places), max_price=max_price, created_at=now,
                script_hash=script_hash(json.loads(stored)))
                .returning(standing_approvals.c.id)).scalar_one()
            conn.execute(insert(audit).values(
                at=now, user=person, action="approve", run_id=None, outcome="standing",
                detail=json.dumps({"standing_approval": new_id, "task_id": task_id,
                                   "skills": skills, "places": places,
                                   "max_price": max_price}, ensure_ascii=False)))
        return self.get(int(new_id))

    def get(self, approval_id: int) -> StandingApproval:
        """The approval ``approval_id``; ``InputError`` when there is none."""
        with self.db.read() as conn:
            row = conn.execute(select(standing_approvals)
                               .where(standing_approvals.c.id == approval_id)).first()
        if row is None:
            raise InputError(f"no standing approval {approval_id} "
                             "(errandbot approvals list shows them)")
        return _approval(row)

    def list(self, person: str | None = None, active: bool = True
             ) -> builtins.list[StandingApproval]:
        """The approvals (of ``person``), newest first; revoked ones only if not ``active``."""
        query = select(standing_approvals).order_by(standing_approvals.c.id.desc())
        if person is not None:
            query = query.where(standing_approvals.c.person == person)
        if active:
            query = query.where(standing_approvals.c.revoked_at.is_(None))
        with self.db.read() as conn:
            return [_approval(r) for r in conn.execute(query).all()]

    def revoke(self, approval_id: int, person: str | None = None) -> StandingApproval:
        """Revoke an approval (of ``person``, when given), and audit it."""
        found = self.get(approval_id)
        if person is not None and found.person != person:
            raise InputError(f"standing approval {approval_id} is not {person}'s")
        if found.revoked_at is not None:
            return found
        now = self.clock()
        with self.db.write() as conn:
            conn.execute(update(standing_approvals)
                         .where(standing_approvals.c.id == approval_id).values(revoked_at=now))
            conn.execute(insert(audit).values(
                at=now, user=found.person, action="approve", run_id=None, outcome="revoked",
                detail=json.dumps({"standing_approval": approval_id,
                                   "task_id": found.task_id})))
        return self.get(approval_id)

    def covering(self, person: str | None, task_id: int | None, skills: Iterable[str],
                 places: Iterable[str]) -> StandingApproval | None:
        """The person's active approval of the task that covers these skills and places and
        was given for the very script the task has now (same hash)."""
        if not person or task_id is None:
            return None
        with self.db.read() as conn:
            stored = conn.execute(select(tasks.c.script).where(tasks.c.id == task_id)).scalar()
        if stored is None:
            return None
        now_hash = script_hash(json.loads(stored))
        wanted_skills, wanted_places = builtins.list(skills), builtins.list(places)
        for approval in self.list(person):
            if approval.task_id == task_id and approval.script_hash == now_hash \
                    and approval.covers(wanted_skills, wanted_places):
                return approval
        return None

    def use(self, approval_id: int, person: str | None, run_id: str, outcome: str,
            **detail: Any) -> None:
        """Audit one use of approval ``approval_id`` for run ``run_id`` (``outcome``: ``used``
        for the plan, ``within`` for a step inside the limits, ``asked`` when the person is
        asked after all)."""
        with self.db.write() as conn:
            conn.execute(insert(audit).values(
                at=self.clock(), user=person, action="approve", run_id=run_id,
                outcome=outcome, detail=json.dumps({"standing_approval": approval_id,
                                                    **detail}, ensure_ascii=False,
                                                   default=str)))

    def active(self, approval_id: int) -> StandingApproval | None:
        """The approval if it is still in force, else None."""
        try:
            found = self.get(approval_id)
        except InputError:
            return None
        return found if found.revoked_at is None else None


def over_limit(approval: StandingApproval | None, skill: str, price: str | None,
               read: bool = True) -> str | None:
    """Why an approval-level step needs the person after all (revoked, another skill, or, for
    a step with a price to check (``read``: an item read on site, or any item bought, fixed
    in the task or not), a price above the ceiling or none read under one), else None."""
    if approval is None:
        return "the standing approval was revoked"
    if skill not in approval.skills:
        return f"{skill} is not in the standing approval"
    if approval.max_price is None or not read:
        return None
    value = price_value(price)
    if value is None:
        return f"no price was read, and the standing approval is up to {approval.max_price:g}"
    if value > approval.max_price:
        return f"{price} is above the standing approval's limit of {approval.max_price:g}"
    return None


def listing(db: Database, person: str) -> builtins.list[dict[str, Any]]:
    """The person's standing approvals in force, each with its task's instruction (the web
    page's list)."""
    from errandbot.store.models import tasks

    found = Approvals(db).list(person)
    ids = [a.task_id for a in found]
    with db.read() as conn:
        names = dict(conn.execute(select(tasks.c.id, tasks.c.instruction)
                                  .where(tasks.c.id.in_(ids))).all()) if ids else {}
    return [{**a.to_dict(), "instruction": names.get(a.task_id)} for a in found]


def revoke_for(db: Database, person: str, approval_id: int) -> dict[str, Any]:
    """Revoke the person's own standing approval ``approval_id`` (the web page's button); one
    of another person's is refused as one that does not exist (404), so ids reveal nothing."""
    from errandbot.web.service import NotFound

    store = Approvals(db)
    if not any(a.id == approval_id for a in store.list(person, active=False)):
        raise NotFound(f"no standing approval {approval_id} of {person}")
    return store.revoke(approval_id, person).to_dict()
