"""The hardening probe's cases (issue 16) kept as a regression suite, each against a real
``errandbot serve`` or the real command line: bodies bounded and the token checked before a body
is read, failed logins counted against the real peer address, revoked tokens' sockets closed."""

from __future__ import annotations

import json
import logging
import os
import signal
import socket
import subprocess
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

import httpx
import pytest
from sqlalchemy import select
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from errandbot.runs import RunStore
from errandbot.store import Database
from errandbot.store.models import web_runs
from web_harness import ERRANDBOT, Server, running_server

FRIDGE = "Go to the fridge and give me @drink@."
MAX_BODY = 4096


def configured(tmp: Path, text: str) -> dict[str, str]:
    """The environment of a server set up by a configuration file holding ``text``."""
    config = tmp / "errandbot.toml"
    config.write_text(text, encoding="utf-8")
    return {"ERRANDBOT_CONFIG": str(config)}


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    """A server whose bodies may be at most ``MAX_BODY`` bytes."""
    tmp = tmp_path_factory.mktemp("hard")
    env = configured(tmp, f'[serve]\nmax_body = {MAX_BODY}\nrate_auth = "1000/60"\n')
    with running_server(tmp, env, users=("alice", "bob", "carol")) as srv:
        yield srv


def raw_post(server: Server, headers: dict[str, str], body: bytes, total: int) -> tuple[bytes,
                                                                                        int]:
    """POST ``/api/errands`` over a bare socket announcing ``total`` body bytes but sending only
    ``body``; the server's answer, and how many body bytes it had taken when it answered."""
    url = urlsplit(server.url)
    with socket.create_connection((url.hostname, url.port), timeout=10) as sock:
        lines = ["POST /api/errands HTTP/1.1", f"Host: {url.netloc}",
                 "Content-Type: application/json", f"Content-Length: {total}",
                 *(f"{k}: {v}" for k, v in headers.items())]
        sock.sendall(("\r\n".join(lines) + "\r\n\r\n").encode("latin-1"))
        sock.sendall(body)
        answer = b""
        while b"\r\n\r\n" not in answer:
            chunk = sock.recv(65536)
            if not chunk:
                break
            answer += chunk
        # The refusal closes the connection: the rest of the body is never read. A server that
        # closes with the sent body unread makes the kernel answer with a reset, which ends the
        # answer as a close does (its headers are in by then).
        sock.settimeout(10)
        rest = b""
        while True:
            try:
                chunk = sock.recv(65536)
            except ConnectionResetError:
                break
            if not chunk:
                break
            rest += chunk
    return answer + rest, len(body)


def test_an_unauthenticated_huge_post_is_refused_before_its_body_is_read(server: Server) -> None:
    started = time.monotonic()
    answer, _ = raw_post(server, {}, b'{"instruction": "' + b"x" * 1000, total=100_000_000)
    assert answer.startswith(b"HTTP/1.1 401"), answer[:200]
    assert b"connection: close" in answer.lower()
    assert b"missing Authorization: Bearer TOKEN" in answer
    assert time.monotonic() - started < 10
    token = server.tokens["alice"]
    answer, _ = raw_post(server, {"Authorization": f"Bearer {token}"}, b"{", total=100_000_000)
    assert answer.startswith(b"HTTP/1.1 413"), answer[:200]
    assert f"request body over {MAX_BODY} bytes (serve.max_body)".encode() in answer


def test_malformed_json_without_a_token_gets_401_with_one_gets_a_one_line_400(
        server: Server) -> None:
    with server.client(None) as c:
        r = c.post("/api/errands", content=b"{not json",
                   headers={"Content-Type": "application/json"})
        assert r.status_code == 401 and r.headers["www-authenticate"] == "Bearer"
    with server.client("alice") as c:
        r = c.post("/api/errands", content=b"{not json",
                   headers={"Content-Type": "application/json"})
        assert (r.status_code, r.json()) == (400, {"detail": "the request body is not valid "
                                                             "JSON"})
        r = c.post("/api/errands", content=b'{"instruction": "Go to the fridge \xff"}',
                   headers={"Content-Type": "application/json"})  # not UTF-8
        assert r.status_code == 400 and "\n" not in r.json()["detail"], r.text
        r = c.post("/api/runs/abc/answer", json={"answer": ["approve"]})
        assert r.status_code == 400 and r.json()["detail"].startswith("invalid request: answer")


def test_a_body_over_the_limit_is_refused_while_it_streams(server: Server) -> None:
    def chunks() -> Iterator[bytes]:
        yield b'{"instruction": "'
        for _ in range(10):
            yield b"y" * 1000
        yield b'"}'

    with server.client("bob") as c:
        before = c.get("/api/runs").json()
        r = c.post("/api/errands", content=chunks(),  # chunked: no Content-Length to trust
                   headers={"Content-Type": "application/json"})
        assert r.status_code == 413 and "serve.max_body" in r.json()["detail"]
        r = c.post("/api/errands", json={"instruction": FRIDGE + " " * (MAX_BODY + 1)})
        assert r.status_code == 413
        assert c.get("/api/runs").json() == before
        # Under the limit, the same body is read and checked as always.
        r = c.post("/api/errands", json={"instruction": "x" * 600})
        assert r.status_code == 400 and "at most 500" in r.json()["detail"]


def test_a_websocket_message_over_the_limit_closes_the_socket(server: Server) -> None:
    with connect(server.ws_url, origin=server.url) as ws:
        ws.send("eb_" + "x" * (MAX_BODY + 1))
        with pytest.raises(ConnectionClosed) as closed:
            ws.recv(timeout=10)
        assert closed.value.rcvd is not None and closed.value.rcvd.code == 1009  # too big


def test_revoking_or_replacing_a_token_closes_its_open_websockets(server: Server) -> None:
    for action in ("revoke", "token"):
        name = "carol" if action == "revoke" else "bob"
        with connect(server.ws_url, origin=server.url) as ws:
            ws.send(server.tokens[name])
            assert json.loads(ws.recv(timeout=10)) == {"type": "hello", "user": name}
            subprocess.run(ERRANDBOT + ["users", action, name, "--db", str(server.db)],
                           env=server.env, check=True, capture_output=True, timeout=120)
            sent = time.monotonic()
            with pytest.raises(ConnectionClosed) as closed:
                while True:
                    ws.recv(timeout=10)
            assert closed.value.rcvd is not None and closed.value.rcvd.code == 4401
            assert time.monotonic() - sent < 5
        with server.client(name) as c:
            assert c.get("/api/me").status_code == 401
    # Another person's socket stays open.
    with connect(server.ws_url, origin=server.url) as ws:
        ws.send(server.tokens["alice"])
        assert json.loads(ws.recv(timeout=10))["type"] == "hello"
        time.sleep(2.5)
        ws.send('{"type": "ping"}')
        assert json.loads(ws.recv(timeout=10)) == {"type": "pong"}


def failed_logins(server: Server, addresses: list[str]) -> list[int]:
    """One request with a wrong token per spoofed ``X-Forwarded-For`` address; the statuses."""
    with httpx.Client(base_url=server.url, timeout=30) as c:
        return [c.get("/api/me", headers={"Authorization": "Bearer eb_wrong",
                                          "X-Forwarded-For": address}).status_code
                for address in addresses]


SPOOFED = [f"203.0.113.{n}" for n in range(1, 6)]


def test_a_spoofed_forwarded_address_gets_no_fresh_login_allowance(tmp_path: Path) -> None:
    env = configured(tmp_path, '[serve]\nrate_auth = "3/60"\n')
    with running_server(tmp_path, env, users=("alice",)) as srv:
        assert failed_logins(srv, SPOOFED) == [401, 401, 401, 429, 429]
        # WebSocket logins draw on the same allowance, and are refused alike once it is spent.
        with connect(srv.ws_url, origin=srv.url) as ws:
            ws.send("eb_wrong")
            error = json.loads(ws.recv(timeout=10))
            assert error["type"] == "error" and "too many failed logins" in error["error"]
            with pytest.raises(ConnectionClosed) as closed:
                ws.recv(timeout=10)
            assert closed.value.rcvd is not None and closed.value.rcvd.code == 4429
        # A valid token still works from the same address.
        with srv.client("alice") as c:
            assert c.get("/api/me").status_code == 200
        assert not any(address in "".join(srv.log) for address in SPOOFED)


def test_forwarded_addresses_are_believed_only_from_configured_proxies(tmp_path: Path) -> None:
    env = configured(tmp_path, '[serve]\nrate_auth = "3/60"\n'
                               'forwarded_allow_ips = ["127.0.0.1"]\n')
    with running_server(tmp_path, env, users=("alice",)) as srv:
        assert failed_logins(srv, SPOOFED) == [401] * 5
        assert failed_logins(srv, ["198.51.100.7"] * 4) == [401, 401, 401, 429]


def test_the_websocket_login_is_throttled_without_http(tmp_path: Path) -> None:
    env = configured(tmp_path, '[serve]\nrate_auth = "2/60"\n')
    with running_server(tmp_path, env, users=("alice",)) as srv:
        codes = []
        for _ in range(3):
            with connect(srv.ws_url, origin=srv.url) as ws:
                ws.send("eb_wrong")
                ws.recv(timeout=10)
                with pytest.raises(ConnectionClosed) as closed:
                    ws.recv(timeout=10)
                assert closed.value.rcvd is not None
                codes.append(closed.value.rcvd.code)
        assert codes == [4401, 4401, 4429]
        assert failed_logins(srv, ["x"]) == [429]


def cli(args: list[str | bytes], env: dict[str, str], db: str | None = None
        ) -> subprocess.CompletedProcess[bytes]:
    """``errandbot ARGS`` as a subprocess (arguments may be raw bytes, as a shell passes them)."""
    extra: list[str | bytes] = ["--db", db] if db is not None else []
    return subprocess.run([*ERRANDBOT, *args, *extra], env=env, capture_output=True,
                          timeout=120, stdin=subprocess.DEVNULL)


def one_line(proc: subprocess.CompletedProcess[bytes], words: str) -> None:
    """The command failed with one clear line naming what is wrong, and no traceback."""
    err = proc.stderr.decode("utf-8", "replace")
    assert proc.returncode == 2, err
    assert err.strip().count("\n") == 0 and words in err and "Traceback" not in err, err


def test_bytes_that_are_not_utf8_are_one_line(tmp_path: Path) -> None:
    env = {**os.environ, "ERRANDBOT_DATA_DIR": str(tmp_path / "data")}
    env.pop("ERRANDBOT_CONFIG", None)
    db = str(tmp_path / "e.sqlite3")
    proc = cli([b"run", b"Go to the fridge \xff and give me @drink@.", b"--yes"], env, db)
    one_line(proc, "argument 'Go to the fridge \\xff and give me @drink@.' is not UTF-8 text")
    world = tmp_path / "world.yaml"
    world.write_bytes(b"name: x\nplaces:\n  - symbol: /a\n    name: caf\xe9\n")
    for args in (["world", "check", str(world)], ["plan", "Go to the fridge", "--world",
                                                  str(world)]):
        one_line(cli(list(args), env), f"{world}: not UTF-8 text (byte 0xe9 at offset 44)")
    skills = tmp_path / "skills.yaml"
    skills.write_bytes(b"skills:\n  - name: g\xf6\n")
    one_line(cli(["skills", "check", str(skills)], env), "not UTF-8 text (byte 0xf6")
    config = tmp_path / "errandbot.toml"
    config.write_bytes(b'world = "\xe9"\n')
    one_line(cli(["config", "show"], {**env, "ERRANDBOT_CONFIG": str(config)}),
             f"{config}: not UTF-8 text (byte 0xe9 at offset 9)")
    assert not Path(db).exists()


def test_a_read_only_database_is_one_line_and_nonzero(tmp_path: Path) -> None:
    env = {**os.environ, "ERRANDBOT_DATA_DIR": str(tmp_path / "data")}
    env.pop("ERRANDBOT_CONFIG", None)
    path = tmp_path / "ro.sqlite3"
    assert cli(["users", "add", "zed"], env, str(path)).returncode == 0
    before = path.read_bytes()
    # Read-only as SQLite opens it (a chmod would not stop root, who runs the suite in CI).
    ro = f"sqlite:///file:{path}?mode=ro&uri=true"
    for args in (["users", "add", "amy"],
                 ["run", FRIDGE, "--yes", "--choose", "drink=Georgia"]):
        proc = cli(list(args), env, ro)
        one_line(proc, "cannot write to the database")
        assert "attempt to write a readonly database" in proc.stderr.decode()
    assert path.read_bytes() == before


SECRET_URL = "postgresql://bot:hunter2@db.lab/errandbot"


def test_log_records_are_masked_for_every_handler(caplog: pytest.LogCaptureFixture) -> None:
    """Records of errandbot's loggers and uvicorn's access log, through the real logging module
    and uvicorn's own formatter: no password of a URL in what any handler writes."""
    from uvicorn.logging import AccessFormatter

    from errandbot.redact import mask_logs

    make = logging.getLogRecordFactory()
    mask_logs()
    try:
        mask_logs()  # once is enough: a second call changes nothing
        caplog.set_level(logging.INFO)
        log = logging.getLogger("errandbot.web")
        log.info("cannot reach %s", SECRET_URL)
        log.warning(f"planner at {SECRET_URL} failed")
        try:
            raise ConnectionError(f"connecting to {SECRET_URL}")
        except ConnectionError:
            log.exception("run %s failed inside the server", "abc")
        access = logging.getLogger("uvicorn.access").makeRecord(
            "uvicorn.access", logging.INFO, __file__, 1, '%s - "%s %s HTTP/%s" %d',
            ("127.0.0.1:5", "GET", "/api/runs?token=eb_secret123", "1.1", 401), None)
        line = AccessFormatter("%(client_addr)s %(request_line)s %(status_code)s",
                               use_colors=False).format(access)
        written = caplog.text + "".join(logging.Formatter().format(r) for r in caplog.records)
        assert "hunter2" not in written and "postgresql://bot:***@db.lab/errandbot" in written
        assert written.count("bot:***@") >= 4  # message, argument, f-string and traceback
        assert line == '127.0.0.1:5 GET /api/runs?token=*** HTTP/1.1 401 Unauthorized'
    finally:
        logging.setLogRecordFactory(make)


@contextmanager
def silent_model_server() -> Iterator[str]:
    """An OpenAI-compatible address whose server takes connections and never answers (a hung
    llama.cpp or Ollama): a plan the parser leaves to the model waits on it until given up."""
    listener = socket.create_server(("127.0.0.1", 0))
    listener.settimeout(0.2)
    held: list[socket.socket] = []
    done = threading.Event()

    def accept() -> None:
        while not done.is_set():
            try:
                held.append(listener.accept()[0])
            except OSError:
                continue

    thread = threading.Thread(target=accept, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{listener.getsockname()[1]}/v1"
    finally:
        done.set()
        thread.join(timeout=5)
        for conn in held:
            conn.close()
        listener.close()


UNREAD = "Do the usual"
"""An errand the parser does not read: it goes to the model."""


def hung_planner(tmp: Path, base_url: str, serve: str) -> dict[str, str]:
    """A server whose model never answers, with the ``[serve]`` settings ``serve``."""
    return configured(tmp, f'[planner]\nbackend = "openai"\nbase_url = "{base_url}"\n'
                           f'fallback = true\ntimeout = 300\nretries = 0\n[serve]\n{serve}\n')


def post(srv: Server, user: str, instruction: str) -> str:
    with srv.client(user) as c:
        r = c.post("/api/errands", json={"instruction": instruction})
    assert r.status_code == 202, r.text
    return str(r.json()["run_id"])


def status_of(srv: Server, user: str, run_id: str) -> dict[str, Any]:
    with srv.client(user) as c:
        view: dict[str, Any] = c.get(f"/api/runs/{run_id}").json()
    return view


def test_planning_is_fair_bounded_and_cancellable(tmp_path: Path) -> None:
    budget = 6.0  # wide enough that a loaded 2-core machine does not blur one plan and two
    with silent_model_server() as model, running_server(
            tmp_path, hung_planner(tmp_path, model, f"plan_budget = {budget}"),
            users=("alice", "bob")) as srv:
        sent = time.monotonic()
        mine = [post(srv, "alice", f"{UNREAD} {n}") for n in range(3)]
        bobs = post(srv, "bob", FRIDGE)
        # Bob's errand waits for at most one of Alice's plans (her others wait in her queue).
        srv.wait_for("bob", bobs, lambda v: v["status"] == "waiting", timeout=60)
        bob_planned = time.monotonic() - sent
        # Alice's first plan is given up when its budget is spent: one line, the errand refused.
        first = srv.wait_for("alice", mine[0], lambda v: v["status"] == "refused", timeout=60)
        refused_after = time.monotonic() - sent
        assert first["error"] == (f"planning took longer than {budget:g} s (serve.plan_budget); "
                                  "the errand was not planned")
        # the planner never answers, so any refusal proves the bound; under the whole suite on
        # 2 loaded cores it came at 11.0 s, so the slack is the budget again, not 5 s
        assert budget - 0.5 < refused_after < 2 * budget
        assert bob_planned < 2 * budget - 1, bob_planned  # behind two plans: >= 2 * budget
        # Her third errand still waits for its turn: cancelled at once.
        with srv.client("alice") as c:
            r = c.post(f"/api/runs/{mine[2]}/cancel")
            assert (r.status_code, r.json()["status"]) == (200, "cancelled"), r.text
            # Her second is being planned now: a cancel interrupts it well within its budget.
            asked = time.monotonic()
            r = c.post(f"/api/runs/{mine[1]}/cancel")
            assert r.status_code == 200 and r.json()["status"] == "planning", r.text
        second = srv.wait_for("alice", mine[1], lambda v: v["status"] == "cancelled",
                              timeout=30)
        assert time.monotonic() - asked < budget - 1 and second["error"] == \
            "cancelled while being planned"
        assert status_of(srv, "alice", mine[2])["status"] == "cancelled"
        with srv.client("alice") as c:
            audit = c.get("/api/audit").json()
        assert [(e["run_id"], e["outcome"]) for e in audit if e["action"] == "run"] == [
            (mine[1], "cancelled"), (mine[0], "refused")]
        assert "Traceback" not in "".join(srv.log)


def test_sigterm_stops_in_a_bounded_grace_and_leaves_the_rest_durable(tmp_path: Path) -> None:
    grace = 3.0
    with silent_model_server() as model:
        env = {**hung_planner(tmp_path, model, f"plan_budget = 120\ngrace = {grace}"),
               "ERRANDBOT_SIM_STEP_DELAY": "1.5"}
        srv = Server(tmp_path, env, users=("alice", "bob"))
        srv.start()
        try:
            run_id = post(srv, "alice", FRIDGE)
            view = srv.wait_for("alice", run_id, lambda v: v["status"] == "waiting")
            with srv.client("alice") as c:
                c.post(f"/api/runs/{run_id}/answer",
                       json={"answer": "approve",
                             "options_hash": view["question"]["options_hash"]})
            srv.wait_for("alice", run_id, lambda v: v["status"] == "running" and any(
                s["status"] == "current" for s in v["steps"]))
            queued = [post(srv, "bob", f"{UNREAD} {n}") for n in range(3)]
            assert srv.proc is not None
            stopped = time.monotonic()
            srv.proc.send_signal(signal.SIGTERM)
            # uvicorn ends by raising the signal again once it has shut down (exit by SIGTERM).
            assert srv.proc.wait(timeout=grace + 15) in (0, -signal.SIGTERM)
            took = time.monotonic() - stopped
            srv.proc = None
            assert took < grace + 5, took
            time.sleep(0.2)
            log = "".join(srv.log)
            assert "Traceback" not in log and "Finished server process" in log, log[-3000:]
            # The running step finished; the run stopped before its next one.
            assert f"run {run_id} stopped for the server to stop" in log
            with Database(srv.db).read() as conn:
                left = dict(conn.execute(select(web_runs.c.run_id, web_runs.c.status).where(
                    web_runs.c.run_id.in_(queued))).all())
            assert left == {r: "planning" for r in queued}  # still queued, not refused
            # Started again: Alice's run goes on where it stopped, Bob's errands are planned.
            srv.start()
            view = srv.wait_for("alice", run_id, lambda v: v["status"] == "waiting"
                                and v["question"]["kind"] == "choose", timeout=120)
            with srv.client("alice") as c:
                c.post(f"/api/runs/{run_id}/answer",
                       json={"variable": "drink", "answer": "Georgia",
                             "options_hash": view["question"]["options_hash"]})
            view = srv.wait_for("alice", run_id, lambda v: v["status"] == "succeeded",
                                timeout=120)
            keys = [e["key"] for e in RunStore(Database(srv.db)).robot_log(run_id) if e["key"]]
            assert len(keys) == len(set(keys)) == 5  # navigate, open, pick, navigate, hand over
            assert all(status_of(srv, "bob", r)["status"] == "planning" for r in queued)
        finally:
            srv.stop()


@pytest.mark.parametrize(("variable", "value", "words"), [
    ("ERRANDBOT_SERVE_MAX_BODY", "100", "serve.max_body 100: expected 1024 to 67108864 bytes"),
    ("ERRANDBOT_SERVE_PLAN_BUDGET", "nan", "serve.plan_budget nan: a number of seconds above 0"),
    ("ERRANDBOT_SERVE_GRACE", "-1", "serve.grace -1.0: a number of seconds above 0"),
    ("ERRANDBOT_SERVE_FORWARDED_ALLOW_IPS", "", None),
])
def test_the_hardening_settings_are_checked(tmp_path: Path, variable: str, value: str,
                                            words: str | None) -> None:
    env = {**os.environ, "ERRANDBOT_DATA_DIR": str(tmp_path), variable: value}
    env.pop("ERRANDBOT_CONFIG", None)
    proc = cli(["config", "show"], env)
    if words is None:
        shown = json.loads(proc.stdout)["serve"]
        assert proc.returncode == 0 and shown["forwarded_allow_ips"] == []
        assert (shown["max_body"], shown["plan_budget"], shown["grace"]) == (65536, 60.0, 10.0)
    else:
        one_line(proc, words)
