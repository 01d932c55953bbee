"""``errandbot serve``: the HTTP API, the live WebSocket and the chat page, on FastAPI and uvicorn.

``create_app`` builds the FastAPI application from a ``Wiring`` (made by ``errandbot.cli``) and
the security settings; ``serve`` runs it on uvicorn. Every ``/api`` call needs ``Authorization:
Bearer TOKEN``; the WebSocket's first message must be the token, or it is closed; a request whose
``Origin`` header is not on the allow-list is refused (requests without one, such as ``curl`` or
a ROS node, are not browsers and are let through to the token check); errands and answers are
rate-limited per person. The page is static, hand-written HTML, CSS and JavaScript served from
``static/``, with a Content-Security-Policy that allows only this server.

Every ``/api`` request but ``/api/meta`` has its token checked by the ``Guard`` before a byte of
its body is read, and its body is bounded (``serve.max_body``): a stranger's 100 MB POST or broken
JSON gets its ``401`` at once and the connection is closed. Errors have one shape, ``{"detail":
"one line"}``, validation errors included (``400``, not FastAPI's ``422`` lists), and the OpenAPI
schema declares the bearer scheme and that shape.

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
from fastapi import Depends, FastAPI, Query, Request, Security, WebSocket, WebSocketDisconnect
from fastapi.concurrency import run_in_threadpool
from fastapi.exceptions import RequestValidationError
from fastapi.openapi.utils import get_openapi
from fastapi.responses import FileResponse, JSONResponse
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, Field
from starlette.websockets import WebSocketState

from errandbot.errors import ChoiceError, ErrandError, InputError
from errandbot.places import Pose
from errandbot.redact import mask_logs, redacted
from errandbot.status import meta as status_meta
from errandbot.template import USER_VARIABLE, VARIABLE_PATTERN
from errandbot.web.audit import AuditLog
from errandbot.web.auth import ASSISTANT, User, UserStore, bearer_token, token_hash
from errandbot.web.channel import Turns
from errandbot.web.events import EventHub
from errandbot.web.limits import MAX_BODY, BodyTooLarge, RateLimiter, rates_from_env, read_body
from errandbot.web.service import (
    GRACE_S,
    PLAN_BUDGET_S,
    Conflict,
    NotFound,
    RunService,
    Unavailable,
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

WS_TOO_MANY = 4429
"""Close code of a WebSocket login refused because its address failed too often."""

TOKEN_RECHECK_S = 1.0
"""Seconds between checks that the open WebSockets' tokens are still live (revoked or replaced
ones are closed with ``WS_UNAUTHORIZED``)."""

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


PUBLIC_API = frozenset({"/api/meta"})
"""The ``/api`` paths that need no token."""

CLOSE = {"Connection": "close"}
"""Sent with a refusal made before the body was read: the rest of it is never read."""


def unauthorized(limits: RateLimiter, client: str, header: str) -> JSONResponse:
    """The answer to a request without a valid token: ``401``, or ``429`` once ``client`` has
    failed too often (``serve.rate_auth``)."""
    wait = limits.take("auth", client)
    if wait:
        return too_many("too many failed logins from this address", wait)
    detail = ("missing Authorization: Bearer TOKEN (errandbot users add NAME makes one)"
              if not header else "invalid or revoked token")
    return JSONResponse({"detail": detail}, status_code=401,
                        headers={"WWW-Authenticate": "Bearer", **CLOSE})


MCP_PATH = "/api/mcp"
"""Where the MCP tools are mounted: the only place an assistant token reaches."""


def kind_refused(user: User, path: str) -> str | None:
    """Why ``user``'s token may not reach ``path`` (an assistant token anywhere but the MCP
    tools, a person's own token at them), else None."""
    mcp = path == MCP_PATH or path.startswith(MCP_PATH + "/")
    if user.kind == ASSISTANT and not mcp:
        return f"an assistant token reaches only {MCP_PATH}/ (the page's API takes the " \
               "person's own token)"
    if user.kind != ASSISTANT and mcp:
        return (f"{MCP_PATH}/ takes an assistant token, not the person's own "
                f"(errandbot users token {user.name} --assistant makes one)")
    return None


def too_many(message: str, wait: float) -> JSONResponse:
    """``429`` with ``Retry-After``: ``wait`` seconds, rounded up."""
    seconds = max(1, int(wait + 0.999))
    return JSONResponse({"detail": f"{message}; try again in {seconds} s"}, status_code=429,
                        headers={"Retry-After": str(seconds)})


class Guard:
    """ASGI middleware, in front of everything: refuse an HTTP request from an origin not on
    the allow-list, then an ``/api`` request without a valid token, then a body over
    ``max_body`` bytes, each before the body is read; add the security headers (and
    ``no-store`` on the API) to every response."""

    def __init__(self, app: Any, allowed: frozenset[str], users: UserStore,
                 limits: RateLimiter, max_body: int = MAX_BODY) -> None:
        """Wrap ``app``; ``allowed`` holds the allowed origins; tokens are checked in ``users``
        and failed logins counted in ``limits``."""
        self.app = app
        self.allowed = allowed
        self.users = users
        self.limits = limits
        self.max_body = max_body

    async def __call__(self, scope: Any, receive: Any, send: Any) -> None:
        """Handle one ASGI connection."""
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = dict(scope["headers"])
        origin = headers[b"origin"].decode("latin-1") if b"origin" in headers else None
        path: str = scope["path"]
        extra = SECURITY_HEADERS + ([(b"cache-control", b"no-store")]
                                    if path.startswith("/api") else [])

        async def send_with_headers(message: Any) -> None:
            if message["type"] == "http.response.start":
                message["headers"] = list(message.get("headers", [])) + extra
            await send(message)

        if origin is not None and origin.rstrip("/") not in self.allowed:
            await JSONResponse({"detail": f"origin {origin!r} is not allowed "
                                          "(ERRANDBOT_ALLOWED_ORIGINS or --allow-origin)"},
                               status_code=403, headers=CLOSE)(scope, receive, send_with_headers)
            return
        if path.startswith("/api/") and path not in PUBLIC_API:
            header = headers.get(b"authorization", b"").decode("latin-1")
            user = await run_in_threadpool(self.users.authenticate, bearer_token(header))
            if user is None:
                client = scope["client"][0] if scope.get("client") else "unknown"
                await unauthorized(self.limits, client, header)(scope, receive,
                                                                 send_with_headers)
                return
            refused = kind_refused(user, path)
            if refused:
                await JSONResponse({"detail": refused}, status_code=403,
                                   headers=CLOSE)(scope, receive, send_with_headers)
                return
            scope.setdefault("state", {})["user"] = user
        try:
            body = await read_body(receive, self.max_body, scope["headers"])
        except BodyTooLarge as exc:
            await JSONResponse({"detail": str(exc)}, status_code=413,
                               headers=CLOSE)(scope, receive, send_with_headers)
            return
        if body is None:
            return
        replayed = False

        async def replay() -> Any:
            nonlocal replayed
            if replayed:
                return await receive()
            replayed = True
            return {"type": "http.request", "body": body, "more_body": False}

        await self.app(scope, replay, send_with_headers)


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
    if isinstance(exc, Unavailable):
        return 503
    return 500


BEARER = HTTPBearer(auto_error=False, scheme_name="token",
                    description="a person's token, from errandbot users add NAME")
"""The security scheme the OpenAPI schema declares (the ``Guard`` does the checking)."""


def current_user(request: Request,
                 _: Annotated[HTTPAuthorizationCredentials | None, Security(BEARER)]) -> User:
    """The person whose token the ``Guard`` checked before the request got here."""
    user: User | None = request.scope.get("state", {}).get("user")
    if user is None:  # only a path the Guard does not guard could get here
        raise _Unauthorized("missing Authorization: Bearer TOKEN")
    return user


Person = Annotated[User, Depends(current_user)]
"""An endpoint parameter: the authenticated person."""


def _one_line(exc: RequestValidationError) -> str:
    """A validation error as one line: what is wrong with which field."""
    errors = exc.errors()
    if not errors:
        return "invalid request"
    first = errors[0]
    if first.get("type") == "json_invalid":
        return "the request body is not valid JSON"
    where = ".".join(str(p) for p in first.get("loc", ()) if p != "body")
    message = str(first.get("msg", "invalid")).splitlines()[0]
    more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
    return redacted(f"invalid request: {where + ': ' if where else ''}{message}{more}")


ERROR_SCHEMA = {"title": "Error", "type": "object", "required": ["detail"],
                "properties": {"detail": {"type": "string", "title": "Detail"}},
                "description": "every error: what is wrong, in one line"}

ERRORS = {"400": "bad input (validation errors too)", "401": "no valid token",
          "403": "origin not allowed", "404": "no such run of yours",
          "409": "the run's state does not allow it", "413": "request body too large",
          "422": "not among the options, or a bad pose", "429": "rate limit (Retry-After)",
          "503": "the server is stopping"}
"""The error statuses of the API, each answered with ``ERROR_SCHEMA``."""


def openapi_schema(app: FastAPI) -> dict[str, Any]:
    """The OpenAPI schema with the bearer scheme and the one error shape (no ``422`` lists)."""
    schema = get_openapi(title=app.title, version=app.version, summary=app.summary,
                         description=app.description, routes=app.routes)
    components = schema.setdefault("components", {})
    shapes = components.setdefault("schemas", {})
    shapes.pop("HTTPValidationError", None)
    shapes.pop("ValidationError", None)
    shapes["Error"] = ERROR_SCHEMA
    ref = {"application/json": {"schema": {"$ref": "#/components/schemas/Error"}}}
    for path, item in schema.get("paths", {}).items():
        for operation in item.values():
            responses = operation.setdefault("responses", {})
            responses.pop("422", None)
            codes = ["400", "403", "413"]
            if "security" in operation:
                codes += ["401", "429"]
            if "{run_id}" in path:
                codes += ["404", "409", "422"]
            if path == "/api/errands":
                codes += ["503"]
            for code in codes:
                responses[code] = {"description": ERRORS[code], "content": ref}
    return schema


def create_app(wiring: Wiring, allowed_origins: list[str],
               limiter: RateLimiter | None = None, workers: int = 16,
               turns: Turns | None = None, max_body: int = MAX_BODY,
               plan_budget: float = PLAN_BUDGET_S, grace: float = GRACE_S) -> FastAPI:
    """The FastAPI application of ``errandbot serve``; background work takes ``turns``;
    request bodies are at most ``max_body`` bytes; a plan may take ``plan_budget`` seconds;
    stopping, running steps get ``grace`` seconds."""
    users = UserStore(wiring.database)
    audit = AuditLog(wiring.database)
    hub = EventHub()
    service = RunService(wiring, audit, hub, workers=workers, turns=turns,
                         plan_budget=plan_budget)
    lanes = Lanes()
    limits = limiter or RateLimiter(rates_from_env())
    allowed = frozenset(o.rstrip("/") for o in allowed_origins)
    from errandbot.mcp_server import http_mount

    # the MCP tools at /api/mcp/ (None without the mcp extra), within the same rate limits
    assistant = http_mount(service, limits)

    async def watch_tokens() -> None:
        """Close the WebSockets whose token was revoked or replaced since they logged in."""
        while True:
            await asyncio.sleep(TOKEN_RECHECK_S)
            hashes = hub.token_hashes()
            if not hashes:
                continue
            try:
                live = await run_in_threadpool(users.live_hashes, hashes)
            except Exception:  # the database is away for a moment: check again later
                log.exception("checking the open WebSockets' tokens failed")
                continue
            closed = hub.close_tokens(hashes - live, WS_UNAUTHORIZED, "token revoked")
            if closed:
                log.info("closed %d WebSocket(s) whose token was revoked or replaced", closed)

    @contextlib.asynccontextmanager
    async def lifespan(_: FastAPI) -> AsyncIterator[None]:
        hub.bind(asyncio.get_running_loop())
        resumed = await run_in_threadpool(service.recover)
        if resumed:
            log.info("resumed %d run(s) left running", resumed)
        watcher = asyncio.create_task(watch_tokens())
        async with assistant.lifespan() if assistant else contextlib.nullcontext():
            yield
        watcher.cancel()
        left = await run_in_threadpool(service.stop, grace)
        if left:
            log.info("%d job(s) still working after %g s; their runs go on at the next start",
                     left, grace)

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
    app.state.grace = grace
    app.state.max_body = max_body
    app.state.hub = hub
    app.state.users = users
    app.state.limits = limits

    app.add_middleware(Guard, allowed=allowed, users=users, limits=limits, max_body=max_body)
    app.openapi = lambda: app.openapi_schema or _cache(app)  # type: ignore[method-assign]

    @app.exception_handler(ErrandError)
    async def errand_error(_: Request, exc: ErrandError) -> JSONResponse:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        return JSONResponse({"detail": redacted(message)}, status_code=_status_of(exc))

    @app.exception_handler(RequestValidationError)
    async def invalid(_: Request, exc: RequestValidationError) -> JSONResponse:
        return JSONResponse({"detail": _one_line(exc)}, status_code=400)

    @app.exception_handler(Exception)
    async def internal(_: Request, exc: Exception) -> JSONResponse:
        # A bug: logged with its traceback (masked), answered in the one shape, without it.
        log.error("internal error answering a request", exc_info=exc)
        return JSONResponse({"detail": f"internal error: {type(exc).__name__}"},
                            status_code=500)

    def throttle(kind: str, user: User, what: str) -> None:
        refused = limits.refusal(kind, user.name, what)
        if refused:
            raise _TooMany(*refused)

    @app.exception_handler(_Unauthorized)
    async def no_token(_: Request, exc: _Unauthorized) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=401,
                            headers={"WWW-Authenticate": "Bearer"})

    @app.exception_handler(_TooMany)
    async def rate_limited(_: Request, exc: _TooMany) -> JSONResponse:
        return too_many(str(exc), exc.wait)

    # ------------------------------------------------------------------ page

    @app.get("/", include_in_schema=False)
    def index() -> FileResponse:
        return FileResponse(STATIC / "index.html", media_type="text/html")

    app.mount("/static", StaticFiles(directory=STATIC), name="static")
    if assistant is not None:
        app.mount(MCP_PATH, assistant.asgi, name="mcp")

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

    @app.get("/api/approvals", summary="the person's standing approvals of stored tasks")
    async def list_approvals(user: Person) -> list[dict[str, Any]]:
        from errandbot.approvals import listing

        found: list[dict[str, Any]] = await _in(lanes.reads, listing, wiring.database,
                                                user.name)
        return found

    @app.post("/api/approvals/{approval_id}/revoke",
              summary="revoke one of the person's standing approvals")
    async def revoke_approval(approval_id: int, user: Person) -> dict[str, Any]:
        from errandbot.approvals import revoke_for

        throttle("answers", user, "requests")
        done: dict[str, Any] = await _in(lanes.answers, revoke_for, wiring.database,
                                         user.name, approval_id)
        return done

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
        login = await _ws_login(ws_conn)
        if login is None:
            return
        user, hashed = login
        sub = hub.subscribe(user.id, hashed)
        await ws_conn.send_text(json.dumps({"type": "hello", "user": user.name}))

        async def sender() -> None:
            while True:
                text = await sub.queue.get()
                if text is None:
                    code, reason = sub.closing
                    with contextlib.suppress(RuntimeError, WebSocketDisconnect):
                        await ws_conn.close(code=code, reason=reason)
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

    async def _ws_login(ws_conn: WebSocket) -> tuple[User, str] | None:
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
        if user is not None and user.kind == ASSISTANT:
            if ws_conn.client_state == WebSocketState.CONNECTED:
                with contextlib.suppress(RuntimeError, WebSocketDisconnect):
                    await ws_conn.send_text(json.dumps({"type": "error", "error": kind_refused(
                        user, "/ws")}))
                    await ws_conn.close(code=WS_UNAUTHORIZED, reason="assistant token")
            return None
        if user is None:
            wait = limits.take("auth", client)  # counted and refused as HTTP logins are
            error, code, reason = "the first message must be a valid token", WS_UNAUTHORIZED, \
                "unauthorized"
            if wait:
                error = (f"too many failed logins from this address; try again in "
                         f"{max(1, int(wait + 0.999))} s")
                code, reason = WS_TOO_MANY, "too many failed logins"
            if ws_conn.client_state == WebSocketState.CONNECTED:
                with contextlib.suppress(RuntimeError, WebSocketDisconnect):
                    await ws_conn.send_text(json.dumps({"type": "error", "error": error}))
                    await ws_conn.close(code=code, reason=reason)
            return None
        return user, token_hash(token)

    return app


def _cache(app: FastAPI) -> dict[str, Any]:
    app.openapi_schema = openapi_schema(app)
    return app.openapi_schema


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


def serve(app: FastAPI, sock: socket.socket, log_level: str = "info",
          forwarded_allow_ips: list[str] | None = None) -> None:
    """Run ``app`` on uvicorn on the listening socket ``sock`` until interrupted.

    ``X-Forwarded-For`` is believed only from the proxies in ``forwarded_allow_ips``
    (``serve.forwarded_allow_ips``); by default from none, so a client cannot pick the address
    its failed logins are counted against. (uvicorn's own default believes 127.0.0.1.) SIGTERM
    or Ctrl-C: the service takes no new work at once, and the server exits once running steps
    have stopped or the grace (``serve.grace``) is over.
    """
    import uvicorn

    proxies = list(forwarded_allow_ips or [])
    service: RunService = app.state.service
    grace: float = app.state.grace
    config = uvicorn.Config(app, log_level=log_level, ws="websockets-sansio", lifespan="on",
                            server_header=False, proxy_headers=bool(proxies),
                            forwarded_allow_ips=proxies or None,
                            ws_max_size=app.state.max_body,
                            timeout_graceful_shutdown=max(1, int(grace + 0.999)))
    mask_logs()
    package = logging.getLogger("errandbot")
    if not package.handlers:  # errandbot's own lines beside uvicorn's, in the server's log
        handler = logging.StreamHandler()
        handler.setFormatter(logging.Formatter("%(levelname)s:     %(name)s: %(message)s"))
        package.addHandler(handler)
        package.setLevel(log_level.upper())
        package.propagate = False

    class Server(uvicorn.Server):
        def handle_exit(self, sig: int, frame: Any) -> None:
            service.begin_stop(grace)  # no new work, running steps head for a stop at once
            super().handle_exit(sig, frame)

    Server(config).run(sockets=[sock])
