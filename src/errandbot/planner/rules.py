"""A deterministic parser for errands whose plan the wording decides, before any model runs.

Most errands are imperative clauses a grammar reads exactly: a verb ("bring", "take", "find",
"guide", "tell me how many"), a thing or a person, and places after prepositions that the world
knows ("from the shelf", "to Tanaka in the lobby"). ``parse_plan`` cuts the errand into clauses,
reads each clause's verb from a fixed lexicon, finds the known places in it (only places the
world names, so "the moon" is never invented as a place; a motion verb's own object is kept as
said and the checker refuses it if the world does not know it), and writes the steps with the
skills the request offers, tracking where the robot is, what it holds and whom it has found.
When any clause is not understood it returns None and the model plans the whole errand, so a
plan is never half rules and half guesses. ``RulesFirst`` wraps a model backend that way.

Decision: rules decide only what the words settle (who, what, where, in which order), and the
step sentences use the request's own action verbs, so the compiler and the checker judge them
exactly like a model's plan. Rejected alternatives: a statistical parser or a larger model,
which would need data or memory the default configuration does not have, and letting rules fill
in part of a plan for the model to finish, which makes failures hard to explain to a person.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from errandbot.planner.base import ActionSpec, PlanBackend, PlanRequest
from errandbot.template import USER

USER_PLACE = f"the @{USER}@"

# Verb phrases at the start of a clause, and the concept each one names. Longest match wins.
_LEXICON: dict[str, tuple[str, ...]] = {
    "go": ("go to", "go back to", "go into", "go in", "go near", "go inside", "go", "move to",
           "move into", "move near", "move", "navigate to", "navigate", "head to",
           "head over to", "head", "walk to", "walk into", "walk", "come to", "come back to",
           "come into", "drive to", "proceed to", "get to", "return to", "enter", "reach",
           "approach", "visit", "run to", "get into", "get inside", "get near"),
    "bring": ("bring", "bring me", "bring us", "fetch", "fetch me", "carry", "get me",
              "hand me", "pass me", "give me", "bring back", "go fetch", "go and fetch",
              "go and bring", "go bring", "go get me"),
    "take": ("take", "grab", "get", "pick up", "pick", "grasp", "collect", "retrieve",
             "take out", "take away", "remove", "lift", "catch", "go get", "go grab",
             "go pick up", "go and get", "go and grab", "go and take"),
    "deliver": ("deliver", "give", "hand", "pass", "hand over", "offer"),
    "put": ("put", "place", "set", "leave", "drop", "lay", "hang", "put down", "store",
            "throw", "release", "let go of", "drop off"),
    "find": ("find", "locate", "look for", "search for", "search", "seek", "spot",
             "look around for", "try to find", "go find", "go and find", "look"),
    "meet": ("meet", "meet with"),
    "follow": ("follow", "go along with", "come along with", "go after", "come with",
               "go with"),
    "guide": ("guide", "lead", "escort", "accompany", "show the way to", "conduct"),
    "greet": ("greet", "salute", "say hello to", "say hi to", "introduce yourself to",
              "welcome", "wave to"),
    "answer": ("answer", "respond to", "reply to"),
    "tell": ("tell", "say", "announce", "speak", "report"),
    "count": ("count",),
    "observe": ("inspect", "check", "look at", "observe", "describe", "examine", "identify",
                "watch", "explore"),
    "open": ("open",),
    "close": ("close", "shut"),
    "buy": ("buy", "purchase", "order"),
}
_VERBS = sorted(
    ((phrase, concept) for concept, phrases in _LEXICON.items() for phrase in phrases),
    key=lambda p: -len(p[0]),
)
_POLITE = re.compile(
    r"^(?:please|kindly|robot|hey robot|hey|ok|okay|now|then|and|also|first|finally|next|"
    r"(?:can|could|would|will|may|might) you(?: please)?(?: go ahead and)?|"
    r"(?:i|we) (?:really )?(?:want|need|would like|'d like) you to|"
    r"you (?:should|must|have to|need to)|(?:please )?(?:carefully|quickly|just|now)|"
    r"i ask you to|go ahead and|let 's|let's|try to|be so kind to)(?:\s+|$)",
    re.IGNORECASE,
)
_TRAILING = re.compile(r"(?:^|\s+)(?:please|for me|now|thanks|thank you|right now|robot)$",
                       re.IGNORECASE)
_SPLIT = re.compile(
    r"\s*(?:,\s*and then|,\s*then|,\s*and|\band then\b|\bafter that\b|\bafterwards\b|"
    r"\bthen\b|\band\b|,|;|\b(?:can|could|would|will|may) you(?: please)?\b)\s*",
    re.IGNORECASE,
)
_PREPS = ("in front of", "next to", "close to", "on top of", "out of", "inside of", "from",
          "into", "onto", "inside", "on", "in", "at", "to", "near", "by", "beside", "behind",
          "under", "towards", "toward", "off", "of", "for", "with")
_LOCATIVE = frozenset(p for p in _PREPS if p not in {"of", "for", "with"})
_DETERMINERS = ("the", "a", "an", "some", "my", "your", "our", "his", "her", "their", "this",
                "that", "any")
_OBJECT_PRONOUNS = {"it", "this", "that", "one", "them", "these", "those", "some", "it all",
                    "them all", "this one", "that one"}
_PERSON_PRONOUNS = {"them", "him", "her", "they", "the person", "this person", "that person"}
_ME = {"me", "us", "myself"}
_PERSON_WORDS = re.compile(
    r"\b(?:person|persons|people|man|woman|men|women|guy|lady|someone|somebody|guest|visitor|"
    r"child|kid|boy|girl|wearing|waving|sitting|standing|lying|raising|pointing)\b",
    re.IGNORECASE,
)
_HOW_MANY = re.compile(
    r"^(?:tell me |say |report )?how many (?P<what>.+?)(?: there are| are there| there is)?"
    r"(?: (?:on|in|at) (?P<where>.+?))?(?: (?:are|is) (?P<doing>.+))?$",
    re.IGNORECASE,
)
_WHAT_IS = re.compile(
    r"^(?:tell me |say )?(?:what|which) (?:is|are|'s) (?P<what>.+?)"
    r"(?: (?:on|in|at|inside) (?P<where>.+))?$",
    re.IGNORECASE,
)
_INFO_OF = re.compile(
    r"^(?:tell|say)(?P<me> me)? (?P<info>the (?:name|pose|gesture|age|shirt color|"
    r"clothes|height)) of (?P<who>.+?)(?: to (?P<to>.+))?$",
    re.IGNORECASE,
)
_WORD = re.compile(r"@[A-Za-z0-9_-]+@|[A-Za-z0-9][A-Za-z0-9'-]*")


@dataclass
class _Span:
    """A known place found in a clause: where it starts and ends, its text, and the
    preposition right before it (empty when none)."""

    start: int
    end: int
    text: str
    prep: str
    at: int = -1


@dataclass
class _State:
    """What the plan so far has done: where the robot is, what it holds and has found, whom
    it has found (and where), and the steps."""

    actions: dict[str, ActionSpec]
    steps: list[str] = field(default_factory=list)
    next: str = ""
    here: str | None = None
    holding: str | None = None
    found: str | None = None
    person: str | None = None
    person_here: bool = False
    pending: bool = False
    context: tuple[str, str | None] | None = None


class _Unparsed(Exception):
    """A clause the parser does not read; the model plans the errand instead."""


def _norm(text: str) -> str:
    """Lower-case words without determiners, for comparing names."""
    words = [w for w in _WORD.findall(text.lower()) if w not in _DETERMINERS]
    return " ".join(words)


def _strip_det(text: str) -> str:
    """``text`` without a leading determiner ("the cup" -> "cup")."""
    words = text.split()
    while words and words[0].lower() in _DETERMINERS:
        words = words[1:]
    return " ".join(words)


def _concepts(actions: list[ActionSpec]) -> dict[str, ActionSpec]:
    """The request's actions by what they do ("go", "pick", "find_person", ...)."""
    out: dict[str, ActionSpec] = {}
    for a in actions:
        verb = a.verb.lower().strip()
        first = verb.split()[0] if verb else ""
        if verb.startswith(("find the person", "find person", "meet", "look for the person")):
            key = "find_person"
        elif verb.startswith(("go", "move", "navigate")) and a.argument == "place":
            key = "go"
        elif first in {"pick", "grab", "take"} and a.argument != "place":
            key = "pick"
        elif first in {"pass", "hand", "give"}:
            key = "pass"
        elif first in {"place", "put"}:
            key = "place"
        elif first in {"find", "locate"}:
            key = "find"
        elif first in {"say", "tell", "speak"}:
            key = "say"
        elif first in {"observe", "describe", "inspect"}:
            key = "observe"
        elif first in {"guide", "lead", "escort"}:
            key = "guide"
        elif first in {"follow", "greet", "answer", "count", "open", "close", "buy"}:
            key = first
        else:
            continue
        out.setdefault(key, a)
    return out


class _Clause:
    """One clause: its verb concept, the words after the verb, and the known places in them."""

    def __init__(self, concept: str, verb: str, rest: str, places: list[str]) -> None:
        self.concept = concept
        self.verb = verb
        self.rest = rest
        self.spans = _find_places(rest, places)

    def head(self) -> str:
        """The words before the first preposition that introduces a known place, "me" or a
        person: the direct object of the verb."""
        cut = len(self.rest)
        for span in self.spans:
            if span.prep in _LOCATIVE:
                cut = min(cut, span.at)
        for m in re.finditer(r"\b(?:to|for) (?:me|us)\b|\bhere\b", self.rest, re.IGNORECASE):
            cut = min(cut, m.start())
        head = self.rest[:cut].strip(" ,")
        return re.sub(r"\s+(?:that|which|who) (?:is|are)$|\s+(?:that|which)$", "", head,
                      flags=re.IGNORECASE)

    def place(self, *preps: str, direct: bool = False) -> _Span | None:
        """The first known place introduced by one of ``preps`` (or by none, if ``direct``)."""
        for span in self.spans:
            if span.prep in preps or (direct and not span.prep):
                return span
        return None


def _find_places(text: str, places: list[str]) -> list[_Span]:
    """Known place names in ``text`` (longest first, whole words, after an optional
    determiner), each with the preposition right before it, in order of position."""
    taken: list[tuple[int, int]] = []
    spans: list[_Span] = []
    names = sorted({p.strip() for p in places if p.strip()}, key=len, reverse=True)
    for name in names:
        bare = _strip_det(name)
        if not bare:
            continue
        det = r"(?:(?:the|a|an|my|your|our|their|his|her)\s+)?"
        pattern = re.compile(rf"(?<![\w@]){det}{re.escape(bare)}(?![\w@])", re.IGNORECASE)
        for m in pattern.finditer(text):
            if any(m.start() < b and m.end() > a for a, b in taken):
                continue
            before = text[: m.start()].rstrip().lower()
            prep = next((p for p in _PREPS if before == p or before.endswith(" " + p)), "")
            at = len(before) - len(prep)
            if prep == "of":
                # "in the center of the table", "to the left of the sink": the place is the
                # table, introduced by the preposition before the part ("in").
                part = re.search(r"(?:^|\s)(in front of|next to|in|on|at|to|near|from|by)\s+"
                                 r"(?:the\s+|a\s+)?(?:[\w'-]+\s+){0,3}of$", before)
                if part is not None:
                    prep, at = part.group(1), part.start(1)
            taken.append((m.start(), m.end()))
            spans.append(_Span(m.start(), m.end(), m.group(0), prep, at))
    return sorted(spans, key=lambda s: s.start)


_CONTEXT = re.compile(
    r"^(?:there (?:are|is|'s|should be)|(?:i|we) (?:would like|want|need|'d like))\s+"
    r"(?P<thing>(?!to\b).+?)(?:\s+(?P<rest>(?:on|in|at|inside|near|under|next to|in front of)"
    r"\s+.+))?$",
    re.IGNORECASE,
)
_WISH = re.compile(r"^(?:i|we) (?:want|would like|need|'d like|am|'m|are) to\b", re.IGNORECASE)


def _split(instruction: str) -> list[str]:
    """The clauses of an errand; a piece without a known verb is joined back to the one
    before ("salt and pepper")."""
    body = instruction.strip().rstrip(".!?")
    body = re.sub(r"\s+", " ", body)
    pieces = [p for p in _SPLIT.split(body) if p and p.strip()]
    out: list[str] = []
    for piece in pieces:
        clean = _polite(piece)
        if not clean:
            continue
        words = clean.split()
        if _verb(clean) is None and len(words) > 1 and _verb(" ".join(words[1:])) is not None \
                and words[0].lower() not in _DETERMINERS + ("i", "you", "we", "it"):
            clean = " ".join(words[1:])  # a name the person calls the robot by: "robot, go ..."
        for part in _at_verbs(clean):
            if out and _verb(part) is None and _CONTEXT.match(part) is None and \
                    _WISH.match(part) is None:
                last = _verb(out[-1])
                if last is not None and last[0] == "go" and re.match(
                        r"^(?:to|in|into|inside|near|at)\b", part, re.IGNORECASE):
                    out.append(f"{last[1]} {part}")
                else:
                    out[-1] = f"{out[-1]} and {part}"
            else:
                out.append(part)
    return out


_BREAK_VERBS = ("go", "take", "find", "bring", "put", "grab", "pick", "search", "give",
                "open", "close", "follow", "place", "fetch", "carry", "come", "move")
_NO_BREAK_AFTER = {"to", "and", "you", "i", "we", "please", "would", "can", "could", "will",
                   "the", "a", "an", "me", "let", "'s", "not", "don't", "or", "then",
                   "should", "must", "might", "may", "also", "just", "go", "come", "really",
                   "want", "need", "like"}


def _at_verbs(clause: str) -> list[str]:
    """Cut a clause where a new command starts without a conjunction ("go to the lab pick up
    the cups"): before a strong verb that follows a noun."""
    words = clause.split()
    parts: list[list[str]] = [[]]
    for i, word in enumerate(words):
        if i > 1 and word.lower() in _BREAK_VERBS and words[i - 1].lower() not in \
                _NO_BREAK_AFTER and _verb(" ".join(parts[-1])) is not None or (
                    i > 1 and word.lower() in _BREAK_VERBS and _CONTEXT.match(
                        " ".join(parts[-1])) is not None):
            parts.append([])
        parts[-1].append(word)
    return [" ".join(p) for p in parts if p]


def _polite(text: str) -> str:
    """``text`` without polite openings and endings ("could you please ... for me")."""
    prev = None
    text = text.strip()
    while prev != text:
        prev = text
        text = _POLITE.sub("", text).strip()
        text = _TRAILING.sub("", text).strip()
    return text


def _verb(clause: str) -> tuple[str, str, str] | None:
    """(concept, verb phrase, rest) for a clause that opens with a known verb."""
    low = clause.lower()
    if _HOW_MANY.match(low):
        return "count", "", clause
    for phrase, concept in _VERBS:
        if low == phrase or low.startswith(phrase + " "):
            return concept, clause[: len(phrase)], clause[len(phrase) :].strip()
    return None


def _is_person(text: str, places: list[str]) -> bool:
    """A name ("Tanaka"), a pronoun for a person, or a description with person words."""
    low = text.lower().strip()
    if not low or low in _OBJECT_PRONOUNS - {"them"}:
        return False
    if low in _PERSON_PRONOUNS or _PERSON_WORDS.search(low):
        return True
    words = text.split()
    return len(words) == 1 and words[0][:1].isupper() and _norm(text) not in {
        _norm(p) for p in places
    }


class _Writer:
    """Writes the steps of clauses into a ``_State`` with the request's verbs."""

    def __init__(self, request: PlanRequest) -> None:
        self.request = request
        self.places = list(request.places)
        self.state = _State(_concepts(request.actions))

    def verb(self, concept: str) -> ActionSpec:
        """The action for ``concept``; without one the errand cannot be written by rules."""
        action = self.state.actions.get(concept)
        if action is None:
            raise _Unparsed(f"no action for {concept}")
        return action

    def emit(self, step: str) -> None:
        """Add a step, skipping an exact repeat of the previous one."""
        if not self.state.steps or self.state.steps[-1] != step:
            self.state.steps.append(step)

    def go(self, place: str | None, again: bool = False) -> None:
        """Move to ``place`` unless the robot is already there (``again``: a place the errand
        names anew for a new part of the job, such as a room where someone is to be found)."""
        if place is None:
            return
        if self.state.here is not None and _norm(self.state.here) == _norm(place) and not (
            again and self.state.steps and not self.state.steps[-1].startswith(
                self.verb("go").verb)
        ):
            return
        self.emit(f"{self.verb('go').verb} {place}")
        self.state.here = place
        self.state.found = None
        self.state.person_here = False

    def flush(self) -> None:
        """Deliver to the person who asked what a "bring" left in hand with nobody named."""
        if self.state.pending and self.state.holding is not None:
            self.state.pending = False
            self.hand(None, None)
        self.state.pending = False

    def thing(self, text: str) -> str:
        """An object as a step argument: a variable as written, a pronoun as what was found or
        is held, otherwise the words with their determiner."""
        text = text.strip(" ,")
        variables = re.findall(r"@[A-Za-z0-9_-]+@", text)
        if variables:
            return variables[0]
        if text.lower() in _OBJECT_PRONOUNS:
            held = self.state.holding or self.state.found
            if held is None and self.state.context is not None:
                held = self.state.context[0]
            if held is None:
                raise _Unparsed("a pronoun with nothing before it")
            return held
        if not text:
            raise _Unparsed("no object")
        return text

    def named(self, thing: str) -> str:
        """How a step names an object: a variable bare, a literal with "the"."""
        if thing.startswith("@"):
            return thing
        return f"the {_strip_det(thing)}"

    def find_person(self, who: str | None) -> None:
        """Find a person here, unless they were just found."""
        if who is None:
            return
        low = who.lower().strip()
        if low in _ME:
            return
        if low in _PERSON_PRONOUNS:
            if self.state.person is None or self.state.person_here:
                if self.state.person is None and low not in {"the person", "this person",
                                                             "that person"}:
                    raise _Unparsed("a pronoun for nobody")
                if self.state.person is not None:
                    return
            else:
                who = self.state.person
        action = self.state.actions.get("find_person")
        desc = _strip_det(who)
        if action is None:
            self.emit(f"{self.verb('find').verb} {who}")
        elif action.verb.lower() == "find the person" and desc.lower().startswith("person "):
            self.emit(f"{action.verb} {desc[7:]}")
        elif _PERSON_WORDS.search(desc):
            self.emit(f"{action.verb.split()[0]} the {desc}")
        else:
            self.emit(f"{action.verb} {desc}")
        self.state.person = who
        self.state.person_here = True

    def pick(self, thing: str, source: str | None) -> None:
        """Get ``thing`` in hand: go to its place, find a named object first, then pick it."""
        if self.state.holding == thing:
            return
        if source is None and self.state.context is not None and self.state.context[0] == thing:
            source = self.state.context[1]
        self.go(source)
        if not thing.startswith("@") and self.state.found != thing and "find" in \
                self.state.actions:
            self.emit(f"{self.verb('find').verb} {self.named(thing)}")
            self.state.found = thing
        self.emit(f"{self.verb('pick').verb} {self.named(thing)}")
        self.state.holding = thing

    def hand(self, recipient: str | None, room: str | None) -> None:
        """Take what is held to ``recipient``: the person who asked, someone (in ``room``) or,
        when ``recipient`` is a known place, put it down there."""
        if recipient is None or recipient.lower() in _ME:
            self.go(USER_PLACE)
            self.emit(self.verb("pass").verb)
        elif _is_person(recipient, self.places) and _norm(recipient) not in {
            _norm(p) for p in self.places
        }:
            self.go(room, again=True)
            self.find_person(recipient)
            self.emit(self.verb("pass").verb)
        else:
            self.go(recipient)
            self.emit(self.put_down())
        self.state.holding = None

    def put_down(self) -> str:
        """The step that puts the held object down here."""
        action = self.verb("place")
        return f"{action.verb} it"

    def report(self, text: str) -> None:
        """Come back to the person who asked and tell them ``text``."""
        self.go(USER_PLACE)
        self.emit(f"{self.verb('say').verb} {text}")


def _person_and_place(text: str, clause: _Clause) -> tuple[str, str | None]:
    """Split "Tanaka in the lobby" into the person and the place where they are."""
    for span in clause.spans:
        if span.prep in {"in", "at", "on", "near", "by", "next to", "beside", "from", "inside"}:
            at = text.lower().find(span.text.lower())
            if at > 0:
                who = text[:at].rstrip()
                who = re.sub(rf"\s+{re.escape(span.prep)}$", "", who, flags=re.IGNORECASE)
                return who.strip(" ,"), span.text
    return text.strip(" ,"), None


def _after(text: str, word: str) -> str | None:
    """The words after the first whole ``word`` in ``text``, or None."""
    m = re.search(rf"\b{re.escape(word)}\s+(.*)$", text, re.IGNORECASE)
    return m.group(1).strip() if m else None


def _clause_steps(w: _Writer, text: str) -> None:
    """Write the steps of one clause, or raise ``_Unparsed``."""
    context = _CONTEXT.match(text)
    if context is not None:
        where = _Clause("", "", context.group("rest") or "", w.places).place(*_LOCATIVE)
        w.state.context = (context.group("thing"), where.text if where else None)
        return
    if _WISH.match(text):
        return
    found = _verb(text)
    if found is None:
        raise _Unparsed(f"no verb in {text!r}")
    concept, verb, rest = found
    if concept == "go" and verb.lower() == "move" and rest and not re.match(
            r"^(?:to|into|in|inside|near|towards|toward|next|close|forward|back|ahead|left|"
            r"right|away|closer|over|around)\b", rest, re.IGNORECASE):
        concept = "take"  # "move the bin from the kitchen to the studio"
    c = _Clause(concept, verb, rest, w.places)
    low_rest = rest.lower()
    if not (concept in {"deliver", "put", "bring", "take"} and
            re.match(r"^(?:it|them|this|that)\b", low_rest)):
        w.flush()
    if concept == "go":
        span = c.place(*_LOCATIVE, direct=True)
        if span is not None:
            w.go(span.text)
            return
        target = re.sub(r"^(?:to|into|inside|near|towards|toward)\s+", "", rest, flags=re.I)
        if not target or target.lower() in {"here", "there", "back", "forward", "left", "right",
                                            "ahead", "straight"} or " your " in f" {target} ":
            raise _Unparsed("a motion without a place")
        w.go(target if target.lower().startswith(_DETERMINERS) else f"the {target}")
        return
    if concept in {"bring", "take", "deliver"}:
        _fetch(w, c, concept, verb.lower(), rest)
        return
    if concept == "put":
        head = c.head()
        if head.lower().startswith(("down", "it down")):
            head = "it"
        thing = w.thing(head or "it")
        src = c.place("from", "out of", "off")
        if w.state.holding != thing:
            w.pick(thing, src.text if src else None)
        dest = c.place("on", "in", "into", "onto", "on top of", "inside", "at", "near", "next to",
                       "under", "beside", "behind", "to", "in front of")
        w.go(dest.text if dest else None)
        w.emit(w.put_down())
        w.state.holding = None
        return
    if concept in {"find", "meet"}:
        head = c.head()
        sought = re.search(r"\bfor\s+(.+)$", rest, re.IGNORECASE)
        if concept == "find" and sought is not None:
            head = re.split(r"\s+(?:in|on|at|inside|near|under)\s+", sought.group(1))[0]
            if not c.place("in", "at", "on", "inside", "near", "under"):
                direct = c.place(direct=True)
                if direct is not None:
                    w.go(direct.text)
        where = c.place("in", "at", "on", "near", "inside", "next to", "by", "beside", "under",
                        "behind", "in front of", "on top of")
        if concept == "meet" or _is_person(head, w.places):
            w.go(where.text if where else None)
            w.find_person(head)
            return
        if not head:
            raise _Unparsed("nothing to find")
        w.go(where.text if where else None)
        thing = w.thing(head)
        w.emit(f"{w.verb('find').verb} {w.named(thing) if not thing.startswith('@') else thing}"
               if thing != head else f"{w.verb('find').verb} {head}")
        w.state.found = thing
        return
    if concept in {"follow", "guide"}:
        head = c.head()
        src = c.place("from", "at", "in", "near", "by", "next to", "beside")
        dest = c.place("to", "into", "towards", "toward", "until", "up to")
        who = head or ("them" if w.state.person else None)
        if who is not None and who.lower() in _ME:
            who = None
        if concept == "guide" and dest is None:
            raise _Unparsed("a guide without a destination")
        w.go(src.text if src else None)
        if who is not None and not (who.lower() in _PERSON_PRONOUNS and w.state.person is None):
            w.find_person(who)
        action = w.verb(concept)
        tail = f" to {dest.text}" if dest else ""
        if who is None:
            w.emit(f"{action.verb} me{tail}")
        else:
            w.emit(f"{action.verb} them{tail}")
        return
    if concept == "greet":
        who, room = _person_and_place(rest, c)
        w.go(room)
        w.find_person(who or "them")
        w.emit(f"{w.verb('greet').verb} them")
        return
    if concept == "answer":
        m = re.match(r"^(?P<q>(?:the|a|an|their|his|her|my)?\s*(?:question|quiz|riddle)s?)"
                     r"(?: (?:of|from) (?P<who>.+))?$", rest, re.IGNORECASE)
        if m is None:
            raise _Unparsed("an answer without a question")
        if m.group("who"):
            who, room = _person_and_place(m.group("who"), c)
            w.go(room)
            w.find_person(who)
        w.emit(f"{w.verb('answer').verb} {m.group('q').strip()}")
        return
    if concept == "count" or (concept == "tell" and _HOW_MANY.match(low_rest)):
        _count(w, c, text)
        return
    if concept == "tell":
        _tell(w, c, verb, rest)
        return
    if concept == "observe":
        head = c.head() or (c.spans[0].text if c.spans else "")
        where = c.place("in", "at", "on", "inside", "near", direct=True)
        if not head:
            raise _Unparsed("nothing to observe")
        w.go(where.text if where else None)
        w.emit(f"{w.verb('observe').verb} {head}")
        return
    if concept in {"open", "close"}:
        head = c.head() or "it"
        where = c.place("", "of", "in", "at", "on", direct=True)
        action = w.verb(concept)
        if head.lower() in _OBJECT_PRONOUNS:
            w.emit(f"{action.verb} it")
            return
        w.go(where.text if where else None)
        w.emit(f"{action.verb} {head}")
        return
    if concept == "buy":
        head = c.head()
        where = c.place("at", "in", "from")
        if not head:
            raise _Unparsed("nothing to buy")
        w.go(where.text if where else None)
        thing = w.thing(head)
        w.emit(f"{w.verb('buy').verb} {thing}")
        w.state.holding = thing
        return
    raise _Unparsed(f"no rule for {concept}")


def _fetch(w: _Writer, c: _Clause, concept: str, verb: str, rest: str) -> None:
    """bring / take / deliver: get the thing (unless held), then hand it over or put it down."""
    to_me = verb.endswith((" me", " us")) or bool(
        re.search(r"\b(?:to|for) (?:me|us)\b|\bhere\b", rest, re.I))
    head = c.head()
    head = re.split(r"\s+to\s+", head, maxsplit=1, flags=re.IGNORECASE)[0]
    if head.lower().startswith("me "):
        head, to_me = head[3:], True
    dest = c.place("to", "into", "onto", "in", "on", "at", "near", "next to", "inside",
                   "beside", "under", "behind", "in front of")
    src = c.place("from", "out of", "off")
    # "take Sato from the sofa to the lab", "take them to the door": a person is guided.
    if concept in {"take", "bring"} and head and _is_person(head, w.places) and \
            (dest is not None or head.lower() in _PERSON_PRONOUNS) and not to_me and \
            "guide" in w.state.actions:
        if dest is None:
            raise _Unparsed("a person taken nowhere")
        w.go(src.text if src else None)
        w.find_person(head)
        w.emit(f"{w.verb('guide').verb} them to {dest.text}")
        return
    recipient_text = _after(rest, "to")
    several = [h.strip() for h in re.split(r"\s+and\s+", head)] if " and " in head else []
    if several and all(re.fullmatch(r"@[A-Za-z0-9_-]+@", h) for h in several):
        for h in several[:-1]:
            w.pick(h, src.text if src else None)  # "give me @drink@ and @snack@"
        head = several[-1]
    thing = w.thing(head or "it")
    handed_on = re.match(r"^(?:put|place|set|leave|drop|give|deliver|hand|bring|take|carry|"
                         r"hang|lay|store)\s+(?:it|them|this|that|those|these)\b",
                         w.state.next, re.IGNORECASE) is not None
    locatives = [sp for sp in c.spans if sp.prep in _LOCATIVE and sp.prep not in
                 {"from", "out of", "off"}]
    if src is None and dest is not None and dest.prep != "to" and w.state.holding != thing:
        if to_me or handed_on or concept not in {"bring", "take"}:
            src, dest = dest, None  # "bring me the book on the table": where it is
        elif len(locatives) > 1:
            # "take the box on the table to the door", "... on the table on the shelf"
            src, dest = locatives[0], locatives[-1]
        elif concept == "take" and verb in {"take", "move", "carry"}:
            pass  # "take the book on the table" is read as taking it there
        else:
            src, dest = dest, None
    if w.state.holding != thing:
        if concept == "deliver" and thing != head:
            pass
        w.pick(thing, src.text if src else None)
    if (concept == "take" and not to_me and dest is None and recipient_text is None) or (
            handed_on and dest is None and recipient_text is None):
        return
    if to_me:
        w.hand(None, None)
        return
    if recipient_text is not None and (dest is None or dest.prep != "to" or
                                       recipient_text.lower().find(dest.text.lower()) > 0):
        who, room = _person_and_place(recipient_text, c)
        if _is_person(who, w.places):
            w.hand(who, room)
            return
        if dest is None and who.lower() not in _ME:
            # "bring it to the meeting room": a place the world may not know; the checker
            # refuses an unknown one rather than the plan quietly going elsewhere.
            w.hand(who if who.lower().startswith(_DETERMINERS) else f"the {who}", None)
            return
    if dest is not None:
        w.hand(dest.text, None)
        return
    if concept == "deliver":
        w.hand(None, None)
    elif concept == "bring":
        w.state.pending = True


def _count(w: _Writer, c: _Clause, text: str) -> None:
    """"tell me how many drinks there are on the counter": go, count, come back, tell."""
    body = re.sub(r"^count\s+", "", text, flags=re.IGNORECASE)
    m = _HOW_MANY.match(body)
    what = m.group("what") if m else body
    where = c.place("on", "in", "at", "inside")
    if where is not None:
        what = re.sub(rf"\s+(?:on|in|at|inside)\s+{re.escape(where.text)}.*$", "", what,
                      flags=re.IGNORECASE)
        doing = m.group("doing") if m and m.group("doing") else None
        if doing is None and m and m.group("where"):
            tail = m.group("where")
            low = tail.lower()
            at = low.find(where.text.lower())
            rest = tail[at + len(where.text):].strip() if at >= 0 else ""
            rest = re.sub(r"^(?:are|is)\s+", "", rest)
            doing = rest or None
        if doing:
            what = f"{what} {doing}"
    what = re.sub(r"\s+(?:there are|are there)$", "", what.strip())
    w.go(where.text if where else None)
    w.emit(f"{w.verb('count').verb} the {_strip_det(what)}")
    if re.match(r"^(?:tell|say|report)", text, re.IGNORECASE) or text.lower().startswith("how"):
        w.report("how many there are")


def _tell(w: _Writer, c: _Clause, verb: str, rest: str) -> None:
    """tell me what is ..., tell me the pose of ..., say X to someone, say X."""
    text = f"{verb} {rest}"
    what = _WHAT_IS.match(rest) if rest.lower().startswith(("me what", "me which")) else None
    if rest.lower().startswith(("me what", "me which")):
        what = _WHAT_IS.match(rest[3:])
    if what is not None:
        where = c.place("on", "in", "at", "inside")
        thing = what.group("what")
        if where is not None:
            thing = re.sub(rf"\s+(?:on|in|at|inside)\s+{re.escape(where.text)}.*$", "", thing,
                           flags=re.IGNORECASE)
        w.go(where.text if where else None)
        w.emit(f"{w.verb('observe').verb} {thing}")
        w.report("what it is")
        return
    info = _INFO_OF.match(text)
    if info is not None:
        who, room = _person_and_place(info.group("who"), c)
        w.go(room)
        w.find_person(who)
        w.emit(f"{w.verb('observe').verb} their {info.group('info').split(' ', 1)[1]}")
        if info.group("me"):
            w.report("what you found out")
            return
        target = info.group("to")
        if target is None:
            raise _Unparsed("told to nobody")
        sub = _Clause("tell", "", target, w.places)
        who2, where2 = _person_and_place(target, sub)
        w.state.person = None
        w.go(where2)
        w.find_person(who2)
        w.emit(f"{w.verb('say').verb} what you found out")
        return
    # "say the time to the person by the window", "tell Suzuki hello".
    m = re.match(r"^(?P<say>.+?) to (?P<who>.+)$", rest, re.IGNORECASE)
    if m is not None:
        sub = _Clause("tell", "", m.group("who"), w.places)
        who, room = _person_and_place(m.group("who"), sub)
        if _is_person(who, w.places) and who.lower() not in _ME:
            w.go(room)
            w.find_person(who)
            w.emit(f"{w.verb('say').verb} {m.group('say')}")
            return
    words = rest.split()
    if words and words[0].lower() in _ME and len(words) > 1:
        w.report(" ".join(words[1:]))
        return
    if not rest:
        raise _Unparsed("nothing to say")
    w.emit(f"{w.verb('say').verb} {rest}")


def parse_plan(request: PlanRequest) -> list[str] | None:
    """The plan's steps when every clause of the errand is read by the rules, else None.

    Corrections and repairs are left to the backend behind (None): the rules would only write
    the same plan again.
    """
    if request.correction is not None or request.feedback:
        return None
    w = _Writer(request)
    try:
        clauses = _split(request.instruction)
        for i, clause in enumerate(clauses):
            w.state.next = clauses[i + 1] if i + 1 < len(clauses) else ""
            _clause_steps(w, clause)
        w.flush()
    except _Unparsed:
        return None
    steps = w.state.steps
    used = {v for s in steps for v in re.findall(r"@([A-Za-z0-9_-]+)@", s)}
    if not steps or not set(request.variables) <= used:
        return None
    return steps


class RulesFirst:
    """A backend that plans with ``parse_plan`` and asks ``backend`` (a model) only for what
    the rules do not read, and for corrections and repairs."""

    def __init__(self, backend: PlanBackend) -> None:
        self.backend = backend
        self.name = backend.name
        self.last_source = ""

    def start(self) -> None:
        """Nothing: the backend behind is started on the first errand the rules do not read,
        so a parser-planned errand never loads the model."""

    def plan_steps(self, request: PlanRequest) -> list[str]:
        """The rules' plan, or the backend's; ``last_source`` says which ("rules"/"model")."""
        steps = parse_plan(request)
        if steps is not None:
            self.last_source = "rules"
            return steps
        self.last_source = "model"
        self.backend.start()
        return self.backend.plan_steps(request)
