"""A real ``errandbot serve`` for the web tests: its own data folder and database, a free loopback
port picked by the server itself (``--port 0``), users made with ``errandbot users add NAME
--json``, and its log kept so that tests can check no token was ever written to it."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import httpx

ERRANDBOT = [sys.executable, "-m", "errandbot"]
READY_TIMEOUT_S = 180.0


def artifacts_dir(name: str) -> Path:
    """Where a test saves what a person would look at: ``$ERRANDBOT_ARTIFACTS`` or
    ``test-artifacts/`` in the checkout (git-ignored)."""
    root = Path(os.environ.get("ERRANDBOT_ARTIFACTS")
                or Path(__file__).resolve().parent.parent / "test-artifacts")
    path = root / name
    path.mkdir(parents=True, exist_ok=True)
    return path


def add_user(env: dict[str, str], db: Path, name: str) -> str:
    """``errandbot users add NAME --json``; returns the token."""
    out = subprocess.run(ERRANDBOT + ["users", "add", name, "--json", "--db", str(db)], env=env,
                         capture_output=True, text=True, timeout=120, check=True)
    data = json.loads(out.stdout)
    assert data["name"] == name and data["token"].startswith("eb_")
    return str(data["token"])


class Server:
    """One ``errandbot serve`` process."""

    def __init__(self, tmp: Path, extra_env: dict[str, str] | None = None,
                 users: tuple[str, ...] = ("alice", "bob")) -> None:
        self.tmp = tmp
        self.db = tmp / "errandbot.sqlite3"
        self.env = {**os.environ, "ERRANDBOT_DATA_DIR": str(tmp / "data"),
                    "PYTHONUNBUFFERED": "1", **(extra_env or {})}
        self.env.pop("ERRANDBOT_ALLOWED_ORIGINS", None)
        self.tokens = {name: add_user(self.env, self.db, name) for name in users}
        self.proc: subprocess.Popen[str] | None = None
        self.log: list[str] = []
        self.url = ""

    def start(self) -> None:
        """Start the server and wait until it answers."""
        self.proc = subprocess.Popen(
            ERRANDBOT + ["serve", "--port", "0", "--db", str(self.db), "--log-level", "info"],
            env=self.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        found = threading.Event()

        def read() -> None:
            assert self.proc is not None and self.proc.stdout is not None
            for line in self.proc.stdout:
                self.log.append(line)
                match = re.search(r"serving (http://\S+?)/? ", line)
                if match:
                    self.url = match.group(1).rstrip("/")
                    found.set()

        threading.Thread(target=read, daemon=True).start()
        deadline = time.monotonic() + READY_TIMEOUT_S
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError("errandbot serve exited:\n" + "".join(self.log))
            if found.is_set():
                try:
                    if httpx.get(self.url + "/", timeout=2).status_code == 200:
                        return
                except httpx.HTTPError:
                    pass
            time.sleep(0.2)
        raise RuntimeError("errandbot serve did not start:\n" + "".join(self.log))

    def stop(self) -> None:
        """Stop the server (SIGTERM, then SIGKILL)."""
        if self.proc is None:
            return
        self.proc.terminate()
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(timeout=10)
        self.proc = None

    @property
    def ws_url(self) -> str:
        """The WebSocket URL."""
        return self.url.replace("http://", "ws://") + "/ws"

    def client(self, user: str | None) -> httpx.Client:
        """An HTTP client with ``user``'s token (none for ``None``)."""
        headers = {"Authorization": f"Bearer {self.tokens[user]}"} if user else {}
        return httpx.Client(base_url=self.url, headers=headers, timeout=30)

    def wait_for(self, user: str, run_id: str, predicate: Any, timeout: float = 120.0
                 ) -> dict[str, Any]:
        """Poll ``GET /api/runs/{id}`` until ``predicate(view)`` holds; returns the view."""
        deadline = time.monotonic() + timeout
        view: dict[str, Any] = {}
        with self.client(user) as c:
            while time.monotonic() < deadline:
                view = c.get(f"/api/runs/{run_id}").json()
                if predicate(view):
                    return view
                time.sleep(0.1)
        raise AssertionError(f"run {run_id} did not get there in {timeout} s: "
                             f"{json.dumps(view)[:2000]}")


@contextmanager
def running_server(tmp: Path, extra_env: dict[str, str] | None = None,
                   users: tuple[str, ...] = ("alice", "bob")) -> Iterator[Server]:
    """A started server, stopped on exit."""
    server = Server(tmp, extra_env, users)
    server.start()
    try:
        yield server
    finally:
        server.stop()
