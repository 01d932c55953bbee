"""Step compiler: a plan step in words becomes a call of a registered skill, or is refused.

This is the job Dialogflow does in the paper, done deterministically: each skill's training
phrases become anchored patterns with a slot per parameter; the step matches the pattern with
the most literal words, and each slot is resolved by its kind (places through the world's
aliases, variables kept verbatim, pronouns to the previous step's object). Nothing a model or a
camera wrote can name a function: the skill comes from the library and a place from the map, or
the step is refused with the reason. Rejected alternative: asking the LLM for a function name
and arguments as JSON, which is exactly how a hallucinated call would reach the robot.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Sequence
from dataclasses import dataclass

from errandbot.errors import CompileError, InputError
from errandbot.places import AmbiguousPlaceError, PlaceMap
from errandbot.script import Call
from errandbot.skills import Skill, SkillLibrary
from errandbot.template import USER, is_variable, variables_in

_PRONOUNS = {"it", "them", "this", "that", "these", "those", "one"}
_ARTICLES = re.compile(r"^(the|a|an|some|any)\s+", re.IGNORECASE)
_POLITE = re.compile(r"^(please|kindly|then|and|now)\s+|\s+(please|now)$", re.IGNORECASE)
_TRAIL = " .,!?;:"
_VAR_IN_TEXT = re.compile(r"@[A-Za-z0-9_-]+@")


@dataclass(frozen=True)
class _Pattern:
    skill: Skill
    phrase: str
    regex: re.Pattern[str]
    literal: int
    lead: str


def _compile_phrase(skill: Skill, phrase: str) -> _Pattern:
    parts: list[str] = []
    literal = 0
    lead_words: list[str] = []
    for token in phrase.split():
        slot = re.fullmatch(r"\{(\w+)\}", token)
        if slot:
            parts.append(f"(?P<{slot.group(1)}>.+?)")
        else:
            parts.append(re.escape(token))
            literal += len(token)
            if len(lead_words) == len(parts) - 1:
                lead_words.append(token)
    regex = re.compile(r"\s+".join(parts), re.IGNORECASE)
    return _Pattern(skill, phrase, regex, literal, " ".join(lead_words).lower())


class Compiler:
    """Maps step sentences to ``Call``s against a skill library and a world."""

    def __init__(self, skills: SkillLibrary, world: PlaceMap) -> None:
        self.skills = skills
        self.world = world
        self._patterns = [_compile_phrase(s, p) for s in skills for p in s.phrases]
        self._leads = sorted({p.lead for p in self._patterns if p.lead})

    def compile(self, step: str, previous: Sequence[Call] = (), index: int | None = None) -> Call:
        """Compile one step; ``previous`` calls resolve pronouns. Raises ``CompileError``."""
        text = _normalise(step)
        if not text:
            raise CompileError(step, "empty step", index)
        match = self._match(text)
        if match is None:
            fixed = self._fix_typo(text)
            match = self._match(fixed) if fixed else None
        if match is None:
            raise CompileError(step, "no action recognised", index)
        pattern, slots = match
        args: dict[str, str] = {}
        for param in pattern.skill.params:
            raw = slots.get(param.name)
            if raw is None:
                if param.required:
                    raise CompileError(step, f"missing argument {param.name!r}", index)
                continue
            args[param.name] = self._resolve(step, param.kind, raw, previous, index)
        for name in variables_in(step):
            if f"@{name}@" not in args.values():
                raise CompileError(step, f"variable @{name}@ is not an argument of the step", index)
        return Call(skill=pattern.skill.name, args=args, step=step.strip())

    def compile_all(self, steps: Sequence[str]) -> list[Call]:
        """Compile a plan; the first step that fails raises ``CompileError`` naming it."""
        calls: list[Call] = []
        for i, step in enumerate(steps):
            calls.append(self.compile(step, calls, i))
        return calls

    def _match(self, text: str) -> tuple[_Pattern, dict[str, str]] | None:
        best: tuple[int, _Pattern, dict[str, str]] | None = None
        for pattern in self._patterns:
            m = pattern.regex.fullmatch(text)
            if m is None:
                continue
            slots = {k: v.strip(_TRAIL) for k, v in m.groupdict().items() if v is not None}
            if any(not v for v in slots.values()):
                continue
            if best is None or pattern.literal > best[0]:
                best = (pattern.literal, pattern, slots)
        return None if best is None else (best[1], best[2])

    def _fix_typo(self, text: str) -> str | None:
        """Correct a misspelt leading verb ("Pcik @drink@") against the phrases' leading words."""
        words = text.split()
        for n in (2, 1):
            if len(words) < n:
                continue
            head = " ".join(words[:n]).lower()
            close = difflib.get_close_matches(head, self._leads, n=1, cutoff=0.75)
            if close and close[0] != head:
                return " ".join([close[0], *words[n:]])
        return None

    def _resolve(
        self, step: str, kind: str, raw: str, previous: Sequence[Call], index: int | None
    ) -> str:
        value = raw.strip(_TRAIL)
        bare = _ARTICLES.sub("", value).strip()
        variables = _VAR_IN_TEXT.findall(value)
        if kind == "place":
            if variables:
                if len(variables) > 1 or _ARTICLES.sub("", value).strip() != variables[0]:
                    if not re.fullmatch(r"(the\s+)?(place of\s+)?" + re.escape(variables[0]),
                                        value, re.IGNORECASE):
                        raise CompileError(step, f"cannot read a place from {value!r}", index)
                return variables[0]
            if bare.lower() in {"me", "you", "user", "the user"}:
                return f"@{USER}@"
            try:
                return self.world.resolve(value).symbol
            except AmbiguousPlaceError as exc:
                raise CompileError(step, str(exc), index) from exc
            except InputError as exc:
                raise CompileError(step, str(exc), index) from exc
        if variables:
            if len(variables) == 1 and bare == variables[0]:
                return variables[0]
            if len(variables) == 1 and is_variable(bare.split()[-1]):
                return bare.split()[-1]
            raise CompileError(step, f"cannot read one argument from {value!r}", index)
        if kind in {"object", "item"} and bare.lower() in _PRONOUNS:
            for call in reversed(previous):
                for key in ("object", "item"):
                    if key in call.args:
                        return call.args[key]
            raise CompileError(step, f"{bare!r} refers to no earlier object", index)
        if kind in {"object", "item", "person"}:
            return bare
        return value


def _normalise(step: str) -> str:
    """A step without numbering, politeness and final punctuation."""
    text = re.sub(r"^\s*\d+[.)]\s*", "", step).strip().strip(_TRAIL)
    prev = None
    while prev != text:
        prev = text
        text = _POLITE.sub("", text).strip().strip(_TRAIL)
    return " ".join(text.split())
