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
_POLITE = re.compile(
    r"^(please|kindly|then|and|now|also|just|quickly|slowly|carefully|gently)\s+"
    r"|\s+(please|now|quickly|slowly|carefully|gently)$",
    re.IGNORECASE,
)
_ADVERB = re.compile(r"^(\w+)\s+(quickly|slowly|carefully|gently)\s+", re.IGNORECASE)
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
        """The best pattern for ``text``: most literal words, then slots that fit their kinds."""
        best: tuple[tuple[int, int], _Pattern, dict[str, str]] | None = None
        for pattern in self._patterns:
            m = pattern.regex.fullmatch(text)
            if m is None:
                continue
            slots = {k: v.strip(_TRAIL) for k, v in m.groupdict().items() if v is not None}
            if any(not v for v in slots.values()):
                continue
            fit = sum(self._fits(pattern.skill.param(k).kind, v) for k, v in slots.items())
            score = (pattern.literal, fit)
            if best is None or score > best[0]:
                best = (score, pattern, slots)
        return None if best is None else (best[1], best[2])

    def _fits(self, kind: str, value: str) -> int:
        """+1 when ``value`` looks like its slot's kind, -1 when it looks like another kind."""
        bare = _ARTICLES.sub("", value).strip()
        personish = _looks_like_person(bare)
        if kind == "person":
            return 1 if personish else -1
        if kind in {"object", "item"}:
            return -1 if personish and not bare.startswith("@") else 0
        if kind == "place":
            return 1 if self._place_or_none(value) is not None else 0
        return 0

    def _place_or_none(self, value: str) -> str | None:
        try:
            return self._resolve_place(value)
        except InputError:
            return None

    def _fix_typo(self, text: str) -> str | None:
        """Correct a misspelt leading verb ("Pcik @drink@") against the phrases' first words.

        Only one word, of four letters or more, with the same first letter: "turn on" must not
        become "return to".
        """
        words = text.split()
        if not words or len(words[0]) < 4:
            return None
        head = words[0].lower()
        firsts = sorted({lead.split()[0] for lead in self._leads if lead[:1] == head[:1]})
        close = difflib.get_close_matches(head, firsts, n=1, cutoff=0.75)
        if close and close[0] != head:
            return " ".join([close[0], *words[1:]])
        return None

    def _resolve(
        self, step: str, kind: str, raw: str, previous: Sequence[Call], index: int | None
    ) -> str:
        value = raw.strip(_TRAIL)
        bare = _ARTICLES.sub("", value).strip()
        variables = _VAR_IN_TEXT.findall(value)
        if kind == "place":
            try:
                return self._resolve_place(value)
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


    def _resolve_place(self, value: str) -> str:
        """A place phrase to a symbol (or ``@user@``): prepositions dropped, then qualifiers.

        "on the table in the kitchen" tries "the table in the kitchen", then "the table"; the
        first phrase the world resolves wins, and an ambiguity or an unknown place is raised.
        """
        phrase = _PREPOSITION.sub("", value.strip(_TRAIL)).strip()
        variables = _VAR_IN_TEXT.findall(phrase)
        if variables:
            rest = re.sub(r"^(the\s+)?(place\s+of\s+)?", "", phrase, flags=re.IGNORECASE)
            if len(variables) == 1 and rest == variables[0]:
                return variables[0]
            raise InputError(f"cannot read a place from {value!r}")
        if _ARTICLES.sub("", phrase).strip().lower() in _USER_WORDS:
            return f"@{USER}@"
        first: InputError | None = None
        for candidate in _shorter(phrase):
            try:
                return self.world.resolve(candidate).symbol
            except AmbiguousPlaceError:
                raise
            except InputError as exc:
                first = first or exc
        assert first is not None
        raise first


_USER_WORDS = {"me", "you", "user", "the user", "operator", "the operator", "my place"}
_PREPOSITION = re.compile(
    r"^(?:(?:in front of|next to|close to|near to|on top of|inside of|into|onto|towards|toward|"
    r"to|on|in|at|near|by|inside|from|behind|beside|(?:the\s+)?(?:left|right|front|back|side|"
    r"top|middle|center|centre|corner|edge)\s+of)\s+)+",
    re.IGNORECASE,
)
_QUALIFIER = re.compile(
    r"\s+(?:in|on|at|near|next to|by|of|from|inside|behind|beside|that|which|with|through|"
    r"where|under|above|below|close to)\s+",
    re.IGNORECASE,
)
_PERSON_WORDS = re.compile(
    r"\b(person|persons|people|man|woman|men|women|someone|somebody|guest|visitor|operator|"
    r"wearing|sitting|standing|lying|waving|raising|pointing|child|kid|boy|girl)\b",
    re.IGNORECASE,
)


def _shorter(phrase: str) -> list[str]:
    """``phrase`` and its prefixes before each qualifier ("in the kitchen"), longest first."""
    cuts = [m.start() for m in _QUALIFIER.finditer(phrase)]
    return [phrase] + [phrase[:at] for at in reversed(cuts) if phrase[:at].strip()]


def _looks_like_person(text: str) -> bool:
    """A name ("Sophie") or a description of a person ("the person wearing a red shirt")."""
    if _PERSON_WORDS.search(text):
        return True
    words = text.split()
    return len(words) == 1 and words[0][:1].isupper() and words[0][1:].islower()


def _normalise(step: str) -> str:
    """A step without numbering, politeness and final punctuation."""
    text = re.sub(r"^\s*\d+[.)]\s*", "", step).strip().strip(_TRAIL)
    text = _ADVERB.sub(r"\1 ", text)
    prev = None
    while prev != text:
        prev = text
        text = _POLITE.sub("", text).strip().strip(_TRAIL)
    return " ".join(text.split())
