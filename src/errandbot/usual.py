"""The usual: what a person has chosen for a stored task's variable, again and again.

A person's usual for a task's variable is the item they chose (an intervention of kind
``choose``) at least ``USUAL_AFTER`` times in their runs of that task, and more often than any
other. The runtime offers it first and marks it, the person may answer "the usual", and with
the task's skip setting on (``errandbot usual skip TASK on``) the robot chooses it unasked and
says what it chose, but only when it is among the options the image verified this time;
otherwise the person is asked as always.

Design decision: the usual is counted from the interventions, so it is exactly what the person
did, and a choice the robot made for them does not reinforce itself; nor does a choice their
assistant made over MCP (source ``mcp``), which is not the person's own. Rejected alternative: a
stored "favourite" the person sets by hand, one more thing to keep up to date from a phone.
"""

from __future__ import annotations

import builtins
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from sqlalchemy import func, insert, select, update

from errandbot.runtime import Usual
from errandbot.store import Database
from errandbot.store.models import interventions, runs, task_settings

USUAL_AFTER = 3
"""Times the same item must have been chosen before it is the usual."""

ASSISTANT_SOURCES = ("mcp",)
"""Answer sources of the person's assistant, whose choices do not make the usual."""


@dataclass(frozen=True)
class UsualChoice:
    """A person's usual item for one variable of one stored task."""

    task_id: int
    variable: str
    item: str
    times: int
    skip: bool

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"task_id": self.task_id, "variable": self.variable, "item": self.item,
                "times": self.times, "skip": self.skip}


class Usuals:
    """The usual choices and the skip settings in one database."""

    def __init__(self, db: Database, clock: Callable[[], float] = time.time) -> None:
        """Use ``db``."""
        self.db = db
        self.clock = clock

    def _counts(self, person: str, task_id: int | None = None
                ) -> dict[tuple[int, str], list[tuple[str, int]]]:
        query = (select(runs.c.task_id, interventions.c.variable, interventions.c.item,
                        func.count().label("n"))
                 .join(runs, runs.c.run_id == interventions.c.run_id)
                 .where(runs.c.person == person, interventions.c.kind == "choose",
                        interventions.c.source.not_in(ASSISTANT_SOURCES),
                        runs.c.task_id.is_not(None), interventions.c.item.is_not(None))
                 .group_by(runs.c.task_id, interventions.c.variable, interventions.c.item))
        if task_id is not None:
            query = query.where(runs.c.task_id == task_id)
        counts: dict[tuple[int, str], list[tuple[str, int]]] = {}
        with self.db.read() as conn:
            for row in conn.execute(query).all():
                counts.setdefault((int(row.task_id), str(row.variable)), []).append(
                    (str(row.item), int(row.n)))
        return counts

    @staticmethod
    def _top(items: list[tuple[str, int]]) -> tuple[str, int] | None:
        ranked = sorted(items, key=lambda pair: (-pair[1], pair[0]))
        if not ranked or ranked[0][1] < USUAL_AFTER:
            return None
        if len(ranked) > 1 and ranked[1][1] == ranked[0][1]:
            return None  # a tie is no usual
        return ranked[0]

    def skip(self, person: str, task_id: int) -> bool:
        """Whether the person's usual is chosen unasked for this task."""
        with self.db.read() as conn:
            value = conn.execute(select(task_settings.c.skip_choice).where(
                task_settings.c.person == person, task_settings.c.task_id == task_id)).scalar()
        return bool(value)

    def set_skip(self, person: str, task_id: int, on: bool) -> None:
        """Turn skip-choice on or off for the person's task."""
        now = self.clock()
        with self.db.write() as conn:
            done = conn.execute(update(task_settings).where(
                task_settings.c.person == person, task_settings.c.task_id == task_id)
                .values(skip_choice=on, updated_at=now)).rowcount
            if not done:
                conn.execute(insert(task_settings).values(person=person, task_id=task_id,
                                                          skip_choice=on, updated_at=now))

    def list(self, person: str) -> builtins.list[UsualChoice]:
        """The person's usual choices, by task and variable."""
        found = []
        for (task_id, variable), items in sorted(self._counts(person).items()):
            top = self._top(items)
            if top is not None:
                found.append(UsualChoice(task_id, variable, top[0], top[1],
                                         self.skip(person, task_id)))
        return found

    def for_run(self, person: str | None, task_id: int | None,
                variables: Iterable[str]) -> dict[str, Usual]:
        """The runtime's usual per variable of a run of the person's task (empty if none)."""
        if not person or task_id is None:
            return {}
        counts = self._counts(person, task_id)
        skip = self.skip(person, task_id)
        usual: dict[str, Usual] = {}
        for variable in variables:
            top = self._top(counts.get((task_id, variable), []))
            if top is not None:
                usual[variable] = Usual(top[0], skip)
        return usual
