"""The web channel: the person is on a web page, so a run never blocks a thread waiting for them.

``confirm`` and ``choose`` raise ``WaitingForAnswer``: the run is stored ``waiting`` with its
question, the page shows it, and the answer comes back later through ``POST
/api/runs/{id}/answer``, which stores it in the durable runtime and resumes the run in a worker.
``notify`` forwards the runtime's progress (step, action, chosen, done) to the owner's open
WebSockets and writes every robot action to the audit log. Rejected alternative: a channel that
blocks its worker thread on a ``threading.Event`` until the answer arrives, which loses the
question when the process restarts and holds a thread per waiting person.

Each job runs on a fresh thread. A resume runs at once, at the server's normal CPU priority,
until its first event is out, so that what the person waits for after an answer comes first; the
rest of the job (moving, rendering the camera view, reading it), like recalling or planning a new
errand, is background work: it runs at a lower priority and only when it has one of a few turns
(``Turns``). The turns matter more than the priority: Python runs one thread at a time, and a
thread that wants to run waits for every other runnable thread in turn, so fifty errands working
at once would hold an answer up for seconds whatever their priority; with two turns it waits for
at most two. Rejected alternative: a process per job, which would load the models per job.

When the server is stopping, the channel stops its run at the next step (``ServerStopping``,
raised before the step is recorded as started, where a resume picks it up without repeating
anything).
"""

from __future__ import annotations

import contextlib
import os
import threading
from collections.abc import Callable, Iterator, Sequence
from typing import TYPE_CHECKING, Any

from errandbot.channels.base import Decision, Event, Question
from errandbot.errors import WaitingForAnswer

if TYPE_CHECKING:
    from errandbot.planner.base import NotDone

LOW_PRIORITY = 10
"""The nice value of the long part of a job and of the models' threads (the server's is 0)."""


def lower_priority() -> None:
    """Lower the calling thread's CPU priority (Linux keeps one per thread); else do nothing."""
    with contextlib.suppress(AttributeError, OSError):
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), LOW_PRIORITY)


class ServerStopping(Exception):
    """The server is stopping: the job ends here, its run left for the next start to resume."""


class Turns:
    """At most ``n`` threads do background work at once; a thread keeps its turn until it leaves.

    A job's thread takes a turn (waiting for one if need be) when it goes to the background and
    gives it back when the job stops; the turn belongs to the thread, so taking it twice is once.
    """

    def __init__(self, n: int = 2) -> None:
        """``n`` turns (at least one)."""
        self.n = max(1, n)
        self._free = threading.BoundedSemaphore(self.n)
        self._mine = threading.local()

    def take(self) -> None:
        """Lower this thread's priority and wait for a turn, unless it has one."""
        if getattr(self._mine, "held", False):
            return
        lower_priority()
        self._free.acquire()
        self._mine.held = True

    def give_back(self) -> None:
        """Give this thread's turn back, if it has one."""
        if getattr(self._mine, "held", False):
            self._mine.held = False
            self._free.release()

    @contextlib.contextmanager
    def lent(self) -> Iterator[None]:
        """Lend this thread's turn (if it has one) while it waits for something that needs no
        Python of its own (a model busy on its thread); take a turn again after."""
        if not getattr(self._mine, "held", False):
            yield
            return
        self.give_back()
        try:
            yield
        finally:
            self.take()


class WebChannel:
    """The channel of one run, owned by one person."""

    source = "web"
    """How answers through this channel are labelled in a run's answers log."""

    def __init__(self, run_id: str, publish: Callable[[dict[str, Any]], None],
                 on_action: Callable[[dict[str, Any]], None] | None = None,
                 background: Callable[[], None] = lower_priority,
                 stopping: Callable[[], bool] = lambda: False,
                 on_first_event: Callable[[], None] | None = None) -> None:
        """Publish the events of run ``run_id``; ``on_action`` sees each finished robot step;
        ``background()`` is called once, after the first event (``Turns.take``), and
        ``on_first_event()`` before it; a step does not start once ``stopping()``."""
        self.run_id = run_id
        self.publish = publish
        self.on_action = on_action
        self.background = background
        self.stopping = stopping
        self.on_first_event = on_first_event
        self.lowered = False

    def confirm(self, instruction: str, steps: list[str], eus: str,
                not_done: Sequence[NotDone] = ()) -> Decision:
        """The plan waits for the person's approval on the page (which shows ``not_done``
        from the stored script, in the plan question and the plan card)."""
        raise WaitingForAnswer("the plan needs the person's approval")

    def choose(self, question: Question) -> str:
        """The choice waits for the person on the page."""
        raise WaitingForAnswer(f"a choice for @{question.variable}@ is needed")

    def notify(self, event: Event) -> None:
        """Forward a progress event to the owner's pages (and robot actions to the audit)."""
        if self.on_first_event is not None:
            first, self.on_first_event = self.on_first_event, None
            first()
        if event.kind == "step" and self.stopping():
            raise ServerStopping(f"run {self.run_id} stops before its next step")
        if event.kind == "action" and self.on_action is not None:
            self.on_action(event.data)
        self.publish({"type": "event", "run_id": self.run_id, "kind": event.kind,
                      "data": event.data})
        if not self.lowered:
            self.lowered = True
            self.background()
