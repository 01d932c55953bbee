"""``errandbot serve``: the HTTP API, the live WebSocket and the chat page, on FastAPI and uvicorn.

``create_app`` builds the FastAPI application from a ``Wiring`` (made by ``errandbot.cli``) and
the security settings; ``serve`` runs it on uvicorn. Every ``/api`` call needs ``Authorization:
Bearer TOKEN``; the WebSocket's first message must be the token, or it is closed; a request whose
``Origin`` header is not on the allow-list is refused (requests without one, such as ``curl`` or
a ROS node, are not browsers and are let through to the token check); errands and answers are
rate-limited per person. The page is static, hand-written HTML, CSS and JavaScript served from
``static/``, with a Content-Security-Policy that allows only this server.

Design decision: the token goes in a header or the WebSocket's first message, never in a URL, so
that no access log, browser history or ``Referer`` can carry it. Rejected alternative: a session
cookie, which would need CSRF protection on every POST and does not fit non-browser clients.

Requests do their work on threads in three lanes (``Lanes``): answers (and cancels, corrections),
new errands, and reads of the state (a run, the list, the audit, an image). Each lane lets a few
requests work at once and queues the rest in order of arrival, so that fifty pages re-reading their
runs after an event, or fifty errands posted in the same second, do not share Python's one running
thread with a person's answer fifty ways. Rejected alternative: every request on the shared pool of
forty threads, where an answer in a burst waited several hundred milliseconds.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import os
import socket
from collections.abc import AsyncIterator, Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

from anyio import CapacityLimiter, to_thread
from fastapi import Depends, FastAPI, Query, Request, WebSocket, WebSocketDisconnect
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import FileResponse, JSONResponse
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, Field
from starlette.websockets import WebSocketState

from errandbot.errors import ChoiceError, ErrandError, InputError
from errandbot.places import Pose
from errandbot.redact import redacted
from errandbot.status import meta as status_meta
from errandbot.template import USER_VARIABLE, VARIABLE_PATTERN
from errandbot.web.audit import AuditLog
from errandbot.web.auth import User, UserStore
from errandbot.web.channel import Turns
from errandbot.web.events import EventHub
from errandbot.web.limits import RateLimiter, rates_from_env
from errandbot.web.service import (
    Conflict,
    NotFound,
    RunService,
    Unprocessable,
    Wiring,
)

log = logging.getLogger("errandbot.web")

STATIC = Path(__file__).parent / "static"
AUTH_TIMEOUT_S = 10.0
"""Seconds a WebSocket has to send its token."""

WS_UNAUTHORIZED = 4401
"""Close code of a WebSocket whose first message was not a valid token."""

WS_POLICY = 1008
"""Close code of a WebSocket from an origin that is not allowed."""

CSP = ("default-src 'self'; img-src 'self' blob: data:; connect-src 'self'; "
       "style-src 'self'; script-src 'self'; frame-ancestors 'none'; base-uri 'none'; "
       "form-action 'self'")


class ErrandIn(BaseModel):
    """A new errand."""

    instruction: str = Field(description="the errand in plain language, with @variables@",
                             examples=["Go to the Subway and buy @food@."])


class ErrandOut(BaseModel):
    """A started errand; it is being recalled or planned."""

    run_id: str
    status: str
    instruction: str
    corrects: str | None = None


class PoseIn(BaseModel):
    """Where the chosen object goes: metres from the surface's centre (x right, y away from the
    person), z the height of the surface, yaw in degrees counter-clockwise; ``frame`` names the
    destination place."""

    frame: str
    x: float
    y: float
    z: float | None = None
    yaw: float = 0.0


class AnswerIn(BaseModel):
    """An answer to the run's pending question: the plan (no variable) or a variable's choice."""

    variable: str | None = Field(None, description="the variable chosen; null for the plan")
    answer: str = Field(description="'approve' or 'reject' for the plan; else an option's name")
    options_hash: str | None = Field(
        None, description="the options_hash of the question shown: a stale answer is refused")
    pose: PoseIn | None = Field(None, description="for a placement: where the object goes")


class CorrectIn(BaseModel):
    """A correction of the plan waiting for approval, in words."""

    text: str
    options_hash: str | None = None


class AnswerOut(BaseModel):
    """What became of an answer; it is stored when this is returned."""

    outcome: str = Field(description="'applied', or 'duplicate' (already applied, applied once)")
    question_id: str
    variable: str | None
    item: str
    message: str
    pose: dict[str, Any] | None = None


def default_origins(host: str, port: int) -> list[str]:
    """The origins a page served by this server has (loopback names included on loopback)."""
    hosts = {host}
    if host in ("127.0.0.1", "localhost", "::1", "0.0.0.0", "::"):
        hosts |= {"127.0.0.1", "localhost", "[::1]"}
    hosts.discard("0.0.0.0")
    hosts.discard("::")
    hosts = {f"[{h}]" if ":" in h and not h.startswith("[") else h for h in hosts}
    return sorted(f"http://{h}:{port}" for h in hosts)


ORIGINS_ENV = "ERRANDBOT_ALLOWED_ORIGINS"
"""Comma-separated origins allowed besides the server's own (``https://robot.example:8443``)."""


def _is_ping(message: str) -> bool:
    """Whether a WebSocket message is ``{"type": "ping"}``, however its JSON is spaced."""
    try:
        data = json.loads(message)
    except ValueError:
        return False
    return isinstance(data, dict) and data.get("type") == "ping"


def allowed_origins(host: str, port: int, extra: list[str] | None = None) -> list[str]:
    """The server's own origins, those in ``ERRANDBOT_ALLOWED_ORIGINS``, and ``extra``."""
    given = [o.strip() for o in os.environ.get(ORIGINS_ENV, "").split(",") if o.strip()]
    out = default_origins(host, port)
    for origin in given + list(extra or []):
        origin = origin.rstrip("/")
        scheme, sep, rest = origin.partition("://")
        if not sep or scheme not in ("http", "https") or not rest or "/" in rest:
            raise InputError(f"allowed origin {origin!r}: expected scheme://host[:port], "
                             "e.g. https://robot.example:8443")
        out.append(origin)
    return sorted(set(out))


SECURITY_HEADERS = [(b"content-security-policy", CSP.encode()),
                    (b"x-content-type-options", b"nosniff"),
                    (b"referrer-policy", b"no-referrer"),
                    (b"x-frame-options", b"DENY")]


class Guard:
    """ASGI middleware: refuse an HTTP request from an origin not on the allow-list, and add
    the security headers (and ``no-store`` on the API) to every response."""

    def __init__(self, app: Any, allowed: frozenset[str]) -> None:
        """Wrap ``app``; ``allowed`` holds the allowed origins."""
        self.app = app
        self.allowed = allowed

    async def __call__(self, scope: Any, receive: Any, send: Any) -> None:
        """Handle one ASGI connection."""
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        origin = next((v.decode("latin-1") for k, v in scope["headers"] if k == b"origin"),
                      None)
        if origin is not None and origin.rstrip("/") not in self.allowed:
            response = JSONResponse({"detail": f"origin {origin!r} is not allowed "
                                               "(ERRANDBOT_ALLOWED_ORIGINS or --allow-origin)"},
                                    status_code=403)
            await response(scope, receive, send)
            return
        extra = SECURITY_HEADERS + ([(b"cache-control", b"no-store")]
                                    if scope["path"].startswith("/api") else [])

        async def send_with_headers(message: Any) -> None:
            if message["type"] == "http.response.start":
                message["headers"] = list(message.get("headers", [])) + extra
            await send(message)

        await self.app(scope, receive, send_with_headers)


@dataclass
class Lanes:
    """How many requests of each kind work at once (the rest wait their turn, in order)."""

    answers: CapacityLimiter = field(default_factory=lambda: CapacityLimiter(4))
    errands: CapacityLimiter = field(default_factory=lambda: CapacityLimiter(2))
    reads: CapacityLimiter = field(default_factory=lambda: CapacityLimiter(2))


async def _in(lane: CapacityLimiter, func: Callable[..., Any], *args: Any) -> Any:
    """``func(*args)`` on a worker thread once ``lane`` has room."""
    return await to_thread.run_sync(func, *args, limiter=lane)


def _status_of(exc: ErrandError) -> int:
    if isinstance(exc, NotFound):
        return 404
    if isinstance(exc, Conflict):
        return 409
    if isinstance(exc, (Unprocessable, ChoiceError)):
        return 422
    if isinstance(exc, InputError):
        return 400
    return 500


def _client(request: Request) -> str:
    return request.client.host if request.client else "unknown"


def current_user(request: Request) -> User:
    """The person whose token is in ``Authorization: Bearer``; 401 (429 after many) if none."""
    header = request.headers.get("authorization", "")
    scheme, _, token = header.partition(" ")
    users: UserStore = request.app.state.users
    user = users.authenticate(token.strip()) if scheme.lower() == "bearer" else None
    if user is None:
        limits: RateLimiter = request.app.state.limits
        wait = limits.take("auth", _client(request))
        if wait:
            raise _TooMany("too many failed logins from this address", wait)
        detail = ("missing Authorization: Bearer TOKEN (errandbot users add NAME makes one)"
                  if not header else "invalid or revoked token")
        raise _Unauthorized(detail)
    return user


Person = Annotated[User, Depends(current_user)]
"""An endpoint parameter: the authenticated person."""


def create_app(wiring: Wiring, allowed_origins: list[str],
               limiter: RateLimiter | None = None, workers: int = 16,
               turns: Turns | None = None) -> FastAPI:
    """The FastAPI application of ``errandbot serve``; background work takes ``turns``."""
    users = UserStore(wiring.database)
    audit = AuditLog(wiring.database)
    hub = EventHub()
    service = RunService(wiring, audit, hub, workers=workers, turns=turns)
    lanes = Lanes()
    limits = limiter or RateLimiter(rates_from_env())
    allowed = frozenset(o.rstrip("/") for o in allowed_origins)

    @contextlib.asynccontextmanager
    async def lifespan(_: FastAPI) -> AsyncIterator[None]:
        hub.bind(asyncio.get_running_loop())
        resumed = await run_in_threadpool(service.recover)
        if resumed:
            log.info("resumed %d run(s) left running", resumed)
        yield
        await run_in_threadpool(service.close)

    app = FastAPI(
        title="errandbot",
        summary="Send a service robot on an errand; answer its questions.",
        description=("Every /api call needs `Authorization: Bearer TOKEN` (`errandbot users add "
                     "NAME`). Live events: `WS /ws`, whose first message must be the token."),
        version="1",
        lifespan=lifespan,
        docs_url=None,
        redoc_url=None,
    )
    app.state.service = service
    app.state.hub = hub
    app.state.users = users
    app.state.limits = limits

    app.add_middleware(Guard, allowed=allowed)

    @app.exception_handler(ErrandError)
    async def errand_error(_: Request, exc: ErrandError) -> JSONResponse:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        return JSONResponse({"detail": redacted(message)}, status_code=_status_of(exc))


    def throttle(kind: str, user: User, what: str) -> None:
        wait = limits.take(kind, user.name)
        if wait:
            rate = limits.rates[kind]
            raise _TooMany(f"too many {what}: at most {rate.count} per {rate.seconds:g} s", wait)

    @app.exception_handler(_Unauthorized)
    async def unauthorized(_: Request, exc: _Unauthorized) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=401,
                            headers={"WWW-Authenticate": "Bearer"})

    @app.exception_handler(_TooMany)
    async def too_many(_: Request, exc: _TooMany) -> JSONResponse:
        seconds = max(1, int(exc.wait + 0.999))
        return JSONResponse({"detail": f"{exc}; try again in {seconds} s"}, status_code=429,
                            headers={"Retry-After": str(seconds)})

    # ------------------------------------------------------------------ page

    @app.get("/", include_in_schema=False)
    def index() -> FileResponse:
        return FileResponse(STATIC / "index.html", media_type="text/html")

    app.mount("/static", StaticFiles(directory=STATIC), name="static")

    # ------------------------------------------------------------------ API

    @app.get("/api/me", summary="who the token belongs to")
    def me(user: Person) -> dict[str, Any]:
        return {"name": user.name}

    @app.get("/api/meta",
             summary="how the page reads what the server sends (variable pattern, run statuses)")
    def meta() -> dict[str, Any]:
        return {"variable_pattern": VARIABLE_PATTERN, "user_variable": USER_VARIABLE,
                **status_meta()}

    @app.get("/api/world", summary="the places of the world (names, floors, surfaces)")
    async def world(user: Person) -> dict[str, Any]:
        def places() -> list[dict[str, Any]]:
            found = [service.place_info(p.symbol) for p in wiring.world.places()]
            return [p for p in found if p is not None]
        return {"name": wiring.world.name, "user_place": wiring.user_place,
                "places": await _in(lanes.reads, places)}

    @app.post("/api/errands", status_code=202, response_model=ErrandOut,
              summary="start an errand (recalled or planned in the background)")
    async def post_errand(body: ErrandIn, user: Person) -> dict[str, Any]:
        throttle("errands", user, "errands")
        started: dict[str, Any] = await _in(lanes.errands, service.start, user, body.instruction)
        return started

    @app.get("/api/runs", summary="the person's runs, newest first")
    async def list_runs(user: Person, limit: Annotated[int, Query(ge=1, le=200)] = 50
                        ) -> list[dict[str, Any]]:
        found: list[dict[str, Any]] = await _in(lanes.reads, service.runs_of, user, limit)
        return found

    @app.get("/api/runs/{run_id}",
             summary="the run report (the shape of `errandbot run --json`, with the question "
                     "as the page shows it, steps, where the robot is, placements)")
    async def get_run(run_id: str, user: Person) -> dict[str, Any]:
        view: dict[str, Any] = await _in(lanes.reads, service.view, user, run_id)
        return view

    @app.post("/api/runs/{run_id}/answer", response_model=AnswerOut,
              summary="answer the pending question (stored before this returns)")
    async def post_answer(run_id: str, body: AnswerIn, user: Person) -> dict[str, Any]:
        throttle("answers", user, "answers")
        pose = Pose(**body.pose.model_dump()) if body.pose is not None else None
        done: dict[str, Any] = await _in(lanes.answers, service.answer, user, run_id,
                                         body.variable, body.answer, body.options_hash, pose)
        return done

    @app.post("/api/runs/{run_id}/correct", status_code=202, response_model=ErrandOut,
              summary="reject the plan waiting for approval and plan again with a correction")
    async def post_correct(run_id: str, body: CorrectIn, user: Person) -> dict[str, Any]:
        throttle("errands", user, "errands")
        started: dict[str, Any] = await _in(lanes.answers, service.correct, user, run_id,
                                            body.text, body.options_hash)
        return started

    @app.post("/api/runs/{run_id}/cancel", summary="cancel a run (at its next safe point)")
    async def post_cancel(run_id: str, user: Person) -> dict[str, Any]:
        throttle("answers", user, "requests")
        done: dict[str, Any] = await _in(lanes.answers, service.cancel, user, run_id)
        return done

    @app.get("/api/runs/{run_id}/image/{variable}", response_class=FileResponse,
             summary="the camera image the run read the options of a variable from")
    async def get_image(run_id: str, variable: str, user: Person) -> FileResponse:
        path: Path = await _in(lanes.reads, service.image_path, user, run_id, variable)
        return FileResponse(path, media_type="image/png")

    @app.get("/api/audit", summary="the person's own audit log, newest first")
    async def get_audit(user: Person, run_id: str | None = None) -> list[dict[str, Any]]:
        def entries() -> list[dict[str, Any]]:
            return [e.to_dict() for e in audit.entries(user=user.name, run_id=run_id)]
        found: list[dict[str, Any]] = await _in(lanes.reads, entries)
        return found

    # ------------------------------------------------------------------ live events

    @app.websocket("/ws")
    async def ws(ws_conn: WebSocket) -> None:
        origin = ws_conn.headers.get("origin")
        if origin is not None and origin.rstrip("/") not in allowed:
            await ws_conn.close(code=WS_POLICY, reason="origin not allowed")
            return
        await ws_conn.accept()
        user = await _ws_login(ws_conn)
        if user is None:
            return
        sub = hub.subscribe(user.id)
        await ws_conn.send_text(json.dumps({"type": "hello", "user": user.name}))

        async def sender() -> None:
            while True:
                text = await sub.queue.get()
                if text is None:
                    await ws_conn.close(code=1013, reason="too slow; reconnect")
                    return
                await ws_conn.send_text(text)

        task = asyncio.create_task(sender())
        try:
            while True:
                message = await ws_conn.receive_text()
                if message.strip() == "ping" or _is_ping(message):
                    await ws_conn.send_text('{"type":"pong"}')
        except (WebSocketDisconnect, RuntimeError):
            pass
        finally:
            hub.unsubscribe(sub)
            task.cancel()

    async def _ws_login(ws_conn: WebSocket) -> User | None:
        client = ws_conn.client.host if ws_conn.client else "unknown"
        try:
            first = await asyncio.wait_for(ws_conn.receive_text(), AUTH_TIMEOUT_S)
        except (TimeoutError, WebSocketDisconnect, RuntimeError, KeyError):
            first = ""
        token = first.strip()
        if token.startswith("{"):
            try:
                token = str(json.loads(token).get("token", ""))
            except (ValueError, AttributeError):
                token = ""
        user = await run_in_threadpool(users.authenticate, token)
        if user is None:
            limits.take("auth", client)
            if ws_conn.client_state == WebSocketState.CONNECTED:
                with contextlib.suppress(RuntimeError, WebSocketDisconnect):
                    await ws_conn.send_text(json.dumps(
                        {"type": "error", "error": "the first message must be a valid token"}))
                    await ws_conn.close(code=WS_UNAUTHORIZED, reason="unauthorized")
            return None
        return user

    return app


class _Unauthorized(Exception):
    """No valid token."""


class _TooMany(Exception):
    """A rate limit was hit; ``wait`` seconds until the next request is allowed."""

    def __init__(self, message: str, wait: float) -> None:
        super().__init__(message)
        self.wait = wait


def bind(host: str, port: int) -> socket.socket:
    """A listening socket on ``host:port``; ``InputError`` naming the problem if it cannot be."""
    if not 0 <= port < 65536:
        raise InputError(f"port {port}: expected 1-65535 (or 0 for any free port)")
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as exc:
        raise InputError(f"host {host!r}: {exc.strerror}") from exc
    family, kind, proto, _, address = infos[0]
    sock = socket.socket(family, kind, proto)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind(address)
    except OSError as exc:
        sock.close()
        raise InputError(f"cannot listen on {host}:{port}: {exc.strerror}") from exc
    sock.listen(128)
    sock.set_inheritable(True)
    return sock


def serve(app: FastAPI, sock: socket.socket, log_level: str = "info") -> None:
    """Run ``app`` on uvicorn on the listening socket ``sock`` until interrupted."""
    import uvicorn

    config = uvicorn.Config(app, log_level=log_level, ws="websockets-sansio", lifespan="on",
                            server_header=False)
    uvicorn.Server(config).run(sockets=[sock])
