"""Live events: from the worker threads that run errands to each person's open WebSockets.

A run's channel (``web.channel.WebChannel``) publishes from a worker thread; the hub hands each
message to the event loop with ``call_soon_threadsafe`` and puts it on the queue of every
connection of the run's owner, and only theirs. Messages are serialised once, in the publishing
thread. A connection whose queue is full (a client that stopped reading) is dropped rather than
let the server's memory grow; the page re-reads the run's state when it reconnects, so a dropped
event loses nothing. Design decision: events are a notification, the database is the state: the
page re-reads ``GET /api/runs/{id}`` on each event for that run, so a reload, a second tab or a
missed event all show the same thing. Rejected alternative: replaying an event history to late
subscribers, a second source of truth beside the durable runs.

Each connection remembers the hash of the token it logged in with, so that the server can close
the connections whose token was revoked or replaced since (``close_tokens``).
"""

from __future__ import annotations

import asyncio
import json
import time
from typing import Any

QUEUE_SIZE = 1000
"""Messages a connection may have waiting before it is dropped."""


SLOW = (1013, "too slow; reconnect")
"""Close code and reason of a connection whose queue overflowed."""


class Subscription:
    """One WebSocket's queue of messages (JSON text), or None once it must close (with the code
    and reason in ``closing``)."""

    def __init__(self, user_id: int, size: int = QUEUE_SIZE, token_hash: str | None = None
                 ) -> None:
        """A subscription for ``user_id`` holding at most ``size`` waiting messages, logged in
        with the token whose hash is ``token_hash``."""
        self.user_id = user_id
        self.token_hash = token_hash
        self.queue: asyncio.Queue[str | None] = asyncio.Queue(size)
        self.dropped = False
        self.closing: tuple[int, str] = SLOW

    def close(self, code: int, reason: str) -> None:
        """Drop what waits and tell the connection to close with ``code`` and ``reason``."""
        if self.dropped:
            return
        self.dropped = True
        self.closing = (code, reason)
        while not self.queue.empty():
            self.queue.get_nowait()
        self.queue.put_nowait(None)


class EventHub:
    """Routes messages to the connections of one person."""

    def __init__(self, queue_size: int = QUEUE_SIZE) -> None:
        """An empty hub; ``bind`` it to the server's event loop before publishing."""
        self.queue_size = queue_size
        self._subs: dict[int, set[Subscription]] = {}
        self._loop: asyncio.AbstractEventLoop | None = None

    def bind(self, loop: asyncio.AbstractEventLoop) -> None:
        """Deliver on ``loop`` (the server's)."""
        self._loop = loop

    def subscribe(self, user_id: int, token_hash: str | None = None) -> Subscription:
        """A new subscription to ``user_id``'s messages, logged in with the token whose hash is
        ``token_hash`` (call on the event loop)."""
        sub = Subscription(user_id, self.queue_size, token_hash)
        self._subs.setdefault(user_id, set()).add(sub)
        return sub

    def unsubscribe(self, sub: Subscription) -> None:
        """Stop delivering to ``sub`` (call on the event loop)."""
        subs = self._subs.get(sub.user_id)
        if subs is not None:
            subs.discard(sub)
            if not subs:
                del self._subs[sub.user_id]

    def connections(self, user_id: int | None = None) -> int:
        """How many connections are subscribed (to ``user_id``, or in all)."""
        if user_id is not None:
            return len(self._subs.get(user_id, ()))
        return sum(len(s) for s in self._subs.values())

    def token_hashes(self) -> set[str]:
        """The token hashes the open connections logged in with (call on the event loop)."""
        return {sub.token_hash for subs in self._subs.values() for sub in subs
                if sub.token_hash is not None and not sub.dropped}

    def close_tokens(self, hashes: set[str], code: int, reason: str) -> int:
        """Close every connection logged in with one of ``hashes``; how many (call on the
        event loop)."""
        closed = 0
        for subs in list(self._subs.values()):
            for sub in list(subs):
                if sub.token_hash in hashes and not sub.dropped:
                    sub.close(code, reason)
                    closed += 1
        return closed

    def publish(self, user_id: int, message: dict[str, Any]) -> None:
        """Send ``message`` to every connection of ``user_id``; safe from any thread."""
        loop = self._loop
        if loop is None or loop.is_closed():
            return
        message.setdefault("at", time.time())
        text = json.dumps(message, ensure_ascii=False, default=str)
        try:
            loop.call_soon_threadsafe(self._deliver, user_id, text)
        except RuntimeError:
            pass

    def _deliver(self, user_id: int, text: str) -> None:
        for sub in list(self._subs.get(user_id, ())):
            if sub.dropped:
                continue
            try:
                sub.queue.put_nowait(text)
            except asyncio.QueueFull:
                sub.close(*SLOW)
