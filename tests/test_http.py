"""The shared HTTP client's retries and one-line errors, against scripted server answers.

The server is an ``httpx.MockTransport`` (httpx's own transport double): the client's real
request, retry and error code runs, only the socket is replaced, and the waits between retries
are recorded instead of slept. The same behaviour over a real loopback server is in
``test_planner_openai.py``.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

import httpx
import pytest

from errandbot.http import BackendError, HttpClient
from errandbot.planner.base import PlanRequest
from errandbot.planner.checker import action_specs
from errandbot.planner.openai import OpenAIPlanner
from errandbot.skills import SkillLibrary

Answer = Callable[[httpx.Request], httpx.Response]


def _client(answers: list[Answer], waits: list[float], **kw: Any) -> tuple[HttpClient, list[
        httpx.Request]]:
    """A client whose server gives ``answers`` in turn; the requests it got."""
    seen: list[httpx.Request] = []

    def handler(request: httpx.Request) -> httpx.Response:
        seen.append(request)
        return answers[min(len(seen), len(answers)) - 1](request)

    options: dict[str, Any] = {"retries": 3, "backoff": 0.5}
    options.update(kw)
    client = HttpClient("http://llm.test/v1", sleep=waits.append,
                        transport=httpx.MockTransport(handler), **options)
    client.connect()
    return client, seen


def _status(code: int, headers: dict[str, str] | None = None) -> Answer:
    return lambda request: httpx.Response(code, json={"error": "busy"}, headers=headers)


def _ok(request: httpx.Request) -> httpx.Response:
    return httpx.Response(200, json={"ok": True})


def test_5xx_is_retried_with_exponential_backoff() -> None:
    waits: list[float] = []
    client, seen = _client([_status(503), _status(502), _ok], waits)
    assert client.post_json("/chat", {"a": 1}) == {"ok": True}
    assert len(seen) == 3 and waits == [0.5, 1.0]
    assert seen[0].url == "http://llm.test/v1/chat"


def test_retry_after_is_honoured_and_capped() -> None:
    waits: list[float] = []
    client, _ = _client([_status(429, {"Retry-After": "3"}), _status(429, {"Retry-After": "600"}),
                         _ok], waits)
    assert client.post_json("/chat", {}) == {"ok": True}
    assert waits == [3.0, 30.0]


def test_a_4xx_is_not_retried_and_is_one_line() -> None:
    waits: list[float] = []
    client, seen = _client([lambda r: httpx.Response(400, text="bad\nrequest: no model")], waits)
    with pytest.raises(BackendError) as info:
        client.post_json("/chat", {})
    assert len(seen) == 1 and waits == []
    assert str(info.value) == "http://llm.test/v1/chat answered HTTP 400: bad request: no model"


def test_giving_up_names_the_attempts() -> None:
    waits: list[float] = []
    client, seen = _client([_status(503)], waits, retries=2)
    with pytest.raises(BackendError, match=r"HTTP 503: .* \(after 3 attempts\)$"):
        client.post_json("/chat", {})
    assert len(seen) == 3 and waits == [0.5, 1.0]


@pytest.mark.parametrize(("body", "message"), [
    (b"<html>oops</html>", "answered with something that is not JSON"),
    (b"[1, 2]", "answered with JSON that is not an object"),
])
def test_an_answer_that_is_not_a_json_object_is_refused(body: bytes, message: str) -> None:
    client, _ = _client([lambda r: httpx.Response(200, content=body)], [])
    with pytest.raises(BackendError, match=message):
        client.post_json("/chat", {})


def test_a_connection_error_is_retried_then_one_line() -> None:
    def refuse(request: httpx.Request) -> httpx.Response:
        raise httpx.ConnectError("connection refused", request=request)

    waits: list[float] = []
    client, seen = _client([refuse], waits, retries=1)
    with pytest.raises(BackendError) as info:
        client.post_json("/chat", {})
    assert len(seen) == 2 and waits == [0.5]
    assert str(info.value) == ("cannot reach http://llm.test/v1/chat (ConnectError: connection "
                               "refused) (after 2 attempts)")


def test_the_planner_sends_its_request_through_the_transport() -> None:
    """The OpenAI-compatible planner over the double: one chat request, the steps read back."""
    bodies: list[Any] = []

    def server(request: httpx.Request) -> httpx.Response:
        bodies.append(json.loads(request.content))
        content = json.dumps({"steps": ["Go to the fridge", "Pick up @drink@"]})
        return httpx.Response(200, json={"choices": [{"message": {"content": content}}]})

    planner = OpenAIPlanner("http://llm.test/v1", retries=0, shots=1,
                            transport=httpx.MockTransport(server))
    planner.start()
    skills = SkillLibrary.builtin()
    steps = planner.plan_steps(PlanRequest("Go to the fridge and give me @drink@.", ["drink"],
                                           action_specs(skills), ["the fridge"]))
    assert steps == ["Go to the fridge", "Pick up @drink@"]
    assert bodies and bodies[0]["messages"][-1]["role"] == "user"
    assert "@drink@" in bodies[0]["messages"][-1]["content"]
