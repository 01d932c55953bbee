"""The HTTP client every network backend shares (OpenAI-compatible planner and vision).

One small client with timeouts, retries with exponential backoff on 429 and 5xx (honouring
``Retry-After``), and one-line errors that say which server and why, so each backend only builds
its payload. The API key is read from the environment variable the configuration names, at
``connect()``, never stored in the configuration. Rejected alternative: the ``openai`` SDK, a large
dependency whose retries and errors differ between versions and which hides the request that a
lab debugging its vLLM or Ollama server needs to see.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import Any

from errandbot.errors import ErrandError, InputError

RETRY_STATUS = {429, 500, 502, 503, 504}


class BackendError(ErrandError):
    """A network backend failed: unreachable, refused, or answered with an error."""

    exit_code = 7


def chat_content(data: Any, where: str) -> Any:
    """The ``content`` of a chat completion's first choice, as the server sent it; a
    ``BackendError`` naming ``where`` when the answer has no message at all."""
    try:
        return data["choices"][0]["message"]["content"]
    except (KeyError, IndexError, TypeError):
        raise BackendError(f"{where} answered without a message") from None


class HttpClient:
    """JSON over HTTP to one server, with retries; ``connect()`` before ``post_json``."""

    def __init__(
        self,
        base_url: str,
        api_key_env: str | None = None,
        timeout: float = 30.0,
        retries: int = 3,
        backoff: float = 0.5,
        sleep: Callable[[float], None] = time.sleep,
        transport: Any = None,
    ) -> None:
        """``transport`` is an ``httpx`` transport to send through instead of the network
        (``httpx.MockTransport`` scripts a server's answers in tests); ``sleep`` waits
        between retries (a test passes one that records the waits)."""
        self.base_url = base_url.rstrip("/")
        self.api_key_env = api_key_env
        self.timeout = timeout
        self.retries = retries
        self.backoff = backoff
        self._sleep = sleep
        self._transport = transport
        self._client: Any = None

    def connect(self) -> None:
        """Read the key from the environment and open the connection pool."""
        try:
            import httpx
        except ImportError as exc:
            raise ErrandError("the network backends need httpx: pip install httpx") from exc
        headers = {"Content-Type": "application/json"}
        if self.api_key_env:
            key = os.environ.get(self.api_key_env)
            if not key:
                raise InputError(
                    f"environment variable {self.api_key_env} (the API key for {self.base_url})"
                    " is not set"
                )
            headers["Authorization"] = f"Bearer {key}"
        self._client = httpx.Client(base_url=self.base_url, headers=headers,
                                    timeout=self.timeout, transport=self._transport)

    def close(self) -> None:
        """Close the connection pool."""
        if self._client is not None:
            self._client.close()
            self._client = None

    def post_json(self, path: str, payload: dict[str, Any]) -> dict[str, Any]:
        """POST ``payload`` and return the JSON answer; retries 429/5xx and connection errors."""
        import httpx

        if self._client is None:
            self.connect()
        url = f"{self.base_url}{path}"
        last = ""
        for attempt in range(self.retries + 1):
            try:
                response = self._client.post(path, json=payload)
            except httpx.TimeoutException:
                last = f"no answer from {url} within {self.timeout:g} s"
            except httpx.TransportError as exc:
                last = f"cannot reach {url} ({type(exc).__name__}: {exc})"
            else:
                if response.status_code < 400:
                    try:
                        data = response.json()
                    except ValueError as exc:
                        raise BackendError(f"{url} answered with something that is not JSON") \
                            from exc
                    if not isinstance(data, dict):
                        raise BackendError(f"{url} answered with JSON that is not an object")
                    return data
                last = f"{url} answered HTTP {response.status_code}: {_brief(response.text)}"
                if response.status_code not in RETRY_STATUS:
                    raise BackendError(last)
                retry_after = response.headers.get("Retry-After")
                if retry_after and retry_after.isdigit() and attempt < self.retries:
                    self._sleep(min(float(retry_after), 30.0))
                    continue
            if attempt < self.retries:
                self._sleep(self.backoff * (2 ** attempt))
        raise BackendError(f"{last} (after {self.retries + 1} attempts)")


def _brief(text: str, limit: int = 160) -> str:
    """The first line of an error body, shortened, for a one-line message."""
    line = " ".join(text.split())
    return line if len(line) <= limit else line[: limit - 1] + "…"
