"""The web channel: the person is on a web page, so a run never blocks a thread waiting for them.

``confirm`` and ``choose`` raise ``WaitingForAnswer``: the run is stored ``waiting`` with its
question, the page shows it, and the answer comes back later through ``POST
/api/runs/{id}/answer``, which stores it in the durable runtime and resumes the run in a worker.
``notify`` forwards the runtime's progress (step, action, chosen, done) to the owner's open
WebSockets and writes every robot action to the audit log. Rejected alternative: a channel that
blocks its worker thread on a ``threading.Event`` until the answer arrives, which loses the
question when the process restarts and holds a thread per waiting person.

Each job runs on a fresh thread. A resume runs at the server's normal CPU priority until its
first event is out, so that what the person waits for after an answer comes first; the rest of
the job (moving, rendering the camera view, reading it) then runs at a lower priority and yields
the CPU to other people's answers, as does recalling or planning a new errand.
"""

from __future__ import annotations

import contextlib
import os
import threading
from collections.abc import Callable
from typing import Any

from errandbot.channels.base import Decision, Event, Question
from errandbot.errors import WaitingForAnswer

LOW_PRIORITY = 10
"""The nice value of the long part of a job and of the models' threads (the server's is 0)."""


def lower_priority() -> None:
    """Lower the calling thread's CPU priority (Linux keeps one per thread); else do nothing."""
    with contextlib.suppress(AttributeError, OSError):
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), LOW_PRIORITY)


class WebChannel:
    """The channel of one run, owned by one person."""

    source = "web"
    """How answers through this channel are labelled in a run's answers log."""

    def __init__(self, run_id: str, publish: Callable[[dict[str, Any]], None],
                 on_action: Callable[[dict[str, Any]], None] | None = None) -> None:
        """Publish the events of run ``run_id``; ``on_action`` sees each finished robot step."""
        self.run_id = run_id
        self.publish = publish
        self.on_action = on_action
        self.lowered = False

    def confirm(self, instruction: str, steps: list[str], eus: str) -> Decision:
        """The plan waits for the person's approval on the page."""
        raise WaitingForAnswer("the plan needs the person's approval")

    def choose(self, question: Question) -> str:
        """The choice waits for the person on the page."""
        raise WaitingForAnswer(f"a choice for @{question.variable}@ is needed")

    def notify(self, event: Event) -> None:
        """Forward a progress event to the owner's pages (and robot actions to the audit)."""
        if event.kind == "action" and self.on_action is not None:
            self.on_action(event.data)
        self.publish({"type": "event", "run_id": self.run_id, "kind": event.kind,
                      "data": event.data})
        if not self.lowered:
            self.lowered = True
            lower_priority()
