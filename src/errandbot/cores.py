"""How busy this process's cores are with other work, for the parts that pick a thread count
per task (the local model's decoding, the reader's OCR).

Decision: busy time from ``/proc/stat`` less this process's own, measured between two looks.
Rejected: ``os.getloadavg`` alone (a minute late, and it counts our own threads), used only
where ``/proc/stat`` cannot be read.
"""

from __future__ import annotations

import os
import time


def cores() -> list[int]:
    """The CPUs this process may run on (all the machine's where that cannot be asked)."""
    if hasattr(os, "sched_getaffinity"):
        return sorted(os.sched_getaffinity(0))
    return list(range(os.cpu_count() or 2))


_CLOCK_TICKS = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100


def busy_seconds(names: set[str]) -> float | None:
    """Seconds the CPUs named ``names`` ("cpu0", ...) have been busy since boot, together: user,
    system, interrupts and time taken by the host, not idle or waiting (None off Linux)."""
    busy = 0
    try:
        with open("/proc/stat", "rb") as stat:
            for line in stat:
                fields = line.split()
                if fields and fields[0].decode() in names:
                    ticks = [int(x) for x in fields[1:9]]
                    busy += sum(ticks) - ticks[3] - ticks[4]
    except (OSError, ValueError, IndexError):
        return None
    return busy / _CLOCK_TICKS


class Contention:
    """How many of this process's cores other work keeps busy, per second since the last look:
    their busy time (``/proc/stat``) less this process's own (the calling thread's CPU time times
    the threads it ran with); off Linux, the 1-minute load average less those threads."""

    def __init__(self) -> None:
        self._cores = {f"cpu{c}" for c in cores()}
        self._wall = time.monotonic()
        self._busy = busy_seconds(self._cores)
        self._own = 0.0
        self._threads_lately = 0

    def add_own(self, cpu_seconds: float, threads: int) -> None:
        """Count ``cpu_seconds`` of the calling thread, run with ``threads`` threads."""
        self._own += cpu_seconds * threads
        self._threads_lately = threads

    def others(self) -> float | None:
        """Cores busy with other work since the last call, or None if too little time passed
        or it cannot be told."""
        now = time.monotonic()
        if now - self._wall < 0.25:
            return None
        busy = busy_seconds(self._cores)
        value: float | None = None
        if busy is not None and self._busy is not None:
            value = max(0.0, (busy - self._busy - self._own) / (now - self._wall))
        elif hasattr(os, "getloadavg"):
            value = max(0.0, os.getloadavg()[0] - self._threads_lately)
        self._wall, self._busy, self._own = now, busy, 0.0
        return value
