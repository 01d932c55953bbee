"""How a ROS backend calls the site's endpoints, shared by ROS 1 and ROS 2: the ``Outcome`` of
one goal or service call, reading a result by the site's field names, the placeholders' context
of a call, and the skill methods of the ``Robot`` protocol as calls of the site's skills.

Design decision: a mixin (``SiteSkills``) maps every skill method, and speech, to one ``_skill``
or ``_speak`` written here over four calls each backend implements with its own client library
(``_run``, ``_act``, ``_context``, ``_publish_speech``), so the argument order, the ``pass``
placement, the buy line and the location after a moving skill live once. Rejected alternative:
fifteen near-identical methods per backend.
"""

from __future__ import annotations

import json
import string
import uuid
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from errandbot.places import Place, PlaceMap, Pose, UnknownPlaceError
from errandbot.robot.base import ActionResult
from errandbot.robot.roswire.convert import msg_to_dict, yaw_to_quaternion
from errandbot.robot.roswire.goals import _Blank, message_fields
from errandbot.robot.roswire.site import _MOVING_SKILLS, SKILLS, Endpoint, SiteConfig


@dataclass
class Outcome:
    """How one goal or service call ended."""

    ok: bool
    status: str
    error: str | None = None
    detail: dict[str, Any] = field(default_factory=dict)


def read_result(ep: Endpoint, result: Any) -> tuple[bool, str | None, dict[str, Any]]:
    """(ok, error, detail) from a result or response by the endpoint's field names.

    Without a mapping, a ``success`` bool, a ``message`` string and a ``detail_json`` string
    are used when the message has them (std_srvs Trigger and errandbot's Skill result do).
    """
    if result is None:
        return True, None, {}
    slots = set(message_fields(result))
    ok_field = ep.result.get("ok") or ("success" if "success" in slots else None)
    error_field = ep.result.get("error") or ("message" if "message" in slots else None)
    detail_field = ep.result.get("detail") or ("detail_json" if "detail_json" in slots else None)
    for name in (ok_field, error_field, detail_field):
        if name is not None and name not in slots:
            return False, f"the result has no field {name!r}", {}
    ok = bool(getattr(result, ok_field)) if ok_field else True
    error = str(getattr(result, error_field)) if error_field else None
    detail: dict[str, Any] = {}
    if detail_field:
        raw = getattr(result, detail_field)
        try:
            parsed = json.loads(raw) if raw else {}
        except json.JSONDecodeError:
            parsed = {"detail": raw}
        detail = parsed if isinstance(parsed, dict) else {"detail": parsed}
    elif slots - {ok_field, error_field}:
        detail = {"result": msg_to_dict(result)}
    if ok and error_field and error:
        detail.setdefault("message", error)
    return ok, (error or None) if not ok else None, detail


def call_context(site: SiteConfig, here: Place, args: Mapping[str, Any], key: str | None,
                 goal_id: str) -> dict[str, Any]:
    """The placeholders of one call at ``here``: the place's pose in its frame, the key, the
    goal id and the call's own arguments (documented in the site files)."""
    frame = site.frame_of(here)
    z = float(here.surface["height"]) if here.surface else 0.0
    qx, qy, qz, qw = yaw_to_quaternion(here.yaw)
    first = next(iter(args.values()), None) if args else None
    return {
        "here": here.symbol, "floor": here.floor, "frame": frame, "x": here.x, "y": here.y,
        "z": z, "yaw": here.yaw, "qx": qx, "qy": qy, "qz": qz, "qw": qw,
        "pose": Pose(frame, here.x, here.y, z, here.yaw), "key": key or "",
        "goal_id": goal_id, "args_json": json.dumps(dict(args), ensure_ascii=False),
        "arg": first, **args,
    }


class SiteSkills:
    """The skill methods of the ``Robot`` protocol, each one call of the site's skill, and
    speech; a backend supplies the calls over its own client library (``_run``, ``_act``,
    ``_context``, ``_publish_speech``) and the attributes below."""

    site: SiteConfig
    world: PlaceMap
    location_source: str
    _location: str
    _speech: Any

    def _run(self, ep: Endpoint, context: Mapping[str, Any], goal_id: str) -> Outcome:
        """Call endpoint ``ep`` under ``goal_id`` and wait for its outcome."""
        raise NotImplementedError

    def _act(self, action: str, args: dict[str, Any], key: str | None,
             body: Callable[[str], ActionResult]) -> ActionResult:
        """Run one action once under its idempotency ``key`` (``body`` gets the goal id)."""
        raise NotImplementedError

    def _context(self, args: Mapping[str, Any], key: str | None, goal_id: str,
                 place: Place | None = None) -> dict[str, Any]:
        """The placeholders' values for one call (``call_context``)."""
        raise NotImplementedError

    def _publish_speech(self, text: str) -> Outcome:
        """Say ``text`` on the site's speech topic."""
        raise NotImplementedError

    def _speak(self, text: str, person: str | None = None,
               goal_id: str | None = None) -> Outcome:
        """Say ``text``: the site's speech action or service (under ``goal_id``, if given),
        else a String on its topic."""
        if self.site.speech is not None:
            say_id = goal_id or f"say-{uuid.uuid4().hex}"
            context = self._context({"text": text, "person": person}, None, say_id)
            return self._run(self.site.speech, context, say_id)
        return self._publish_speech(text)

    def say(self, text: str, person: str | None = None, key: str | None = None) -> ActionResult:
        """Say ``text`` (to ``person`` if given) through the site's speech topic or action."""

        def body(goal_id: str) -> ActionResult:
            outcome = self._speak(text, person, goal_id)
            if not outcome.ok:
                return ActionResult(False, outcome.detail, error=outcome.error)
            detail: dict[str, Any] = {"text": text, **outcome.detail}
            if person:
                detail["to"] = person
            return ActionResult(True, detail)

        return self._act("say", {"text": text, "person": person}, key, body)

    # ------------------------------------------------------------------ skills

    def _skill(self, skill: str, key: str | None, *values: str | None,
               placement: dict[str, Any] | None = None) -> ActionResult:
        """Run site skill ``skill`` with its arguments in the ``SKILLS`` order."""
        method, names = SKILLS[skill]
        args: dict[str, Any] = dict(zip(names, values, strict=False))
        if placement is not None:
            args["placement"] = dict(placement)
        value = values[0] if values else None

        def body(goal_id: str) -> ActionResult:
            ep = self.site.skills.get(skill)
            if ep is None:
                return ActionResult(False, error=f"{skill}: {self.site.source} wires no action "
                                    f"or service for {skill!r}")
            extra: dict[str, Any] = {}
            speaks = self._speech is not None or self.site.speech is not None
            if skill == "buy" and self.site.buy_line and speaks:
                line = string.Formatter().vformat(self.site.buy_line, (), _Blank(item=value))
                told = self._speak(line)
                extra = {"told_staff": line, "heard": told.ok}
            outcome = self._run(ep, self._context(args, key, goal_id), goal_id)
            detail = {**outcome.detail, **extra}
            if not outcome.ok:
                return ActionResult(False, detail, error=outcome.error)
            end = args.get("place") if skill in _MOVING_SKILLS else None
            if end:
                try:
                    self._location = self.world.get(end).symbol
                    self.location_source = skill
                except UnknownPlaceError:
                    pass
            return ActionResult(True, detail)

        return self._act(method, args, key, body)

    def open(self, target: str | None = None, key: str | None = None) -> ActionResult:
        """Open a container or door here through the site's ``open`` action."""
        return self._skill("open", key, target)

    def close(self, target: str | None = None, key: str | None = None) -> ActionResult:
        """Close a container or door here through the site's ``close`` action."""
        return self._skill("close", key, target)

    def pick(self, item: str, key: str | None = None) -> ActionResult:
        """Pick ``item`` here through the site's ``pick`` action."""
        return self._skill("pick", key, item)

    def place(self, target: str | None = None, item: str | None = None,
              key: str | None = None) -> ActionResult:
        """Put what is held down here (on ``target``) through the site's ``place`` action."""
        return self._skill("place", key, target, item)

    def hand_over(self, person: str | None = None, key: str | None = None,
                  pose: Pose | None = None) -> ActionResult:
        """Hand what is held over through the site's ``pass`` action; a pose the person placed
        it at goes with the goal as ``placement`` in ``{args_json}``."""
        return self._skill("pass", key, person,
                           placement=pose.to_dict() if pose is not None else None)

    def buy(self, item: str, key: str | None = None) -> ActionResult:
        """Tell the staff (speech topic) and buy ``item`` through the site's ``buy`` action."""
        return self._skill("buy", key, item)

    def find(self, thing: str, key: str | None = None) -> ActionResult:
        """Look for ``thing`` here through the site's ``find`` action (``detail["found"]``)."""
        return self._skill("find", key, thing)

    def find_person(self, person: str, key: str | None = None) -> ActionResult:
        """Look for ``person`` here through the site's ``find_person`` action."""
        return self._skill("find_person", key, person)

    def greet(self, person: str | None = None, key: str | None = None) -> ActionResult:
        """Greet ``person`` through the site's ``greet`` action."""
        return self._skill("greet", key, person)

    def answer(self, question: str | None = None, key: str | None = None) -> ActionResult:
        """Answer a question through the site's ``answer`` action."""
        return self._skill("answer", key, question)

    def observe(self, thing: str, key: str | None = None) -> ActionResult:
        """Describe ``thing`` here through the site's ``observe`` action."""
        return self._skill("observe", key, thing)

    def count(self, thing: str, key: str | None = None) -> ActionResult:
        """Count ``thing`` here through the site's ``count`` action."""
        return self._skill("count", key, thing)

    def follow(self, person: str | None = None, place: str | None = None,
               key: str | None = None) -> ActionResult:
        """Follow ``person`` (to ``place``) through the site's ``follow`` action."""
        return self._skill("follow", key, person, place)

    def guide(self, person: str | None, place: str, key: str | None = None) -> ActionResult:
        """Guide ``person`` to ``place`` through the site's ``guide`` action."""
        return self._skill("guide", key, person, place)

    def bring(self, thing: str, place: str | None = None, key: str | None = None) -> ActionResult:
        """Bring ``thing`` (from ``place``) through the site's ``bring`` action."""
        return self._skill("bring", key, thing, place)
