"""The web side of errandbot: ``errandbot serve`` (chat page, spatial view, HTTP API, WebSocket).

FastAPI and uvicorn are imported only by ``errandbot.web.server``, and only when the server
starts, so that the rest of errandbot runs without them. Rejected alternative: importing them at
package import, which would make every command need the web extra.
"""

from __future__ import annotations

from errandbot.errors import ErrandError

INSTALL_HINT = 'the web server needs FastAPI and uvicorn: pip install -e ".[web]"'


class WebUnavailable(ErrandError):
    """FastAPI, uvicorn or websockets is not installed."""

    exit_code = 2


def require_web() -> None:
    """Raise ``WebUnavailable`` with the install hint if the web extra is missing."""
    try:
        import fastapi  # noqa: F401
        import uvicorn  # noqa: F401
        import websockets  # noqa: F401
    except ImportError as exc:
        raise WebUnavailable(f"{INSTALL_HINT} ({exc.name} is missing)") from exc
