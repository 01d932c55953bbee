"""The person's effort: every action the person took for a run, with when it was asked and done.

An intervention is one of ``KINDS``: approving, rejecting or correcting a plan, choosing an
option, placing an object, typing a value, asking to look again, cancelling. Each is written in
the same transaction as the answer it records (``RunStore.answer``, ``RunJournal.answered``,
``RunStore.place``), or right after the run is stored for a plan approved before it
(``errands.errand``), so that ``runs show`` and ``benchmarks/taps.py`` count what the person
really did. ``waited`` is how long the person waited for that question since their previous
action (or since sending the errand): the time a busy person must keep an eye on the phone.
A choice made for the person ("the usual", skip-choice on) is not an intervention.

Design decision: a table of its own, appended to, rather than a count derived from the
``answers`` log, which holds rejected and duplicate answers and knows nothing of plans approved
before the run existed or of placements. Rejected alternative: counting the channel's calls in
memory, which a crash or an answer given later through ``runs answer`` would lose.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from sqlalchemy import Connection, func, insert, select

from errandbot.store.models import interventions, runs

KINDS = ("approve", "reject", "correct", "choose", "place", "type", "look again", "cancel")
"""What the person may have done."""

NOT_THE_PERSON = frozenset({"usual", "standing"})
"""Answer sources that are made for the person, not by them (no intervention)."""


@dataclass(frozen=True)
class Intervention:
    """One action of the person, for the record and the run's JSON."""

    kind: str
    source: str
    asked_at: float
    at: float
    waited: float
    question_id: str | None = None
    variable: str | None = None
    item: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"kind": self.kind, "source": self.source, "question_id": self.question_id,
                "variable": self.variable, "item": self.item, "asked_at": self.asked_at,
                "at": self.at, "waited": round(self.waited, 3)}


def answer_kind(options: Sequence[dict[str, Any]], item: str) -> str:
    """The kind of an answer that picked ``item`` among a question's stored ``options``: a
    control of a look that found nothing ("look again", "cancel"), a typed value, or a choice."""
    controls = {str(o.get("item")): str(o.get("action")) for o in options if o.get("action")}
    if item in controls:
        return "look again" if controls[item] == "look" else "cancel"
    return "type" if controls else "choose"


def _last_action(conn: Connection, run_id: str) -> float | None:
    """When the person last acted for the run, else when the errand was sent."""
    last = conn.execute(select(func.max(interventions.c.at))
                        .where(interventions.c.run_id == run_id)).scalar()
    if last is not None:
        return float(last)
    row = conn.execute(select(runs.c.sent_at, runs.c.created_at)
                       .where(runs.c.run_id == run_id)).first()
    if row is None:
        return None
    return float(row.sent_at if row.sent_at is not None else row.created_at)


def add(conn: Connection, run_id: str, kind: str, source: str, asked_at: float, at: float,
        question_id: str | None = None, variable: str | None = None,
        item: str | None = None, waited: float | None = None) -> Intervention | None:
    """Record one action of the person in the caller's write transaction ``conn`` (nothing for
    a source that is not the person, ``NOT_THE_PERSON``); ``waited`` defaults to the time from
    the person's previous action (or the sending) to ``asked_at``."""
    if kind not in KINDS:
        raise ValueError(f"unknown intervention {kind!r}")
    if source in NOT_THE_PERSON:
        return None
    if waited is None:
        since = _last_action(conn, run_id)
        waited = max(0.0, asked_at - since) if since is not None else 0.0
    conn.execute(insert(interventions).values(
        run_id=run_id, kind=kind, question_id=question_id, variable=variable, item=item,
        source=source, asked_at=asked_at, at=at, waited=waited))
    return Intervention(kind, source, asked_at, at, waited, question_id, variable, item)


def of_run(conn: Connection, run_id: str) -> list[Intervention]:
    """The run's interventions, oldest first."""
    rows = conn.execute(select(interventions).where(interventions.c.run_id == run_id)
                        .order_by(interventions.c.id)).all()
    return [Intervention(r.kind, r.source, float(r.asked_at), float(r.at), float(r.waited),
                         r.question_id, r.variable, r.item) for r in rows]


def summary(done: Sequence[Intervention]) -> dict[str, Any]:
    """The run's effort: how many actions, of which kinds, and the seconds waited in all."""
    kinds: dict[str, int] = {}
    for one in done:
        kinds[one.kind] = kinds.get(one.kind, 0) + 1
    return {"count": len(done), "kinds": kinds,
            "waiting_s": round(sum(one.waited for one in done), 3)}
