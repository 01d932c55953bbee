"""The compiled task: calls of registered skills with literal, place and variable arguments.

A script is plain data (JSON round-trips to an equal script), and its EusLisp export is text in
the paper's style, one ``(send *ri* :method "arg" ...)`` form per step. Every argument is written
as an escaped string literal, never spliced as code, so a place name or an item read from a
camera such as ``") (unix:system "rm`` stays a string. Rejected alternative: emitting symbols
for places (``:subway-front``), which reads nicer but lets names reach the reader unquoted.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

from errandbot.errors import InputError
from errandbot.planner.base import NotDone
from errandbot.skills import SkillLibrary
from errandbot.template import is_variable, var_name

SCRIPT_VERSION = 1


@dataclass(frozen=True)
class Call:
    """One step of a script: a registered skill and its resolved arguments (all strings)."""

    skill: str
    args: dict[str, str] = field(default_factory=dict)
    step: str = ""

    def variables(self) -> list[str]:
        """Names of the variables this call's arguments hold."""
        return [var_name(v) for v in self.args.values() if is_variable(v)]

    def to_dict(self) -> dict[str, Any]:
        """The JSON form of the call (the ``script`` entries of ``run --json``)."""
        return {"skill": self.skill, "args": dict(self.args)}


@dataclass
class TaskScript:
    """A compiled errand: its instruction, the approved plan and one call per step.

    ``not_done``: the parts of the instruction the plan does not do, in the person's words,
    with why (``NotDone``, or ``{"text", "reason"}`` mappings, which are read into one). It is
    written to JSON only when there is something in it, so older stored scripts (without the
    field) load, and scripts that do everything look as they always did.
    """

    instruction: str
    plan: list[str]
    calls: list[Call]
    version: int = SCRIPT_VERSION
    not_done: list[NotDone] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.not_done = [not_done_from(item) for item in self.not_done]

    @property
    def variables(self) -> list[str]:
        """Every variable the calls use, in order of first use."""
        seen: list[str] = []
        for call in self.calls:
            for name in call.variables():
                if name not in seen:
                    seen.append(name)
        return seen

    def to_dict(self) -> dict[str, Any]:
        """The JSON form, with a version field, that ``from_dict`` reads back."""
        return {
            "version": self.version,
            "instruction": self.instruction,
            "plan": list(self.plan),
            "variables": self.variables,
            "calls": [
                {"skill": c.skill, "args": dict(c.args), "step": c.step} for c in self.calls
            ],
            **({"not_done": [n.to_dict() for n in self.not_done]} if self.not_done else {}),
        }

    def to_json(self) -> str:
        """The script as indented JSON text."""
        return json.dumps(self.to_dict(), indent=2, ensure_ascii=False)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> TaskScript:
        """Read a script written by ``to_dict``; a malformed one is an ``InputError``."""
        try:
            version = int(data.get("version", SCRIPT_VERSION))
            if version != SCRIPT_VERSION:
                raise InputError(f"script version {version} is not supported")
            calls = [
                Call(
                    skill=str(c["skill"]),
                    args={str(k): str(v) for k, v in dict(c.get("args", {})).items()},
                    step=str(c.get("step", "")),
                )
                for c in data["calls"]
            ]
            return cls(
                instruction=str(data["instruction"]),
                plan=[str(s) for s in data["plan"]],
                calls=calls,
                version=version,
                not_done=[not_done_from(n) for n in data.get("not_done") or []],
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"malformed task script: {exc}") from exc

    def to_eus(self, skills: SkillLibrary, receiver: str = "*ri*") -> str:
        """EusLisp source, one ``send`` form per step, arguments in the skill's parameter order."""
        lines = [
            f";; errandbot task script v{self.version}",
            ";; instruction: " + _comment(self.instruction),
        ]
        for i, step in enumerate(self.plan, 1):
            lines.append(f";; {i}. {_comment(step)}")
        for item in self.not_done:
            lines.append(f";; not done: {_comment(item.text)} ({_comment(item.reason)})")
        for call in self.calls:
            skill = skills.get(call.skill)
            parts = [f"(send {receiver} :{skill.eus}"]
            for param in skill.params:
                if param.name in call.args:
                    parts.append(eus_string(call.args[param.name]))
            lines.append(" ".join(parts) + ")")
        return "\n".join(lines) + "\n"


def not_done_from(item: NotDone | dict[str, Any]) -> NotDone:
    """A ``NotDone`` from itself or from its JSON form ``{"text", "reason"}``."""
    if isinstance(item, NotDone):
        return item
    if not isinstance(item, dict):
        raise TypeError(f"a not-done entry must be {{text, reason}}, not {item!r}")
    return NotDone(text=str(item["text"]), reason=str(item.get("reason", "")))


def eus_string(value: str) -> str:
    """``value`` as a EusLisp string literal: backslash and double quote escaped, one line."""
    clean = "".join(ch if ch.isprintable() else " " for ch in value)
    return '"' + clean.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _comment(text: str) -> str:
    """Text safe inside a ``;;`` comment (no line breaks)."""
    return " ".join(text.split())


def check_balanced(source: str) -> bool:
    """Whether EusLisp ``source`` has balanced parentheses outside strings and comments.

    The EusLisp reader tolerates unbalanced text, so exports are checked here instead.
    """
    depth = 0
    in_string = escaped = in_comment = False
    for ch in source:
        if in_comment:
            in_comment = ch != "\n"
        elif in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == ";":
            in_comment = True
        elif ch == '"':
            in_string = True
        elif ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth < 0:
                return False
    return depth == 0 and not in_string
