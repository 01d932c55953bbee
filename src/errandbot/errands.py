"""The errand flow: recall, plan and confirm, store, run, resume and cancel one errand.

This is the use case every front end calls: ``errandbot run`` and ``runs resume``, the demo and
the web server's workers all go through ``errand()`` and ``resume()`` with an ``App``
(``errandbot.app``) and a channel to the person. The order is fixed: a recalled task is reused
(after the person's approval when it buys, hands over or leaves part of the errand undone), else
the errand is planned and the plan confirmed; the run is stored before the robot moves, with the
answers given up front; then it runs, and a task planned for this run is saved in the library
once the run has got somewhere (``should_save_task``). Front ends only parse their input, pick a
channel and show the ``RunReport`` they get back.

Design decision: plain functions over an ``App``, so the command line and the server share one
path and a test can call it with a scripted channel. Rejected alternative: a class holding the
app, which would only add a second name for it.
"""

from __future__ import annotations

import dataclasses
import os
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from errandbot.config import data_dir
from errandbot.errors import InputError, PlanError, WaitingForAnswer
from errandbot.status import FINISHED, RunStatus
from errandbot.template import USER, checked_instruction, is_variable

if TYPE_CHECKING:
    from errandbot.app import App
    from errandbot.approvals import StandingApproval
    from errandbot.channels.base import Channel, Decision
    from errandbot.interventions import Intervention
    from errandbot.library import RecallHit
    from errandbot.planner.base import NotDone
    from errandbot.planner.checker import Plan
    from errandbot.robot.base import Robot
    from errandbot.runs import RunRecord
    from errandbot.runtime import Guard, RunReport
    from errandbot.script import Call, TaskScript
    from errandbot.transcript import Transcript


class _LazyVision:
    """The app's vision backend, started only when a run first looks at something (a resumed
    run whose options are stored never loads OCR)."""

    def __init__(self, app: App) -> None:
        self.app = app

    @property
    def name(self) -> str:
        """The configured backend's name (``[vision] backend``), for the run's record."""
        return str(self.app.config.vision.backend)

    def start(self) -> None:
        """Start the backend."""
        self.app.vision.start()

    def ask(self, image: Any, prompt: str) -> Any:
        """Ask the backend, starting it first."""
        return self.app.vision.ask(image, prompt)



def recall(app: App, instruction: str) -> tuple[TaskScript | None, RecallHit | None]:
    """The stored task this instruction asks for again, as a script with its variables renamed
    to the instruction's (and the hit, for the report), or ``(None, None)``."""
    from errandbot.library import rename_script
    from errandbot.script import TaskScript

    hit = app.library.recall(instruction, places=app.places_in)
    if hit is None:
        return None, None
    data = rename_script(hit.task.script, hit.renames)
    data["instruction"] = instruction
    return TaskScript.from_dict(data), hit


def _confirm(channel: Channel, effort: list[Intervention] | None, instruction: str,
             steps: list[str], eus: str, not_done: Any) -> Decision:
    """Ask the person about a plan through ``channel``; their decision is appended to
    ``effort`` (the run is not stored yet), with when it was asked and answered."""
    from errandbot.interventions import Intervention

    asked = time.time()
    decision = channel.confirm(instruction, steps, eus, not_done=not_done)
    if effort is not None:
        since = effort[-1].at if effort else asked
        effort.append(Intervention(decision.action, getattr(channel, "source", "channel"),
                                   asked, time.time(), max(0.0, asked - since)))
    return decision


def plan_and_confirm(app: App, instruction: str, channel: Channel,
                     transcript: Transcript | None,
                     correction: tuple[str, list[str]] | None = None,
                     effort: list[Intervention] | None = None
                     ) -> tuple[TaskScript, Plan, bool]:
    """Plan, show, and loop on the person's corrections until approved or rejected.

    Returns the script, the plan and whether it was approved; ``False`` means nobody can be
    asked now (the run is kept waiting for ``errandbot runs approve``). ``correction`` (the
    person's words and the steps they corrected) makes the first plan a corrected one; each
    decision of the person is appended to ``effort``.
    """
    app.planner.clarify = getattr(channel, "clarify", None)  # a person who can be asked
    plan = (app.planner.plan(instruction, correction=correction[0], previous=correction[1])
            if correction else app.planner.plan(instruction))
    while True:
        script = plan.script()
        eus = script.to_eus(app.skills, app.config.receiver)
        if transcript:
            transcript.plan(plan.steps, plan.attempts)
            transcript.eus(eus)
        try:
            decision = _confirm(channel, effort, instruction, plan.steps, eus, plan.not_done)
        except WaitingForAnswer:
            return script, plan, False
        if decision.action == "approve":
            return script, plan, True
        if decision.action == "reject":
            raise InputError("plan rejected; nothing was stored and the robot did not move")
        plan = app.planner.plan(instruction, correction=decision.text, previous=plan.steps)


def _confirm_recalled(app: App, instruction: str, script: TaskScript, channel: Channel,
                      transcript: Transcript | None, defer: bool,
                      effort: list[Intervention] | None = None
                      ) -> tuple[TaskScript, bool, bool]:
    """Ask the person to approve a recalled script (or leave the run waiting when ``defer`` or
    nobody can be asked now); returns the script, whether it is approved, and whether the person
    corrected it (then it is planned afresh and is no longer a recall)."""
    if defer:
        return script, False, False
    try:
        decision = _confirm(channel, effort, instruction, list(script.plan),
                            script.to_eus(app.skills, app.config.receiver), script.not_done)
    except WaitingForAnswer:
        return script, False, False
    if decision.action == "reject":
        raise InputError("plan rejected; nothing was stored and the robot did not move")
    if decision.action == "correct":
        planned, _, approved = plan_and_confirm(app, instruction, channel, transcript,
                                                (decision.text or "", list(script.plan)),
                                                effort)
        return planned, approved, True
    return script, True, False


def _report_for(run_id: str, instruction: str, script: TaskScript, reused: bool,
                recall: dict[str, Any] | None) -> RunReport:
    from errandbot.runtime import RunReport

    return RunReport(run_id=run_id, instruction=instruction, reused=reused,
                     plan=list(script.plan), script=[c.to_dict() for c in script.calls],
                     recall=recall, not_done=[n.to_dict() for n in script.not_done])


def partial_refusal(not_done: list[NotDone]) -> PlanError:
    """The one-line refusal of a plan approved up front (``--yes``) that leaves part of the
    errand undone: it names the first such part and says that ``--allow-partial`` runs the rest."""
    first = not_done[0]
    text = " ".join(first.text.split())
    reason = " ".join(first.reason.split())
    more = f" (and {len(not_done) - 1} more part{'s' if len(not_done) > 2 else ''})" \
        if len(not_done) > 1 else ""
    because = f": {reason}" if reason else ""
    return PlanError(f"the plan does not do '{text}'{because}{more}; nothing was run "
                     "(--allow-partial runs the rest)")


def errand(app: App, instruction: str, channel: Channel, transcript: Transcript | None,
           choices: dict[str, str], robot: Robot | None = None,
           reports: list[RunReport] | None = None, approve: bool = False,
           run_id: str | None = None, confirm_recalled: bool = False,
           correction: tuple[str, list[str]] | None = None,
           allow_partial: bool = False, person: str | None = None) -> RunReport:
    """One errand: recall or plan, confirm, store the run, run it. The caller handles exit codes.

    The run is in the database before the robot moves; answers given up front (``choices``,
    ``approve``) are stored with it, so ``errandbot runs resume`` uses them after a crash.
    ``confirm_recalled`` makes a recalled script with an approval-level skill (buy, pass) wait
    for the person's approval like a planned one (the web server); ``correction`` plans afresh
    with the person's correction of an earlier plan instead of recalling. A plan (planned or
    recalled) that leaves part of the instruction undone (``not_done``) is shown to the person
    before they approve it; approved up front (``approve``), it is refused with ``PlanError``
    before anything is stored, unless ``allow_partial``. ``person`` is who sent it (else the
    web server's owner of ``run_id``); every decision they make is kept as an intervention.
    """
    sent_at = time.time()
    effort: list[Intervention] = []
    instruction = checked_instruction(instruction)  # the same bar as the web server's
    run_id = run_id or os.urandom(6).hex()
    person = person if person is not None else app.runs.web_owner(run_id)
    script, hit = (None, None) if correction else recall(app, instruction)
    recall_info = None
    approved = True
    if script is not None and hit is not None:
        recall_info = {"task_id": hit.task.id, "score": round(hit.score, 3), "reason": hit.reason}
        if transcript:
            transcript.instruction(instruction, recall_info)
            transcript.plan(script.plan)
            transcript.eus(script.to_eus(app.skills, app.config.receiver))
        needs = bool(script.not_done) or any(app.skills.get(c.skill).approval != "none"
                                             for c in script.calls)
        standing = _standing(app, person, run_id, hit.task.id, script) if needs else None
        if needs and standing is not None:  # approved once for later runs: no question
            recall_info["standing_approval"] = standing
        elif needs and approve:  # approved up front (--yes): the person's one action
            from errandbot.interventions import Intervention

            effort.append(Intervention("approve", "up-front", sent_at, sent_at, 0.0))
        elif needs:
            # A recalled script that buys or hands over, or that leaves part of the errand
            # undone, still needs this person's approval.
            script, approved, corrected = _confirm_recalled(app, instruction, script, channel,
                                                            transcript, confirm_recalled,
                                                            effort)
            if corrected:
                hit, recall_info = None, None
    else:
        if transcript:
            transcript.instruction(instruction)
        script, _, approved = plan_and_confirm(app, instruction, channel, transcript,
                                               correction, effort)
    if approve and script.not_done and not allow_partial:
        raise partial_refusal(script.not_done)
    robot = robot if robot is not None else app.robot(
        on_progress=transcript.progress if transcript else None)
    report = _report_for(run_id, instruction, script, hit is not None, recall_info)
    if reports is not None:
        reports.append(report)
    state = robot.state()
    from errandbot.runs import RunRecord

    record = RunRecord(
        run_id=run_id, instruction=instruction,
        status=RunStatus.RUNNING if approved else RunStatus.WAITING,
        script=script.to_dict(), world=app.world.name, reused=hit is not None,
        task_id=hit.task.id if hit is not None else None, recall=recall_info,
        bindings={USER: choices[USER]} if USER in choices else {},
        approve=approve or approved, choices=dict(choices), robot_state=state,
        answer_timeout=app.timeout, sent_at=sent_at, person=person,
        error=None if approved else _needs_approval(run_id),
    )
    app.runs.create(record, approval_timeout=None if approved else app.timeout)
    if effort:  # the first decision waited from the sending
        effort[0] = dataclasses.replace(effort[0], waited=max(0.0, effort[0].asked_at - sent_at))
        app.runs.record_interventions(run_id, effort)
    if hit is not None and hit.task.id is not None:
        app.library.mark_used(hit.task.id)
    if not approved:
        report.status = RunStatus.WAITING
        report.error = record.error
        report.question = app.runs.question(run_id)
        return report
    return execute(app, record, report, channel, transcript, robot)


def _needs_approval(run_id: str) -> str:
    """What a run waiting for its plan's approval tells the person."""
    return f"the plan needs approval (errandbot runs approve {run_id})"


def _standing(app: App, person: str | None, run_id: str, task_id: int | None,
              script: TaskScript) -> int | None:
    """The id of the person's standing approval that covers this recalled script (its
    skills and places), audited as used for run ``run_id``; else None."""
    from errandbot.approvals import Approvals, script_reach

    if not person or task_id is None:
        return None
    approvals = Approvals(app.database)
    skills, places = script_reach(
        script.to_dict(), lambda skill, param: app.skills.get(skill).param(param).kind == "place")
    found = approvals.covering(person, task_id, skills, places)
    if found is None:
        return None
    approvals.use(found.id, person, run_id, "used", task_id=task_id)
    return found.id


def _guard(app: App, record: RunRecord) -> Guard | None:
    """The check of each approval-level step of a run under a standing approval: the
    approval still in force, the skill in it, the price read within its ceiling (each use
    audited); None for a run the person approved themselves."""
    from errandbot.approvals import Approvals, over_limit

    approval_id = (record.recall or {}).get("standing_approval")
    if approval_id is None:
        return None
    approvals = Approvals(app.database)

    def guard(call: Call, resolved: Call, report: RunReport) -> str | None:
        price, read = None, False
        for name, value in call.args.items():
            offered = report.options.get(value.strip("@"), []) if is_variable(value) else []
            read = read or bool(offered)
            for option in offered:
                if option.item == resolved.args.get(name):
                    price = option.price
        buys = any(param.kind == "item" for param in app.skills.get(resolved.skill).params
                   if param.name in resolved.args)  # a fixed item bought is priced too
        reason = over_limit(approvals.active(int(approval_id)), resolved.skill, price,
                            read or buys)
        approvals.use(int(approval_id), record.person, record.run_id,
                      "asked" if reason else "within", skill=resolved.skill,
                      args=resolved.args, price=price, reason=reason)
        return reason

    return guard


def execute(app: App, record: RunRecord, report: RunReport, channel: Channel,
            transcript: Transcript | None, robot: Robot) -> RunReport:
    """Run (or go on running) a stored run on ``robot``, recording as it goes; stores the
    task in the library once the run has got somewhere, if it was planned for this run. A
    run under a standing approval checks each approval-level step again (``_guard``); the
    person's usual choices are offered first (``errandbot.usual``)."""
    from errandbot.library import StoredTask
    from errandbot.runtime import Runner
    from errandbot.usual import Usuals

    script = record.task_script()
    images = data_dir() / "images"
    runner = Runner(robot, _LazyVision(app), app.skills, app.world, channel,
                    user_place=app.config.user_place, images_dir=images,
                    on_look=transcript.look if transcript else None,
                    journal=app.runs.journal(record.run_id),
                    placements=app.runs.placements(record.run_id),
                    guard=_guard(app, record),
                    usual=Usuals(app.database).for_run(record.person, record.task_id,
                                                       script.variables))
    runner.run(script, report, dict(record.bindings))
    if report.status == RunStatus.WAITING:
        report.question = app.runs.question(record.run_id) or report.question
    if should_save_task(record, report):
        task = StoredTask(instruction=record.instruction, variables=script.variables,
                          plan=list(script.plan), script=script.to_dict(), approved=True)
        record.task_id = app.library.save(task)
        app.runs.set_task(record.run_id, record.task_id)
    return report


def should_save_task(record: RunRecord, report: RunReport) -> bool:
    """Whether the run's script goes into the task library now: it was planned for this run
    (not recalled, not saved already) and the run got somewhere (anything but a failure at its
    first step, which says nothing about whether the plan was right)."""
    return (not record.reused and record.task_id is None
            and (report.status != RunStatus.FAILED or bool(report.trace)))


def resume(app: App, run_id: str, channel_for: Callable[[dict[str, str]], Channel],
           transcript: Transcript | None) -> RunReport:
    """Resume a stored run where it stopped (after a crash, an answer, or an expired question)."""
    from errandbot.runs import APPROVE

    record = app.runs.claim(run_id)
    if record.status in FINISHED:
        return app.runs.report(record.run_id)
    report = app.runs.report(record.run_id)
    if not record.approve:
        decision = app.runs.approval(record.run_id)
        if decision is None:
            report.status = RunStatus.WAITING
            report.error = _needs_approval(record.run_id)
            report.question = app.runs.ask_approval(record.run_id, app.timeout, report.error)
            return report
        if decision != APPROVE:
            # Release the claim first: a run this process holds would only get a cancel request.
            app.runs.set_status(record.run_id, RunStatus.WAITING)
            app.runs.cancel(record.run_id)
            return app.runs.report(record.run_id)
    if transcript:
        transcript.instruction(record.instruction, record.recall)
        transcript.heading(f"Resuming run {record.run_id} at step {len(report.trace) + 1}")
    robot = app.robot(record.robot_state,
                      on_progress=transcript.progress if transcript else None)
    return execute(app, record, report, channel_for(record.choices), transcript, robot)


def cancel(app: App, run_id: str, wait: float = 0.0,
           sleep: Callable[[float], None] = time.sleep) -> RunRecord:
    """Cancel the run: at once if it waits, else ask the process running it to stop at its next
    safe point and wait up to ``wait`` seconds for it to end. Returns the run as it is then."""
    record = app.runs.cancel(run_id)
    deadline = time.monotonic() + wait
    while record.status not in FINISHED and time.monotonic() < deadline:
        sleep(0.2)
        record = app.runs.get(record.run_id)
    return record


PERSON_ENV = "ERRANDBOT_PERSON"
"""Environment variable naming the person at this terminal (default: the login name)."""


def local_person() -> str:
    """Who sends errands from this terminal: ``ERRANDBOT_PERSON``, else the login name."""
    import getpass

    name = os.environ.get(PERSON_ENV, "").strip()
    if name:
        return name
    try:
        return getpass.getuser()
    except (KeyError, OSError):
        return "local"


def approve_task(app: App, person: str, task_id: int,
                 max_price: float | None = None) -> StandingApproval:
    """The person approves stored task ``task_id`` for later runs: within its skills and
    places (read from its script now) and, when given, a price ceiling."""
    from errandbot.approvals import Approvals, script_reach

    task = app.library.get(task_id)
    skills, places = script_reach(
        task.script, lambda skill, param: app.skills.get(skill).param(param).kind == "place")
    return Approvals(app.database).grant(person, task_id, skills, places, max_price)
