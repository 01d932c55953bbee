"""``errandbot mcp`` end to end with the official MCP Python SDK's client over stdio: the
paper's two errands sent by an assistant, the plan approved by the person at the terminal (the
assistant may not approve a purchase or a hand-over), the choice read with its camera image and
answered by the assistant, then again under a standing approval with one answer; places, skills,
runs, resources and cancel. The server is a real ``errandbot`` process on the real parts
(parser, embedder, simulated robot, OCR, SQLite); scripted answers stand in for the person."""

from __future__ import annotations

import base64
import json
import subprocess
import sys
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from pathlib import Path
from typing import Any

import anyio
import pytest

from components import require
from errandbot.cli import main

try:
    from mcp import ClientSession, StdioServerParameters, stdio_client
    from mcp.types import ImageContent
    MISSING = None
except ImportError as exc:  # the mcp extra: make test installs it
    MISSING = f"the MCP Python SDK ({exc.name}); pip install -e '.[mcp]'"

SUBWAY = "Go to the Subway and buy @food@."
FRIDGE = "Go to the fridge and give me @drink@."
ERRANDBOT = str(Path(sys.executable).parent / "errandbot")


@pytest.fixture(autouse=True)
def sdk(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    require("mcp", MISSING)
    # the person at the terminal (``person``) uses the test's own data folder, restored after
    monkeypatch.setenv("ERRANDBOT_DATA_DIR", str(tmp_path / "data"))


@asynccontextmanager
async def session(tmp_path: Path) -> AsyncIterator[ClientSession]:
    params = StdioServerParameters(
        command=ERRANDBOT, args=["mcp", "--db", str(tmp_path / "db.sqlite3"), "--person", "ken"],
        env={"ERRANDBOT_DATA_DIR": str(tmp_path / "data"), "HOME": str(tmp_path)})
    with open(tmp_path / "server.log", "w") as errlog:
        async with stdio_client(params, errlog=errlog) as (read, write):
            async with ClientSession(read, write) as client:
                await client.initialize()
                yield client


def text(result: Any) -> str:
    """The text of a result's first content part (a tool's, or a resource's)."""
    part = (result.content if hasattr(result, "content") else result.contents)[0]
    assert isinstance(part.text, str)
    return part.text


async def call(client: ClientSession, tool: str, **args: Any) -> tuple[Any, Any]:
    result = await client.call_tool(tool, args)
    assert not result.is_error, result.content
    return result.structured_content, result


def person(tmp_path: Path, *argv: str) -> int:
    """The person at the terminal, on the same database (and data folder, set by ``sdk``)."""
    return main([*argv, "--db", str(tmp_path / "db.sqlite3")])


async def errand_twice(tmp_path: Path, instruction: str, variable: str, choice: str) -> None:
    async with session(tmp_path) as client:
        run, _ = await call(client, "send_errand", instruction=instruction)
        assert run["status"] == "waiting", run
        assert run["question"]["kind"] == "approve" and run["question"]["person_only"]
        refused = await client.call_tool("answer", {"run_id": run["run_id"],
                                                    "answer": "approve"})
        assert refused.is_error and "person's own approval" in text(refused)
        assert person(tmp_path, "runs", "approve", run["run_id"]) == 0  # at the terminal

        asked, raw = await call(client, "get_run", run_id=run["run_id"])
        question = asked["question"]
        assert question["kind"] == "choose" and question["variable"] == variable
        items = [o["item"] for o in question["options"]]
        assert any(i.startswith(choice) for i in items) and all(
            o["verified"] for o in question["options"])
        images = [c for c in raw.content if isinstance(c, ImageContent)]
        assert len(images) == 1 and images[0].mime_type.startswith("image/")
        assert len(base64.b64decode(images[0].data)) > 1000

        done, _ = await call(client, "answer", run_id=run["run_id"], answer=choice,
                             options_hash=question["options_hash"])
        assert done["status"] == "succeeded", done
        assert done["bindings"][variable].startswith(choice)
        assert done["interventions"] == 2

        tasks = await client.read_resource("errandbot://tasks")
        [task] = json.loads(text(tasks))
        assert task["instruction"] == instruction
        assert person(tmp_path, "approvals", "add", str(task["id"]), "--person", "ken") == 0

        again, _ = await call(client, "send_errand", instruction=instruction)
        assert again["status"] == "waiting" and again["reused"]
        assert again["question"]["kind"] == "choose"  # no plan question: standing approval
        done, _ = await call(client, "answer", run_id=again["run_id"], answer=choice)
        assert done["status"] == "succeeded" and done["interventions"] == 1


def test_the_subway_errand_from_an_assistant(tmp_path: Path) -> None:
    anyio.run(errand_twice, tmp_path, SUBWAY, "food", "Chili Chicken")


def test_the_fridge_errand_from_an_assistant(tmp_path: Path) -> None:
    anyio.run(errand_twice, tmp_path, FRIDGE, "drink", "Georgia")


async def browse(tmp_path: Path) -> None:
    async with session(tmp_path) as client:
        tools = {t.name: t for t in (await client.list_tools()).tools}
        assert {"send_errand", "get_run", "answer", "cancel_run", "list_runs", "list_places",
                "list_skills"} <= set(tools)
        assert "person's own approval" in (tools["answer"].description or "")
        assert "person's own approval" in (tools["send_errand"].description or "")
        places, _ = await call(client, "list_places")
        assert any(p["name"] == "Subway" and p["menu"] for p in places["items"])
        skills, _ = await call(client, "list_skills")
        needs = {s["name"] for s in skills["items"] if s["needs_person_approval"]}
        assert "buy" in needs and "go_to" not in needs
        world = await client.read_resource("errandbot://world")
        assert json.loads(text(world))["name"] == "eng2"

        # a plan with no approval-level skill the assistant may approve
        run, _ = await call(client, "send_errand", instruction="Go to room 31A.")
        assert run["question"]["kind"] == "approve" and not run["question"]["person_only"]
        done, _ = await call(client, "answer", run_id=run["run_id"], answer="approve")
        assert done["status"] == "succeeded"

        waiting, _ = await call(client, "send_errand", instruction=SUBWAY)
        cancelled, _ = await call(client, "cancel_run", run_id=waiting["run_id"])
        assert cancelled["status"] == "cancelled"
        runs, _ = await call(client, "list_runs")
        assert [r["run_id"] for r in runs["items"]] == [waiting["run_id"], run["run_id"]]

        bad = await client.call_tool("send_errand", {"instruction": "Go to the @food."})
        assert bad.is_error and len(text(bad).splitlines()) == 1
        missing = await client.call_tool("get_run", {"run_id": "nope"})
        assert missing.is_error and "no run" in text(missing)


def test_tools_resources_and_refusals(tmp_path: Path) -> None:
    anyio.run(browse, tmp_path)


def assistant_token(server: Any, name: str) -> str:
    """``errandbot users token NAME --assistant --json`` on the server's database."""
    out = subprocess.run([sys.executable, "-m", "errandbot", "users", "token", name,
                          "--assistant", "--json", "--db", str(server.db)], env=server.env,
                         capture_output=True, text=True, timeout=120, check=True)
    data = json.loads(out.stdout)
    assert data["kind"] == "assistant" and data["token"] != server.tokens[name]
    return str(data["token"])


async def over_http(server: Any, instruction: str, variable: str, choice: str) -> None:
    from httpx2 import AsyncClient
    from mcp.client.streamable_http import streamable_http_client

    async def until(client: ClientSession, run_id: str, done: Any) -> tuple[Any, Any]:
        for _ in range(600):
            view, raw = await call(client, "get_run", run_id=run_id)
            if done(view):
                return view, raw
            await anyio.sleep(0.2)
        raise AssertionError(f"run {run_id} did not get there: {view}")

    headers = {"Authorization": f"Bearer {assistant_token(server, 'alice')}"}
    async with AsyncClient(headers=headers, timeout=60) as http, \
            streamable_http_client(f"{server.url}/api/mcp/", http_client=http) as (read, write), \
            ClientSession(read, write) as client:
        await client.initialize()
        started, _ = await call(client, "send_errand", instruction=instruction)
        run_id = started["run_id"]
        plan, _ = await until(client, run_id, lambda v: v.get("question") is not None)
        assert plan["question"]["kind"] == "approve" and plan["question"]["person_only"]
        refused = await client.call_tool("answer", {"run_id": run_id, "answer": "approve"})
        assert refused.is_error and "person's own approval" in text(refused)
        with server.client("alice") as page:  # the person approves on the web page
            assert page.post(f"/api/runs/{run_id}/answer",
                             json={"variable": None, "answer": "approve"}).status_code == 200
        asked, raw = await until(client, run_id, lambda v: (v.get("question") or {}).get(
            "kind") == "choose")
        assert asked["question"]["variable"] == variable
        assert any(isinstance(c, ImageContent) for c in raw.content)
        await call(client, "answer", run_id=run_id, answer=choice)
        done, _ = await until(client, run_id, lambda v: v["status"] in ("succeeded", "failed"))
        assert done["status"] == "succeeded" and done["bindings"][variable].startswith(choice)
        assert done["interventions"] == 2
        mine, _ = await call(client, "list_runs")
        assert [r["run_id"] for r in mine["items"]] == [run_id]
        with server.client("alice") as page:  # the same run on the person's web page
            assert page.get(f"/api/runs/{run_id}").json()["status"] == "succeeded"
            entries = page.get("/api/audit", params={"run_id": run_id}).json()
        by = {(e["action"], e["detail"].get("source")) for e in entries
              if e["action"] in ("errand", "approve", "choose")}
        assert by == {("errand", "mcp"), ("approve", None), ("choose", "mcp")}, entries

    headers = {"Authorization": f"Bearer {assistant_token(server, 'bob')}"}
    async with AsyncClient(headers=headers, timeout=60) as http, \
            streamable_http_client(f"{server.url}/api/mcp/", http_client=http) as (read, write), \
            ClientSession(read, write) as client:
        await client.initialize()
        other = await client.call_tool("get_run", {"run_id": run_id})
        assert other.is_error  # alice's run is not bob's
        assert (await call(client, "list_runs"))[0]["items"] == []


@pytest.mark.parametrize(("instruction", "variable", "choice"),
                         [(SUBWAY, "food", "Chili Chicken"), (FRIDGE, "drink", "Georgia")])
def test_the_paper_errands_over_streamable_http_with_the_bearer_token(
        tmp_path: Path, instruction: str, variable: str, choice: str) -> None:
    import httpx

    from web_harness import running_server

    with running_server(tmp_path) as server:
        nobody = httpx.post(f"{server.url}/api/mcp/", json={"jsonrpc": "2.0", "id": 1,
                                                            "method": "tools/list"})
        assert nobody.status_code == 401
        wrong = httpx.post(f"{server.url}/api/mcp/", json={}, headers={
            "Authorization": "Bearer eb_not-a-token"})
        assert wrong.status_code == 401
        own = httpx.post(f"{server.url}/api/mcp/", json={}, headers={
            "Authorization": f"Bearer {server.tokens['alice']}"})
        assert own.status_code == 403 and "--assistant" in own.json()["detail"]
        anyio.run(over_http, server, instruction, variable, choice)


def test_an_assistant_token_reaches_only_the_mcp_tools(tmp_path: Path) -> None:
    import httpx

    from web_harness import running_server

    with running_server(tmp_path, users=("alice",)) as server:
        token = assistant_token(server, "alice")
        with server.client("alice") as page:  # the person's own token still works
            run_id = page.post("/api/errands", json={"instruction": SUBWAY}).json()["run_id"]
        auth = {"Authorization": f"Bearer {token}"}
        for method, path, body in [
                ("POST", f"/api/runs/{run_id}/answer", {"variable": None, "answer": "approve"}),
                ("POST", "/api/errands", {"instruction": SUBWAY}),
                ("POST", f"/api/runs/{run_id}/cancel", {}),
                ("GET", f"/api/runs/{run_id}", None),
                ("GET", "/api/approvals", None)]:
            refused = httpx.request(method, f"{server.url}{path}", json=body, headers=auth)
            assert refused.status_code == 403, (path, refused.text)
            detail = refused.json()["detail"]
            assert "only /api/mcp/" in detail and "\n" not in detail
        listed = httpx.post(f"{server.url}/api/mcp/", headers={
            **auth, "Accept": "application/json, text/event-stream"},
            json={"jsonrpc": "2.0", "id": 1, "method": "tools/list"})
        assert listed.status_code != 403, listed.text
        with server.client("alice") as page:  # the run was not answered nor cancelled
            assert page.get(f"/api/runs/{run_id}").json()["status"] in ("planning", "waiting")


def test_without_the_sdk_the_command_names_the_extra(tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(sys.modules, "mcp", None)  # as if the mcp extra were not installed
    assert person(tmp_path, "mcp") == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and 'pip install -e ".[mcp]"' in err


async def over_the_limit(server: Any) -> None:
    from httpx2 import AsyncClient
    from mcp.client.streamable_http import streamable_http_client

    headers = {"Authorization": f"Bearer {assistant_token(server, 'alice')}"}
    async with AsyncClient(headers=headers, timeout=60) as http, \
            streamable_http_client(f"{server.url}/api/mcp/", http_client=http) as (read, write), \
            ClientSession(read, write) as client:
        await client.initialize()
        await call(client, "send_errand", instruction=FRIDGE)
        await call(client, "send_errand", instruction=FRIDGE)
        refused = await client.call_tool("send_errand", {"instruction": FRIDGE})
        assert refused.is_error and "too many errands: at most 2 per 60 s" in text(refused)
        assert len((await call(client, "list_runs"))[0]["items"]) == 2
    with server.client("alice") as page:  # the page and the assistant share the person's limit
        assert page.post("/api/errands", json={"instruction": FRIDGE}).status_code == 429


def test_the_persons_rate_limits_apply_to_the_assistant(tmp_path: Path) -> None:
    from web_harness import running_server

    with running_server(tmp_path, {"ERRANDBOT_RATE_ERRANDS": "2/60"}, users=("alice",)) as server:
        anyio.run(over_the_limit, server)
