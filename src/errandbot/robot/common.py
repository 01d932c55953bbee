"""What every robot backend shares: the idempotent action log and the floors a route passes.

A resumed run re-issues its unfinished step with the same idempotency key (run id and step), so
each backend keeps a log of its actions and answers a key it already finished from the log
instead of acting again (``replayed`` in the detail). Failed tries under a key are counted, so
a backend that names its goals after the key (ROS 1: ``KEY``, ``KEY#2``, ...) never reuses one.
The log is what ``state()`` saves with the run, so it has one entry shape for every backend:
``action``, ``args``, ``key``, ``ok``, ``at`` (where the robot was), ``attempt`` (1 for the
first try under a key), ``detail``, ``error``, and whatever the backend adds (``goal_id``).

Design decision: the log is a list (of JSON-ready dicts) with these methods, so a saved state
is plain data and a test can read ``robot.log`` as it reads any list. Rejected alternative: a
log per backend, which had drifted (one counted failed tries, the other did not).
"""

from __future__ import annotations

import copy
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

from errandbot.robot.base import ActionResult

if TYPE_CHECKING:
    from errandbot.places import Leg


class ActionLog(list[dict[str, Any]]):
    """The actions a robot carried out, oldest first, one JSON-ready dict each."""

    def __init__(self, entries: Iterable[dict[str, Any]] = ()) -> None:
        """A log holding copies of ``entries`` (a saved state's ``log``)."""
        super().__init__(copy.deepcopy(list(entries)))

    def replay(self, action: str, key: str | None) -> ActionResult | None:
        """What to answer instead of acting: the result of ``action`` already finished under
        ``key`` (its detail marked ``replayed``), a failure if ``key`` finished another action,
        or None (act: no key, or no finished action under it)."""
        if key is None:
            return None
        for entry in self:
            if entry["key"] == key and entry["ok"]:
                if entry["action"] != action:
                    return ActionResult(False, error=f"key {key!r} was already used for "
                                        f"{entry['action']!r}, not {action!r}")
                detail = copy.deepcopy(entry["detail"])
                detail["replayed"] = True
                return ActionResult(True, detail)
        return None

    def failed_tries(self, key: str | None) -> int:
        """How many tries under ``key`` failed so far (0 without a key)."""
        if key is None:
            return 0
        return sum(1 for entry in self if entry["key"] == key and not entry["ok"])

    def record(self, action: str, args: dict[str, Any], key: str | None, at: str,
               result: ActionResult, **extra: Any) -> None:
        """Add one try of ``action`` at ``at``, numbered after the failed tries before it."""
        self.append({"action": action, "args": copy.deepcopy(args), "key": key,
                     "ok": result.ok, "at": at, "attempt": self.failed_tries(key) + 1,
                     **extra, "detail": copy.deepcopy(result.detail), "error": result.error})


def route_floors(start_floor: str, legs: Iterable[Leg]) -> list[str]:
    """The floors a route passes, in order: ``start_floor``, then each floor a leg arrives on
    that differs from the last one (an elevator ride)."""
    floors = [start_floor]
    for leg in legs:
        if leg.to_floor and leg.to_floor != floors[-1]:
            floors.append(leg.to_floor)
    return floors
