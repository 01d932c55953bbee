"""Web server benchmark: many people at once, each running an errand over HTTP and WebSocket.

    .venv/bin/python benchmarks/serve.py [--clients 50] [--ramp SECONDS] [--workers 64] [--out FILE]

Starts a real ``errandbot serve`` (uvicorn, loopback, a fresh database in a temporary folder)
with the default planner, OCR and simulated robot, makes one user per client, and runs two
warm-up errands (the paper's two, planned and stored, so the clients' errands are recalled the
way a busy robot's would be). Then every client at once: open the WebSocket and send its token,
post an errand (the Subway and the fridge errand alternately), approve the plan when it waits,
choose an option when the robot asks (the fridge's drink placed on the desk with a pose), and
wait for the result. By default they all start in the same instant (the worst case: 50 errands
created at once); ``--ramp S`` spreads their starts evenly over S seconds instead.

Measured for every answer: **answer → next event**, from sending ``POST /api/runs/{id}/answer``
to the first live event of that run's progress on the person's WebSocket (the resumed run's
step, after the answer was committed, a worker picked the run up, claimed it and restored the
robot), and **answer → ack**, to the ``answer`` notice the server sends once the answer is
stored. **Errors**: any refused request, dropped connection, run that did not succeed, or client
past its time limit. The target is p99 answer → next event ≤ 100 ms on loopback with 0 errors.
The machine is shared, so ``os.getloadavg()`` is recorded before and after.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import httpx
from websockets.asyncio.client import connect

from errandbot.store import Database
from errandbot.web.auth import UserStore

SUBWAY = ("Go to the Subway and buy @food@.", "food", "Chili Chicken")
FRIDGE = ("Go to the fridge and give me @drink@.", "drink", "Georgia")
DESK_POSE = {"frame": "/eng2/7f/room73B2-desk-front", "x": 0.1, "y": -0.05, "z": 0.72,
             "yaw": 15.0}
CLIENT_TIMEOUT_S = 600.0
OUT = Path(__file__).parent / "results" / "serve.json"


def start_server(tmp: Path, workers: int) -> tuple[subprocess.Popen[str], str, list[str]]:
    """``errandbot serve --port 0``; returns the process, its URL and its log lines."""
    env = {**os.environ, "ERRANDBOT_DATA_DIR": str(tmp / "data"),
           "ERRANDBOT_RATE_ERRANDS": "1000/60", "ERRANDBOT_RATE_ANSWERS": "1000/60",
           "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "errandbot", "serve", "--port", "0", "--db",
         str(tmp / "bench.sqlite3"), "--workers", str(workers), "--log-level", "warning"],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    log: list[str] = []
    found: list[str] = []
    ready = threading.Event()

    def read() -> None:
        assert proc.stdout is not None
        for line in proc.stdout:
            log.append(line)
            match = re.search(r"serving (http://\S+?)/? ", line)
            if match:
                found.append(match.group(1).rstrip("/"))
                ready.set()

    threading.Thread(target=read, daemon=True).start()
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise SystemExit("errandbot serve exited:\n" + "".join(log))
        if ready.is_set():
            try:
                if httpx.get(found[0] + "/", timeout=2).status_code == 200:
                    return proc, found[0], log
            except httpx.HTTPError:
                pass
        time.sleep(0.2)
    proc.kill()
    raise SystemExit("errandbot serve did not start:\n" + "".join(log))


class Client:
    """One person: a WebSocket, an HTTP client, one errand."""

    def __init__(self, url: str, name: str, token: str, errand: tuple[str, str, str]) -> None:
        self.url, self.name, self.token, self.errand = url, name, token, errand
        self.samples: list[dict[str, Any]] = []
        self.next_event_ms: list[float] = []
        self.ack_ms: list[float] = []
        self.errors: list[str] = []
        self.errand_s: float | None = None
        self.seen: list[tuple[float, dict[str, Any]]] = []
        self.arrived = asyncio.Event()

    async def run(self, delay: float = 0.0) -> None:
        """The whole errand after ``delay`` seconds; every failure is recorded, none raised."""
        await asyncio.sleep(delay)
        try:
            await asyncio.wait_for(self._run(), CLIENT_TIMEOUT_S)
        except TimeoutError:
            self.errors.append(f"{self.name}: no result within {CLIENT_TIMEOUT_S:.0f} s")
        except Exception as exc:  # recorded as an error of this client
            self.errors.append(f"{self.name}: {type(exc).__name__}: {exc}")

    async def _run(self) -> None:
        ws_url = self.url.replace("http://", "ws://") + "/ws"
        headers = {"Authorization": f"Bearer {self.token}"}
        async with connect(ws_url, origin=self.url) as ws, httpx.AsyncClient(  # type: ignore[arg-type]
                base_url=self.url, headers=headers, timeout=60) as http:
            await ws.send(self.token)
            hello = json.loads(await ws.recv())
            if hello.get("type") != "hello":
                raise RuntimeError(f"no hello: {hello}")
            reader = asyncio.create_task(self._read(ws))
            try:
                await self._errand(http)
            finally:
                reader.cancel()

    async def _read(self, ws: Any) -> None:
        async for text in ws:
            self.seen.append((time.perf_counter(), json.loads(text)))
            self.arrived.set()

    async def _until(self, run_id: str, test: Any, since: int = 0) -> tuple[float, dict[str, Any]]:
        """The first message of the run from index ``since`` on that passes ``test``, waiting
        for it (messages of one answer may arrive in any order: the run's next event can come
        before the answer notice)."""
        index = since
        while True:
            while index < len(self.seen):
                at, message = self.seen[index]
                index += 1
                if message.get("run_id") == run_id and test(message):
                    return at, message
            self.arrived.clear()
            if index < len(self.seen):
                continue
            await self.arrived.wait()

    async def _errand(self, http: httpx.AsyncClient) -> None:
        instruction, variable, choice = self.errand
        began = time.perf_counter()
        r = await http.post("/api/errands", json={"instruction": instruction})
        r.raise_for_status()
        run_id = r.json()["run_id"]
        for step in ("approve", "choose"):
            view = await self._waiting(http, run_id, step)
            q = view["question"]
            body: dict[str, Any] = {"options_hash": q["options_hash"]}
            if step == "approve":
                body.update(variable=None, answer="approve")
            else:
                body.update(variable=variable, answer=choice)
                if q.get("present") == "placement":
                    body["pose"] = DESK_POSE
            mark = len(self.seen)
            sent = time.perf_counter()
            r = await http.post(f"/api/runs/{run_id}/answer", json=body)
            if r.status_code != 200:
                raise RuntimeError(f"answer {step}: {r.status_code} {r.text}")
            ack_at, _ = await self._until(run_id, lambda m: m.get("type") == "answer", mark)
            next_at, _ = await self._until(run_id, lambda m: m.get("type") == "event", mark)
            self.ack_ms.append((ack_at - sent) * 1000)
            self.next_event_ms.append((next_at - sent) * 1000)
            self.samples.append({"client": self.name, "answer": step, "sent_s": sent,
                                 "ack_ms": round(self.ack_ms[-1], 1),
                                 "next_event_ms": round(self.next_event_ms[-1], 1)})
        _, done = await self._until(run_id, lambda m: m.get("type") == "run"
                                    and m.get("status") not in ("waiting", "running"))
        if done.get("status") != "succeeded":
            raise RuntimeError(f"run {run_id} ended {done.get('status')}: {done.get('error')}")
        self.errand_s = time.perf_counter() - began

    async def _waiting(self, http: httpx.AsyncClient, run_id: str, kind: str) -> dict[str, Any]:
        """Wait for the run to stop at a question of ``kind`` (events first, then the state)."""
        while True:
            mark = len(self.seen)
            view: dict[str, Any] = (await http.get(f"/api/runs/{run_id}")).json()
            q = view.get("question") or {}
            if view.get("status") == "waiting" and q.get("kind") == kind:
                return view
            if view.get("status") in ("succeeded", "failed", "cancelled", "refused"):
                raise RuntimeError(f"run {run_id} ended {view['status']} before {kind}: "
                                   f"{view.get('error')}")
            try:
                await asyncio.wait_for(
                    self._until(run_id, lambda m: m.get("type") == "run", mark), 5)
            except TimeoutError:
                pass


def pct(values: list[float], p: float) -> float | None:
    """The ``p``-th percentile (nearest rank), or None for no values."""
    if not values:
        return None
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, max(0, int(round(p / 100 * len(ordered) + 0.5)) - 1))]


async def bench(url: str, tokens: dict[str, str], ramp: float) -> dict[str, Any]:
    """Run every client (all at once, or started over ``ramp`` seconds); the figures."""
    clients = [Client(url, name, token, SUBWAY if i % 2 == 0 else FRIDGE)
               for i, (name, token) in enumerate(tokens.items())]
    began = time.perf_counter()
    await asyncio.gather(*(c.run(ramp * i / len(clients)) for i, c in enumerate(clients)))
    wall = time.perf_counter() - began
    nxt = [v for c in clients for v in c.next_event_ms]
    ack = [v for c in clients for v in c.ack_ms]
    errands = [c.errand_s for c in clients if c.errand_s is not None]
    errors = [e for c in clients for e in c.errors]

    def rounded(v: float | None) -> float | None:
        return round(v, 1) if v is not None else None

    return {
        "clients": len(clients), "ramp_s": ramp, "succeeded": len(errands), "answers": len(nxt),
        "errors": len(errors), "error_messages": errors[:20],
        "answer_to_next_event_ms": {"p50": rounded(pct(nxt, 50)), "p99": rounded(pct(nxt, 99)),
                                    "max": rounded(max(nxt) if nxt else None)},
        "answer_to_ack_ms": {"p50": rounded(pct(ack, 50)), "p99": rounded(pct(ack, 99)),
                             "max": rounded(max(ack) if ack else None)},
        "errand_s": {"p50": rounded(statistics.median(errands)) if errands else None,
                     "max": rounded(max(errands)) if errands else None},
        "wall_s": round(wall, 1),
        "samples": sorted(({**x, "sent_s": round(x["sent_s"] - began, 2)}
                           for c in clients for x in c.samples), key=lambda x: x["sent_s"]),
    }


async def warm_up(url: str, token: str) -> None:
    """The two errands once each, planned and stored (not measured)."""
    for errand in (SUBWAY, FRIDGE):
        client = Client(url, "warm-up", token, errand)
        await client.run()
        if client.errors:
            raise SystemExit("warm-up failed: " + "; ".join(client.errors))


def main() -> int:
    """Run the benchmark, print the table, write the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clients", type=int, default=50)
    parser.add_argument("--ramp", type=float, default=0.0,
                        help="start the clients over this many seconds (default: all at once)")
    parser.add_argument("--workers", type=int, default=64, help="errandbot serve --workers")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    if args.clients < 1:
        parser.error("--clients must be at least 1")
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="errandbot-serve-bench-") as raw:
        tmp = Path(raw)
        db = Database(tmp / "bench.sqlite3")
        store = UserStore(db)
        tokens = {f"person{i:02d}": store.add(f"person{i:02d}")[1] for i in range(args.clients)}
        warm = store.add("warm-up")[1]
        db.close()
        proc, url, log = start_server(tmp, args.workers)
        try:
            asyncio.run(warm_up(url, warm))
            figures = asyncio.run(bench(url, tokens, args.ramp))
        finally:
            proc.terminate()
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
        if any("Traceback" in line for line in log):
            figures["errors"] += 1
            figures["error_messages"].append("the server logged a traceback")
    report = {"benchmark": "serve", "figures": figures,
              "target": {"answer_to_next_event_p99_ms": 100, "errors": 0},
              "machine": {"cpus": os.cpu_count(), "load_before": load_before,
                          "load_after": os.getloadavg()},
              "at": time.strftime("%Y-%m-%dT%H:%M:%S")}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2))
    f = figures
    rows = [
        ("clients (concurrent errands)", f["clients"]),
        ("started over (s)", f["ramp_s"]),
        ("errands succeeded", f["succeeded"]),
        ("answers measured", f["answers"]),
        ("errors", f["errors"]),
        ("answer → next event p50 / p99 / max (ms)",
         f"{f['answer_to_next_event_ms']['p50']} / {f['answer_to_next_event_ms']['p99']} / "
         f"{f['answer_to_next_event_ms']['max']}"),
        ("answer → ack p50 / p99 / max (ms)",
         f"{f['answer_to_ack_ms']['p50']} / {f['answer_to_ack_ms']['p99']} / "
         f"{f['answer_to_ack_ms']['max']}"),
        ("errand p50 / max (s)", f"{f['errand_s']['p50']} / {f['errand_s']['max']}"),
        ("wall (s)", f["wall_s"]),
        ("load before / after (1 min)", f"{load_before[0]:.2f} / {os.getloadavg()[0]:.2f}"),
    ]
    width = max(len(r[0]) for r in rows)
    print(f"{'figure':{width}}  value")
    for name, value in rows:
        print(f"{name:{width}}  {value}")
    for message in f["error_messages"]:
        print("error:", message)
    print(f"wrote {args.out}")
    ok = f["errors"] == 0 and (f["answer_to_next_event_ms"]["p99"] or 1e9) <= 100
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
