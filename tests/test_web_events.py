"""The event hub (``errandbot.web.events``) and the web channel on a real asyncio loop, fed from
worker threads as the server does."""

from __future__ import annotations

import asyncio
import json
import threading
import time
from collections.abc import Callable

import pytest

from errandbot.channels.base import Event, Question
from errandbot.errors import WaitingForAnswer
from errandbot.options import Option
from errandbot.web.channel import Turns, WebChannel
from errandbot.web.events import EventHub


def test_messages_reach_only_their_person() -> None:
    async def main() -> tuple[list[str], bool]:
        hub = EventHub()
        hub.bind(asyncio.get_running_loop())
        alice, bob = hub.subscribe(1), hub.subscribe(2)
        channel = WebChannel("run1", lambda m: hub.publish(1, m))
        worker = threading.Thread(target=lambda: [
            channel.notify(Event("step", {"index": i})) for i in range(3)])
        worker.start()
        worker.join()
        got = [await asyncio.wait_for(alice.queue.get(), 5) for _ in range(3)]
        await asyncio.sleep(0.05)
        hub.unsubscribe(alice)
        hub.unsubscribe(bob)
        return [t for t in got if t], bob.queue.empty() and hub.connections() == 0

    got, bob_empty = asyncio.run(main())
    data = [json.loads(t) for t in got]
    assert [d["data"]["index"] for d in data] == [0, 1, 2]
    assert all(d["run_id"] == "run1" and d["kind"] == "step" for d in data)
    assert bob_empty


def test_a_client_that_stops_reading_is_dropped() -> None:
    async def main() -> list[str | None]:
        hub = EventHub(queue_size=3)
        hub.bind(asyncio.get_running_loop())
        sub = hub.subscribe(7)
        for i in range(5):
            hub.publish(7, {"i": i})
        await asyncio.sleep(0.05)
        return [sub.queue.get_nowait() for _ in range(sub.queue.qsize())]

    assert asyncio.run(main()) == [None]


def test_the_channel_never_blocks_for_the_person() -> None:
    channel = WebChannel("run1", lambda m: None)
    with pytest.raises(WaitingForAnswer):
        channel.confirm("x", ["Go to the Subway"], "")
    with pytest.raises(WaitingForAnswer, match="@food@"):
        channel.choose(Question("food", "Which food?", [Option("Egg")]))


def test_background_work_takes_turns() -> None:
    turns = Turns(2)
    lock = threading.Lock()
    running = [0]
    most = [0]

    def job() -> None:
        turns.take()
        turns.take()  # a thread that has a turn keeps it: taking it again is once
        with lock:
            running[0] += 1
            most[0] = max(most[0], running[0])
        time.sleep(0.05)
        with lock:
            running[0] -= 1
        turns.give_back()
        turns.give_back()

    threads = [threading.Thread(target=job) for _ in range(6)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(10)
    assert not any(t.is_alive() for t in threads)
    assert most[0] == 2


def test_the_channel_goes_to_the_background_after_its_first_event() -> None:
    calls: list[str] = []
    sent: list[dict[str, object]] = []
    channel = WebChannel("run1", sent.append, background=lambda: calls.append("background"))
    channel.notify(Event("step", {"index": 0}))
    assert calls == ["background"] and sent[0]["kind"] == "step"
    channel.notify(Event("step", {"index": 1}))
    assert calls == ["background"]


def test_a_job_waiting_for_a_model_lends_its_turn() -> None:
    from errandbot.web.workers import OnOneThread

    turns = Turns(1)
    release = threading.Event()

    class Model:
        def read(self) -> str:
            release.wait(10)
            return "read"

    model = OnOneThread(Model, "model", turns)
    got: list[str] = []

    def job() -> None:
        turns.take()
        got.append(model.read())
        got.append("job went on")   # it has a turn again here
        turns.give_back()

    waiting = threading.Thread(target=job)
    waiting.start()
    other_ran = threading.Event()

    def other() -> None:
        turns.take()        # free: the first job lent its turn while the model works
        other_ran.set()
        turns.give_back()

    second = threading.Thread(target=other)
    second.start()
    assert other_ran.wait(10), "the turn was not lent while the model worked"
    release.set()
    waiting.join(10)
    second.join(10)
    assert got == ["read", "job went on"]


def test_a_call_given_up_frees_the_queue_for_the_next() -> None:
    """A caller inside ``abandon_when`` stops waiting once its check raises: a call still in
    the queue is never run, a running one finishes unheard on its thread, and the calls after
    it are served at once by a fresh part on a fresh thread."""
    from errandbot.web.workers import OnOneThread, abandon_when

    release = threading.Event()
    made: list[int] = []
    ran: list[str] = []

    class Model:
        def __init__(self) -> None:
            made.append(threading.get_ident())

        def plan(self, text: str) -> str:
            ran.append(text)
            if text == "slow":
                release.wait(30)
            return f"planned {text}"

    model = OnOneThread(Model, "planner")
    deadline = time.monotonic() + 0.5

    def over_budget(started: float | None) -> None:
        if started is not None and time.monotonic() > deadline:
            raise TimeoutError("over budget")

    def cancelled(started: float | None) -> None:
        raise InterruptedError("cancelled")

    errors: list[str] = []

    def give_up(text: str, check: Callable[[float | None], None]) -> None:
        try:
            with abandon_when(check):
                model.plan(text)
        except (TimeoutError, InterruptedError) as exc:
            errors.append(f"{text}: {exc}")

    slow = threading.Thread(target=give_up, args=("slow", over_budget))
    slow.start()
    while not ran:
        time.sleep(0.01)
    queued = threading.Thread(target=give_up, args=("queued", cancelled))
    queued.start()
    queued.join(5)
    slow.join(5)
    assert errors == ["queued: cancelled", "slow: over budget"]
    assert ran == ["slow"]  # the queued one was dropped, never run
    started = time.monotonic()
    assert model.plan("next") == "planned next"  # a fresh part, while the slow one still works
    assert time.monotonic() - started < 5 and len(made) == 2 and made[0] != made[1]
    release.set()
    assert model.plan("after") == "planned after" and ran == ["slow", "next", "after"]
