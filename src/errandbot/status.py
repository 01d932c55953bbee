"""Where a run stands: the one set of run statuses, shared by the runtime, the store, the
command line, the web server and (through ``GET /api/meta``) the page.

A run stored in the database is ``running``, ``waiting`` (for the person), ``waiting-expired``
(its question timed out, the robot idle), or finished: ``succeeded``, ``failed`` or
``cancelled``. An errand posted over HTTP is ``planning`` until its run is stored, ``refused``
if it never gets there, and ``corrected`` once a corrected plan replaced it.

Design decision: a ``StrEnum``, so a status is still the plain string stored in the database and
sent as JSON (``RunStatus.WAITING == "waiting"``), while Python names it once. Rejected
alternative: a ``Literal`` type, which names the strings but gives the page nothing to read.
"""

from __future__ import annotations

from enum import StrEnum


class RunStatus(StrEnum):
    """The status of a run (and of an errand the web server is still planning)."""

    RUNNING = "running"
    WAITING = "waiting"
    WAITING_EXPIRED = "waiting-expired"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"
    PLANNING = "planning"
    """Web only: posted, not yet stored as a run."""
    REFUSED = "refused"
    """Web only: planning refused the errand (or the server stopped while planning)."""
    CORRECTED = "corrected"
    """Web only: the person corrected the plan; a new run replaced this one."""


FINISHED = frozenset({RunStatus.SUCCEEDED, RunStatus.FAILED, RunStatus.CANCELLED})
"""Statuses a run does not leave."""

WAITING = frozenset({RunStatus.WAITING, RunStatus.WAITING_EXPIRED})
"""Statuses of a run that is stopped for an answer (the robot idle)."""

ACTIVE = frozenset({RunStatus.RUNNING, RunStatus.WAITING})
"""Statuses of a run a restarted server picks up again."""

OPEN = frozenset({RunStatus.PLANNING, RunStatus.RUNNING} | WAITING)
"""Statuses of an errand that can still be cancelled (the page offers Cancel)."""


def meta() -> dict[str, object]:
    """The statuses as the page reads them (``GET /api/meta``): each by name, and which are
    finished and which are open."""
    return {"statuses": {s.name: s.value for s in RunStatus},
            "finished": sorted(FINISHED), "open": sorted(OPEN)}
