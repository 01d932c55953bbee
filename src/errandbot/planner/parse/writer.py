"""What the parser knows while it writes a plan: the places a clause names, the plan so far
(where the robot is, what it holds, whom it found), and the steps each concept writes."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

from errandbot import lexicon
from errandbot.planner.base import ActionSpec, PlanRequest
from errandbot.planner.parse.clauses import (
    _LOCATIVE,
    _ME,
    _OBJECT_PRONOUNS,
    _PERSON_PRONOUNS,
    _PERSON_WORDS,
    _PREPS,
    _TO_ME,
    _VERBS,
    USER_PLACE,
    norm,
    strip_det,
    verb_of,
)
from errandbot.template import VARIABLE


@dataclass
class Span:
    """A known place found in a clause: where it starts and ends, its text, and the
    preposition right before it (empty when none)."""

    start: int
    end: int
    text: str
    prep: str
    at: int = -1


@dataclass
class State:
    """What the plan so far has done: where the robot is, what it holds and has found, whom
    it has found (and where), and the steps."""

    actions: dict[str, ActionSpec]
    steps: list[str] = field(default_factory=list)
    next: str = ""
    here: str | None = None
    holding: str | None = None
    recipient: str | None = None
    """Who gets what is held, when the next clause says only where ("get him @food@ and take
    it up to his room")."""
    carried: list[str] = field(default_factory=list)
    """Everything picked up or bought and not yet handed over or put down."""
    got_at: str | None = None
    """Where the last thing was picked up or bought."""
    found: str | None = None
    person: str | None = None
    person_here: bool = False
    pending: bool = False
    context: tuple[str, str | None] | None = None
    moved: dict[str, str] = field(default_factory=dict)
    """People the plan took elsewhere (guided), by name, to where they are now."""
    giving: str | None = None
    """Whom the thing being fetched is for, where the clause says ("give her a green tea")."""
    others_said: list[str] = field(default_factory=list)
    """Whom the last message named besides its hearer ("tell Grandma Ken is coming"): a "him"
    after it may mean either."""


def _singular(word: str) -> str:
    """``word`` without a plural ending ("bars" -> "bar", "boxes" -> "box")."""
    if len(word) > 4 and word.endswith(("ches", "shes", "xes", "sses")):
        return word[:-2]
    if len(word) > 3 and word.endswith("s") and not word.endswith("ss"):
        return word[:-1]
    return word


def _heads(item: str) -> set[str]:
    """The head nouns of a stored item's name and description ("Chocolate Cookies|a packet of
    cookies": cookie), which a thing's head must be to be that item: a hot chocolate is no
    cookie."""
    return {_singular(words[-1]) for part in item.split("|")
            for words in [lexicon.words(part)] if words}


def _wanted(thing: str) -> set[str]:
    """The words of ``thing`` that say what it is: no determiner, no measure ("a can of
    cola": cola)."""
    return {w for w in lexicon.words(thing) if w not in lexicon.DETERMINERS and w not in _MEASURES}


def _said_of(item: str) -> set[str]:
    """Every word of a stored item's name and description, singular too."""
    words = lexicon.words(item.replace("|", " "))
    return set(words) | {_singular(w) for w in words}


_DEFINITE = re.compile(r"^(?:the|my|your|our|his|her|their|this|that)\s", re.IGNORECASE)
"""A thing said as one that exists ("the newspaper"): fetched, never bought."""
_SEVERAL = re.compile(r"^(?:two|three|four|five|six|seven|eight|nine|ten|a dozen|\d+)\s",
                      re.IGNORECASE)
"""A thing said as several ("three sandwiches")."""
_OWNED = re.compile(r"^(?:my|our|his|her|their|(?-i:[A-Z])[\w-]*(?:'s|\u2019s))\s", re.IGNORECASE)
"""A thing said as someone's own ("my sandwich", "Mum's order"): not bought, theirs already."""
_NEAR_SPEAKER = re.compile(r"^(?:this|these)\s+(?!(?:one|ones|kind|kinds|sort|sorts|type|types|"
                           r"brand|brands|time|week|morning|evening|afternoon)\b|\S+'s\b)\S",
                           re.IGNORECASE)
"""A thing the person points at as near them ("this mug"): where they are is where it is."""
_INITIALS = re.compile(r"^(?:(?:the|a|an|some|my|our|your)\s+)?(?P<abbr>(?-i:[A-Z]{2,3}))$",
                       re.IGNORECASE)
"""A thing said by its initials ("an OJ")."""
_SOMEONE_AT = re.compile(
    r"^(?P<who>(?:the|a|an)\s+[a-z][\w-]*(?:\s+[a-z][\w-]*)?)\s+(?:(?:who is|who's|waiting|"
    r"standing|sitting)\s+)?(?P<place>(?P<prep>at|in|by|near|next to|in front of|outside|beside)"
    r"\s+(?:the\s+|room\s+)\S.*)$", re.IGNORECASE)
"""A person described by where they are ("the guest in front of room 31A")."""
_COUNTED = re.compile(r"^(?:the|a|an|some|my|two|three|four|five|six|seven|eight|nine|ten|"
                      r"a few|a couple of|\d+)\s+\S", re.IGNORECASE)
"""A noun phrase that opens with a determiner or a number: one item of a list to buy."""
_PART_OF = re.compile(r"^(?:one|some|a few|a couple|two|a bit|a piece) of (?:the|those|these|"
                      r"my|our|your|his|her|their)\s+", re.IGNORECASE)


class Unparsed(Exception):
    """A clause the parser does not read; the model plans the errand instead."""



def concepts(actions: list[ActionSpec]) -> dict[str, ActionSpec]:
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


class Clause:
    """One clause: its verb concept, the words after the verb, and the known places in them."""

    def __init__(self, concept: str, verb: str, rest: str, places: list[str]) -> None:
        self.concept = concept
        self.verb = verb
        self.rest = rest
        self.places = places
        self.spans = find_places(rest, places)
        self.back = bool(re.search(r"\bback$", rest.strip(), re.IGNORECASE))

    def head(self) -> str:
        """The words before the first preposition that introduces a known place, "me" or a
        person: the direct object of the verb."""
        cut = len(self.rest)
        for span in self.spans:
            if span.prep in _LOCATIVE:
                cut = min(cut, span.at)
        for m in re.finditer(_TO_ME, self.rest, re.IGNORECASE):
            cut = min(cut, m.start())
        head = self.rest[:cut].strip(" ,")
        head = re.sub(r"^(?:just|only|also|please|quickly)\s+", "", head, flags=re.IGNORECASE)
        head = re.sub(r"\s+(?:that|which|who) (?:is|are|was|were)$|\s+(?:that|which|who)"
                      r"(?:'s|\u2019s|'re|\u2019re)$|\s+(?:that|which)$", "", head,
                      flags=re.IGNORECASE)  # "the cola that's in the fridge"
        head = re.sub(r",?\s+(?:and|but)$", "", head, flags=re.IGNORECASE)  # "the bananas, and"
        head = re.sub(r"\s+(?:again|too|as well|also|straight away|right away|after|afterwards|"
                      r"after that|behind you)$", "", head,
                      flags=re.IGNORECASE)
        # a separable verb's particle: "set the cup down", "pick the box up", "bring it back"
        head = re.sub(r"\s+(?:upstairs|downstairs)$", "", head, flags=re.IGNORECASE)
        particle = re.search(r"(?:^|\s+)(?:down|up|over|out|away|off|back)$", head, re.I)
        if particle is not None and head[: particle.start()].strip():
            word = head[particle.start():].strip().lower()
            self.back = self.back or word == "back"
            if word in {"up", "down"} and self.concept in {"bring", "take"} and not self.spans:
                # "bring the laundry basket down": down where? (not "pick the box up")
                raise Unparsed(f"'{word}' names no place")
            head = head[: particle.start()].strip()
        return head

    def place(self, *preps: str, direct: bool = False) -> Span | None:
        """The first known place introduced by one of ``preps`` (or by none, if ``direct``)."""
        for span in self.spans:
            if span.prep in preps or (direct and not span.prep):
                return span
        return None


_VERB_WORDS = frozenset(w for phrase, _ in _VERBS for w in phrase.split())


_MEASURES = frozenset({"can", "cans", "bottle", "bottles", "glass", "glasses", "cup", "cups",
                       "carton", "packet", "bag", "box", "tin", "of", "some", "piece", "slice",
                       "mug", "pack"})
"""Words of how much or in what a thing comes ("a can of cola"): they do not say which."""


def _modifies(word: str) -> bool:
    """Whether ``word``, right after a place name, makes the name a modifier of a noun ("the
    laundry basket", "the kitchen towel") rather than the place itself."""
    low = word.lower()
    return not (low in _VERB_WORDS or low in lexicon.FUNCTION_WORDS or low in _LINKS
                or low in lexicon.DETERMINERS or low in lexicon.PARTICLES
                or any(low == p.split()[0] for p in _PREPS))


_PARTS = frozenset({"center", "centre", "middle", "corner", "end", "side", "edge", "entrance"})
"""Words after a place name that say which part of it ("73B2 center"): kept with the name, so
the map resolves the part or the step is refused, never the whole place instead."""
_LINKS = frozenset({"and", "or", "then", "is", "are", "was", "where", "which", "that", "who",
                    "so", "but", "please", "if", "when", "once", "unless", "for", "with"})


def find_places(text: str, places: list[str]) -> list[Span]:
    """Known place names in ``text`` (longest first, whole words, after an optional
    determiner), each with the preposition right before it, in order of position."""
    taken: list[tuple[int, int]] = []
    spans: list[Span] = []
    names = sorted({p.strip() for p in places if p.strip()}, key=len, reverse=True)
    for name in names:
        bare = strip_det(name)
        if not bare:
            continue
        det = r"(?:(?:the|a|an|my|your|our|their|his|her)\s+)?"
        pattern = re.compile(rf"(?<![\w@]){det}{re.escape(bare)}(?![\w@])", re.IGNORECASE)
        for m in pattern.finditer(text):
            if any(m.start() < b and m.end() > a for a, b in taken):
                continue
            follow = re.match(r"\s+([a-z][\w'-]*)", text[m.end():])
            if follow is not None and _modifies(follow.group(1)):
                continue  # "the laundry basket" is a basket, not the laundry
            end = m.end() + follow.end() if follow is not None and \
                follow.group(1).lower() in _PARTS else m.end()  # "73B2 center": its part, said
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
            taken.append((m.start(), end))
            spans.append(Span(m.start(), end, text[m.start():end], prep, at))
    return _widened(text, sorted(spans, key=lambda s: s.start))


_MODIFIED = re.compile(r"(?:^|\s)(?:(?P<prep>to|into|in|on|at|from|near|by)\s+)?"
                       r"(?P<det>the|a|an|my|your|our)\s+(?P<mods>(?:[a-z][\w'-]*\s+){1,2})$")
_QUALIFIED = re.compile(r"^\s+(?:in|of|on|at)\s+(?:the|a|an|my|our|your|this)\s+[a-z][\w'-]*"
                        r"(?:\s+(?!and\b|then\b|to\b|from\b|with\b)[a-z][\w'-]*)?"
                        r"(?=\s*$|\s*,|\s+(?:and|then|to|from|with|please)\b)")


_JOINS_PLACES = re.compile(r"\s+(?:in|inside|of|on|at|in front of|next to|beside|by|near)\s+",
                           re.IGNORECASE)


def _widened(text: str, spans: list[Span]) -> list[Span]:
    """Spans with the words that say which place is meant kept as said, so the step the parser
    writes carries them to the compiler: "the guest bedroom" (a modifier before the known
    "bedroom"), "the table in the living room" (a qualifier after it, naming no known place)."""
    out: list[Span] = []
    skip: set[int] = set()
    for i, span in enumerate(spans):
        if i in skip:
            continue
        start, end, prep, at = span.start, span.end, span.prep, span.at
        before = text[:start]
        m = _MODIFIED.search(before)
        if m is not None and not span.prep and not any(
                w in _VERB_WORDS or w in lexicon.DETERMINERS for w in m.group("mods").split()):
            start = m.start("det")
            prep, at = (m.group("prep"), m.start("prep")) if m.group("prep") else ("", start)
        nxt = spans[i + 1].start if i + 1 < len(spans) else len(text)
        q = _QUALIFIED.match(text[end:nxt])
        if q is not None:
            end += q.end()
        elif i + 1 < len(spans) and _JOINS_PLACES.fullmatch(text[end:nxt]) and \
                spans[i + 1].prep not in {"to", "into", "onto", "from", "out of"} and not (
                    prep in {"from", "out of", "off"} and spans[i + 1].prep in {"on", "onto"}):
            # ("from the counter on Kurotobi's desk": where from, then where to)
            # "the fridge inside the kitchen", "the table in the living room": one place,
            # said with the place it is in
            end = spans[i + 1].end
            skip.add(i + 1)
        if i not in skip:
            out.append(Span(start, end, text[start:end], prep, at))
    return out



def is_person(text: str, places: list[str]) -> bool:
    """A name ("Tanaka"), a pronoun for a person, or a description with person words."""
    low = text.lower().strip()
    if not low or low in _OBJECT_PRONOUNS - {"them"}:
        return False
    if low in _PERSON_PRONOUNS or lexicon.names_person(low):
        return True
    words = text.split()
    if len(words) == 2 and words[0].lower().rstrip(".") in lexicon.TITLES:
        words = words[1:]  # "Professor Inaba"
    return len(words) == 1 and words[0][:1].isupper() and norm(text) not in {
        norm(p) for p in places
    }


_NOT_IN_A_NAME = frozenset({"it", "them", "him", "you", "me", "us", "i", "we", "he", "she",
                            "they", "her", "forget", "please", "do", "does", "did", "could",
                            "would", "should", "both", "each", "either", "only", "except",
                            "else", "whichever", "whatever", "everyone", "everybody", "anyone",
                            "nothing", "though", "usual", "frm", "instead", "not", "there",
                            "here", "every", "half", "many", "most", "enough"})
"""Words no name of a thing has outside a phrase like "for her" ("the juice first and her
the cola", "the parcel and do the greeting bit")."""
_POSSESSIVE = frozenset({"her", "his", "their", "my", "your", "our"})
_COUNTED_OR_ONE = (r"(?:a|an|the|some|one|two|three|four|five|six|seven|eight|nine|ten|"
                   r"dozen|\d+)\s")
_AMOUNTS = frozenset({"bunch", "pack", "packet", "couple", "few", "dozen", "handful", "pint",
                      "carton", "lot", "load"})
"""Words for how much that name no thing without "of" ("a bunch", "a dozen")."""


def _a_thing(text: str) -> bool:
    """Whether ``text`` can be the name of a thing: no pronoun or auxiliary outside "for her"
    or a possessive opening ("her glasses"), and no part after "and" that opens with a verb."""
    words = lexicon.words(text)
    named = [w for w in words if w not in lexicon.DETERMINERS]
    if len(named) == 1 and named[0] in _AMOUNTS:
        return False  # "buy a bunch" after "if the shop has bananas": a bunch of what?
    for k, word in enumerate(words):
        if word in _NOT_IN_A_NAME and not (k == 0 and word in _POSSESSIVE) and not (
                k and (words[k - 1] in lexicon.LOCATIVE or words[k - 1] in {"for", "to", "of",
                                                                            "with"})):
            return False
    if re.search(r"\band\s+or\b|(?:^|\s)\d+[.)](?:\s|$)", text):
        return False  # "the latte and or a flat white", "bread 2)" from "1) ... 2) ..."
    if re.search(r"\bor\b", text, re.IGNORECASE):
        return False  # "a cola or an orange juice": which one is for the person to say
    if re.search(r"[a-z][.!?]\s+\S|\b(?:somewhere|anywhere|someplace)\b", text, re.IGNORECASE):
        return False  # "water. Sparkling": a sentence's end; "somewhere" is where
    if re.search(r"\band\s+(?-i:[A-Z])[\w-]+\s+(?:the|a|an|some|my|his|her|their|two|three)\s",
                 text) or re.match(r"(?:(?:the|my|our|your)\s+)?[\w'-]+\s+(?:a|an|the|some)\s+\w",
                                   text, re.IGNORECASE):
        return False  # "the crisps and Grandma the cookies": a second person and thing
    if re.search(r"\band\s+(?:[\w-]+\s+)?ones?\b", text, re.IGNORECASE) or \
            re.search(rf"\band\s+(?:then\s+)?{_COUNTED_OR_ONE}", text, re.IGNORECASE):
        return False  # "six eggs and a loaf of bread", "a BLT and one for Inoue": two things
    return not any(verb_of(part) is not None for part in re.split(r"\s+and\s+", text)[1:])


_A_GROUP = re.compile(r"^(?:everyone|everybody|all|all of (?:them|you|us)|each|each of|each one|"
                      r"every|both|both of)\b", re.IGNORECASE)
"""Recipients that are many people: one thing held cannot be handed to each of them."""


class Writer:
    """Writes the steps of clauses into a ``State`` with the request's verbs."""

    def __init__(self, request: PlanRequest) -> None:
        self.request = request
        self.places = list(request.places)
        self.state = State(concepts(request.actions))

    def verb(self, concept: str) -> ActionSpec:
        """The action for ``concept``; without one the errand cannot be written by rules."""
        action = self.state.actions.get(concept)
        if action is None:
            raise Unparsed(f"no action for {concept}")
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
        if self.state.here is not None and norm(self.state.here) == norm(place) and not (
            again and self.state.steps and not self.state.steps[-1].startswith(
                self.verb("go").verb)
        ):
            return
        self.emit(f"{self.verb('go').verb} {place}")
        self.state.here = place
        self.state.found = None
        self.state.person_here = False
        owner = re.match(r"^(?:the\s+)?(?P<name>(?-i:[A-Z])[\w-]+)(?:'s|\u2019s)\s", place)
        if owner is not None and self.state.person is None and \
                lexicon.person_key(owner.group("name")) in self.request.people:
            self.state.person = owner.group("name")  # "go to Inoue's desk, greet her": Inoue

    def flush(self) -> None:
        """Deliver to the person who asked what a "bring" left in hand with nobody named."""
        if self.state.pending and self.state.holding is not None:
            self.state.pending = False
            self.hand(None, None)

    def thing(self, text: str) -> str:
        """An object as a step argument: a variable as written, a pronoun as what was found or
        is held, otherwise the words with their determiner."""
        text = text.strip(" ,")
        variables = VARIABLE.findall(text)
        if variables:
            return variables[0]
        if text.lower() in _OBJECT_PRONOUNS:
            held = self.state.holding or self.state.found
            if held is None and self.state.context is not None:
                held = self.state.context[0]
            if held is None:
                raise Unparsed("a pronoun with nothing before it")
            if text.lower() == "one" and held == self.state.holding and _SEVERAL.match(held):
                # "buy three sandwiches and give one to Inoue": one of them, the robot cannot
                # hand over a part of what it holds
                raise Unparsed("one of several things held")
            return held
        if not text:
            raise Unparsed("no object")
        text = re.sub(r"^(?:just|only)\s+(?=\S)", "", text, flags=re.IGNORECASE)  # "just the milk"
        text = re.sub(r"(?<=\S)\s+(?:somewhere|someplace)$", "", text,
                      flags=re.IGNORECASE)  # "the TV remote somewhere in the lounge"
        # "a latte too", "the cola as well", "the paper on your way", "another cola": the thing
        text = re.sub(r"(?<=\S)\s+(?:too|as well|also|again|on (?:the|your) way\b.*)$", "", text,
                      flags=re.IGNORECASE)
        text = re.sub(r"^another\s+(?=\S)", "a ", text, flags=re.IGNORECASE)
        # "one green tea", "just one BLT": one is "a", where no "of" or "for" follows
        text = re.sub(r"^one\s+(?!(?:of|for|more|or|and|to|in|on|at|from|with|that|which|who)\b)"
                      r"(?=[a-z@])", "a ", text, flags=re.IGNORECASE)
        if re.match(r"(?:the\s+)?other\b|(?:a\s+)?(?:couple|few)\s+(?:of\s+)?\w", text, re.I):
            raise Unparsed("which other one, or several things")  # "the other yogurt"
        if not _a_thing(text):
            raise Unparsed("an object that is not a thing's name")  # "it home", "X and do Y"
        if re.search(r"\s+for\s+(?:(?:each|every|all|both)\b|(?:him|her|me|us|them|"
                     r"(?-i:[A-Z])[\w'-]+)\s+and\s)", text, re.IGNORECASE):
            raise Unparsed("one thing for several people")  # "a cola for each of us", "for
            # her and Ken"
        meant_for = re.search(r"\s+for\s+(?P<who>.+)$", text, re.IGNORECASE)
        if meant_for is not None and (lexicon.names_person(meant_for["who"]) or
                                      is_person(meant_for["who"], self.places)):
            # "a drink for everyone", "a juice for the courier": whom it is for, not read
            raise Unparsed("a thing for someone the rules did not read as its recipient")
        initials = _INITIALS.match(text)
        if initials is not None:  # "an OJ": the Orange Juice the fridge keeps
            spelled = self.spelled_out(initials.group("abbr"))
            if spelled is not None:
                return f"the {spelled}"
        return _PART_OF.sub("the ", text)  # "one of those oat bars": an oat bar

    def spelled_out(self, abbr: str) -> str | None:
        """The one item in the world's stores whose words' initials are ``abbr`` ("OJ" ->
        Orange Juice), or None when none or several are."""
        names = {item.split("|")[0].strip() for item in self.request.stock}
        found = [name for name in names if lexicon.initials(name) == abbr.lower()]
        return found[0] if len(found) == 1 else None

    def named(self, thing: str) -> str:
        """How a step names an object: a variable bare, a literal with "the"."""
        if thing.startswith("@"):
            return thing
        return f"the {strip_det(thing)}"

    def person_meant(self, pronoun: str) -> str | None:
        """The person found last, whom ``pronoun`` stands for; Unparsed when it may not be
        them ("her" for Ken) or when the message said to them named someone else."""
        person = self.state.person
        if person is not None and pronoun.lower() in {"him", "her", "he", "she"} and (
                not lexicon.may_be(pronoun, person) or
                any(lexicon.may_be(pronoun, other) for other in self.state.others_said)):
            raise Unparsed("whom the pronoun means")  # "tell Grandma Ken is up; bring him ..."
        return person

    def recipient(self, pronoun: str) -> str:
        """Whom ``pronoun`` hands a thing to ("give him @drink@"): the person it means, or
        Unparsed when it means nobody said."""
        meant = self.person_meant(pronoun)
        if meant is None:
            raise Unparsed("a pronoun for nobody")
        return meant

    def find_person(self, who: str | None) -> None:
        """Find a person here, unless they were just found."""
        if who is None:
            return
        described = _SOMEONE_AT.match(who.strip())
        if described is not None and described["prep"].lower() == "in" and norm(
                described["place"][3:]) not in {norm(p) for p in self.request.places}:
            described = None  # "the man in the red hat": what he wears, not where he is
        if described is not None and lexicon.names_person(described["who"]):
            # "meet the guest in front of room 31A": there, then the guest; a place the map
            # does not know is refused when the step compiles, never searched for here
            place = described["place"]
            if described["prep"].lower() in {"at", "in", "by", "near"}:
                place = place[len(described["prep"]):].strip()  # "Go to room 31A"
            self.go(place)
            who = described["who"]
            if who.lower().strip() in lexicon.ANY_ONE:
                who = "person"  # "whoever is at Inaba's desk": anyone there, not Inaba
        if re.match(r"^(?-i:[A-Z])[\w'-]+\s+(?:(?:from|at|in|on|by|near)\s|(?:inside|outside|"
                    r"upstairs|downstairs|indoors|outdoors)$)", who.strip(), re.IGNORECASE):
            # "take Grandma from her room": where she is, a place the world does not name
            raise Unparsed("a person said with a place the rules do not know")
        low = who.lower().strip()
        if low in _ME:
            self.go(self.user_place)  # "..., then tell me it's there": where they are
            return
        if low in _PERSON_PRONOUNS:
            self.person_meant(low)
            if self.state.person is None or self.state.person_here:
                if self.state.person is None and low not in {"the person", "this person",
                                                             "that person"}:
                    raise Unparsed("a pronoun for nobody")
                if self.state.person is not None:
                    return
            else:
                who = self.state.person
        key = lexicon.person_key(who)
        home = self.state.moved.get(key) or self.request.people.get(key)
        moved = bool(self.state.steps) and self.state.steps[-1].startswith(self.verb("go").verb)
        other = self.state.person is not None and lexicon.person_key(self.state.person) != key
        if home is not None and (not self.state.person_here or other) and not moved:
            self.go(home)  # "tell Kurotobi ...": where the world says Kurotobi usually is
        action = self.state.actions.get("find_person")
        desc = strip_det(who)
        if action is None:
            self.emit(f"{self.verb('find').verb} {who}")
        elif action.verb.lower() == "find the person" and desc.lower().startswith("person "):
            self.emit(f"{action.verb} {desc[7:]}")
        elif _PERSON_WORDS.search(desc) and desc[:1].islower():
            self.emit(f"{action.verb.split()[0]} the {desc}")  # "Find the waiter"
        else:
            self.emit(f"{action.verb} {desc}")
        if lexicon.person_key(who) != lexicon.person_key(self.state.person or ""):
            self.state.others_said = []
        self.state.person = who
        self.state.person_here = True
        if self.state.here is not None and key and key not in self.state.moved:
            # "find the lady in the green cardigan, then give her a croissant from the cafe":
            # after the cafe, she is looked for where she was found
            self.state.moved[key] = self.state.here

    def pick(self, thing: str, source: str | None, stock: bool = True) -> None:
        """Get ``thing`` in hand: go to its place, find a named object first, then pick it."""
        if self.state.holding == thing:
            return
        if ":" in thing:
            raise Unparsed("a label in a thing's name")  # "Subway: one Roast Beef for Ken"
        parts = re.split(r"\s+and\s+", thing)
        apart = [self.homes(p) for p in parts] if len(parts) == 2 and \
            not VARIABLE.search(thing) and not self.names_whole(thing, False) else []
        if apart and all(apart) and apart[0] != apart[1]:
            # "get me cookies and milk": two things, kept apart, not one called "cookies and
            # milk" from wherever the first is
            raise Unparsed("two things said as one")
        held = self.carrying(thing)
        if held is not None:
            self.state.holding = held  # "buy bread and eggs, then put the eggs in the fridge"
            return
        if source is None and self.state.context is not None and self.state.context[0] == thing:
            source = self.state.context[1]
        if source is None and _NEAR_SPEAKER.match(thing):
            source = self.user_place  # "take this mug to the sink": the one beside the person
        if source is None and stock and self.at_shop() and "buy" in self.state.actions and \
                not self.not_for_sale(thing) and not (
                    not self.just_sent() and self.stocked(thing) is not None and
                    self.state.here is not None and
                    norm(self.state.here) not in {norm(p) for p in self.homes(thing, True)}):
            # "go to the shop, get a chocolate bar": bought there, not fetched from home; but
            # "get eggs at the shop, then bring Grandma a cola": the cola the fridge keeps and
            # the shop does not sell is not bought there, where the robot was not sent for it
            self.buy_here(thing)
            return
        if source is None and stock:
            stored = self.stocked(thing)
            if stored is not None and not self.names_whole(thing, shops=False) and \
                    self.names_whole(thing, shops=True):
                stored = None  # "a chocolate bar": the shop's, not the pantry's Granola Bar
            shop = self.stocked(thing, shops=True) if stored is None and \
                "buy" in self.state.actions and not self.at_shop() and \
                not _DEFINITE.match(thing) else None
            if shop is not None and self.sent_elsewhere(shop):
                shop = None  # "go to the toilet, bring me a roll of toilet paper": not bought
            if shop is not None and self.state.here is not None and \
                    self.is_store(self.state.here) and self.state.steps and \
                    self.state.steps[-1].startswith(self.verb("open").verb):
                shop = None  # "go to the fridge, open it, take out the butter": from there
            if shop is not None:  # "an Americano for me": bought at the one cafe that sells it
                self.go(shop)
                self.buy_here(thing)
                return
            if stored is not None and self.sent_elsewhere(stored, floor=True) and \
                    not self.at_someones():
                stored = None  # "go to the 3F kitchen and bring me a coffee": from there; "go
                # to Inoue's desk and give her a green tea" is the fridge's
            if stored is not None and not (self.state.here and norm(self.state.here) == norm(
                    stored)):
                source = stored  # "bring Ken a glass of milk": from the fridge that has milk
        elif source is not None and stock:
            stored = self.stocked(thing)
            said = [w for w in norm(source).split() if w not in lexicon.DETERMINERS]
            if stored is not None and said and norm(stored) != norm(source) and \
                    set(said) <= set(norm(stored).split()):
                source = stored  # "from the bathroom": the bathroom cabinet that keeps it
        if source is None and self.just_handed() and \
                not re.match(r"^(?:his|her|their)\s", thing, re.IGNORECASE):
            # "... and a hot chocolate for Ken", kept nowhere known: not from where the last
            # thing was just handed over ("and take his mug back" is there)
            raise Unparsed("where to get it is not said")
        self.go(source)
        if self.at_shop() and "buy" in self.state.actions and not self.not_for_sale(thing):
            self.buy_here(thing)  # "get @lunch@ at the Subway": at a shop, getting is buying
            return
        if not thing.startswith("@") and self.state.found != thing and "find" in \
                self.state.actions:
            self.emit(f"{self.verb('find').verb} {self.named(thing)}")
            self.state.found = thing
        self.emit(f"{self.verb('pick').verb} {self.named(thing)}")
        self.got(thing)

    def buy_here(self, thing: str) -> None:
        """Buy ``thing`` where the robot is, each thing of a list on its own ("bread and eggs":
        both, not one thing called "bread and eggs")."""
        several = self.several_bought(thing, self.state.here)
        for one in several if several is not None else [thing]:
            self.emit(f"{self.verb('buy').verb} {self.named(self.thing(one))}")
            self.got(self.thing(one))

    def names_whole(self, thing: str, shops: bool) -> set[str]:
        """The places whose store (with ``shops``, menu) has an item naming every word of
        ``thing`` ("a chocolate bar": the corner shop's Chocolate Bar, not the Granola Bar)."""
        stock = self.request.sold if shops else self.request.stock
        want = _wanted(thing)
        return {home for item, home in stock.items() if want and (
            want <= _said_of(item) or {_singular(w) for w in want} <= _said_of(item))}

    def just_sent(self) -> bool:
        """Whether the robot's last step took it where it is: it was sent there, and what it
        gets next without a place said is got there."""
        go = f"{self.verb('go').verb} "
        return self.state.here is not None and bool(self.state.steps) and \
            self.state.steps[-1] == f"{go}{self.state.here}"

    def at_someones(self) -> bool:
        """Whether the robot is at the place the world gives as the home of whom the thing is
        for (Inoue's desk, "give her a green tea"): what it is to hand them is not kept there
        ("go to Ken's room and get the cola" is got there)."""
        here = norm(self.state.here or "")
        home = self.request.people.get(lexicon.person_key(self.state.giving or ""))
        return bool(here) and home is not None and norm(home) == here

    def sent_elsewhere(self, store: str, floor: bool = False) -> bool:
        """Whether the robot was just sent to a place away from ``store`` (further than
        ``nearby_m``; with ``floor``, on another floor): what it gets next is got there.
        A store is away only on another floor: people send the robot "to the kitchen" for
        what the lab's fridge keeps; a shop is a place of its own."""
        sent = self.where(self.state.here or "")
        kept = self.request.positions.get(norm(store))
        if not self.just_sent() or not sent or not kept:
            return False
        return not any(a[0] == b[0] and (floor or math.hypot(a[1] - b[1], a[2] - b[2]) <=
                                         self.request.nearby_m) for a in sent for b in kept)

    def where(self, place: str) -> list[tuple[str, float, float]]:
        """Where ``place`` (as said) is, as (floor, x, y); a floor said after it ("the mini
        kitchen on the eighth floor") keeps those of its name on that floor."""
        at = self.request.positions.get(norm(place))
        floor = lexicon.FLOOR.search(place)
        if at or floor is None:
            return at or []
        named = norm(place[: floor.start()] + place[floor.end():])
        return [p for p in self.request.positions.get(named, []) if p[0] == lexicon.floor_of(floor)]

    def got(self, thing: str) -> None:
        """``thing`` is in hand now, with whatever else the robot carries."""
        self.state.holding = thing
        self.state.carried.append(thing)
        self.state.got_at = self.state.here

    def carrying(self, thing: str) -> str | None:
        """What the robot carries that ``thing`` names ("the eggs" for "six eggs"), or None."""
        words = norm(thing).split()
        if not words or thing.startswith("@"):
            return thing if thing in self.state.carried else None
        for held in reversed(self.state.carried):
            if norm(held) == norm(thing) or words[-1] in norm(held).split():
                return held
        return None

    def stocked(self, thing: str, shops: bool = False) -> str | None:
        """The one place whose store the world says holds ``thing`` ("juice" -> the fridge
        that has Orange Juice), or None when none or several do; with ``shops``, the one shop
        whose menu has it ("two Egg sandwiches" -> the Subway)."""
        homes = self.homes(thing, shops)
        if len(homes) != 1:
            return None
        home = homes.pop()
        if home not in self.places:
            self.places.append(home)
        return home

    def sold_as_one(self, thing: str) -> bool:
        """Whether a shop's menu has ``thing`` as one item ("a ham and cheese toastie")."""
        return any(strip_det(thing).lower() in key.split("|")[0] for key in self.request.sold)

    def several_bought(self, head: str, shop: str | None) -> list[str] | None:
        """The things of "a loaf of bread and six eggs", bought at ``shop``: each a variable,
        counted, or sold by a shop, and each after the first opening a noun phrase of its own
        or one word; None when ``head`` is one thing ("a ham and cheese toastie", on the menu
        as one; "a ham and egg sandwich", one sandwich)."""
        several = [h.strip() for h in re.split(r"\s+and\s+", head)]
        if len(several) < 2 or self.sold_as_one(head):
            return None

        def sold(h: str) -> bool:  # "buy bread and milk" at the corner shop: its milk
            return self.stocked(h, shops=True) is not None or shop is not None and \
                norm(shop) in {norm(p) for p in self.homes(h, shops=True)}

        if all(VARIABLE.fullmatch(h) or _COUNTED.match(h) or
               (k == 0 or len(h.split()) == 1) and sold(h) for k, h in enumerate(several)):
            return several
        return None

    def not_for_sale(self, thing: str) -> bool:
        """Whether ``thing`` is someone's own ("my sandwich"), or one that exists ("the
        parcel") that no shop of the world sells and no kind of thing shops sell (food, a
        drink) names: at a shop it is picked up, not bought."""
        if _OWNED.match(thing):
            return True  # "collect my sandwich from the Subway", "Mum's order": theirs already
        return bool(_DEFINITE.match(thing)) and not self.homes(thing, shops=True) and \
            lexicon.kind_of(thing) is None

    def homes(self, thing: str, shops: bool = False) -> set[str]:
        """Every place whose store (with ``shops``, whose menu) has ``thing``."""
        stock = self.request.sold if shops else self.request.stock
        if re.search(r"\b(?:empty|used|dirty|finished)\b", thing, re.IGNORECASE):
            return set()  # "Ken's empty cola can": stores keep full ones, not this one
        # "a latte with extra cream": a latte; what it comes with says nothing of where
        thing = re.split(r"\s+(?:with|without|plus|and no|but no)\s+", thing, maxsplit=1,
                         flags=re.IGNORECASE)[0]
        want = _wanted(thing)
        if not want:
            return set()
        # the store whose items name the thing's head noun ("the Georgia coffee": the fridge
        # with canned coffee; "the hand towel" is in no store); one store, or no guess
        head = {_singular(w) for w in [w for w in lexicon.words(thing)
                                        if w not in lexicon.DETERMINERS][-1:]}
        want |= {_singular(w) for w in want}  # "oat bars": the Granola Bar
        homes = {home for item, home in stock.items()
                 if head & _heads(item) or want <= _said_of(item)  # "a Georgia", "oat bars"
                 or set(lexicon.words(item.split("|")[0])) <= want}  # "an Egg sandwich"
        if len(homes) > 1:
            named = {home for item, home in stock.items()
                     if want <= _said_of(item.split("|")[0])}
            if len(named) == 1:
                return named  # "a hot chocolate": the cafe's Hot Chocolate, not a Chocolate Bar
        kind = lexicon.kind_of(thing) if VARIABLE.fullmatch(thing) else None
        if not homes and kind is not None:
            # "@drink@" with nowhere said: the one store that holds drinks
            homes = {home for item, home in stock.items()
                     if set(lexicon.words(item.replace("|", " "))) & kind}
        return homes

    def guided(self, dest: str) -> None:
        """The person found last goes with the robot to ``dest`` and is there from now on."""
        if self.state.person is not None:
            self.state.moved[lexicon.person_key(self.state.person)] = dest
        self.state.here = dest
        self.state.person_here = True

    @property
    def user_place(self) -> str:
        """Where the person who asked is: where they said they are, else ``the @user@``."""
        return self.request.user_place or USER_PLACE

    def at_shop(self) -> bool:
        """Whether the robot is at a place the world lists as a shop (one with a menu)."""
        return self.state.here is not None and self.is_shop(self.state.here)

    def is_store(self, place: str) -> bool:
        """Whether ``place`` (as said) is a place the world lists as a store (the fridge)."""
        return norm(place) in {norm(store) for store in self.request.stock.values()} or \
            norm(place) in self.request.stores  # "the refrigerator", "the fridge in 73B2"

    def close_after_visit(self, place: str) -> bool:
        """Close ``place`` right after the robot's last visit there, before its next move
        ("bring me a beer and close the fridge after"); False when it never went there."""
        go = f"{self.verb('go').verb} "
        went = [i for i, step in enumerate(self.state.steps) if step == f"{go}{place}"]
        if not went:
            return False
        at = went[-1] + 1
        while at < len(self.state.steps) and not self.state.steps[at].startswith(go):
            at += 1
        self.state.steps.insert(at, f"{self.verb('close').verb} {place}")
        return True

    def is_shop(self, place: str) -> bool:
        """Whether ``place`` (as said) is a place the world lists as a shop."""
        shops = {norm(s) for s in self.request.shops}
        # "the register at subway": the place before what says where it is
        return norm(place) in shops or norm(re.split(r"\s+(?:at|in|of|on)\s+", place)[0]) in shops

    def hand(self, recipient: str | None, room: str | None) -> None:
        """Take what is held to ``recipient``: the person who asked, someone (in ``room``) or,
        when ``recipient`` is a known place, put it down there."""
        for who in (recipient, self.state.recipient):
            if who is not None and _A_GROUP.match(who):
                raise Unparsed("one thing handed to a group")  # "a coffee to everyone in 73B2"
        if self.state.recipient is not None and recipient is not None and \
                not is_person(recipient, self.places):
            who, self.state.recipient = self.state.recipient, None
            self.go(recipient)  # the room said, then the person it is for
            self.state.person_here = False
            self.find_person(who)
            self.emit(self.verb("pass").verb)
            self.let_go()
            return
        if recipient is None or recipient.lower() in _ME:
            self.go(self.user_place)
            self.emit(self.verb("pass").verb)
        elif is_person(recipient, self.places) and norm(recipient) not in {
            norm(p) for p in self.places
        }:
            self.go(room, again=True)
            anyone = room is not None and recipient.lower().strip() in lexicon.ANY_ONE
            self.find_person("person" if anyone else recipient)  # "whoever is at Inaba's
            self.emit(self.verb("pass").verb)  # desk": anyone there, not Inaba
        elif self.is_store(recipient):
            # "take the juice back to the fridge": into it, not left in front of it
            self.go(recipient)
            self.emit(f"{self.verb('open').verb} {recipient}")
            self.emit(f"{self.verb('place').verb} it in {recipient}")
            self.emit(f"{self.verb('close').verb} {recipient}")
        else:
            self.go(recipient)
            self.emit(self.put_down())
        self.let_go()

    def let_go(self) -> None:
        """What was held is handed over or put down."""
        if self.state.holding in self.state.carried:
            self.state.carried.remove(self.state.holding)
        self.state.holding = None

    def just_handed(self) -> bool:
        """Whether the last step handed over or put down what the robot held."""
        return bool(self.state.steps) and self.state.steps[-1] in {
            self.verb("pass").verb, self.put_down()}

    def put_down(self) -> str:
        """The step that puts the held object down here."""
        action = self.verb("place")
        return f"{action.verb} it"

    def report(self, text: str) -> None:
        """Come back to the person who asked and tell them ``text``."""
        self.go(self.user_place)
        self.emit(f"{self.verb('say').verb} {text}")


def person_and_place(text: str, clause: Clause) -> tuple[str, str | None]:
    """Split "Tanaka in the lobby" into the person and the place where they are."""
    for span in clause.spans:
        if span.prep in {"in", "at", "on", "near", "by", "next to", "beside", "from", "inside",
                         "in front of", "behind", "opposite", "outside"}:
            at = text.lower().find(span.text.lower())
            if at > 0:
                who = text[:at].rstrip()
                who = re.sub(rf"\s+{re.escape(span.prep)}$", "", who, flags=re.IGNORECASE)
                return who.strip(" ,"), span.text
    known = {p.lower() for p in clause.places}
    for prep in ("in front of", "next to", "behind", "opposite", "beside", "near", "by", "at",
                 "in", "on"):
        # "the guy sitting in front of the TV", where the whole phrase was the span
        m = re.match(rf"^(?P<who>.+?)\s+{prep}\s+(?P<place>.+)$", text.strip(" ,"), re.I)
        if m is not None and lexicon.names_person(m.group("who")) and (
                m.group("place").lower() in known or f"{prep} {m.group('place')}".lower() in known):
            named = f"{prep} {m.group('place')}"  # "in front of room 73A3": a place of its own
            return m.group("who"), named if named.lower() in known and \
                m.group("place").lower() not in known else m.group("place")
    staff = re.match(r"^(?:the\s+)?(?P<place>.+?)\s+(?P<who>staff(?:\s+member)?|people|person|"
                     r"barista|cashier|clerk|waiter|waitress|shopkeeper|cook|chef|manager)$",
                     text.strip(" ,"), re.IGNORECASE)
    if staff is not None:  # "the subway staff": whoever works at the Subway, met there
        for said in (staff["place"], f"the {staff['place']}"):
            if said.lower() in known:
                return f"the {staff['who']}", next(p for p in clause.places
                                                   if p.lower() == said.lower())
    return text.strip(" ,"), None


def after(text: str, word: str) -> str | None:
    """The words after the first whole ``word`` in ``text``, or None."""
    m = re.search(rf"\b{re.escape(word)}\s+(.*)$", text, re.IGNORECASE)
    return m.group(1).strip() if m else None

