"""What DBOS Transact costs the runs: importing it, launching it (first on an empty database,
then again), and an answer's round trip (send a message, the waiting workflow wakes and ends).

    python benchmarks/durable.py [--db PATH_OR_URL] [-n 20] [--poll 0.05]

Without ``--db`` it uses a SQLite file in a temporary folder; pass a ``postgresql://`` URL of
an empty database for PostgreSQL; ``--poll`` is how often DBOS looks for messages where it is
not notified (SQLite), in seconds. Each launch runs in a fresh process, as ``errandbot run``
and ``errandbot serve`` would. The figures also go to ``benchmarks/results/durable.json``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

OUT = Path(__file__).parent / "results" / "durable.json"

CHILD = r"""
import json, sys, time
began = time.perf_counter()
import dbos
imported = time.perf_counter() - began
from errandbot.durable import Engine
engine = Engine(sys.argv[1], "bench").start()
print(json.dumps({"import_s": imported, "launch_s": engine.launch_s}))
engine.stop()
"""


def launches(db: str, count: int) -> list[dict[str, float]]:
    """Import and launch times of ``count`` fresh processes, the first on an empty database."""
    found = []
    for _ in range(count):
        out = subprocess.run([sys.executable, "-c", CHILD, db], capture_output=True, text=True,
                             check=True).stdout
        found.append(json.loads(out.splitlines()[-1]))
    return found


def round_trips(db: str, count: int, poll: float) -> list[float]:
    """Seconds from sending an answer to the waiting workflow's end, ``count`` times."""
    from dbos import DBOS, SetWorkflowID

    from errandbot.durable import Engine, answer_topic

    @DBOS.workflow()
    def wait_for(question: str) -> str:
        return str(DBOS.recv(answer_topic(question), timeout_seconds=60))

    engine = Engine(db, "bench-trip", poll_s=poll).start()
    took = []
    try:
        for index in range(count):
            run_id = f"trip-{time.time_ns()}-{index}"
            with SetWorkflowID(run_id):
                handle = DBOS.start_workflow(wait_for, "q")
            time.sleep(0.05)  # the workflow is in its wait
            began = time.perf_counter()
            DBOS.send(run_id, "tuna", answer_topic("q"))
            handle.get_result()
            took.append(time.perf_counter() - began)
    finally:
        engine.stop()
    return took


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--db", help="a SQLite path or an empty PostgreSQL database's URL")
    parser.add_argument("-n", type=int, default=20, help="round trips (default 20)")
    parser.add_argument("--poll", type=float, default=0.05,
                        help="DBOS's polling interval in seconds (default 0.05)")
    args = parser.parse_args()
    db = args.db or str(Path(tempfile.mkdtemp(prefix="errandbot-durable-")) / "bench.sqlite3")
    from errandbot.store import Database

    Database(db).open()
    first, *later = launches(db, 4)
    trips = sorted(round_trips(db, args.n, args.poll))
    p99 = trips[min(len(trips) - 1, round(0.99 * (len(trips) - 1)))]
    figures = {
        "database": "PostgreSQL" if "://" in db else "SQLite", "poll_s": args.poll,
        "import_ms": statistics.median(x["import_s"] for x in later) * 1000,
        "first_launch_ms": first["launch_s"] * 1000,
        "launch_ms": statistics.median(x["launch_s"] for x in later) * 1000,
        "round_trips": len(trips), "round_trip_median_ms": statistics.median(trips) * 1000,
        "round_trip_p99_ms": p99 * 1000,
    }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(figures, indent=2), encoding="utf-8")
    print(f"database: {figures['database']}")
    print(f"import dbos: {figures['import_ms']:.0f} ms")
    print(f"launch on an empty database: {figures['first_launch_ms']:.0f} ms; again: "
          f"{figures['launch_ms']:.0f} ms (median of 3)")
    print(f"answer round trip ({len(trips)}, poll {args.poll} s): median "
          f"{figures['round_trip_median_ms']:.1f} ms, p99 {figures['round_trip_p99_ms']:.1f} ms")


if __name__ == "__main__":
    main()
