"""The server's shared parts on threads: a part behind one lock (``Serialized``), and a model on
a thread of its own whose calls the caller can give up on (``OnOneThread``, ``abandon_when``).

A job planning an errand waits for the planner's thread; while it waits it checks, a few times a
second, whether it should stop waiting (``abandon_when``: the errand was cancelled, its time
budget is spent, the server is stopping). If it stops, the call is dropped from the queue if it
has not started, and otherwise left to finish on its thread with its result thrown away, while
a fresh thread with a part of its own takes the queue over, so that the next person's plan does
not wait for the abandoned one. Design decision: abandon the wait, not the call, because a model
call (llama.cpp's decode, an HTTP request in flight) cannot be interrupted safely from another
thread. Rejected alternative: one process per plan, killed on abandonment, which would load the
model once per errand.
"""

from __future__ import annotations

import contextlib
import logging
import queue
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Future
from concurrent.futures import TimeoutError as FutureTimeout
from dataclasses import dataclass, field
from typing import Any

from errandbot.web.channel import Turns, lower_priority

log = logging.getLogger("errandbot.web")

POLL_S = 0.1
"""How often a caller that may abandon its call checks whether it should."""

Check = Callable[[float | None], None]
"""``check(started)``: raise to abandon the call (``started``: when it began running, or None
while it waits in the queue)."""

_checks = threading.local()


@contextlib.contextmanager
def abandon_when(check: Check) -> Iterator[None]:
    """While the block runs, calls this thread makes to an ``OnOneThread`` part are given up as
    soon as ``check`` raises (the exception reaches the caller)."""
    previous = getattr(_checks, "check", None)
    _checks.check = check
    try:
        yield
    finally:
        _checks.check = previous


class Serialized:
    """An object whose method calls all take one lock: for a part that is not thread-safe
    (the task library's in-memory index, a model) shared by the server's worker threads."""

    def __init__(self, target: Any, lock: threading.RLock | None = None) -> None:
        """Wrap ``target``; calls hold ``lock`` (a new one by default)."""
        object.__setattr__(self, "_target", target)
        object.__setattr__(self, "_lock", lock or threading.RLock())

    def __getattr__(self, name: str) -> Any:
        """The target's attribute; a method comes back wrapped in the lock."""
        value = getattr(self._target, name)
        if not callable(value):
            return value
        lock = self._lock

        def call(*args: Any, **kwargs: Any) -> Any:
            with lock:
                return value(*args, **kwargs)

        return call


@dataclass
class _Call:
    """One call waiting for, or running on, a part's thread."""

    name: str
    args: tuple[Any, ...]
    kwargs: dict[str, Any]
    future: Future[Any] = field(default_factory=Future)
    started: float | None = None
    abandoned: bool = False
    replacement: Future[Any] | None = None
    """The part of the thread that took the queue over when this call was given up."""


class OnOneThread:
    """A part (a model) made and called on a thread of its own, of lower CPU priority.

    Calls from any thread wait their turn on that thread, so the part is never used by two
    threads at once, and the threads it creates for inference (ONNX Runtime's, llama.cpp's)
    inherit its priority (Linux keeps a nice value per thread): a model busy reading a menu
    yields the CPU to answers and live events. Where the priority cannot be lowered it is left.
    A call made inside ``abandon_when`` can be given up (see the module's docstring); then a new
    thread with a new part (``make()`` again) serves the calls that follow. The threads are
    daemons: a server that stops does not wait for a model busy with an abandoned call.
    """

    def __init__(self, make: Callable[[], Any], name: str = "model",
                 turns: Turns | None = None) -> None:
        """Make the part with ``make()`` on the new thread; a caller holding one of ``turns``
        lends it while it waits for its call (the model's thread runs no job's Python)."""
        object.__setattr__(self, "_make", make)
        object.__setattr__(self, "_name", name)
        object.__setattr__(self, "_turns", turns)
        object.__setattr__(self, "_calls", queue.SimpleQueue())
        object.__setattr__(self, "_target", self._worker().result())

    def _worker(self) -> Future[Any]:
        """Start a thread that makes a part and serves the queue; the future of its part."""
        made: Future[Any] = Future()
        threading.Thread(target=self._serve, args=(made,), name=self._name, daemon=True).start()
        return made

    def _serve(self, made: Future[Any]) -> None:
        lower_priority()
        try:
            target = self._make()
        except BaseException as exc:  # handed to whoever waits for the part
            made.set_exception(exc)
            return
        made.set_result(target)
        calls: queue.SimpleQueue[_Call] = self._calls
        while True:
            call = calls.get()
            if not call.future.set_running_or_notify_cancel():
                continue  # given up before it started
            call.started = time.monotonic()
            try:
                result = getattr(target, call.name)(*call.args, **call.kwargs)
            except BaseException as exc:  # the caller's to handle, if it still waits
                call.future.set_exception(exc)
            else:
                call.future.set_result(result)
            fresh = call.replacement
            if call.abandoned and fresh is not None and fresh.exception() is None:
                return  # a fresh thread serves the queue now; this one and its part are done

    def _abandon(self, call: _Call) -> None:
        """Give ``call`` up: drop it if it has not started, else let a fresh thread (with a
        part of its own) serve the queue while this call finishes unheard."""
        if call.future.cancel() or call.future.done():
            return
        fresh = self._worker()
        call.replacement = fresh
        call.abandoned = True

        def report() -> None:
            if fresh.exception() is not None:  # the old thread goes on serving the queue
                log.error("a fresh %s could not be made: %s", self._name, fresh.exception())

        fresh.add_done_callback(lambda _: report())

    def __getattr__(self, name: str) -> Any:
        """The part's attribute; a method comes back as a call on the part's thread."""
        value = getattr(self._target, name)
        if not callable(value):
            return value
        turns = self._turns

        def call(*args: Any, **kwargs: Any) -> Any:
            waiting = _Call(name, args, kwargs)
            self._calls.put(waiting)
            check: Check | None = getattr(_checks, "check", None)
            with turns.lent() if turns is not None else contextlib.nullcontext():
                return self._wait(waiting, check)

        return call

    def _wait(self, call: _Call, check: Check | None) -> Any:
        if check is None:
            return call.future.result()
        while True:
            try:
                return call.future.result(timeout=POLL_S)
            except FutureTimeout:
                pass
            try:
                check(call.started)
            except BaseException:
                self._abandon(call)
                raise
