"""Step compiler: a plan step in words becomes a call of a registered skill, or is refused.

This is the job Dialogflow does in the paper, done deterministically: each skill's training
phrases become anchored patterns with a slot per parameter; the step matches the pattern with
the most literal words (phrasings of one skill that fill the same slots split the step at its
first preposition), ties go to the reading whose slots fit their kinds (a person, a place the
world names, a pronoun that refers to a person or an object of the previous steps), and each
slot is resolved by its kind (places through the world's names, then the phrase's head noun;
variables kept verbatim; "it" to the previous step's object, "there" to its place). Nothing a
model or a camera wrote can name a function: the skill comes from the library and a place from
the map, or the step is refused with the reason. Rejected alternative: asking the LLM for a
function name and arguments as JSON, which is exactly how a hallucinated call would reach the
robot.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, replace

from errandbot import lexicon
from errandbot.errors import CompileError, InputError
from errandbot.places import NEAR_M, AmbiguousPlaceError, PlaceMap, UnknownPlaceError, normalize
from errandbot.script import Call
from errandbot.skills import Skill, SkillLibrary
from errandbot.template import USER, VARIABLE, is_variable, variables_in

_PRONOUNS = {"it", "them", "this", "that", "these", "those", "one", "ones", "some", "both"}
_PERSON_PRONOUNS = {"him", "her", "they"}
_PLACE_WORDS = {"from", "on", "in", "at", "near", "under", "inside", "off", "out", "over",
                "there", "here", "behind", "beside", "by", "next", "up", "down"}
_ARTICLES = re.compile(r"^(the|a|an|some|any)\s+", re.IGNORECASE)
_MANNER = (r"quickly|slowly|carefully|gently|straight|directly|immediately|fast|closely|fully|"
           r"completely|halfway")
_OPENING = rf"^(please|kindly|then|and|now|also|just|let\s*'s|let\s+us(?!\s+know)|{_MANNER})\s+"
_POLITE = re.compile(rf"{_OPENING}|\s+(please|now|right away|at once|{_MANNER})$", re.IGNORECASE)
_POLITE_OPENING = re.compile(rf"{_OPENING}|\s+please$", re.IGNORECASE)
"""A step's polite opening (and a closing "please"), for a step that says words."""
_SAID = re.compile(r"^(?:(?:please|then|now|and)\s+)*(?:say|tell|announce|speak)\s", re.IGNORECASE)
_ADVERB = re.compile(rf"^(\w+)\s+({_MANNER})\s+", re.IGNORECASE)
_PARTICLE = re.compile(r"^(off|on)\b", re.IGNORECASE)
_TRAIL = " .,!?;:"
_VAR_IN_TEXT = VARIABLE


@dataclass(frozen=True)
class _Pattern:
    skill: Skill
    phrase: str
    regex: re.Pattern[str]
    literal: int
    lead: str
    after_lead: str | None
    first_slot: str | None


def _compile_phrase(skill: Skill, phrase: str) -> _Pattern:
    parts: list[str] = []
    literal = 0
    lead_words: list[str] = []
    after_lead: str | None = None
    for token in phrase.split():
        slot = re.fullmatch(r"\{(\w+)\}", token)
        if slot:
            if parts and len(lead_words) == len(parts):
                after_lead = slot.group(1)
            parts.append(f"(?P<{slot.group(1)}>.+?)")
        else:
            parts.append(re.escape(token))
            literal += len(token)
            if len(lead_words) == len(parts) - 1:
                lead_words.append(token)
    regex = re.compile(r"\s+".join(parts), re.IGNORECASE)
    first = re.search(r"\{(\w+)\}", phrase)
    return _Pattern(skill, phrase, regex, literal, " ".join(lead_words).lower(), after_lead,
                    first.group(1) if first else None)


class Compiler:
    """Maps step sentences to ``Call``s against a skill library and a world."""

    def __init__(self, skills: SkillLibrary, world: PlaceMap) -> None:
        self.skills = skills
        self.world = world
        self._patterns = [_compile_phrase(s, p) for s in skills for p in s.phrases]
        self._leads = sorted({p.lead for p in self._patterns if p.lead})
        self._labels: dict[str, set[str]] = {}
        self._head_index: dict[str, set[str]] = {}
        for place in world.places():
            if place.kind == "floor":
                continue
            for label in (place.name, *place.aliases):
                key = normalize(label)
                if key:
                    self._labels.setdefault(key, set()).add(place.symbol)
                    self._head_index.setdefault(key.split()[-1], set()).add(place.symbol)

    def compile(self, step: str, previous: Sequence[Call] = (), index: int | None = None) -> Call:
        """Compile one step; ``previous`` calls resolve pronouns. Raises ``CompileError``.

        Only when the step does not compile as written is a final "at PLACE" that names where
        the robot already is dropped ("Purchase @snack@ at the register" after "Go to the
        Subway"): a step that compiles is never read another way.
        """
        text = _normalise(step)
        if not text:
            raise CompileError(step, "empty step", index)
        try:
            return self._compile_text(step, text, previous, index)
        except CompileError:
            here = self._here_dropped(text, previous)
            if here is None:
                raise
            call = self._compile_text(step, here, previous, index)
            if any(p.kind == "place" for p in self.skills.get(call.skill).params):
                raise
            return call

    def _compile_text(self, step: str, text: str, previous: Sequence[Call],
                      index: int | None) -> Call:
        """Compile the normalised ``text`` of ``step``."""
        match = self._match(text, previous)
        if match is None:
            fixed = self._fix_typo(text)
            match = self._match(fixed, previous) if fixed else None
        held: str | None = None
        if match is None:
            # "Hand @drink@ over": the object named is the one held, as "it"
            held, text = self._held_as_it(text, previous)
            match = self._match(text, previous) if held else None
            if match is not None and any(p.kind in {"object", "item"}
                                         for p in match[0].skill.params):
                match = None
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
        said = next((k for k in args if pattern.skill.param(k).kind == "text"), None)
        if said is not None and step.rstrip().endswith("?") and text.endswith(args[said]):
            args[said] += "?"  # "Say Do you want tea?": asked, as a question
        for name in variables_in(step):
            inside = said is not None and f"@{name}@" in args[said]  # filled in when said
            if f"@{name}@" not in args.values() and f"@{name}@" != held and not inside \
                    and f"@{name}@" in text:
                raise CompileError(step, f"variable @{name}@ is not an argument of the step", index)
        return Call(skill=pattern.skill.name, args=args, step=step.strip())

    def _held_as_it(self, text: str, previous: Sequence[Call]) -> tuple[str | None, str]:
        """``text`` with the object the robot holds (the latest pick's or purchase's) replaced
        by "it", and that object; (None, text) when the step does not name it."""
        for call in reversed(previous):
            value = call.args.get("object") or call.args.get("item")
            if value is None:
                continue
            for form in (value, f"the {value}"):
                m = re.search(rf"(?<![\w@]){re.escape(form)}(?![\w@])", text, re.IGNORECASE)
                if m is not None:
                    return value, f"{text[: m.start()]}it{text[m.end():]}"
            return None, text
        return None, text

    def _here_dropped(self, text: str, previous: Sequence[Call]) -> str | None:
        """``text`` without a final "at/in PLACE" that names where the robot already is (the
        latest move's place, or one within ``NEAR_M`` on its floor: "Purchase @snack@ at the
        register" right after "Go to the Subway"), else None."""
        last = next((c.args["place"] for c in reversed(previous)
                     if c.skill == "go_to" and c.args.get("place", "").startswith("/")), None)
        m = re.search(r"\s+(?:at|in|inside|from|by)\s+(?P<place>[^@]+)$", text, re.IGNORECASE)
        if last is None or m is None:
            return None
        try:
            named = self.world.resolve(_WHERE_QUALIFIER.sub("", m.group("place")).strip())
        except InputError:
            return None
        went = self.world.get(last)
        near = named.floor == went.floor and math.hypot(named.x - went.x,
                                                        named.y - went.y) <= NEAR_M
        return text[: m.start()] if named.symbol == went.symbol or near else None

    def compile_all(self, steps: Sequence[str]) -> list[Call]:
        """Compile a plan; the first step that fails raises ``CompileError`` naming it."""
        calls: list[Call] = []
        for i, step in enumerate(steps):
            calls.append(self.compile(step, calls, i))
        return calls

    def _match(
        self, text: str, previous: Sequence[Call] = ()
    ) -> tuple[_Pattern, dict[str, str]] | None:
        """The best pattern for ``text``: most literal words, then slots that fit their kinds."""
        referent = _referent(previous)
        found: list[tuple[_Pattern, dict[str, str]]] = []
        split: dict[int, int] = {}
        for pattern in self._patterns:
            m = pattern.regex.fullmatch(text)
            if m is None:
                continue
            slots = {k: v.strip(_TRAIL) for k, v in m.groupdict().items() if v is not None}
            if any(not v for v in slots.values()):
                continue
            if (pattern.after_lead and pattern.skill.param(pattern.after_lead).kind != "place"
                    and _PARTICLE.match(slots[pattern.after_lead])):
                continue    # "shut off the boiler" is switching, not "shut {target}"
            found.append((pattern, slots))
            split[id(pattern)] = m.end(pattern.first_slot) if pattern.first_slot else 0
        if not found:
            return None
        whole = [(p, slots) for p, slots in found
                 if all(len(_QUOTE_OPEN.findall(v)) == len(_QUOTE_CLOSE.findall(v))
                        for v in slots.values())]
        found = whole or found  # 'Say "bring the cola to Ken"': a quotation is one slot's
        # Phrasings of one skill that fill the same slots compete by where they split the
        # step, leftmost first: "put them on the table next to the couch" puts them on the
        # table (the target is the rest), as "put {object} on {target}" reads it, rather than
        # "put {object} next to {target}" with "them on the table" as the object. The group
        # keeps the most literal words any of its phrasings matched.
        groups: dict[tuple[str, frozenset[str]], list[tuple[_Pattern, dict[str, str]]]] = {}
        for pattern, slots in found:
            groups.setdefault((pattern.skill.name, frozenset(slots)), []).append((pattern, slots))
        found = []
        for members in groups.values():
            literal = max(pattern.literal for pattern, _ in members)
            pattern, slots = min(members, key=lambda m: (split[id(m[0])], -m[0].literal))
            found.append((replace(pattern, literal=literal), slots))
        most = max(pattern.literal for pattern, _ in found)
        best: tuple[int, _Pattern, dict[str, str]] | None = None
        fits: dict[tuple[str, str], int] = {}
        for pattern, slots in found:
            if pattern.literal < most:
                continue
            fit = 0
            for k, v in slots.items():
                kind = pattern.skill.param(k).kind
                if (kind, v) not in fits:
                    fits[kind, v] = self._fits(kind, v, referent, previous)
                fit += fits[kind, v]
            if best is None or fit > best[0]:
                best = (fit, pattern, slots)
        assert best is not None
        _, chosen, chosen_slots = best
        if any(chosen.skill.param(k).kind == "person" and not chosen.skill.param(k).required
               and self._fits("person", v, referent, previous) < 0
               for k, v in chosen_slots.items()):
            # "Say please come to my desk": "my desk" is no person, so the whole is what to say
            plain = [(pattern, slots) for pattern, slots in found
                     if pattern.skill is chosen.skill and len(slots) < len(chosen_slots)]
            if plain:
                return max(plain, key=lambda m: m[0].literal)
        return chosen, chosen_slots

    def _fits(
        self, kind: str, value: str, referent: str | None, previous: Sequence[Call]
    ) -> int:
        """+1 when ``value`` looks like its slot's kind, -1 when it looks like another kind.

        A pronoun fits the kind of what the previous steps were about (``referent``): "take
        them to the door" is guiding after "find the guests" and carrying after "pick the cups".
        """
        bare = _ARTICLES.sub("", value).strip()
        if _pronoun(bare) or bare.lower() in _PERSON_PRONOUNS:
            if kind == "person":
                return 1 if referent == "person" else -1
            if kind in {"object", "item"}:
                return -1 if referent == "person" else 0
        personish = _looks_like_person(bare) and (
            bare == value.strip() or lexicon.names_person(bare))  # "the Cola" is a thing
        if kind == "person" and personish and not lexicon.names_person(bare) and \
                self.world.named_exactly(value.strip()) is not None:
            return -1  # "Say the robot is going to Subway": a place's name, not whom to tell
        if kind == "person":
            return 1 if personish else -1
        if kind in {"object", "item"}:
            return -1 if personish and not bare.startswith("@") else 0
        if kind == "place":
            return self._place_fit(value, previous)
        return 0

    def _place_fit(self, value: str, previous: Sequence[Call] = ()) -> int:
        """+1 when the words name a place of the world (even ambiguously), else -1."""
        try:
            self._resolve_place(value, previous)
        except AmbiguousPlaceError:
            return 1
        except InputError:
            return -1
        return 1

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
                return self._resolve_place(value, previous)
            except InputError as exc:
                raise CompileError(step, str(exc), index) from exc
        if variables and kind == "text" and bare not in variables:
            # "Say could I have @object@, please": the words whole, each variable filled in
            # by the runtime from the call before that found it; none there, no plan
            found = {v for call in previous for v in call.args.values() if is_variable(v)}
            unknown = [v for v in variables if v not in found]
            if unknown:
                raise CompileError(
                    step, f"{unknown[0]} is in the words to say but no step before finds it",
                    index)
            quoted = _QUOTED.fullmatch(value)
            return quoted.group("inner") if quoted is not None else value
        if variables:
            if len(variables) == 1 and bare == variables[0]:
                return variables[0]
            if len(variables) == 1 and is_variable(bare.split()[-1]):
                return bare.split()[-1]
            raise CompileError(step, f"cannot read one argument from {value!r}", index)
        if kind in {"object", "item"} and _pronoun(bare):
            bare = _pronoun(bare) or bare
            for call in reversed(previous):
                for key in ("object", "item"):
                    if key in call.args:
                        return call.args[key]
            raise CompileError(step, f"{bare!r} refers to no earlier object", index)
        if kind in {"object", "item", "person"}:
            return bare
        quoted = _QUOTED.fullmatch(value)
        return quoted.group("inner") if quoted is not None else value


    def _resolve_place(self, value: str, previous: Sequence[Call]) -> str:
        """A place phrase to a symbol (or ``@user@``): prepositions dropped, then qualifiers.

        "on the table in the kitchen" tries "the table in the kitchen", then "the table"; the
        first phrase the world resolves wins, and an ambiguity or an unknown place is raised.
        "there" is the place of the latest earlier call that has one. When nothing matches, the
        head noun is tried alone ("the dinner table" -> "table", "the tv set" -> "tv"), but only
        where the world gives that head to one place and the dropped words do not identify a
        place (a name, a possessive, a number: "Tanaka's desk" is not "my desk").
        """
        said = value.strip(_TRAIL).strip()
        for whole in (said, _MOTION_PREP.sub("", said).strip()):
            # "the side of the table", "in front of room 73A3": a place's own name in eng2
            if whole and not _VAR_IN_TEXT.search(whole):
                exact = self.world.named_exactly(whole)
                if exact is not None:
                    return exact
        phrase = _PREPOSITION.sub("", value.strip(_TRAIL)).strip()
        phrase = _DEMONSTRATIVE.sub("the ", phrase)
        stairs = re.search(r"\s(?P<way>upstairs|downstairs)$", phrase, re.IGNORECASE)
        phrase = _WHERE_QUALIFIER.sub("", phrase).strip() or phrase
        variables = _VAR_IN_TEXT.findall(phrase)
        if variables:
            rest = re.sub(r"^(the\s+)?(place\s+of\s+)?", "", phrase, flags=re.IGNORECASE)
            if len(variables) == 1 and rest == variables[0]:
                return variables[0]
            raise InputError(f"cannot read a place from {value!r}")
        bare = _ARTICLES.sub("", phrase).strip().lower()
        if bare in _USER_WORDS:
            return f"@{USER}@"
        if bare in _THERE:
            for call in reversed(previous):
                if call.args.get("place"):
                    return call.args["place"]
            raise InputError(f"{bare!r} refers to no earlier place")
        floor = None
        on_floor = lexicon.FLOOR.search(phrase)
        if on_floor is not None:
            # "the kitchen on the 3rd floor": the floor picks one kitchen among several
            floor = lexicon.floor_of(on_floor)
            phrase = (phrase[: on_floor.start()] + phrase[on_floor.end():]).strip() or phrase
        candidates = _shorter(phrase)
        first: InputError | None = None
        way = stairs["way"].lower() if stairs is not None else None
        beside = _beside(phrase)
        if beside is not None:
            # "the fridge next to the microwave": the fridge, where it is near the microwave;
            # "the desk next to Kurotobi's desk" is not the desk of the person who asked
            candidates = [phrase, beside[0]]
        for candidate in candidates:
            try:
                symbol = self.world.resolve(candidate, floor=floor).symbol
                if beside is not None and candidate != phrase and \
                        not self._near(symbol, beside[0], beside[1]):
                    raise UnknownPlaceError(value.strip(), [self.world.get(symbol).name])
                return self._on_floor_said(symbol, value, floor, way)
            except AmbiguousPlaceError:
                raise
            except InputError as exc:
                first = first or exc
        assert first is not None
        several = [part for part in _CONJUNCTION.split(phrase) if part.strip()]
        if len(several) > 1 and sum(self._place_fit(part) > 0 for part in several) > 1:
            raise InputError(f"{value.strip()!r} names more than one place; one step goes to one")
        for symbols in self._heads(candidates[-1]):
            if len(symbols) > 1:
                raise AmbiguousPlaceError(phrase, [self.world.get(s) for s in sorted(symbols)])
            return self._on_floor_said(next(iter(symbols)), value, floor, way)
        raise first

    def _near(self, symbol: str, head: str, landmark: str) -> bool:
        """Whether place ``symbol`` is within ``NEAR_M`` of ``landmark`` on its floor and no
        other place named by ``head``'s noun is nearer, or ``landmark`` is no place the map
        knows ("the sofa by the window": the map cannot say). "The desk next to the TV" is not
        the user's desk when the TV desk is nearer."""
        try:
            mark = self.world.resolve(landmark)
        except InputError:
            return True
        place = self.world.get(symbol)
        if place.symbol == mark.symbol or place.floor != mark.floor:
            return False
        away = math.hypot(place.x - mark.x, place.y - mark.y)
        noun = normalize(head).split()[-1:] if normalize(head) else []
        nearer = [p for p in self.world.places() if p.symbol not in {place.symbol, mark.symbol}
                  and p.floor == mark.floor and noun and any(
                      noun[0] in normalize(n).split() for n in (p.name, *p.aliases))
                  and math.hypot(p.x - mark.x, p.y - mark.y) < away]
        return away <= NEAR_M and not nearer

    def _on_floor_said(self, symbol: str, said: str, floor: str | None, way: str | None) -> str:
        """``symbol``, where it is on the floor said with it: "the Subway on 3F" is no place
        when the Subway is on 2F (it was the 2F one, silently), "the kitchen upstairs" none
        when the kitchen is on the lowest floor, "downstairs" none on the highest."""
        place = self.world.get(symbol)
        floors = sorted({p.floor for p in self.world.places()}, key=_floor_rank)
        wrong = floor is not None and place.floor.lower() != floor.lower() or \
            way == "upstairs" and place.floor == floors[0] or \
            way == "downstairs" and place.floor == floors[-1]
        if wrong:
            raise UnknownPlaceError(said.strip(), [f"{place.name} on {place.floor}"])
        return symbol

    def _heads(self, phrase: str) -> list[set[str]]:
        """The places named by shorter readings of a noun phrase that keep its head noun.

        A reading counts only when it is a name in the world and every place whose names end in
        that head noun is among the places it names, so dropping words cannot pick one place
        over another of its kind ("the side table" -> "table" only where "table" is all tables).
        """
        words = _ARTICLES.sub("", phrase.strip()).split()
        if any(f" {c}" in f" {' '.join(words).lower()}" for c in lexicon.COMPOUND_PLACES):
            return []  # "the post office" is not the office
        readings = [words[i:] for i in range(1, len(words))]
        if len(words) > 1 and words[-1].lower() in _FILLER_HEADS:
            readings.insert(0, words[:-1])
        found: list[set[str]] = []
        for reading in readings:
            dropped = [w for w in words if w not in reading]
            if any(_identifying(w) for w in dropped):
                continue
            key = normalize(" ".join(reading))
            symbols = self._labels.get(key)
            if symbols and self._head_index.get(key.split()[-1]) == symbols:
                found.append(symbols)
        return found


_USER_WORDS = {"me", "you", "user", "the user", "operator", "the operator", "my place", "here"}
_THERE = {"there", "over there", "that place"}
_DEMONSTRATIVE = re.compile(r"^(?:this|that)\s+", re.IGNORECASE)
_CONJUNCTION = re.compile(r"\s+(?:and then|and|then)\s+", re.IGNORECASE)
_FILLER_HEADS = {"set", "area", "zone", "spot", "region", "unit"}
_PREPOSITION = re.compile(
    r"^(?:(?:in front of|next to|close to|near to|on top of|inside of|into|onto|towards|toward|"
    r"to|on|in|at|near|by|inside|from|behind|beside|(?:the\s+)?(?:(?:far|other|near)\s+)?"
    r"(?:left|right|front|back|side|top|middle|center|centre|corner|edge|end)\s+of)\s+)+",
    re.IGNORECASE,
)
_MOTION_PREP = re.compile(r"^(?:(?:into|onto|towards|toward|to|in|at|inside)\s+)+",
                          re.IGNORECASE)
_QUALIFIER = re.compile(
    r"\s+(?:in|on|at|near|next to|by|of|from|inside|behind|beside|that|which|with|through|"
    r"where|under|above|below|close to|to|via|by way of)\s+",
    re.IGNORECASE,
)
_PERSON_WORDS = lexicon.PERSON_WORDS


def _floor_rank(floor: str) -> tuple[int, str]:
    """A floor's place from the bottom ("B1" below "1F" below "2F"), for "upstairs"."""
    number = re.match(r"^(?P<b>b)?(?P<n>\d+)", floor.lower())
    if number is None:
        return (0, floor)
    return (-int(number["n"]) if number["b"] else int(number["n"]), floor)


_WHERE_QUALIFIER = re.compile(
    r"\s+(?:" + "|".join(sorted(lexicon.PLACE_QUALIFIERS, key=len, reverse=True)) + r")$",
    re.IGNORECASE,
)
"""Words after a place that say where it is ("the Subway downstairs"), dropped before resolving."""


def _shorter(phrase: str) -> list[str]:
    """``phrase`` and its prefixes before each qualifier ("in the kitchen"), longest first."""
    cuts = [m.start() for m in _QUALIFIER.finditer(phrase)]
    return [phrase] + [phrase[:at] for at in reversed(cuts) if phrase[:at].strip()]


def _beside(phrase: str) -> tuple[str, str] | None:
    """The place and the landmark of "the fridge next to the microwave", else None."""
    for m in _QUALIFIER.finditer(phrase):
        if _BESIDE.fullmatch(m.group(0).strip()) and phrase[:m.start()].strip():
            return phrase[:m.start()].strip(), phrase[m.end():].strip()
    return None


_BESIDE = re.compile(r"next to|near|beside|behind|close to|above|below|by|opposite",
                     re.IGNORECASE)


def _pronoun(text: str) -> str | None:
    """The pronoun that ``text`` stands for: "it", or "one" in "one from the fridge"."""
    words = text.lower().split()
    if not words or words[0] not in _PRONOUNS:
        return None
    if len(words) == 1 or words[1] in _PLACE_WORDS or words[1:] == ["one"]:
        return words[0]
    return None


def _referent(previous: Sequence[Call]) -> str | None:
    """Whether the latest earlier call that acted on something acted on a person or an object."""
    for call in reversed(previous):
        if "object" in call.args or "item" in call.args:
            return "object"
        if "person" in call.args:
            return "person"
    return None


def _identifying(word: str) -> bool:
    """A modifier that picks out one place among its kind: a name, a possessive, a number,
    or a word that sets it apart from another ("the other fridge" is not the fridge)."""
    return (word[:1].isupper() or any(c.isdigit() for c in word)
            or word.endswith(("'s", "s'", "\u2019s")) or word.lower() in _SETS_APART)


_SETS_APART = frozenset({"other", "another", "second", "third", "opposite"})


def _looks_like_person(text: str) -> bool:
    """A name ("Sophie") or a description of a person ("the person wearing a red shirt"); not
    a capitalised word that is never a name ("Monday", "Tomorrow")."""
    if lexicon.names_person(text):
        return True
    words = text.split()
    return len(words) == 1 and words[0][:1].isupper() and words[0][1:].islower() and \
        words[0] not in lexicon.NOT_NAMES


_QUOTE_OPEN = re.compile(r'(?:^|(?<=\s))"(?=\S)|\u201c')
_QUOTE_CLOSE = re.compile(r'(?<=\S)"(?=\s|$|[,.!?;:])|\u201d')
"""Where a quotation opens and closes (straight quotes by the space beside them)."""
_QUOTED = re.compile(r'["\u201c](?P<inner>[^"\u201c\u201d]+)["\u201d]')
"""A text that is one quotation: what is said is inside it."""


def _normalise(step: str) -> str:
    """A step without numbering, politeness and final punctuation."""
    text = re.sub(r"^\s*\d+[.)]\s*", "", step).strip().strip(_TRAIL)
    text = _ADVERB.sub(r"\1 ", text)
    said = _SAID.match(text) is not None  # "Say the meeting is now": the words said, whole
    prev = None
    while prev != text:
        prev = text
        text = (_POLITE_OPENING if said else _POLITE).sub("", text).strip().strip(_TRAIL)
    return " ".join(text.split())
