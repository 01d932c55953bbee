"""The ``openai`` planner backend: chat completions on any OpenAI-compatible server.

Works with OpenAI, Ollama, vLLM and llama.cpp's own server (``python -m llama_cpp.server``). The
request carries a system prompt built from the ``PlanRequest`` (the actions with their
descriptions, the place names, the rules), the examples as earlier user/assistant turns, and the
errand with any correction or the reasons a previous plan was rejected. The answer is asked for as
JSON ``{"steps": [...]}``. Decision: structured output is negotiated once per backend, from the
strictest form down (``json_schema``; then ``json_object`` with the schema, which llama.cpp's
server turns into a grammar; then plain ``json_object``), and the form the server accepted is kept.
Rejected alternative: one fixed form, which either loses the schema on servers that have it or
fails outright on servers that only know JSON mode. A malformed answer is the model's mistake, not
the transport's: it is returned as it came, and the checker's repair loop sends it back.
"""

from __future__ import annotations

import json
import re
import time
from collections.abc import Callable
from typing import Any

from errandbot.http import BackendError, HttpClient, chat_content
from errandbot.planner.base import PlanRequest
from errandbot.planner.grammar import MAX_STEPS
from errandbot.planner.prompt import adapt_steps, load_builtin_examples, parse_steps, similarity

SCHEMA: dict[str, Any] = {
    "type": "object",
    "properties": {
        "steps": {
            "type": "array",
            "items": {"type": "string"},
            "minItems": 1,
            "maxItems": MAX_STEPS,
        }
    },
    "required": ["steps"],
    "additionalProperties": False,
}
"""The JSON schema of an answer: the plan's steps as sentences."""

FORMATS: tuple[dict[str, Any], ...] = (
    {"type": "json_schema", "json_schema": {"name": "plan", "strict": True, "schema": SCHEMA}},
    {"type": "json_object", "schema": SCHEMA},
    {"type": "json_object"},
)
"""``response_format`` values tried in order until the server accepts one."""

_REFUSED = re.compile(r"HTTP (400|415|422)\b|response_format|json_schema")
_NUMBER = re.compile(r"^\s*(?:\d+\s*[.)]|[-*•])\s*")


def system_prompt(request: PlanRequest) -> str:
    """The instructions for the model: actions, places, rules and the answer's form."""
    lines = [
        "You plan errands for a service robot. Write the plan as short steps, one action each,",
        "in the order the robot does them. Each step starts with one of these actions:",
    ]
    for a in request.actions:
        shown = a.verb if a.argument is None else f"{a.verb} <{a.argument}>"
        lines.append(f"- {shown}: {a.description}")
    if request.places:
        lines.append("Places the errand names: " + "; ".join(dict.fromkeys(request.places)) + ".")
    lines += [
        "Rules:",
        "- Use only the actions listed above; nothing else.",
        "- Keep every @variable@ exactly as written (for example @drink@); invent none.",
        "- @user@ is the person who asked: write 'Go to the @user@' to come back to them.",
        "- Do only what the errand asks.",
        'Answer with JSON only: {"steps": ["<step>", ...]}',
    ]
    return "\n".join(lines)


def _answer(steps: list[str]) -> str:
    """An assistant turn for ``steps``."""
    return json.dumps({"steps": steps})


def messages(request: PlanRequest, shots: int = 8) -> list[dict[str, str]]:
    """The chat messages for ``request``: system prompt, examples as turns, then the errand.

    Up to ``shots`` examples, each adapted to the actions offered: the retrieved ones (the site's
    approved tasks) first in rank, then the built-in ones most alike in wording; the best-ranked
    example is the last turn before the errand, where a model leans on it most.
    """
    out = [{"role": "system", "content": system_prompt(request)}]
    builtin = sorted(load_builtin_examples(), key=lambda e: -similarity(request.instruction, e[0]))
    seen = {request.instruction.strip()}
    chosen: list[tuple[str, list[str]]] = []
    for instruction, steps in [*request.retrieved(), *builtin]:
        fitted = adapt_steps(list(steps), request.actions) if steps else None
        if fitted is None or instruction.strip() in seen or len(chosen) >= shots:
            continue
        seen.add(instruction.strip())
        chosen.append((instruction.strip(), fitted))
    for instruction, steps in reversed(chosen):
        out.append({"role": "user", "content": f"Errand: {instruction}"})
        out.append({"role": "assistant", "content": _answer(steps)})
    query = f"Errand: {request.instruction.strip()}"
    if request.previous and (request.correction is not None or request.feedback):
        query += f"\nYour plan was: {_answer(request.previous)}"
    if request.correction is not None:
        query += f"\nThe person corrected it: {request.correction.strip()}"
    if request.feedback:
        query += "\nIt was rejected because: " + "; ".join(f.strip() for f in request.feedback)
    if request.previous and (request.correction is not None or request.feedback):
        query += "\nWrite the whole new plan."
    out.append({"role": "user", "content": query})
    return out


def read_steps(content: str) -> list[str]:
    """The steps of an answer: the ``steps`` of its JSON, or, when the answer is not that JSON,
    whatever list it holds (numbered lines), or else the answer itself as one step, so that the
    checker reports what is wrong with it and asks again."""
    text = content.strip()
    if text.startswith("```"):
        text = text.strip("`").removeprefix("json").strip()
    try:
        data = json.loads(text)
    except ValueError:
        data = None
    raw: Any = data.get("steps") if isinstance(data, dict) else data
    if isinstance(raw, list):
        steps = [_NUMBER.sub("", str(s)).strip().rstrip(" .;,!") for s in raw]
        return [s for s in steps if s]
    listed = parse_steps(text)
    if listed:
        return listed
    return [text] if text else []


class OpenAIPlanner:
    """The ``openai`` planner backend (see the module docstring)."""

    name = "openai"

    def __init__(
        self,
        base_url: str,
        model: str | None = None,
        api_key_env: str | None = None,
        timeout: float = 30.0,
        retries: int = 3,
        max_tokens: int = 256,
        backoff: float = 0.5,
        shots: int = 8,
        sleep: Callable[[float], None] = time.sleep,
        transport: Any = None,
    ) -> None:
        """``sleep`` and ``transport`` go to the HTTP client (``HttpClient``)."""
        self.base_url = base_url
        self.model = model
        self.max_tokens = max_tokens
        self.shots = shots
        self.client = HttpClient(base_url, api_key_env, timeout=timeout, retries=retries,
                                 backoff=backoff, sleep=sleep, transport=transport)
        self._probe = HttpClient(base_url, api_key_env, timeout=timeout, retries=0,
                                 transport=transport)
        self._format: int = 0
        self._agreed = False
        self._started = False

    def start(self) -> None:
        """Read the key from the environment and open the connection (no request is sent)."""
        if not self._started:
            self.client.connect()
            self._probe.connect()
            self._started = True

    def close(self) -> None:
        """Close the connections."""
        self.client.close()
        self._probe.close()
        self._started = False

    @property
    def response_format(self) -> dict[str, Any]:
        """The structured-output form this backend asks for now."""
        return FORMATS[self._format]

    def _post(self, payload: dict[str, Any]) -> dict[str, Any]:
        """POST a chat completion; until the server has accepted a ``response_format``, each
        form is tried once without retries (llama.cpp's server refuses an unknown one with HTTP
        500) and the next is tried when the answer says the form was refused."""
        while not self._agreed:
            payload["response_format"] = FORMATS[self._format]
            try:
                data = self._probe.post_json("/chat/completions", payload)
            except BackendError as exc:
                if _REFUSED.search(str(exc)) is not None and self._format + 1 < len(FORMATS):
                    self._format += 1
                    continue
                if _REFUSED.search(str(exc)) is not None:
                    raise
                break
            self._agreed = True
            return data
        payload["response_format"] = FORMATS[self._format]
        data = self.client.post_json("/chat/completions", payload)
        self._agreed = True
        return data

    def plan_steps(self, request: PlanRequest) -> list[str]:
        """Ask the server for the plan of ``request``; the steps as sentences."""
        self.start()
        payload: dict[str, Any] = {
            "messages": messages(request, self.shots),
            "temperature": 0,
            "max_tokens": self.max_tokens,
        }
        if self.model:
            payload["model"] = self.model
        data = self._post(payload)
        content = chat_content(data, f"{self.client.base_url}/chat/completions")
        return read_steps(content if isinstance(content, str) else "")
