"""``errandbot mcp``: errands from any assistant that calls tools (MCP), over stdio, and the same
tools over streamable HTTP at ``/api/mcp/`` of ``errandbot serve``.

The assistant is a channel like the web page, for one person (``--person``): it sends errands,
reads a run and its question (the camera image as an image content part, the options as
structured data), answers choices among the verified options, cancels, and lists runs, places
and skills; the world and the task library are resources. It never blocks on the person: a
question leaves the run waiting (``AssistantChannel``), and the next tool call sees it. What the
assistant may not do is approve a plan or a step that buys or hands over (an approval-level
skill): that needs the person's own approval, standing (``errandbot approvals add``) or given on
the web page or at the terminal (``errandbot runs approve``); a run so approved is resumed by
the next call that reads it. Every answer goes through the durable runs like any other
(``RunStore.answer``, source ``mcp``), so it is checked, logged and counted the same way.
Over HTTP the person is the owner of the assistant token the web server checked (its ``Guard``
lets an assistant token reach only ``/api/mcp/`` and takes no other token there),
and the tools go through the web server's ``RunService`` (``WebErrands``): the runs are the
person's web runs, planned and resumed by its workers, shown on the page and audited.

The tools' annotations are evaluated where they are made (no postponed annotations in this
module), since the SDK reads them to build each tool's schema and its types are imported only
inside ``build_server``.

Design decision: one module over the official MCP Python SDK (``mcp``, imported only here and
only when the server starts, with an install hint), whose tools call the same errand flow as
the command line. Rejected alternative: the assistant driving the command line through a shell
tool, which would let it type ``runs approve`` itself.
"""

import base64
import json
import mimetypes
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from errandbot.channels.base import Decision, Event, Question
from errandbot.errors import ChoiceError, ErrandError, InputError, WaitingForAnswer
from errandbot.status import WAITING

if TYPE_CHECKING:
    from errandbot.app import App
    from errandbot.planner.base import NotDone

INSTALL_HINT = 'the MCP server needs the MCP Python SDK: pip install -e ".[mcp]"'

PERSON_ONLY = ("A plan or step that buys or hands something over (an approval-level skill) "
               "needs the person's own approval: a standing approval they gave "
               "(errandbot approvals add), or their approval on the web page or at the "
               "terminal (errandbot runs approve RUN); the assistant cannot give it.")
"""What every tool description that touches approvals says."""


class McpUnavailable(ErrandError):
    """The MCP Python SDK is not installed."""

    exit_code = 2


class AssistantChannel:
    """The channel of an assistant: every question waits (the assistant reads it with
    ``get_run``); what the robot says it did is kept for the next answer."""

    source = "mcp"
    """How answers through this channel are labelled in a run's answers log."""

    def __init__(self) -> None:
        """No events yet."""
        self.told: list[str] = []

    def confirm(self, instruction: str, steps: list[str], eus: str,
                not_done: "Sequence[NotDone]" = ()) -> Decision:
        """A plan waits for approval (the assistant's, or the person's for a purchase)."""
        raise WaitingForAnswer("the plan needs approval")

    def choose(self, question: Question) -> str:
        """A choice waits for the assistant's answer."""
        raise WaitingForAnswer(f"a choice for @{question.variable}@ is needed")

    def notify(self, event: Event) -> None:
        """Keep what was chosen for the person (the usual) to tell the assistant."""
        if event.kind == "chosen" and event.data.get("usual"):
            self.told.append(f"chose {event.data['item']} for @{event.data['variable']}@ "
                             "(the person's usual)")


class Errands:
    """What the tools do, on one app for one person (no MCP types here, so it reads plainly)."""

    def __init__(self, app: "App", person: str) -> None:
        """Serve ``person``'s errands from ``app``."""
        self.app = app
        self.person = person

    # ------------------------------------------------------------------ reading

    def _own(self, run_id: str) -> str:
        record = self.app.runs.get(run_id)
        if record.person != self.person:
            raise InputError(f"no run with id {run_id!r} of {self.person}")
        return record.run_id

    def _needs_person(self, run_id: str, question: dict[str, Any]) -> bool:
        """Whether the open approval question is one only the person may answer."""
        if question.get("step") is not None:
            return True  # a step a standing approval did not cover (a price above its limit)
        calls = self.app.runs.get(run_id).script.get("calls", [])
        return any(self.app.skills.get(c["skill"]).approval != "none" for c in calls)

    def view(self, run_id: str, told: Sequence[str] = ()) -> dict[str, Any]:
        """The run as the assistant sees it: status, plan, bindings, the open question (with
        who may answer it) and the person's actions so far."""
        report = self.app.runs.report(run_id)
        data: dict[str, Any] = {
            "run_id": report.run_id, "instruction": report.instruction,
            "status": str(report.status), "error": report.error, "plan": report.plan,
            "not_done": report.not_done, "bindings": report.bindings,
            "reused": report.reused,
            "interventions": len(self.app.runs.interventions(report.run_id)),
        }
        if told:
            data["told"] = list(told)
        q = report.question
        if q is not None:
            options = [{k: o.get(k) for k in ("item", "price", "description", "verified",
                                              "usual", "action") if o.get(k) is not None}
                       for o in q.get("options", [])]
            data["question"] = {
                "kind": q.get("kind"), "variable": q.get("variable"), "prompt": q.get("prompt"),
                "options": options, "options_hash": q.get("options_hash"),
                "typed": bool(q.get("typed")), "has_image": bool(q.get("image")),
            }
            if q.get("kind") == "approve":
                data["question"]["person_only"] = self._needs_person(report.run_id, q)
        return data

    def image(self, run_id: str) -> tuple[bytes, str] | None:
        """The camera image of the run's open question, with its MIME type, if it has one."""
        question = self.app.runs.question(run_id)
        path = (question or {}).get("image")
        if not path or not Path(path).is_file():
            return None
        mime = mimetypes.guess_type(path)[0] or "image/png"
        return Path(path).read_bytes(), mime

    def _go_on(self, run_id: str) -> dict[str, Any]:
        """Resume the run if it waits with nothing left to ask (an answer was stored, by the
        assistant or the person elsewhere); its view."""
        record = self.app.runs.get(run_id)
        if record.status in WAITING and self.app.runs.question(run_id) is None:
            channel = AssistantChannel()
            from errandbot import errands

            errands.resume(self.app, run_id, lambda _choices: channel, None)
            return self.view(run_id, channel.told)
        return self.view(run_id)

    def get(self, run_id: str) -> dict[str, Any]:
        """The run (resumed first if the person approved it meanwhile)."""
        return self._go_on(self._own(run_id))

    def check_answer(self, run_id: str, answer: str) -> tuple[dict[str, Any], str | None]:
        """The run's open question and, for a plan question, the answer (``approve`` or
        ``reject``); ``InputError`` when there is none, or when only the person may approve."""
        question = self.app.runs.question(run_id)
        if question is None:
            raise InputError(f"run {run_id} is {self.app.runs.get(run_id).status}; "
                             "it asks nothing now")
        if question["kind"] != "approve":
            return question, None
        wanted = " ".join(answer.split()).casefold()
        if wanted not in ("approve", "reject"):
            raise InputError("the plan question takes 'approve' or 'reject'")
        if wanted == "approve" and self._needs_person(run_id, question):
            raise InputError(f"{PERSON_ONLY.split(': ')[0]}: ask the person to approve "
                             f"run {run_id} on the web page or at the terminal "
                             f"(errandbot runs approve {run_id}), or to give a standing "
                             "approval of this errand")
        return question, wanted

    def runs(self, limit: int = 20) -> list[dict[str, Any]]:
        """The person's newest runs."""
        return [{"run_id": r.run_id, "status": str(r.status), "instruction": r.instruction,
                 "created_at": r.created_at}
                for r in self.app.runs.list(limit=500) if r.person == self.person][:limit]

    def places(self) -> list[dict[str, Any]]:
        """The world's places the robot can be sent to."""
        return [{"name": p.name, "symbol": p.symbol, "floor": p.floor,
                 "aliases": list(p.aliases), "menu": p.menu is not None,
                 "person": p.person}
                for p in self.app.world.places() if p.kind != "floor"]

    def skills(self) -> list[dict[str, Any]]:
        """The robot's skills, with which need the person's approval."""
        return [{"name": s.name, "verb": s.verb, "description": s.description,
                 "needs_person_approval": s.approval != "none",
                 "params": [{"name": p.name, "kind": p.kind} for p in s.params]}
                for s in self.app.skills]

    def tasks(self) -> list[dict[str, Any]]:
        """The task library: stored errands that run again without planning."""
        return [{"id": t.id, "instruction": t.instruction, "variables": t.variables,
                 "plan": t.plan, "uses": t.uses} for t in self.app.library.list()]

    def world(self) -> dict[str, Any]:
        """The world model in brief: its name, floors and places."""
        return {"name": self.app.world.name, "floors": self.app.world.floors(),
                "places": self.places()}

    # ------------------------------------------------------------------ acting

    def send(self, instruction: str) -> dict[str, Any]:
        """Send an errand; returns when it waits for an answer or has ended."""
        from errandbot import errands

        channel = AssistantChannel()
        report = errands.errand(self.app, instruction, channel, None, {}, person=self.person,
                                confirm_recalled=True)
        return self.view(report.run_id, channel.told)

    def answer(self, run_id: str, answer: str, variable: str | None = None,
               options_hash: str | None = None) -> dict[str, Any]:
        """Answer the run's open question (a choice among its options, or a plan approval
        the assistant may give), then let the run go on."""
        full = self._own(run_id)
        question, wanted = self.check_answer(full, answer)
        if wanted is not None:
            self.app.runs.answer(full, None, wanted, options_hash or question.get(
                "options_hash"), source="mcp", kind="approve")
            if wanted == "reject":
                self.app.runs.cancel(full, source="mcp")
                return self.view(full)
        else:
            name = (variable or question.get("variable") or "").strip().strip("@")
            self.app.runs.answer(full, name, answer,
                                 options_hash or question.get("options_hash"), source="mcp")
        return self._go_on(full)

    def cancel(self, run_id: str) -> dict[str, Any]:
        """Cancel the run (at once if it waits)."""
        from errandbot import errands

        full = self._own(run_id)
        errands.cancel(self.app, full, wait=5.0)
        return self.view(full)


class WebErrands(Errands):
    """The tools for the web server's person ``user``: through its ``RunService``, so the
    runs are that person's web runs (planned and resumed by the server's workers)."""

    def __init__(self, service: Any, user: Any, limits: Any = None) -> None:
        """Serve ``user``'s errands through the web server's ``service``, within the person's
        rate ``limits`` (the web server's ``RateLimiter``), as on the page."""
        super().__init__(service.wiring.app, user.name)
        self.service = service
        self.user = user
        self.limits = limits

    def _throttle(self, kind: str, what: str) -> None:
        """Spend one of the person's requests of ``kind``; ``InputError`` once over the limit."""
        refused = self.limits.refusal(kind, self.user.name, what) if self.limits else None
        if refused:
            message, wait = refused
            raise InputError(f"{message}; try again in {max(1, int(wait + 0.999))} s")

    def _stored(self, run_id: str) -> dict[str, Any] | None:
        """The web's view of a run not stored yet (planning, refused), else None."""
        data: dict[str, Any] = self.service.view(self.user, run_id)  # refuses others' runs
        if self.app.runs.exists(run_id):
            return None
        return {"run_id": run_id, "instruction": data.get("instruction"),
                "status": str(data.get("status")), "error": data.get("error")}

    def get(self, run_id: str) -> dict[str, Any]:
        """The run as the server has it now (its workers move it on)."""
        return self._stored(run_id) or self.view(run_id)

    def runs(self, limit: int = 20) -> list[dict[str, Any]]:
        """The person's newest web runs."""
        return [{"run_id": r["run_id"], "status": str(r["status"]),
                 "instruction": r["instruction"], "created_at": r["created_at"]}
                for r in self.service.runs_of(self.user, limit=limit)]

    def send(self, instruction: str) -> dict[str, Any]:
        """Start the errand in the server (planned in a worker); read it with ``get_run``."""
        self._throttle("errands", "errands")
        started: dict[str, Any] = self.service.start(self.user, instruction, source="mcp")
        return {**started, "status": str(started["status"])}

    def answer(self, run_id: str, answer: str, variable: str | None = None,
               options_hash: str | None = None) -> dict[str, Any]:
        """Answer through the server (which resumes the run); a plan or step that buys or
        hands over is refused, as over stdio."""
        if self._stored(run_id) is not None:
            raise InputError(f"run {run_id} is still being planned; it has asked nothing yet")
        question, wanted = self.check_answer(run_id, answer)
        self._throttle("answers", "answers")
        name = None if question["kind"] == "approve" else (
            (variable or question.get("variable") or "").strip().strip("@"))
        self.service.answer(self.user, run_id, name, wanted or answer,
                            options_hash or question.get("options_hash"), source="mcp")
        return self.get(run_id)

    def cancel(self, run_id: str) -> dict[str, Any]:
        """Cancel through the server."""
        self._throttle("answers", "requests")
        self.service.cancel(self.user, run_id, source="mcp")
        return self.get(run_id)


def _require_mcp() -> None:
    try:
        import mcp  # noqa: F401
    except ImportError as exc:
        raise McpUnavailable(f"{INSTALL_HINT} ({exc.name} is missing)") from exc


def build_server(shared: Errands, errands_for: Callable[[Any], Errands] | None = None) -> Any:
    """The MCP server with errandbot's tools and resources (``mcp`` imported here):
    ``shared`` reads the world and the library; ``errands_for(ctx)`` is the person of a tool
    call (default: ``shared``'s person, for stdio)."""
    _require_mcp()
    from mcp.server.mcpserver import Context, MCPServer
    from mcp_types import CallToolResult, ImageContent, TextContent

    mine: Callable[[Any], Errands] = errands_for or (lambda _ctx: shared)

    server = MCPServer(
        name="errandbot",
        instructions=("Send a service robot on errands in plain language, leaving what is "
                      "known only on site as @variables@ (\"Go to the Subway and buy "
                      "@food@.\"). The robot asks when it needs an answer: read the run, "
                      "show the options (and the camera image) to the person, answer with "
                      "their choice. " + PERSON_ONLY),
    )

    def result(data: Any, image: tuple[bytes, str] | None = None) -> CallToolResult:
        content: list[Any] = [TextContent(text=json.dumps(data, ensure_ascii=False))]
        if image is not None:
            content.append(ImageContent(data=base64.b64encode(image[0]).decode("ascii"),
                                        mime_type=image[1]))
        structured = data if isinstance(data, dict) else {"items": data}
        return CallToolResult(content=content, structured_content=structured)

    def failed(exc: Exception) -> CallToolResult:
        return CallToolResult(content=[TextContent(text=str(exc))], is_error=True)

    def guarded(ctx: Any, work: Callable[[Errands], Any]) -> CallToolResult:
        try:
            errands = mine(ctx) if ctx is not None else shared
            data = work(errands)
            image = errands.image(data["run_id"]) if isinstance(data, dict) \
                and "question" in data else None
            return result(data, image)
        except (ErrandError, ChoiceError) as exc:
            return failed(exc)

    @server.tool(description=(
        "Send the robot on an errand in plain language; @name@ marks what the robot finds "
        "out on site (it reads the menu or the shelf and asks). Returns the run: its status "
        "and, when it waits, its question. A new plan waits for approval; " + PERSON_ONLY))
    def send_errand(instruction: str, ctx: Context) -> CallToolResult:
        return guarded(ctx, lambda e: e.send(instruction))

    @server.tool(description=(
        "Read a run: status, plan, bindings, and its open question with the options as "
        "structured data (item, price, description; 'usual' marks the person's usual) and "
        "the camera image the options were read from. A run the person approved elsewhere "
        "goes on when it is read."))
    def get_run(run_id: str, ctx: Context) -> CallToolResult:
        return guarded(ctx, lambda e: e.get(run_id))

    @server.tool(description=(
        "Answer a run's open question: for a choice, an option's item (or its number, or "
        "'the usual'), or for a look that found nothing 'look again', 'cancel' or a typed "
        "value; for a plan question 'approve' or 'reject'. Pass options_hash from get_run to "
        "refuse an answer to options that changed. " + PERSON_ONLY))
    def answer(run_id: str, answer: str, ctx: Context, variable: str | None = None,
               options_hash: str | None = None) -> CallToolResult:
        return guarded(ctx, lambda e: e.answer(run_id, answer, variable, options_hash))

    @server.tool(description="Cancel a run: at once if it waits, else at its next safe point.")
    def cancel_run(run_id: str, ctx: Context) -> CallToolResult:
        return guarded(ctx, lambda e: e.cancel(run_id))

    @server.tool(description="The person's newest runs (id, status, instruction).")
    def list_runs(ctx: Context, limit: int = 20) -> CallToolResult:
        return guarded(ctx, lambda e: e.runs(max(1, min(limit, 100))))

    @server.tool(description="The places the robot knows (names, aliases, floors, menus).")
    def list_places() -> CallToolResult:
        return guarded(None, lambda _e: shared.places())

    @server.tool(description=("The robot's skills; those with needs_person_approval buy or "
                              "hand over and need the person's own approval."))
    def list_skills() -> CallToolResult:
        return guarded(None, lambda _e: shared.skills())

    @server.resource("errandbot://world", name="world", mime_type="application/json",
                     description="The world model: floors and places.")
    def world_resource() -> str:
        return json.dumps(shared.world(), ensure_ascii=False)

    @server.resource("errandbot://tasks", name="tasks", mime_type="application/json",
                     description="The task library: stored errands that run without planning.")
    def tasks_resource() -> str:
        return json.dumps(shared.tasks(), ensure_ascii=False)

    return server


def serve_stdio(app: "App", person: str) -> int:
    """Run the MCP server on stdin/stdout until the client closes it."""
    server = build_server(Errands(app, person))
    server.run("stdio")
    return 0


class HttpMount:
    """The MCP tools as an ASGI app for ``errandbot serve`` (mounted at ``/api/mcp``, behind
    the web server's bearer-token check), and the lifespan its sessions need."""

    def __init__(self, service: Any, limits: Any = None) -> None:
        """Serve the persons of the web server's ``service``, each within their rate
        ``limits``."""
        from mcp.server.transport_security import TransportSecuritySettings

        def person(ctx: Any) -> Errands:
            request = ctx.request_context.request if ctx is not None else None
            user = (getattr(request, "scope", None) or {}).get("state", {}).get("user")
            if user is None:
                raise InputError("no person: the request carried no checked bearer token")
            return WebErrands(service, user, limits)

        self.server = build_server(Errands(service.wiring.app, ""), person)
        # The web server checks the Origin and the token before a request gets here.
        self.asgi = self.server.streamable_http_app(
            streamable_http_path="/", stateless_http=True, json_response=True,
            transport_security=TransportSecuritySettings(enable_dns_rebinding_protection=False))

    def lifespan(self) -> Any:
        """The context the sessions run in, entered by the web server's lifespan."""
        return self.server.session_manager.run()


def http_mount(service: Any, limits: Any = None) -> HttpMount | None:
    """The streamable HTTP mount for ``errandbot serve`` (within the person's rate ``limits``),
    or None without the mcp extra."""
    try:
        _require_mcp()
    except McpUnavailable:
        return None
    return HttpMount(service, limits)

