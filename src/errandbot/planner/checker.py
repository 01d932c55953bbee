"""Checked planning: every plan a person sees has kept its variables and compiles.

The instruction is read first (``parse.reading``: what is taken back, corrected, conditional or
beyond the skills becomes ``not_done``); the backend proposes steps for the rest; this module
checks them (each instruction variable appears, none is invented except ``@user@``, every step
compiles to a registered skill, every place the errand names as where to go is visited, every
word that names something is in a step, purchases happen at a shop, no person is picked up,
``@drink@`` is not looked for at the dock) and sends a failing plan back with the reasons, at
most ``max_retries`` times. A place the instruction names that the
world does not know is the user's mistake, not the model's: it is refused at once rather than
retried, so that a retry cannot quietly swap "the moon" for a place that exists. Rejected
alternative: trusting the grammar alone, which constrains the form of a step but not its sense.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

from errandbot import lexicon
from errandbot.compiler import Compiler
from errandbot.errors import CompileError, InputError, PlanError
from errandbot.places import AmbiguousPlaceError, Place, PlaceMap, UnknownPlaceError, normalize
from errandbot.planner.base import ActionSpec, NotDone, PlanBackend, PlanRequest
from errandbot.planner.parse.clauses import norm, split, verb_of
from errandbot.planner.parse.reading import read
from errandbot.planner.parse.typos import as_typed, fix_typos, vocabulary
from errandbot.script import Call, TaskScript
from errandbot.skills import SkillLibrary
from errandbot.template import USER, Template, checked_instruction, is_variable, variables_in

NEARBY_M = 6.0
"""A place within this distance (metres, same floor) of one the plan goes to counts as visited:
"the fridge in 73B2" names the room and the fridge in it."""

Examples = Callable[[str], list[tuple[str, list[str]]]]
Clarify = Callable[[str, list[str]], "str | None"]
"""Asks the person which of several places a phrase means: (phrase, candidate names) -> the
chosen name, or None when they do not say."""


@dataclass
class Plan:
    """A checked plan: its steps, the compiled calls, and how many attempts it took."""

    instruction: str
    steps: list[str]
    calls: list[Call]
    variables: list[str]
    attempts: int = 1
    rejected: list[list[str]] = field(default_factory=list)
    not_done: list[NotDone] = field(default_factory=list)

    def script(self) -> TaskScript:
        """The task script this plan compiles to."""
        return TaskScript(instruction=self.instruction, plan=list(self.steps), calls=self.calls,
                          not_done=list(self.not_done))


def action_specs(skills: SkillLibrary, buying: bool = True) -> list[ActionSpec]:
    """The planner's view of the skill library: verb, argument kind, description (without
    the skills that buy, unless ``buying``)."""
    specs = []
    for skill in skills:
        if not skill.planner or not buying and skill.robot == "buy":
            continue
        required = [p for p in skill.params if p.required]
        arg = required[0].kind if required else None
        specs.append(ActionSpec(verb=skill.verb, argument=arg, description=skill.description))
    return specs


def shop_names(world: PlaceMap, text: str) -> list[str]:
    """Names and aliases of the places ``text`` mentions that are shops: places with a menu,
    and places within ``NEARBY_M`` of one on its floor (the Subway's register)."""
    shops = [p for p in world.places() if p.menu is not None]
    names: list[str] = []
    for place in world.mentions(text):
        if any(place.floor == s.floor and math.hypot(place.x - s.x, place.y - s.y) <= NEARBY_M
               for s in shops):
            names += [n for n in (place.name, *place.aliases) if n and n not in names]
    return names


def stocked(world: PlaceMap) -> dict[str, str]:
    """Items of the world's containers (``name|description``, lower case) to their place."""
    return _items(world, "container")


def sold(world: PlaceMap) -> dict[str, str]:
    """Items of the world's menus (``name|description``, lower case) to their shop's name, and
    what a shop's own name says it sells ("the coffee shop": coffee, though its menu lists
    only a Latte and an Americano), where that is a kind of thing bought (``lexicon.kind_of``)."""
    found = _items(world, "menu")
    for place in world.places():
        for name in (place.name, *place.aliases) if place.menu is not None else ():
            said = _SELLS.fullmatch(name.strip().lower())
            if said is not None and lexicon.kind_of(said["what"]) is not None:
                found.setdefault(f"{said['what']}|", place.name)
    return found


_SELLS = re.compile(r"(?:the\s+)?(?P<what>[a-z]+)\s+(?:shop|bar|stand|stall|house|store|place)")
"""A shop named by what it sells ("the coffee shop", "the sandwich place")."""


def _items(world: PlaceMap, store: str) -> dict[str, str]:
    """The items of every place's ``store`` ("container" or "menu"), to the place's name."""
    found: dict[str, str] = {}
    for place in world.places():
        held = getattr(place, store)
        for item in held.items if held is not None else ():
            found[f"{item.item}|{item.description or ''}".lower()] = place.name
    return found


def people_places(world: PlaceMap, text: str) -> dict[str, str]:
    """The people ``text`` names whom the world places somewhere (a place's ``person``), each
    (by name, lower case, without a title, and by the last word of the name) to that place."""
    found: dict[str, str] = {}
    words = set(lexicon.words(text))
    words |= {w[:-2] for w in words if w.endswith(("'s", "\u2019s"))}  # "Grandma's question"
    for place in world.places():
        if not place.person:  # the barista at the cafe, as well as Ken at his desk
            continue
        key = lexicon.person_key(place.person)
        if not key or key == "user":
            continue
        if key.split()[-1] in words:
            found[key] = place.name
            found[key.split()[-1]] = place.name
        for other in lexicon.KIN_NAMES.get(key, frozenset()) & words:
            found[other] = place.name  # "my gran" for the world's Grandma
    return found


def positions(world: PlaceMap, text: str) -> dict[str, list[tuple[str, float, float]]]:
    """Where each place ``text`` mentions and each store or shop (a place with a container
    or a menu) is, as (floor, x, y), by every name and alias (as ``norm`` gives it)."""
    found: dict[str, list[tuple[str, float, float]]] = {}
    stores = [p for p in world.places() if p.container is not None or p.menu is not None]
    for place in dict.fromkeys([*world.mentions(text), *stores]):
        for name in dict.fromkeys(n for n in (place.name, *place.aliases) if n):
            found.setdefault(norm(name), []).append((place.floor, place.x, place.y))
    return found


def place_names(world: PlaceMap, text: str | None = None) -> list[str]:
    """Names people use for places (names and aliases), without repeats.

    With ``text``, only the places that text mentions: the grammar then offers a handful of
    places instead of every alias in the building, which keeps constrained decoding fast and
    keeps the model from sending the robot somewhere the person never named.
    """
    places = world.mentions(text) if text is not None else world.places()
    names: list[str] = []
    for place in places:
        for name in (place.name, *place.aliases):
            if place.aliases and name and name not in names:
                names.append(name)
    return names


class Planner:
    """Plans an instruction with a backend and checks the plan before anyone sees it."""

    def __init__(
        self,
        backend: PlanBackend,
        skills: SkillLibrary,
        world: PlaceMap,
        examples: Examples | None = None,
        max_retries: int = 2,
    ) -> None:
        self.backend = backend
        self.skills = skills
        self.world = world
        self.compiler = Compiler(skills, world)
        self.examples = examples
        self.max_retries = max_retries
        self.free_words = _plan_free_words(skills)
        """Words a plan need not repeat (see ``_left_out``), computed once per planner."""
        self._known: tuple[frozenset[str], frozenset[str]] | None = None
        self._people = frozenset(lexicon.person_key(p.person) for p in world.places()
                                 if p.person)
        """The world's people as they are looked up by name ("inaba", "the barista" ->
        "barista"), computed once: the reading asks for each phrase it weighs."""
        self.clarify: Clarify | None = None
        """Set by a front end that can ask the person (the terminal): an ambiguous place the
        errand names is then asked about, rather than refused (KnowNo: ask, do not guess)."""

    def plan(
        self, instruction: str, correction: str | None = None, previous: list[str] | None = None
    ) -> Plan:
        """A checked plan for ``instruction``; ``PlanError`` lists the reasons if none passes.

        A place the errand names that fits several places is asked about through ``clarify``
        (the instruction is then planned with the chosen place's name), at most three times.
        With a backend that does not take corrections (the parser alone, ``corrects`` False), a
        correction is read with the instruction as the person would say it after it ("...
        Actually, from the pantry"): the reading's corrections replace what it names.
        """
        if correction is not None and not getattr(self.backend, "corrects", True):
            said = instruction.strip().rstrip(".!?")
            instruction = f"{said}. Actually, {correction.strip()}"
            correction, previous = None, None
        for _ in range(3):
            try:
                return self._plan(instruction, correction, previous)
            except AmbiguousPlaceError as exc:
                if self.clarify is None or not exc.candidates:
                    raise
                names = [p.name for p in exc.candidates]
                chosen = self.clarify(exc.name, names)
                if chosen is None:
                    raise
                at = instruction.lower().find(exc.name.lower())
                if at < 0:
                    raise
                instruction = instruction[:at] + chosen + instruction[at + len(exc.name):]
        return self._plan(instruction, correction, previous)

    def _plan(
        self, instruction: str, correction: str | None, previous: list[str] | None
    ) -> Plan:
        """One planning of ``instruction`` (see ``plan``)."""
        instruction = checked_instruction(instruction)  # what every front end accepts
        template = Template.parse(instruction)
        known, nouns = self._vocabulary()
        reading = read(self._described_places(self._named_people(
            fix_typos(as_typed(instruction), known, nouns))), self._kind)
        if reading.unclear:
            said = "; ".join(repr(u) for u in reading.unclear)
            raise PlanError(f"cannot tell what {said} changes in the errand: say the errand "
                            "again as it should be done")
        if not reading.clauses:
            parts = "; ".join(f"'{n.text}': {n.reason}" for n in reading.not_done)
            raise PlanError(f"nothing in {instruction.strip()!r} can be done"
                            + (f": {parts}" if parts else ""))
        doable = reading.text
        variables = [v for v in template.variables if v not in reading.released]
        mentioned = f"{doable} {correction or ''}"
        people = people_places(self.world, mentioned)
        for who, where in reading.people_at.items():
            people[who] = where
        places = place_names(self.world, mentioned)
        for home in people.values():
            try:
                place = self.world.resolve(home)
            except InputError:
                continue  # said as the person said it ("the back door with no coat on")
            places += [n for n in (place.name, *place.aliases) if n not in places]
        request = PlanRequest(
            instruction=doable,
            variables=variables,
            # "don't buy it, just pick it up": no purchase is offered to plan with
            actions=action_specs(self.skills, buying=not reading.no_buying),
            places=places,
            example_source=self._examples_for(doable),
            correction=correction,
            previous=previous,
            shops=shop_names(self.world, mentioned),
            people=people,
            stock=stocked(self.world),
            sold=sold(self.world),
            user_place=reading.user_at,
            absent=list(reading.absent),
            positions=positions(self.world, mentioned),
            nearby_m=NEARBY_M,
            stores=[norm(n) for p in self.world.places() if p.container is not None
                    for n in (p.name, *p.aliases) if n],
        )
        rejected: list[list[str]] = []
        reasons: list[str] = []
        repairs = self.max_retries if getattr(self.backend, "corrects", True) else 0
        for attempt in range(1, repairs + 2):
            steps = self.backend.plan_steps(request)
            calls, reasons = self.check(doable, variables, steps, correction,
                                        getattr(self.backend, "last_source", "model") != "rules")
            reasons += self._avoided_visits(reading.avoided, calls)
            if reading.no_buying and any(c.skill == "buy" for c in calls):
                reasons.append("the plan buys, which the errand says not to do")
            if reading.shopping and not any(c.skill == "buy" for c in calls):
                reasons.append("the errand is for while the robot is out shopping, and the "
                               "plan buys nothing: say where to buy it")
            if not reasons:
                steps, calls = _without_repeated_moves(steps, calls, self.world.user_place)
                return Plan(instruction.strip(), steps, calls, variables, attempts=attempt,
                            rejected=rejected, not_done=list(reading.not_done))
            rejected.append(steps)
            request.feedback = reasons
            request.previous = steps
        raise PlanError(
            f"no valid plan for {instruction.strip()!r} after {repairs + 1} attempts: "
            + "; ".join(reasons)
        )

    def _avoided_visits(self, avoided: list[str], calls: list[Call]) -> list[str]:
        """Why the plan is wrong where it goes to a place the errand said the thing is not to
        come from ("bring me chocolate, not from the pantry")."""
        reasons = []
        for said in avoided:
            try:
                symbol = self.world.resolve(said).symbol
            except InputError:
                continue
            if any(c.skill == "go_to" and c.args.get("place") == symbol for c in calls):
                reasons.append(f"the plan goes to {said}, which the errand says not to take it "
                               "from")
        return reasons

    def _vocabulary(self) -> tuple[frozenset[str], frozenset[str]]:
        """The words typing slips are corrected towards, and the world's own among them
        (computed once)."""
        if self._known is None:
            said = [n for p in self.world.places()
                    for n in (p.name, *p.aliases, p.person or "")]
            for place in self.world.places():
                for store in (place.menu, place.container):
                    said += [i.item for i in store.items] if store is not None else []
            nouns = frozenset(w for n in said for w in lexicon.words(n) if w.isalpha())
            self._known = (vocabulary(said), nouns - lexicon.DETERMINERS)
        return self._known

    def _named_people(self, text: str) -> str:
        """``text`` with the world's people written as names ("let inoue know" -> "let Inoue
        know", "get grandma her tea"), as people type them on a phone."""
        names = {w.lower(): w for p in self.world.places() if p.person
                 for w in p.person.split() if w[:1].isupper()}
        if not names:
            return text
        for kin, others in lexicon.KIN_NAMES.items():
            if kin in names and not others & names.keys():
                # "my gran" for the world's Grandma: the name, as the errand could have said
                text = re.sub(rf"\b(?:(?:my|our|your|the)\s+)?(?:{'|'.join(sorted(others))})\b",
                              names[kin], text, flags=re.IGNORECASE)
        honorific = "|".join(lexicon.HONORIFICS)  # "inaba-sensei" -> "Inaba-sensei"
        return re.sub(rf"\b[a-z]\w*(?=-(?:{honorific})\b)|\b[a-z][\w-]*\b",
                      lambda m: names.get(m.group(0), m.group(0)), text)

    def _described_places(self, text: str) -> str:
        """``text`` with a place described by what is near it or what it keeps written by its
        name when the map says which one ("the cupboard next to the fridge", "the cupboard
        where we keep the crisps", "the room with the washing machine": the pantry, the
        pantry, the laundry room); a description the map does not settle, or of a place the
        head already names alone ("the fridge next to the microwave"), stays as said."""
        def named_alone(head: str) -> bool:
            try:
                self.world.resolve(head)
            except InputError:  # unknown, or ambiguous ("the table next to the sofa": the
                return False    # description says which)
            return True

        def near(m: re.Match[str]) -> str:
            alone = named_alone(m.group("head"))
            words = m.group("mark").split()
            for n in range(len(words), 1, -1):  # the longest landmark the map knows
                place = self.world.described(m.group("head"), " ".join(words[:n]))
                if place is not None and alone and \
                        self.world.resolve(m.group("head")).symbol == place.symbol:
                    return m.group(0)  # "the fridge next to the microwave": the fridge
                if place is not None:
                    # "the desk next to the TV": the TV desk, not the desk "the desk" names
                    return f"{place.name}{' ' if n < len(words) else ''}{' '.join(words[n:])}"
            return m.group(0)

        def keeps(m: re.Match[str]) -> str:
            if named_alone(m.group("head")):
                return m.group(0)
            place = self.world.keeping(m.group("head"), m.group("what")) or \
                self.world.described(m.group("head"), m.group("what"))  # "the room with the TV"
            return place.name if place is not None else m.group(0)

        return _KEEPING.sub(keeps, _NEAR.sub(near, text))

    def _kind(self, phrase: str) -> str | None:
        """Whether ``phrase`` names a place of the world, a person, a capitalised word that may
        be a name, or neither (for reading a correction: "the sofa, I meant the armchair"
        replaces a place, "Ken, I mean Mum" a person; and a note: "Beer. Sofa.")."""
        key = lexicon.person_key(phrase)
        if not key:
            return None
        if lexicon.names_person(phrase) or key in self._people:
            return "person"
        try:
            self.world.resolve(phrase)
            return "place"
        except AmbiguousPlaceError:
            return "place"
        except InputError:
            pass
        words = phrase.split()
        if len(words) == 1 and words[0][:1].isupper() and words[0] not in lexicon.NOT_NAMES:
            return "name"  # "Sally" may be a person the map does not list; "Beer" is not
        return None

    def _examples_for(self, instruction: str) -> Callable[[], list[tuple[str, list[str]]]] | None:
        """A deferred look-up of the stored examples for ``instruction`` (None without any)."""
        source = self.examples
        if source is None:
            return None
        return lambda: source(instruction)

    def check(
        self, instruction: str, variables: list[str], steps: list[str],
        correction: str | None = None, by_model: bool = False,
    ) -> tuple[list[Call], list[str]]:
        """Compile and check ``steps``; returns the calls and the reasons the plan fails.

        Every place and thing the errand names must be in the plan; after a correction, those
        the correction names (the person may have replaced the others). A plan a model wrote
        (``by_model``) must also do what each clause's verb asks: the parser's plans are
        written from those verbs."""
        reasons: list[str] = []
        if not steps:
            return [], ["the plan has no steps"]
        used = {name for step in steps for name in variables_in(step)}
        for name in variables:
            if name not in used:
                reasons.append(f"variable @{name}@ of the instruction is not used by any step")
        for name in sorted(used - set(variables) - {USER}):
            reasons.append(f"variable @{name}@ is not in the instruction")
        calls: list[Call] = []
        for i, step in enumerate(steps):
            try:
                calls.append(self.compiler.compile(step, calls, i))
            except CompileError as exc:
                cause = exc.__cause__
                if isinstance(cause, AmbiguousPlaceError) and _named_in(step, instruction):
                    raise cause from exc
                if isinstance(cause, UnknownPlaceError) and _named_in(step, instruction):
                    raise InputError(f"{cause}") from exc
                reasons.append(str(exc))
        if not reasons:
            reasons += self._bought_elsewhere(instruction, calls)
            reasons += self._people_as_things(calls, instruction)
            reasons += _handling(calls, instruction)
            reasons += self._unnamed_people(instruction, calls)
        if not reasons:
            reasons += self._unvisited(correction or instruction, calls)
        if not reasons:
            reasons += self._sources_unused(correction or instruction, calls)
            reasons += self._moved_nowhere(calls)
            reasons += _nothing_for_me(correction or instruction, calls)
            reasons += self._chosen_from_nothing(correction or instruction, calls)
            reasons += self._look_after_delivery(calls)
        if not reasons:
            reasons += self._left_out(correction or instruction, calls)
        if not reasons and correction is None and by_model:
            reasons += _actions_asked(instruction, calls)
        return calls, reasons

    def _people_as_things(self, calls: list[Call], instruction: str = "") -> list[str]:
        """A pick or a purchase of a person ("Pick the Mum"): a misreading, never an errand;
        and one of no thing ("Pick it up"), unless its words are a noun the instruction says
        as one ("this report", "the order": verbs of the lexicon too)."""
        people = {normalize(p.person) for p in self.world.places() if p.person}
        people |= {n.split()[-1] for n in people if n}
        met = {normalize(v) for c in calls if c.skill == "find_person" for v in c.args.values()}
        reasons = []
        for call in calls:
            said_as = {normalize(v) for v in call.args.values()}
            if call.skill in {"pick", "buy", "find"} and met & said_as and not said_as & people:
                # "meet Mr Tanaka ... and take him to Inaba": a person met is led, never carried
                reasons.append(f"step {call.step!r} picks up someone the plan met")
                continue
            words = [w for v in call.args.values() for w in lexicon.words(v)]
            as_noun = bool(words) and re.search(
                r"\b(?:the|a|an|this|that|these|those|my|your|his|her|our|their)\s+" +
                r"\s+".join(re.escape(w) for w in words) + r"\b", instruction, re.I) is not None \
                and not set(words) <= lexicon.FUNCTION_WORDS | lexicon.DETERMINERS
            if call.skill in {"pick", "buy", "find"} and call.args and not as_noun and all(
                    w in self.free_words for w in words):
                reasons.append(f"step {call.step!r} names no thing")
                continue
            said = " ".join(v for k, v in call.args.items() if k in {"object", "item"})
            if call.skill in {"pick", "buy", "find"} and _NO_ONE_THING.search(said):
                # "Find the whatever is": no thing to look for
                reasons.append(f"step {call.step!r}: {said!r} is not one thing the robot can "
                               f"look for; say which")
                continue
            if re.search(r"\s(?:from|out of|into|onto)\s+\S", said, re.IGNORECASE) and not (
                    call.skill == "observe" and re.search(
                        r"\b(?:is|are|'s|'re|running|run|ran)\s+out of\s", said, re.I)):
                # "Find the bag from room 73B1": a place read as part of the thing ("is out of
                # paper" is how a thing looked at is, not a place)
                reasons.append(f"step {call.step!r}: {said!r} has a place in it")
                continue
            if call.skill not in {"pick", "buy"}:
                continue
            thing = " ".join(call.args.values())
            if lexicon.names_person(thing) or normalize(thing) in people:
                reasons.append(f"step {call.step!r}: {thing!r} is a person, not a thing")
        return reasons

    def _unnamed_people(self, instruction: str, calls: list[Call]) -> list[str]:
        """A person the plan acts on who is not one: not a person word ("the waiter"), not a
        person of the world, and not a name the errand writes as a name (capitalised inside a
        sentence). "Find the person the laundry" for "Do the laundry" is a misreading."""
        known = set(self._people) | {k.split()[-1] for k in self._people if k}
        names = {m.group(0).lower() for m in re.finditer(
            r"(?<=[^\s.!?;:]\s)[A-Z][\w'-]*|(?<=[^\s.!?;:],\s)[A-Z][\w'-]*", instruction)}
        names |= {k for k in known if k}
        reasons = []
        since_move = ""
        moved = False
        for call in calls:
            if call.skill == "go_to":
                since_move, moved = "", True
            elif call.skill in {"pick", "buy"}:
                since_move = call.skill
            who = call.args.get("person")
            if not who or is_variable(who) or variables_in(who):
                continue
            kin_name = who[:1].isupper() and who.lower() in lexicon.MALE | lexicon.FEMALE
            if call.skill == "find_person" and not moved and known and \
                    lexicon.person_key(who) not in known and (
                        not lexicon.names_person(who) or kin_name):
                # ("tell Dad ...", where the world has no Dad: who he is, not said)
                # "show Sally to the bathroom": the robot would look for Sally at its dock
                reasons.append(f"step {call.step!r}: the errand does not say where {who} is")
                continue
            if call.skill == "find_person" and since_move and lexicon.person_key(who) not in known:
                # "bring Uncle Jo his hat from the hallway": he is looked for by the hat
                reasons.append(f"step {call.step!r}: the errand does not say where {who} is")
                continue
            key = lexicon.person_key(re.sub(r"^(?:the )?person\s+", "", who, flags=re.I))
            if not key or key in lexicon.FIRST_PERSON or lexicon.names_person(who) or (
                    len(key.split()) > 1 and lexicon.names_person(f"the person {who}")):
                continue  # "the waiter", or the person "with the blonde hair"
            if key in names or all(w in names for w in key.split()):
                continue
            reasons.append(f"step {call.step!r}: {who!r} is not a person the errand names")
        return reasons

    def _walk(self, calls: list[Call]) -> Iterator[tuple[Place | None, Call]]:
        """Each call but the moves, with where the robot is then: the place it last went to
        (``@user@`` read as the user's place), None before its first move. One walk for the
        checks that ask where a step happens."""
        here: Place | None = None
        for call in calls:
            place = call.args.get("place")
            if call.skill == "go_to" and place:
                here = self.world.get(self.world.user_place if place == f"@{USER}@" else place)
            elif call.skill != "go_to":
                yield here, call

    def _bought_elsewhere(self, instruction: str, calls: list[Call]) -> list[str]:
        """A purchase where the robot is not at a shop (a place with a menu, or near one): the
        plan would buy at the robot's dock or at a desk. A pick where the robot starts is one
        only when the errand names that place ("fetch my laptop from room 73B2")."""
        start = self.world.get(self.world.start)
        said_here = _names_place(instruction, start)
        stores = any(p.container is not None or p.menu is not None for p in self.world.places())
        reasons = []
        arrived: Place | None = None
        met = False  # the robot came here to meet someone, and has not moved on
        for went, call in self._walk(calls):
            here = went or start
            if went is not arrived:
                arrived, met = went, call.skill in {"find_person", "greet", "say"}
            thing = str(call.args.get("object", ""))
            if call.skill in {"pick", "find"} and met and went is not None and \
                    not _names_place(instruction, went) and not re.search(
                        rf"\b(?:his|her|their|\w+'s)\s+(?:[\w-]+\s+)?{re.escape(thing)}\b",
                        instruction, re.IGNORECASE):
                # "tell Ken dinner's ready, then put the cheddar on the table": not in his room
                # (unlike "give Ken the cola and take his mug")
                reasons.append(f"step {call.step!r}: the errand does not say where to get it "
                               f"(the robot is at {here.name}, where it went for someone)")
            elif call.skill in {"pick", "find"} and here.symbol == self.world.start and (
                    any(is_variable(v) for v in call.args.values()) or stores) and \
                    not said_here:
                # "bring me @drink@", "bring me my phone": the robot would look at its dock.
                # A thing said by name is judged so only in a world that lists its stores:
                # there, a thing in none of them, with no place said, is nowhere known; a
                # bare map says nothing, and looking around here is the best there is
                reasons.append(f"step {call.step!r}: the errand does not say where to get it "
                               f"(the robot is at {here.name})")
            elif call.skill in {"observe", "count"} and here.symbol == self.world.start and \
                    stores and not _names_place(instruction, start, aliases=True):
                # "check if my train's delayed": a look at the dock, at nothing the map keeps
                reasons.append(f"step {call.step!r}: the errand does not say where to look "
                               f"(the robot is at {here.name})")
            elif call.skill == "buy" and not any(
                    shop.menu is not None and shop.floor == here.floor and math.hypot(
                        shop.x - here.x, shop.y - here.y) <= NEARBY_M
                    for shop in self.world.places()):
                reasons.append(f"step {call.step!r}: the robot is not at a shop there "
                               f"({here.name})")
        return reasons

    def _left_out(self, instruction: str, calls: list[Call]) -> list[str]:
        """Words of the errand that name something (a thing, a person, a place) and that no
        call mentions: "a sandwich at the Subway and a coffee" planned without the coffee
        leaves out "coffee", so the plan does less than was asked and is sent back."""
        said: set[str] = set()
        for call in calls:
            said |= _stems(call.step)
            for key, value in call.args.items():
                if key == "place" and value == f"@{USER}@":
                    value = self.world.user_place
                if key == "place" and value.startswith("/"):
                    place = self.world.get(value)
                    for name in (place.name, place.symbol, place.person or "", *place.aliases):
                        said |= _stems(name)
                else:
                    said |= _stems(value)
                    spelled = lexicon.initials(value)
                    if len(spelled) > 1:  # "the OJ": the Orange Juice
                        said.add(spelled)
        floors = {self.world.get(self.world.user_place if v == f"@{USER}@" else v).floor
                  for call in calls for k, v in call.args.items()
                  if k == "place" and (v.startswith("/") or v == f"@{USER}@")}
        instruction = lexicon.FLOOR.sub(
            lambda m: "" if lexicon.floor_of(m) in floors else m.group(0), instruction)
        measures = set(re.findall(r"\b(glass|cup|mug|bottle|can|carton|pack|packet|box|bag|"
                                  r"bowl|plate|slice|piece|tin|jar|pot)s? of\b",
                                  instruction.lower()))  # "a glass of @drink@": how it comes
        missing = [w for w in lexicon.words(instruction)
                   if w not in self.free_words and not w.startswith("@")
                   and not (_stems(w) & said) and not w.isdigit() and w not in measures]
        return [f"the plan leaves out {w!r} of the errand" for w in dict.fromkeys(missing)]

    def _unvisited(self, instruction: str, calls: list[Call]) -> list[str]:
        """Places the errand names that the plan never goes to, nor near (``NEARBY_M`` on the
        same floor): a plan that leaves out a place the person named does part of something
        else ("a sandwich at the Subway and a coffee from the fridge" planned as the fridge
        alone), so it is sent back rather than shown."""
        went = []
        for call in calls:
            place = call.args.get("place")
            if place == f"@{USER}@":
                place = self.world.user_place
            if place and place.startswith("/"):
                went.append(self.world.get(place))
        # named, but not as where to go or where from ("the box", "me"), is not asked for
        return [f"the plan does not go to {group[0].name!r}, which the errand names"
                for group in self._places_named(instruction, calls, _LOCATIVE_BEFORE)
                if not any(_near(p, group) for p in went)]

    def _places_named(self, instruction: str, calls: list[Call],
                      before: Callable[[str], re.Pattern[str]]) -> list[list[Place]]:
        """The place phrases of ``instruction`` (each as the places it may name) that a
        ``before`` pattern of one of their names finds in it, leaving out floors and what the
        plan acts on as a thing or a person (a place of the map that is also a name)."""
        handled = " ".join(normalize(v) for call in calls for key, v in call.args.items()
                           if key != "place")
        text = normalize(instruction)
        out = []
        for group in self.world.mention_groups(instruction):
            if not group or group[0].kind == "floor":
                continue
            names = {normalize(n) for g in group for n in (g.name, *g.aliases)} - {""}
            if any(re.search(rf"(?<!\S){re.escape(n)}(?!\S)", handled) for n in names):
                continue
            if any(before(n).search(text) for n in names):
                out.append(group)
        return out

    def _sources_unused(self, instruction: str, calls: list[Call]) -> list[str]:
        """A place the errand says to get something from ("from the kitchen", "out of the
        fridge") where the plan does nothing but set things down, or nothing at all: the plan
        has the source and the destination the other way round, or takes the thing elsewhere."""
        start = self.world.get(self.world.start)
        acts = [(here or start, call.skill) for here, call in self._walk(calls)]
        return [f"the plan gets nothing from {group[0].name!r}, which the errand says to get "
                f"it from" for group in self._places_named(instruction, calls, _FROM_BEFORE)
                if not {skill for p, skill in acts if _near(p, group)} - {"place", "pass", "say"}]

    def _chosen_from_nothing(self, instruction: str, calls: list[Call]) -> list[str]:
        """A thing chosen on site (``@snack@``: the person picks from what the camera sees)
        picked where the world keeps nothing to choose from, at a place the errand does not name
        ("Inaba wants @drink@ and Inoue wants @snack@" picking @snack@ at Inaba's desk)."""
        stores = [p for p in self.world.places() if p.container is not None or p.menu is not None]
        if not stores:
            return []
        return [f"step {call.step!r}: nothing is kept at {here.name} to choose from, and the "
                f"errand does not say where to get it"
                for here, call in self._walk(calls)
                if call.skill == "pick" and here is not None and
                any(is_variable(v) for v in call.args.values()) and not _near(here, stores)
                and not _names_place(instruction, here)]

    @staticmethod
    def _look_after_delivery(calls: list[Call]) -> list[str]:
        """A look or a count right after a hand-over or setting down, with no move between
        ("bring me a coffee, oh and check if my train's delayed"): it would look where the thing
        was left, a place chosen for the delivery, not for the look."""
        return [f"step {call.step!r}: the errand does not say where to look"
                for before, call in zip(calls, calls[1:], strict=False)
                if call.skill in {"observe", "count"} and before.skill in {"pass", "place"}]

    def _moved_nowhere(self, calls: list[Call]) -> list[str]:
        """A thing picked up and set down again where it was, with no move between ("take the
        crackers to the pantry" fetched from the pantry, where the world keeps them): the
        errand moves it there from somewhere the plan does not know. A pick where the robot
        already is ("drop the vase", "put it down") moves nothing and is not counted."""
        held: dict[str, Place] = {}  # what was picked -> where
        reasons = []
        for here, call in self._walk(calls):
            if call.skill == "pick" and here is not None:
                held[" ".join(call.args.values())] = here
            elif call.skill == "place" and held:
                thing, where = list(held.items())[-1]
                if here is not None and where.symbol == here.symbol:
                    reasons.append(f"step {call.step!r} sets {thing!r} down where it was "
                                   f"picked up ({here.name}): the errand does not say where it "
                                   f"is now")
                del held[thing]
            elif call.skill == "pass":
                held.clear()
        return reasons


def _names_place(instruction: str, place: Place, aliases: bool = False) -> bool:
    """Whether ``instruction`` names ``place`` ("room 73B2" for "the room 73B2"); with
    ``aliases``, by any name of it too ("73B2", "the lab")."""
    for said in (place.name, *(place.aliases if aliases else ())):
        name = re.sub(r"^the\s+", "", said, flags=re.IGNORECASE)
        if name and re.search(rf"(?<!\w){re.escape(name)}(?!\w)", instruction, re.IGNORECASE):
            return True
    return False


def _near(place: Place, group: list[Place]) -> bool:
    """Whether ``place`` is one of ``group`` or within ``NEARBY_M`` of one on its floor."""
    return any(place.symbol == g.symbol or (place.floor == g.floor and math.hypot(
        place.x - g.x, place.y - g.y) <= NEARBY_M) for g in group)


_FROM_PREPS = "|".join(sorted({w for p in lexicon.PREPOSITIONS for w in p.split()}
                              | lexicon.PARTICLES, key=len, reverse=True))


def _FROM_BEFORE(name: str) -> re.Pattern[str]:  # noqa: N802  (reads as a pattern)
    """A place name after "from" or "out of" (a word or two between, none of them another
    preposition: "from the fridge to Ken's room" gets nothing from Ken's room)."""
    return re.compile(rf"(?<!\S)(?:from|out of)(?:\s+(?!(?:{_FROM_PREPS})(?!\S))\S+){{0,2}}?"
                      rf"\s+{re.escape(name)}(?!\S)")


_DONE_BY: dict[str, frozenset[str]] = {
    "bring": frozenset({"pass", "place"}), "deliver": frozenset({"pass", "place"}),
    "take": frozenset({"pick", "buy", "guide", "follow", "place", "pass"}),
    "put": frozenset({"place"}), "find": frozenset({"find", "find_person", "observe"}),
    "meet": frozenset({"find_person", "greet"}), "follow": frozenset({"follow"}),
    "guide": frozenset({"guide"}), "greet": frozenset({"greet", "say"}),
    "answer": frozenset({"answer"}), "tell": frozenset({"say", "answer", "observe", "count"}),
    "count": frozenset({"count"}), "observe": frozenset({"observe", "find", "count"}),
    "open": frozenset({"open"}), "close": frozenset({"close"}),
    "buy": frozenset({"buy", "pick"}), "go": frozenset({"go_to", "guide", "follow"}),
}
"""The skills that do what a clause's verb asks ("bring" is done by a hand-over or a put-down)."""


def _actions_asked(instruction: str, calls: list[Call]) -> list[str]:
    """Each clause that opens with a verb the lexicon knows is done by a skill that does that:
    "follow Ken to the lab" planned as a guide, or "bring me a cola" planned without a
    hand-over, does something else than was asked. (The order is the handling check's: "close
    it after" is done before the hand-over.)"""
    skills = {call.skill for call in calls}
    return [f"no step does {clause!r}" for clause in split(instruction)
            for found in [verb_of(clause)]
            if found is not None and found[0] in _DONE_BY and not skills & _DONE_BY[found[0]]]


def _without_repeated_moves(steps: list[str], calls: list[Call],
                            user_place: str = "") -> tuple[list[str], list[Call]]:
    """The plan without a move to where the robot already is ("Go to the fidge", then "Go to
    the fridge": one place said two ways; "go to the fridge, open it, take out a tea": the
    taking needs no second move). A move to ``@user@`` right where the plan already took the
    robot to ``user_place`` (the person's desk) is left out too, unless the robot took
    something there ("grab my phone from my desk and bring it here": the person is elsewhere)."""
    kept: list[int] = []
    here: str | None = None
    taken = False  # something was picked up where the robot is
    for i, call in enumerate(calls):
        if call.skill == "go_to":
            place = call.args.get("place")
            if place is not None and (place == here or (
                    place == f"@{USER}@" and user_place and here == user_place and not taken)):
                continue  # (not the other way: where the person is may change by the run)
            here, taken = place, False
        elif call.skill in {"guide", "follow"}:
            here = None  # the robot ends where the person was taken or led it
        elif call.skill == "pick":
            taken = True
        kept.append(i)
    return [steps[i] for i in kept], [calls[i] for i in kept]


_SEVERAL = re.compile(r"^(?:(?:two|three|four|five|six|seven|eight|nine|ten|several|both|all|"
                      r"a few|few|a couple of|couple of|some of the|all the|both the|[2-9]|\d\d+)"
                      r"\s)", re.IGNORECASE)
"""A thing named as several ("two colas", "all the cans")."""


def _handling(calls: list[Call], instruction: str = "") -> list[str]:
    """What the robot holds, step by step: a hand-over or a put-down with nothing picked up or
    bought, or the same thing picked up twice ("put the coffee on his desk, so grab it from the
    fridge" planned in the order said), is a plan in the wrong order, sent back. So is a plan
    that delivers something and then picks up more that it never delivers ("a sandwich at the
    Subway and a coffee from the fridge" with the coffee left in the robot's hand): the person
    asked for both, and a plan that ends holding one does part of something else. A pick or a
    purchase with something already in hand is sent back too: the robot carries one thing at a
    time (every backend hands over or puts down the one thing it holds). Things bought at one
    shop in one visit are one thing, the shop's bag ("buy bread and eggs at the corner shop")."""
    held = 0
    here: str | None = None
    bag_at: str | None = None  # where what is held was bought, while it is all bought there
    picked: set[str] = set()
    said = [normalize(v) for v in re.findall(r"@[\w-]+@", instruction)]
    said_twice = {v for v in said if said.count(v) > 1}  # may be picked again once delivered
    # "bring me a cola, and one for Grandma too": one more of it, once the first is delivered
    one_more = re.search(r"\b(?:another|one more|one for|one to|the same for)\b", instruction,
                         re.IGNORECASE) is not None
    delivered = False
    after: list[str] = []
    reasons = []
    for call in calls:
        if call.skill == "go_to":
            here = call.args.get("place")
            continue
        if call.skill in {"pick", "buy"}:
            thing = normalize(" ".join(call.args.values()))
            if call.skill == "buy" and held and bag_at is not None and bag_at == here:
                if thing in picked:
                    reasons.append(f"step {call.step!r} picks up {thing!r} a second time")
                picked.add(thing)  # into the bag of what was bought here
                if delivered:
                    after.append(thing)
                continue
            bag_at = here if call.skill == "buy" and not held else None
            if call.skill == "pick" and _SEVERAL.match(thing):
                # "two Boss coffees from the fridge", "all the cans": one at a time
                reasons.append(f"step {call.step!r} picks up several things (the robot carries "
                               "one thing at a time)")
            if held:
                reasons.append(f"step {call.step!r}: the robot still holds what it got before "
                               "(it carries one thing at a time)")
            if thing in picked:
                reasons.append(f"step {call.step!r} picks up {thing!r} a second time")
            picked.add(thing)
            held += 1
            if delivered:
                after.append(thing)
        elif call.skill in {"place", "pass"}:
            if not held:
                reasons.append(f"step {call.step!r}: the robot holds nothing by then")
            held = max(0, held - 1)
            bag_at = None
            delivered, after = True, []
            picked -= said_twice  # "bring me a @drink@ and bring Ken a @drink@ too": one more
            picked -= {t for t in picked if len(re.findall(
                rf"\b(?:a|an|another|one)\s+{re.escape(t)}\b", instruction, re.IGNORECASE)) > 1}
            if one_more:
                picked.clear()
    if after:
        reasons.append(f"the plan ends with {after[-1]!r} still in the robot's hand")
    return reasons


def _stems(text: str) -> set[str]:
    """Words of ``text`` and their forms without a plural or possessive ending."""
    out: set[str] = set()
    for word in lexicon.words(text):
        word = word.removesuffix("'s").removesuffix("\u2019s")
        out |= {word, word.removesuffix("s"), word.removesuffix("es"),
                lexicon.PAST_BASE.get(word, word)}
    return out


_NEAR = re.compile(
    r"\b(?P<head>(?:the|a|an)\s+(?:[\w-]+\s+)?[\w-]+)\s+(?:that's\s+|which is\s+)?(?:right\s+)?"
    r"(?:next to|near|beside|by|close to|in front of|behind|opposite|across from|under|"
    r"underneath|below|above|over)\s+(?P<mark>(?:the|a|an|my|our)\s+[\w'-]+"
    r"(?:\s+[\w'-]+){0,2})", re.IGNORECASE)
"""A place said by what is near it ("the cupboard next to the fridge", "the shelf above the
sink"): the map keeps positions, not sides, so every such word means near."""
_KEEPING = re.compile(
    r"\b(?P<head>(?:the|a|an)\s+(?:[\w-]+\s+)?[\w-]+)\s+(?:where\s+(?:we|you|they|i|people)\s+"
    r"(?:keep|store|put)|with)\s+(?P<what>(?:the|a|an|our|my|all the)\s+[\w-]+(?:\s+(?!(?:on|in|"
    r"at|to|from|into|onto|by|next|near|under|and|then|for|in)\b)[\w-]+)?(?=$|[\s,.;!?]))",
    re.IGNORECASE)
"""A place said by what it keeps or holds ("the cupboard where we keep the crisps")."""
_FOR_ME = re.compile(r"\b(?:bring|get|fetch|grab|buy|hand|pass|give|carry|pick)\s+(?:me|us)"
                     r"\b(?!\s+(?:up|to|at|from|with)\b)", re.IGNORECASE)
"""An errand for the person who asks ("bring me", "get us"), not "pick me up at 3"."""


def _nothing_for_me(instruction: str, calls: list[Call]) -> list[str]:
    """An errand that gets something for the person who asks ("bring me a cola and a beer for
    Ken") whose plan hands everything to someone else: what was for them is not handed to them.
    A hand-over with no other person found first is to them (wherever they said they are)."""
    if not _FOR_ME.search(instruction) or not any(c.skill in {"pick", "buy"} for c in calls):
        return []
    other = False
    for call in calls:
        if call.skill == "go_to":
            other = False
        elif call.skill == "find_person":
            other = True
        elif call.skill in {"pass", "place"} and not other:
            return []
    return ["the errand asks for something for the person who asked, and the plan hands "
            "nothing to them"]


_NO_ONE_THING = re.compile(
    r"^(?:the\s+)?(?:whatever|whichever|anything|something|everything|what|which|who|how)\b"
    r"|^(?:the\s+)?(?:and|or|but|nor|to|for|with|of|than|could|would|should|shall|might|"
    r"does|did|is|are|was|were)\s"  # not "can": "a can of cola"
    r"|\s(?:or|and|but|nor|to|for|with|of|from)$|^[^:]*\bthings?:\s", re.IGNORECASE)
"""A thing to fetch that names none ("whatever is there", "something"), or the rest of a
sentence read as one ("the and Mum a cola each", "the Could the cola", "the cola or", "two
things: a cola"): the robot cannot tell what to look for, so the person is asked to say. "An
apple or an orange" does name what to look for (either will do), and "all the plates" which."""


def _plan_free_words(skills: SkillLibrary) -> frozenset[str]:
    """Words a plan need not repeat: function words, pronouns, prepositions, and the words of
    the verbs that the parser and the skills' phrases read."""
    from errandbot.planner.parse.clauses import _LEXICON

    verbs = {w for phrases in _LEXICON.values() for phrase in phrases
             for w in phrase.split()}
    for skill in skills:
        verbs |= {w.lower() for phrase in skill.phrases for w in phrase.split()
                  if not w.startswith("{")}
    return frozenset(
        verbs | lexicon.FUNCTION_WORDS | lexicon.DETERMINERS | lexicon.FIRST_PERSON
        | lexicon.SUBJECTS | lexicon.PARTICLES | lexicon.TITLES
        | {w for p in lexicon.PREPOSITIONS for w in p.split()}
        | {w for p in lexicon.OBJECT_PRONOUNS | lexicon.PERSON_PRONOUNS for w in p.split()}
        | {"my", "mine", "your", "yours", "his", "her", "hers", "its", "our", "their",
           "him", "they", "he", "she", "we", "us", "myself", "yourself"}
        # whom a message is for where the robot goes ("tell the people in 73B2 that ...")
        | {"people", "team", "folks", "staff", "whoever", "anyone", "anybody"}
        | {"somewhere", "someplace"}  # "the remote somewhere in the lounge": in the lounge
        | {"another"})  # "another cola": a cola


def _LOCATIVE_BEFORE(name: str) -> re.Pattern[str]:  # noqa: N802  (reads as a pattern)
    """A place name after a preposition that makes it where to go, or where from."""
    preps = "|".join(re.escape(p) for p in sorted(lexicon.LOCATIVE | {"over to", "up to",
                                                                      "down to"},
                                                     key=len, reverse=True))
    return re.compile(rf"(?<!\S)(?:{preps})(?:\s+\S+){{0,2}}?\s+{re.escape(name)}(?!\S)")


def _named_in(step: str, instruction: str) -> bool:
    """Whether the place words of ``step`` come from the instruction itself."""
    words = [w.strip(".,!?").lower() for w in step.split()[2:]]
    content = [w for w in words if w not in {"the", "a", "an", "to", "my"}]
    text = instruction.lower()
    return bool(content) and all(w in text for w in content)
