"""Rate limits per person: a token bucket for each (person, kind of request).

``RATE`` strings are ``COUNT/SECONDS`` ("10/60": ten errands a minute, all ten at once if the
bucket is full). Defaults: errands 10/60, answers 60/60, failed logins per client address 20/60;
``ERRANDBOT_RATE_ERRANDS``, ``ERRANDBOT_RATE_ANSWERS`` and ``ERRANDBOT_RATE_AUTH`` override them.
Design decision: in memory, in the server process, because the limits protect this process's
robot and workers and a restart that forgets them loses nothing. Rejected alternative: counting
in the database, one more write on every request, for limits that need no durability.

Request bodies are bounded too (``read_body``: ``MAX_BODY`` bytes unless ``serve.max_body``
says otherwise), from ``Content-Length`` before a byte is read and again while the body streams
in, so a client that sends no length or lies about it is cut off at the limit as well.
"""

from __future__ import annotations

import math
import os
import threading
import time
from collections.abc import Awaitable, Callable
from dataclasses import dataclass
from typing import Any

from errandbot.errors import InputError

DEFAULTS = {"errands": "10/60", "answers": "60/60", "auth": "20/60"}
"""Kind of request -> default rate."""


@dataclass(frozen=True)
class Rate:
    """``count`` requests per ``seconds``, with bursts of up to ``count``."""

    count: int
    seconds: float

    @classmethod
    def parse(cls, text: str, what: str = "rate") -> Rate:
        """``"10/60"`` -> ``Rate(10, 60.0)``; a bad string is an ``InputError``."""
        count, sep, seconds = text.strip().partition("/")
        try:
            rate = cls(int(count), float(seconds)) if sep else None
        except ValueError:
            rate = None
        if rate is None or rate.count < 1 or not rate.seconds > 0 or math.isinf(rate.seconds):
            raise InputError(f"{what} {text!r}: expected COUNT/SECONDS, e.g. 10/60")
        return rate


def rates_from_env(configured: dict[str, str | None] | None = None) -> dict[str, Rate]:
    """The rates in force: the defaults, then ``configured`` (kind -> ``COUNT/SECONDS``, from
    the configuration's ``[serve]``), then ``ERRANDBOT_RATE_<KIND>``."""
    given = configured or {}
    out = {}
    for kind, default in DEFAULTS.items():
        env = f"ERRANDBOT_RATE_{kind.upper()}"
        if os.environ.get(env):
            out[kind] = Rate.parse(os.environ[env], env)
        elif given.get(kind):
            out[kind] = Rate.parse(str(given[kind]), f"serve.rate_{kind}")
        else:
            out[kind] = Rate.parse(default)
    return out


class RateLimiter:
    """Token buckets keyed by (kind, who)."""

    def __init__(self, rates: dict[str, Rate],
                 clock: Callable[[], float] = time.monotonic) -> None:
        """Use ``rates`` (kind -> rate); ``clock`` gives the time in seconds (monotonic)."""
        self.rates = dict(rates)
        self.clock = clock
        self._buckets: dict[tuple[str, str], tuple[float, float]] = {}
        self._lock = threading.Lock()

    def take(self, kind: str, who: str) -> float:
        """Spend one request of ``kind`` for ``who``: 0.0 if allowed, else the seconds to wait."""
        rate = self.rates[kind]
        per_second = rate.count / rate.seconds
        now = self.clock()
        with self._lock:
            tokens, since = self._buckets.get((kind, who), (float(rate.count), now))
            tokens = min(float(rate.count), tokens + (now - since) * per_second)
            if tokens >= 1.0:
                self._buckets[(kind, who)] = (tokens - 1.0, now)
                return 0.0
            self._buckets[(kind, who)] = (tokens, now)
            return (1.0 - tokens) / per_second

    def refusal(self, kind: str, who: str, what: str) -> tuple[str, float] | None:
        """Spend one request of ``kind`` (``what``, as the refusal names it) for ``who``: None
        if allowed, else the one-line refusal and the seconds to wait. The page's routes and
        the MCP tools both ask here, so an assistant gets the person's limits."""
        wait = self.take(kind, who)
        if not wait:
            return None
        rate = self.rates[kind]
        return f"too many {what}: at most {rate.count} per {rate.seconds:g} s", wait


MAX_BODY = 64 * 1024
"""The most bytes a request body may have by default (an errand or an answer is a few hundred)."""


class BodyTooLarge(Exception):
    """A request body is over the limit (said by its ``Content-Length`` or found streaming)."""

    def __init__(self, limit: int) -> None:
        """The body is over ``limit`` bytes."""
        super().__init__(f"request body over {limit} bytes (serve.max_body)")
        self.limit = limit


def declared_length(headers: list[tuple[bytes, bytes]]) -> int | None:
    """The ``Content-Length`` of ASGI ``headers``, or None if there is none or it is not a
    number (then only the streaming count applies)."""
    for key, value in headers:
        if key == b"content-length":
            try:
                return int(value)
            except ValueError:
                return None
    return None


async def read_body(receive: Callable[[], Awaitable[dict[str, Any]]], limit: int,
                    headers: list[tuple[bytes, bytes]]) -> bytes | None:
    """The whole body of an ASGI HTTP request, at most ``limit`` bytes (None if the client left
    first); ``BodyTooLarge`` as soon as ``Content-Length`` or the bytes so far say it is longer."""
    declared = declared_length(headers)
    if declared is not None and declared > limit:
        raise BodyTooLarge(limit)
    chunks: list[bytes] = []
    size = 0
    while True:
        message = await receive()
        if message["type"] != "http.request":
            return None
        chunk = message.get("body", b"")
        size += len(chunk)
        if size > limit:
            raise BodyTooLarge(limit)
        chunks.append(chunk)
        if not message.get("more_body", False):
            break
    return b"".join(chunks)
