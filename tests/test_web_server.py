"""``errandbot serve`` over HTTP and WebSocket: a real uvicorn server on a free loopback port, a
real database, the real planner, OCR and simulated robot; only the person is scripted (these
requests are what their page would send)."""

from __future__ import annotations

import json
import re
import threading
import time
from collections.abc import Iterator
from typing import Any

import httpx
import pytest
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import ClientConnection, connect

from errandbot.status import RunStatus
from errandbot.template import VARIABLE_PATTERN
from web_harness import Server, running_server

FRIDGE = "Go to the fridge and give me @drink@."
SUBWAY = "Go to the Subway and buy @food@."
DESK = "/eng2/7f/room73B2-desk-front"


LAB = "https://robot.example:8443"
"""A page origin allowed by the server's configuration file."""


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    """A server set up by a configuration file's ``[serve]``: the errands' rate and one more
    allowed origin."""
    tmp = tmp_path_factory.mktemp("serve")
    config = tmp / "errandbot.toml"
    config.write_text(f'[serve]\nrate_errands = "30/60"\nallowed_origins = ["{LAB}"]\n',
                      encoding="utf-8")
    with running_server(tmp, {"ERRANDBOT_CONFIG": str(config)},
                        users=("alice", "bob", "carol", "dave")) as srv:
        yield srv


class Events:
    """A person's WebSocket, read in a thread: every message, with when it arrived."""

    def __init__(self, server: Server, user: str) -> None:
        self._connection = connect(server.ws_url, origin=server.url)
        self.ws: ClientConnection = self._connection.__enter__()
        self.ws.send(server.tokens[user])
        hello = json.loads(self.ws.recv(timeout=10))
        assert hello == {"type": "hello", "user": user}
        self.messages: list[tuple[float, dict[str, Any]]] = []
        self.lock = threading.Lock()
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    def _read(self) -> None:
        try:
            for text in self.ws:
                with self.lock:
                    self.messages.append((time.monotonic(), json.loads(text)))
        except ConnectionClosed:
            pass

    def of(self, run_id: str) -> list[dict[str, Any]]:
        with self.lock:
            return [m for _, m in self.messages if m.get("run_id") == run_id]

    def close(self) -> None:
        self._connection.__exit__(None, None, None)
        self.thread.join(timeout=5)


def start(server: Server, user: str, instruction: str) -> str:
    with server.client(user) as c:
        r = c.post("/api/errands", json={"instruction": instruction})
    assert r.status_code == 202, r.text
    body = r.json()
    assert body["status"] == "planning" and body["instruction"] == instruction
    return str(body["run_id"])


def waiting_on(kind: str) -> Any:
    return lambda v: v["status"] == "waiting" and (v.get("question") or {}).get("kind") == kind


def test_openapi_schema_documents_the_api(server: Server) -> None:
    schema = httpx.get(server.url + "/openapi.json").json()
    paths = schema["paths"]
    assert "post" in paths["/api/errands"]
    assert "get" in paths["/api/runs/{run_id}"]
    assert "post" in paths["/api/runs/{run_id}/answer"]
    assert {"instruction"} <= set(schema["components"]["schemas"]["ErrandIn"]["properties"])
    # The bearer scheme is declared, on the calls that need it; errors have one shape.
    assert schema["components"]["securitySchemes"]["token"] == {
        "type": "http", "scheme": "bearer",
        "description": "a person's token, from errandbot users add NAME"}
    assert paths["/api/errands"]["post"]["security"] == [{"token": []}]
    assert "security" not in paths["/api/meta"]["get"]
    shapes = schema["components"]["schemas"]
    assert "HTTPValidationError" not in shapes and shapes["Error"]["required"] == ["detail"]
    answer = paths["/api/runs/{run_id}/answer"]["post"]["responses"]
    assert {"400", "401", "404", "409", "413", "422", "429"} <= set(answer)
    assert answer["422"]["content"]["application/json"]["schema"] == {
        "$ref": "#/components/schemas/Error"}
    page = httpx.get(server.url + "/")
    assert page.status_code == 200 and "errandbot" in page.text
    assert "script-src 'self'" in page.headers["content-security-policy"]


def test_every_api_call_needs_a_valid_token(server: Server) -> None:
    with server.client(None) as c:
        for method, path in [("GET", "/api/runs"), ("POST", "/api/errands"),
                             ("GET", "/api/runs/abc"), ("POST", "/api/runs/abc/answer"),
                             ("GET", "/api/audit")]:
            r = c.request(method, path, json={"instruction": FRIDGE})
            assert r.status_code == 401, (method, path, r.text)
            assert r.headers["www-authenticate"] == "Bearer"
            assert "errandbot users add" in r.json()["detail"]
        wrong = {"Authorization": "Bearer eb_" + "x" * 43}
        r = c.get("/api/me", headers=wrong)
        assert r.status_code == 401 and r.json()["detail"] == "invalid or revoked token"
        r = c.get("/api/me", headers={"Authorization": "Basic " + server.tokens["alice"]})
        assert r.status_code == 401
    with server.client("alice") as c:
        assert c.get("/api/me").json() == {"name": "alice"}


def test_the_page_reads_the_variable_pattern_from_the_server(server: Server) -> None:
    meta = httpx.get(server.url + "/api/meta").json()
    assert meta["variable_pattern"] == VARIABLE_PATTERN and meta["user_variable"] == "@user@"
    page = httpx.get(server.url + "/static/app.js").text
    assert "/api/meta" in page
    # The run statuses too: the page names none of them itself.
    assert meta["statuses"] == {s.name: s.value for s in RunStatus}
    assert set(meta["finished"]) == {"succeeded", "failed", "cancelled"}
    assert set(meta["open"]) == {"planning", "running", "waiting", "waiting-expired"}
    assert not re.search(r'(view|run)\.status\s*[!=]==\s*"', page)
    assert not re.search(r'\]\.includes\(view\.status\)', page)


def test_a_wrong_origin_is_refused(server: Server) -> None:
    with server.client("alice") as c:
        r = c.get("/api/me", headers={"Origin": "http://evil.example"})
        assert r.status_code == 403
        assert "origin 'http://evil.example' is not allowed" in r.json()["detail"]
        r = c.post("/api/errands", json={"instruction": FRIDGE},
                   headers={"Origin": "http://evil.example"})
        assert r.status_code == 403
        assert c.get("/api/me", headers={"Origin": server.url}).status_code == 200
        assert c.get("/api/me", headers={"Origin": LAB}).status_code == 200
    with pytest.raises(InvalidStatus) as refused:
        connect(server.ws_url, origin="http://evil.example")
    assert refused.value.response.status_code == 403


def test_the_websocket_first_message_must_be_the_token(server: Server) -> None:
    with connect(server.ws_url, origin=server.url) as ws:
        ws.send(json.dumps({"type": "ping"}))
        assert json.loads(ws.recv(timeout=10))["type"] == "error"
        with pytest.raises(ConnectionClosed) as closed:
            ws.recv(timeout=10)
        assert closed.value.rcvd is not None and closed.value.rcvd.code == 4401
    with connect(server.ws_url, origin=server.url) as ws:
        ws.send(server.tokens["alice"] + "x")
        assert json.loads(ws.recv(timeout=10))["type"] == "error"
    with connect(server.ws_url, origin=server.url) as ws:
        ws.send(json.dumps({"token": server.tokens["bob"]}))
        assert json.loads(ws.recv(timeout=10)) == {"type": "hello", "user": "bob"}
        ws.send('{"type":"ping"}')
        assert json.loads(ws.recv(timeout=10)) == {"type": "pong"}
        ws.send(json.dumps({"type": "ping"}))  # as json.dumps and the docs write it
        assert json.loads(ws.recv(timeout=10)) == {"type": "pong"}


def test_an_assistant_token_reaches_neither_the_api_nor_the_websocket(server: Server) -> None:
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "errandbot", "users", "token", "bob",
                          "--assistant", "--json", "--db", str(server.db)], env=server.env,
                         capture_output=True, text=True, timeout=120, check=True)
    token = json.loads(out.stdout)["token"]
    with connect(server.ws_url, origin=server.url) as ws:
        ws.send(token)
        said = json.loads(ws.recv(timeout=10))
        assert said["type"] == "error" and "only /api/mcp/" in said["error"]
        with pytest.raises(ConnectionClosed):
            ws.recv(timeout=10)
    r = httpx.get(f"{server.url}/api/me", headers={"Authorization": f"Bearer {token}"})
    assert r.status_code == 403 and "only /api/mcp/" in r.json()["detail"]
    with server.client("bob") as c:  # the person's own token still works
        assert c.get("/api/me").status_code == 200


def test_bad_input_is_one_clear_line_and_changes_nothing(server: Server) -> None:
    with server.client("carol") as c:
        before = c.get("/api/runs").json()
        for instruction, words in [("", "empty instruction"),
                                   ("Go to the fridge and give me @drink.", "unclosed variable"),
                                   ("x" * 501, "at most 500"),
                                   ("Go to the fridge\x00", "control characters")]:
            r = c.post("/api/errands", json={"instruction": instruction})
            assert r.status_code == 400, r.text
            detail = r.json()["detail"]
            assert words in detail and "\n" not in detail
        r = c.post("/api/errands", json={"text": "no instruction key"})
        assert r.status_code == 400
        assert r.json() == {"detail": "invalid request: instruction: Field required"}
        r = c.post("/api/errands", content=b'{"instruction": ',
                   headers={"Content-Type": "application/json"})
        assert r.status_code == 400
        assert r.json() == {"detail": "the request body is not valid JSON"}
        assert c.get("/api/runs").json() == before
        assert c.get("/api/runs/000000000000").status_code == 404


def test_fridge_errand_over_the_api_placed_on_the_desk(server: Server) -> None:
    events = Events(server, "alice")
    bob = Events(server, "bob")
    try:
        run_id = start(server, "alice", FRIDGE)
        view = server.wait_for("alice", run_id, waiting_on("approve"))
        assert view["plan"] == ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]
        approve_hash = view["question"]["options_hash"]
        with server.client("alice") as c:
            r = c.post(f"/api/runs/{run_id}/answer",
                       json={"answer": "approve", "options_hash": approve_hash})
            assert r.status_code == 200, r.text
            assert r.json()["outcome"] == "applied"
            # Sent twice (a double tap): stored once; the robot is still looking at the fridge.
            again = c.post(f"/api/runs/{run_id}/answer",
                           json={"answer": "approve", "options_hash": approve_hash})
            assert again.status_code == 200 and again.json()["outcome"] == "duplicate"
        view = server.wait_for("alice", run_id, waiting_on("choose"))
        q = view["question"]
        assert q["variable"] == "drink" and q["present"] == "placement"
        dest = q["destination"]
        assert dest["symbol"] == DESK
        assert dest["surface"] == {"width": 1.2, "depth": 0.7, "height": 0.72}
        items = [o["item"] for o in q["options"]]
        assert "Georgia Emerald Mountain Blend" in items
        # Images by URL only: no path on the server (its data folder) in what the page gets.
        assert str(server.tmp) not in json.dumps(view) and "image" not in q
        assert [lk["image_url"] for lk in view["looks"]] == [q["image_url"]]
        with server.client("alice") as c:
            image = c.get(q["image_url"])
            assert image.status_code == 200 and image.content[:8] == b"\x89PNG\r\n\x1a\n"
            base = {"variable": "drink", "answer": "Georgia", "options_hash": q["options_hash"]}
            refusals = [
                ({"pose": {"frame": DESK, "x": 0.9, "y": 0.0, "yaw": 0}}, 422, "is off"),
                ({"pose": {"frame": "/eng2/7f/room73B2-table-front1", "x": 0, "y": 0}}, 422,
                 "place the object on the user's desk"),
                ({"pose": {"frame": DESK, "x": 0, "y": 0, "z": 1.5}}, 422, "not on the surface"),
                ({"answer": "Chili Chicken"}, 422, "not among"),
                ({"options_hash": "0000000000000000"}, 409, "changed since they were shown"),
                ({"variable": None, "answer": "reject", "options_hash": None}, 409,
                 "no longer pending"),
            ]
            for change, status, words in refusals:
                r = c.post(f"/api/runs/{run_id}/answer", json={**base, **change})
                assert r.status_code == status, (change, r.text)
                assert words in r.json()["detail"], (change, r.text)
            pose = {"frame": DESK, "x": 0.25, "y": -0.1, "z": 0.72, "yaw": 390}
            sent = time.monotonic()
            r = c.post(f"/api/runs/{run_id}/answer", json={**base, "pose": pose})
            assert r.status_code == 200, r.text
            body = r.json()
            assert body["outcome"] == "applied"
            assert body["item"] == "Georgia Emerald Mountain Blend"
            assert body["pose"] == {"variable": "drink", "item": body["item"], "frame": DESK,
                                    "x": 0.25, "y": -0.1, "z": 0.72, "yaw": 30.0}
            again = c.post(f"/api/runs/{run_id}/answer", json={**base, "pose": pose})
            # A duplicate (whether or not the run has finished meanwhile): applied once.
            assert (again.status_code, again.json().get("outcome")) == (200, "duplicate"), \
                again.text
        view = server.wait_for("alice", run_id, lambda v: v["status"] == "succeeded")
        assert view["bindings"] == {"drink": "Georgia Emerald Mountain Blend", "user": DESK}
        assert [t["skill"] for t in view["trace"]] == ["go_to", "pick", "go_to", "pass"]
        assert view["trace"][2]["args"] == {"place": DESK}
        # the robot set the drink down where it was placed, not just somewhere at the desk
        assert view["trace"][3]["detail"]["pose"] == {"frame": DESK, "x": 0.25, "y": -0.1,
                                                      "z": 0.72, "yaw": 30.0}
        assert view["where"]["symbol"] == DESK
        assert [(p["item"], p["yaw"]) for p in view["placements"]] == [(body["item"], 30.0)]
        time.sleep(0.3)
        assert str(server.tmp) not in json.dumps(view) + json.dumps(events.of(run_id))
        kinds = [m.get("kind") or m["type"] for m in events.of(run_id)]
        assert "answer" in kinds and "step" in kinds and "done" in kinds
        after = [t for t, m in events.messages if m.get("run_id") == run_id
                 and m.get("kind") == "chosen"]
        assert after and after[0] > sent
        assert bob.of(run_id) == []
        with server.client("alice") as c:
            audit = c.get("/api/audit", params={"run_id": run_id}).json()
        actions = [(e["action"], e["outcome"]) for e in reversed(audit)]
        assert actions[0] == ("errand", "ok")
        assert ("approve", "applied") in actions and ("approve", "duplicate") in actions
        assert [a for a in actions if a == ("choose", "applied")] == [("choose", "applied")]
        assert ("choose", "stale") in actions and ("choose", "refused") in actions
        # One entry per robot action in the run's stored action log, in order, once each.
        robot = [e for e in reversed(audit) if e["action"] == "robot"]
        assert [(e["detail"]["command"], e["detail"]["skill"], e["outcome"]) for e in robot] == [
            ("navigate", "go_to", "done"), ("open", "pick", "done"), ("capture", None, "done"),
            ("pick", "pick", "done"), ("navigate", "go_to", "done"), ("hand_over", "pass", "done")]
        assert [e["detail"]["n"] for e in robot] == list(range(6))
        chosen = next(e for e in audit if e["action"] == "choose" and e["outcome"] == "applied")
        assert chosen["user"] == "alice" and chosen["detail"]["pose"]["yaw"] == 30.0
    finally:
        events.close()
        bob.close()


def test_a_recalled_errand_with_a_buy_still_waits_for_approval(server: Server) -> None:
    first = start(server, "alice", SUBWAY)
    view = server.wait_for("alice", first, waiting_on("approve"))
    with server.client("alice") as c:
        c.post(f"/api/runs/{first}/answer",
               json={"answer": "approve", "options_hash": view["question"]["options_hash"]})
        view = server.wait_for("alice", first, waiting_on("choose"))
        c.post(f"/api/runs/{first}/answer",
               json={"variable": "food", "answer": "Chili Chicken",
                     "options_hash": view["question"]["options_hash"]})
    server.wait_for("alice", first, lambda v: v["status"] == "succeeded")
    again = start(server, "bob", "Go to the Subway and buy @lunch@.")
    view = server.wait_for("bob", again, waiting_on("approve"))
    assert view["reused"] is True and view["trace"] == []
    with server.client("bob") as c:
        r = c.post(f"/api/runs/{again}/answer",
                   json={"answer": "reject", "options_hash": view["question"]["options_hash"]})
        assert r.status_code == 200
    view = server.wait_for("bob", again, lambda v: v["status"] == "cancelled")
    assert all(t["status"] == "skipped" for t in view["trace"])


def test_another_persons_run_is_not_found(server: Server) -> None:
    run_id = start(server, "alice", FRIDGE)
    view = server.wait_for("alice", run_id, waiting_on("approve"))
    with server.client("bob") as c:
        assert c.get(f"/api/runs/{run_id}").status_code == 404
        assert c.get(f"/api/runs/{run_id[:6]}").status_code == 404
        r = c.post(f"/api/runs/{run_id}/answer",
                   json={"answer": "approve", "options_hash": view["question"]["options_hash"]})
        assert r.status_code == 404 and "of yours" in r.json()["detail"]
        assert c.post(f"/api/runs/{run_id}/cancel").status_code == 404
        assert c.post(f"/api/runs/{run_id}/correct", json={"text": "no"}).status_code == 404
        assert c.get(f"/api/runs/{run_id}/image/drink").status_code == 404
        assert run_id not in [r["run_id"] for r in c.get("/api/runs").json()]
        assert all(e["user"] == "bob" for e in c.get("/api/audit").json())
    with server.client("alice") as c:
        r = c.post(f"/api/runs/{run_id}/cancel")
        assert r.status_code == 200 and r.json()["status"] == "cancelled"


def test_correction_replans_and_the_old_plan_is_kept_as_rejected(server: Server) -> None:
    run_id = start(server, "carol", FRIDGE)
    view = server.wait_for("carol", run_id, waiting_on("approve"))
    with server.client("carol") as c:
        r = c.post(f"/api/runs/{run_id}/correct",
                   json={"text": "Bring it to Inaba's desk instead",
                         "options_hash": view["question"]["options_hash"]})
        assert r.status_code == 202, r.text
        new = r.json()["run_id"]
        assert r.json()["corrects"] == run_id
    old = server.wait_for("carol", run_id, lambda v: v["status"] == "cancelled")
    assert old["corrected_by"] == new
    view = server.wait_for("carol", new, waiting_on("approve"))
    assert view["plan"][2] == "Go to Inaba's desk" and view["correction"]
    assert view["corrects"] == run_id


def test_the_plan_question_says_what_the_plan_does_not_do(server: Server) -> None:
    """The page is told, with the plan it asks the person to approve, which part of the errand
    the plan leaves undone; approved, the rest runs and the report still says it."""
    run_id = start(server, "bob", "Go to the kitchen on 7F and wash the dishes")
    view = server.wait_for("bob", run_id, waiting_on("approve"))
    assert view["plan"] == ["Go to the kitchen on 7F"]
    question = view["question"]
    assert question["present"] == "plan"
    assert [n["text"] for n in question["not_done"]] == ["wash the dishes"]
    assert "wash" in question["not_done"][0]["reason"]
    assert view["not_done"] == question["not_done"]
    with server.client("bob") as c:
        r = c.post(f"/api/runs/{run_id}/answer",
                   json={"answer": "approve", "options_hash": question["options_hash"]})
        assert r.status_code == 200 and r.json()["outcome"] == "applied", r.text
    view = server.wait_for("bob", run_id, lambda v: v["status"] == "succeeded")
    assert [t["skill"] for t in view["trace"]] == ["go_to"]
    assert view["not_done"] == question["not_done"]


def test_rate_limit_on_errands(server: Server) -> None:
    with server.client("dave") as c:
        codes = [c.post("/api/errands", json={"instruction": "bad @x"}).status_code
                 for _ in range(31)]
        assert codes == [400] * 30 + [429]
        r = c.post("/api/errands", json={"instruction": FRIDGE})
        assert r.status_code == 429
        assert "at most 30 per 60 s" in r.json()["detail"]
        assert int(r.headers["retry-after"]) >= 1
    with server.client("alice") as c:
        assert c.post("/api/errands", json={"instruction": "bad @x"}).status_code == 400


def test_no_token_reaches_the_log_or_the_audit(server: Server) -> None:
    log = "".join(server.log)
    assert "POST /api/errands" in log
    with server.client("alice") as c:
        audit = json.dumps(c.get("/api/audit").json())
    for token in server.tokens.values():
        assert token not in log and token not in audit
    assert "Traceback" not in log


def test_a_question_survives_a_crash_of_the_server(tmp_path_factory: pytest.TempPathFactory
                                                   ) -> None:
    srv = Server(tmp_path_factory.mktemp("crash"), users=("erin",))
    srv.start()
    try:
        run_id = start(srv, "erin", SUBWAY)
        view = srv.wait_for("erin", run_id, waiting_on("approve"))
        with srv.client("erin") as c:
            c.post(f"/api/runs/{run_id}/answer",
                   json={"answer": "approve", "options_hash": view["question"]["options_hash"]})
        asked = srv.wait_for("erin", run_id, waiting_on("choose"))["question"]
        assert srv.proc is not None
        srv.proc.kill()
        srv.proc.wait(timeout=10)
        srv.proc = None
        srv.start()
        view = srv.wait_for("erin", run_id, waiting_on("choose"))
        assert view["question"]["id"] == asked["id"]
        with srv.client("erin") as c:
            r = c.post(f"/api/runs/{run_id}/answer",
                       json={"variable": "food", "answer": "BLT",
                             "options_hash": asked["options_hash"]})
            assert r.status_code == 200 and r.json()["outcome"] == "applied"
        view = srv.wait_for("erin", run_id, lambda v: v["status"] == "succeeded")
        assert view["bindings"] == {"food": "BLT"}
        assert [t["status"] for t in view["trace"]] == ["done", "done"]
    finally:
        srv.stop()
