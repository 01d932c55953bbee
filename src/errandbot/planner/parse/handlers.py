"""One handler per concept ("go", "bring", "find", ...): the steps a clause of that concept
writes."""

from __future__ import annotations

import re
from collections.abc import Callable

from errandbot import lexicon
from errandbot.planner.parse.clauses import (
    _CONTEXT,
    _DETERMINERS,
    _HOW_MANY,
    _INFO_OF,
    _LOCATIVE,
    _ME,
    _OBJECT_PRONOUNS,
    _PERSON_PRONOUNS,
    _TO_ME,
    _WHAT_IS,
    _WISH,
    mask_quotes,
    norm,
    strip_det,
    unmask,
    verb_of,
)
from errandbot.planner.parse.writer import (
    Clause,
    Span,
    Unparsed,
    Writer,
    after,
    find_places,
    is_person,
    person_and_place,
)
from errandbot.template import USER_VARIABLE, VARIABLE

_HERE_WORDS = re.compile(
    r"^(?:(?:right )?(?:now|first|please|again|quickly|then|downstairs|upstairs|nearby|"
    r"over there|there|next door|for me|for a moment)\b[ ,]*)+$",
    re.IGNORECASE,
)
_UNKNOWN_PLACE = re.compile(
    r"^(?P<thing>.+?)\s+(?:at|from|in|inside|out of)\s+(?P<place>(?:the|a|an|my|our|your)\s+.+)$",
    re.IGNORECASE,
)


_TOLD_AT = re.compile(
    r"^(?P<who>.+?)\s+(?:in front of|in|at|by|on|near|outside)\s+(?P<place>.+?)\s+"
    r"(?P<how>that|to|whether|if|what|when|where|why|how|who|which)\s+(?P<msg>\S.*)$",
    re.IGNORECASE)
"""Whom to tell, said with where they are ("Mum in the garden that ...")."""
# one hearer, by name, or by a family word said low ("tell mummy and daddy that ...")
_ONE_HEARER = (r"(?:(?:(?:Professor|Prof\.?|Dr\.?|Mr\.?|Mrs\.?|Ms\.?|Miss)\s+)?[A-Z][\w'-]*"
               r"(?:\s+(?!I\b|I'|It\b|It'|He\b|He'|She\b|She'|They\b|We\b|"
               r"(?:Professor|Prof|Dr|Mr|Mrs|Ms|Miss)\b)[A-Z][\w'-]*)?"
               rf"|(?i:{lexicon.KIN_WORDS})\b)")
_DESCRIBED_AT = (r"(?:the|a|an)\s+[a-z][\w'-]*\s+(?:waiting|standing|sitting|who is|who's)\s+"
                 r"(?:by|at|in|near|outside|next to)\s+")
"""A person told of by where they are ("the man waiting by the 1F elevator hall")."""
_TOLD = re.compile(
    rf"^(?P<who>{_ONE_HEARER}(?:\s+and\s+{_ONE_HEARER})*|him|her|them|everyone|everybody|"
    # "the man waiting by the 1F elevator that ...": who, by where they are
    rf"{_DESCRIBED_AT}[\w' -]+?(?=\s+(?:that|to|whether|if)\s)|"
    r"(?:my|the|your|our)\s+[\w'-]+)(?:,(?=\s+(?:that|whether|if)\s))?\s+"
    r"(?P<how>that\s+|to\s+|whether\s+|if\s+|about\s+)?"
    r"(?P<msg>.+)$"
)
"""Whom to tell what: "Kurotobi that ...", "Ken to ...", "Inoue and Professor Inaba that ..."."""


def _hearer(w: Writer, who: str) -> bool:
    """Whether ``who`` can be told something: a person, one the world places, or a pronoun for
    the person found last."""
    low = who.lower()
    if low in {"him", "her", "them"}:
        return w.state.person is not None
    return is_person(who, w.places) or lexicon.person_key(who) in w.request.people


def clause_steps(w: Writer, text: str) -> None:
    """Write the steps of one clause, or raise ``Unparsed``."""
    context = _CONTEXT.match(text)
    if context is not None:
        said = context.group("rest") or context.group("where") or ""
        where = Clause("", "", said, w.places).place(*_LOCATIVE)
        thing = context.group("thing") or context.group("subject")
        w.state.context = (thing, where.text if where else None)
        return
    if _WISH.match(text):
        return
    if re.fullmatch(r"(?:return|get back|head back)(?:\s+(?:here|to me|to us))?", text, re.I):
        text = "come back"  # "get @drink@ and return": to the person (not "return it")
    found = verb_of(text)
    if found is None:
        raise Unparsed(f"no verb in {text!r}")
    concept, verb, rest = found
    if concept == "go" and verb.lower() == "move" and rest and not re.match(
            r"^(?:to|into|in|inside|near|towards|toward|next|close|forward|back|ahead|left|"
            r"right|away|closer|over|around)\b", rest, re.IGNORECASE):
        concept = "take"  # "move the bin from the kitchen to the studio"
    particle = re.match(r"^(?P<p>away|up|down|out|over|back|off)\s+(?=(?:the|a|an|my|your|some|"
                        r"this|that|these|those|his|her|their)\s|@)", rest, re.IGNORECASE)
    if particle is not None and concept in {"take", "bring", "deliver", "put"}:
        rest = rest[particle.end():]  # "set down the cup", "hand over @drink@"
    c = Clause(concept, verb, rest, w.places)
    if particle is not None and particle.group("p").lower() == "back":
        c.back = True
    low_rest = rest.lower()
    if not (concept in {"deliver", "put", "bring", "take", "open", "close"} and
            re.match(r"^(?:it|them|this|that)\b", low_rest)) and not (
            concept in {"open", "close"} and re.search(
                r"\s(?:after|afterwards|behind you|when you'?re done|on your way out)$", low_rest)):
        w.flush()  # ("close it after": before the delivery, at the place just left open)
    steps = w.state.steps
    if concept == "deliver" and w.state.holding is None and steps and \
            steps[-1] == w.verb("pass").verb and re.fullmatch(
                r"(?:it|them)(?:\s+(?:over|across))?(?:\s+to\s+(?:him|her|them))?", low_rest):
        return  # "take it to Inaba and hand it to him": the hand-over just written, said again
    if concept == "tell" and _HOW_MANY.match(low_rest):
        concept = c.concept = "count"
    if concept == "find" and re.match(r"out\s+(?:what|who|which|where|whether|if|how)\b",
                                      low_rest):
        rest = rest[4:]  # "find out what's on the coffee table": a look, not a search
        concept, c = "observe", Clause("observe", verb, rest, w.places)
    handler = HANDLERS.get(concept)
    if handler is None:
        raise Unparsed(f"no rule for {concept}")
    handler(w, c, verb, rest)


def _fetch(w: Writer, c: Clause, concept: str, verb: str, rest: str) -> None:
    """bring / take / deliver: get the thing (unless held), then hand it over or put it down."""
    if re.match(r"^(?!(?:the|a|an|some|my|your|our|me|us|him|her|them|it)\b)(?-i:[a-z])[\w'-]*\s+"
                r"(?:his|her|their)\s+\S", rest, re.IGNORECASE):
        raise Unparsed("whom to give it to, said as no one the rules know")  # "give daddy his
        # coffee": daddy, not a thing called "daddy his coffee"
    if w.state.holding is not None and re.match(r"^(?:(?:back|over)\s+)?to\s+\S", rest,
                                                re.IGNORECASE):
        rest = f"it {rest}"  # "take the tea from the fridge, bring to Inaba": what is held
        c = Clause(c.concept, c.verb, rest, w.places)
    at_shop = re.search(r"\s+for\s+(?P<who>[^,]+?)\s+at\s+(?P<shop>(?:the\s+)?[\w' -]+?)\s*$",
                        rest, re.IGNORECASE)
    given_at = re.match(r"^(?P<who>(?-i:[A-Z])[\w'-]+|him|her|them)\s+(?P<thing>(?:a|an|the|"
                        r"some|@)\S*.*?)\s+at\s+(?P<shop>(?:the\s+)?[\w' -]+?)\s*$", rest)
    if at_shop is not None and concept in {"take", "bring"} and w.is_shop(at_shop["shop"]):
        # "get a juice for Ken at the corner shop": got there, then Ken's; not Ken looked for
        # at the shop with a juice from the fridge
        rest = f"{rest[:at_shop.start()]} from {at_shop['shop']} for {at_shop['who']}"
        c = Clause(c.concept, c.verb, rest, w.places)
    elif given_at is not None and concept in {"take", "bring"} and \
            w.is_shop(given_at["shop"]) and not re.search(r"\bto\s", rest):
        rest = f"{given_at['who']} {given_at['thing']} from {given_at['shop']}"  # "get Ken a
        c = Clause(c.concept, c.verb, rest, w.places)  # juice at the corner shop": bought
    to_me = verb.endswith((" me", " us")) or bool(re.search(_TO_ME, rest, re.I))
    head = c.head()
    head = re.split(r"(?<!\bnext)(?<!\bclose)\s+to\s+", head, maxsplit=1, flags=re.IGNORECASE)[0]
    head = re.sub(r"(?<=\S)\s+(?:next|close)$", "", head, flags=re.IGNORECASE)
    head = re.sub(r"(?<=\S)(?:\s+(?:over|back|down|up|out|in|away|off|inside|indoors|outside|"
                  r"outdoors))+$", "", head, flags=re.IGNORECASE)  # "hand it over to Grandma",
    # "bring Mum back inside to the living room"
    if head.lower().startswith(("me ", "us ")):
        head, to_me = head[3:], True  # "grab us a cola": for the one who asked
    head = re.sub(r"\s+from(?:\s+(?:upstairs|downstairs|outside|inside|out there|in there))?$",
                  "", head, flags=re.IGNORECASE)  # "some from upstairs": where its store is
    src = c.place("from", "out of", "off")
    if src is None:
        # "the sample box from next to the microwave": where it is, not where it goes
        src = next((sp for sp in c.spans if sp.prep and re.search(
            rf"\bfrom\s+{re.escape(sp.prep)}\s+{re.escape(sp.text)}", rest, re.IGNORECASE)),
            None)
    # "from the bin in 73B2 down to the garbage station": "to" says where, "in" which bin
    dest = c.place("to", "into", "onto") if src is not None else None
    dest = dest or c.place("to", "into", "onto", "in", "on", "at", "near", "next to", "inside",
                           "beside", "under", "behind", "in front of")
    if dest is not None and dest is src:
        dest = None  # the one place is where it comes from
    if src is None and dest is not None and concept == "bring" and dest.prep in {
            "next to", "beside", "near", "by", "close to"} and \
            not re.search(r"(?<!\bnext )(?<!\bclose )\bto\s", rest, re.IGNORECASE):
        # "bring the cola next to the sofa": the one by the sofa, or put it there? Not said
        raise Unparsed("where it is or where it goes")
    if src is None and dest is None:
        unknown = re.match(r"^(?P<thing>.+?)\s+(?:from|out of)\s+(?P<place>(?:(?:the|a|an|my|our)"
                           r"\s+.+|room\s+\S+|\S*\d\S*.*))$", head, re.IGNORECASE)
        if unknown is not None:  # "the drill from the garage": kept, and refused if unknown
            head = unknown.group("thing")
            w.go(unknown.group("place"))
    if c.back and dest is None and concept in {"bring", "take"} and \
            after(rest, "to") is None:
        to_me = True  # "bring it back": back to the person who asked
    # "take Sato from the sofa to the lab", "take them to the door": a person is guided.
    held_them = head.lower() == "them" and (  # the glasses held, or just said to be somewhere
        w.state.holding is not None or w.state.context is not None and
        not is_person(w.state.context[0], w.places))
    if concept in {"take", "bring"} and head and is_person(head, w.places) and not held_them \
            and (dest is not None or to_me or head.lower() in _PERSON_PRONOUNS) and \
            (not to_me or head.lower() != "them") and "guide" in w.state.actions:
        if dest is None and not to_me:
            raise Unparsed("a person taken nowhere")
        if dest is not None and re.search(rf"{re.escape(dest.text)}\s+(?:a|an|some|the|@)",
                                          rest, re.IGNORECASE):
            # "bring the visitor at the 1F elevator hall a lunch set": a thing for them
            raise Unparsed("a person brought a thing the rules did not read")
        # "my colleague is at the elevator, bring her down to me": to where the person asked
        # ("bring them to me" after "find my keys" is the keys)
        where = dest.text if dest is not None else f"the {USER_VARIABLE}"
        onward = c.place("to", "into")
        if src is None and onward is not None and onward is not dest:
            src, where = dest, onward.text  # "the visitor waiting at the door to Inoue's desk"
        w.go(src.text if src else None)
        _find_to_lead(w, head, where)
        w.emit(f"{w.verb('guide').verb} them to {where}")
        w.guided(where)
        return
    if re.search(r"\bone\s+for\s+.+\band\s+(?:one|the other|another)\s+for\s", rest,
                 re.IGNORECASE):
        raise Unparsed("one for each of two people")  # "one for me and one for Mum"
    to = re.search(r"(?<!\bnext )(?<!\bclose )(?<!\bup )\bto\s+(.*)$", rest, re.IGNORECASE)
    recipient_text = to.group(1).strip() if to else None if re.search(
        r"\b(?:next|close) to\s", rest, re.IGNORECASE) else after(rest, "to")  # not "next to" X
    if recipient_text is not None:  # "to Inoue on the third floor": the floor says nothing more
        recipient_text = lexicon.FLOOR.sub("", recipient_text).strip() or recipient_text
    given = re.match(r"^(?P<who>him|her|them|(?:(?:Professor|Prof\.?|Dr\.?|Mr\.?|Mrs\.?|Ms\.?|"
                     r"Miss)\s+)?[A-Z][\w'-]+|(?:my|our|the) [a-z]+)\s+(?:back\s+)?"
                     r"(?P<obj>(?:the|a|an|some|"
                     r"my|his|her|their|this|that|these|those|your|our|@)\S*.*|"
                     r"[A-Z][\w-]*(?:'s|\u2019s)\s.+|"  # "give Mum Ken's crisps"
                     # "take Grandma crackers", "bring Ken two colas": a bare noun or a number,
                     # not where ("take Ken upstairs")
                     r"(?!(?:up|down|upstairs|downstairs|outside|inside|indoors|outdoors|home|"
                     r"back|there|here|over|along|around|round|out|in|away|to|with|from|"
                     r"through|across|too|as well)\b)(?P<bare>(?:\d+|[a-z])[\w'-]*.*))$", head)
    if given is not None and given.group("bare") and (
            given.group("who").lower() in lexicon.DETERMINERS or
            given.group("who").endswith(("'s", "\u2019s"))):
        given = None  # "The plasters in the cabinet", "Ken's football boots": one thing
    given_to: str | None = None
    purpose = re.search(r"\bfor (?P<who>(?:(?:Professor|Prof\.?|Dr\.?|Mr\.?|Mrs\.?|Ms\.?)\s+)?"
                        r"[A-Z][\w'-]*|him|her|them|(?:my|our) [\w'-]+)"
                        r"(?:\s+on (?:the )?\w+(?: floor)?)?(?=$|\s+(?:from|out of|at)\s)", rest)
    someone = _FOR_SOMEONE_AT.search(rest) if purpose is None else None
    if someone is not None and concept in {"take", "bring", "deliver"} and \
            lexicon.names_person(someone["who"].split(" at ")[0]):
        # "get a juice from the fridge for whoever is at the TV": handed to them, not put
        # down at the TV
        given_to = someone["who"]
        head = head.replace(someone.group(0), "").strip() or head
        rest = rest.replace(someone.group(0), "").strip()
        c = Clause(c.concept, c.verb, rest, w.places)
    elif purpose is not None and is_person(purpose.group("who"), w.places) and \
            concept in {"take", "bring", "deliver"}:
        # "take @drink@ out of the fridge for Kurotobi": Kurotobi gets it
        given_to = purpose.group("who")
        head = re.sub(rf"\s+for {re.escape(given_to)}(?:\s+on (?:the )?\w+(?: floor)?)?"
                      rf"(?=$|\s+(?:from|out of|at)\s)", "", head)
    if given is not None and concept in {"deliver", "bring", "take"} and (
            given.group("who").lower() in _PERSON_PRONOUNS or
            is_person(given.group("who"), w.places)):
        # "give him @drink@", "bring Mum a sparkling water": the first object is who gets it
        given_to = given.group("who")
        if given_to.lower() in _PERSON_PRONOUNS:
            given_to = w.recipient(given_to)
        head = given.group("obj")
    several = [h.strip() for h in re.split(r"\s+and\s+", head)] if " and " in head else []
    items = several if several and (all(
        VARIABLE.fullmatch(h) or re.match(r"^(?:the|a|an|some|my|two|three)\s", h, re.IGNORECASE)
        for h in several) or not w.names_whole(head, False) and all(
            len(w.homes(h)) == 1 and re.fullmatch(r"(?-i:[a-z])[\w'-]*", h) for h in several[:1])
        and all(len(w.homes(h)) == 1 for h in several)) else [head]
    # "get me cookies and a cola": each kept in its own store ("mac and cheese", kept as one,
    # is one thing)
    if len(items) == 1 and not VARIABLE.search(head) and any(
            _may_describe(w, h) and w.stocked(h) is None for h in several[1:]):
        raise Unparsed("a word that may say what the thing is like")  # "a coffee, black"
    w.state.giving = given_to
    for i, item in enumerate(items):  # "give me @drink@ and @snack@": one trip for each
        if i:
            w.flush()
            if src is None and w.stocked(w.thing(item)) is None:
                if not VARIABLE.fullmatch(item) or w.state.got_at is None:
                    raise Unparsed("where to get it is not said")  # "a yogurt and a spoon"
                w.go(w.state.got_at)  # "@drink@ and @drink2@": the next from where the last was
        _pick_and_pass(w, c, concept, verb, item, src, dest, to_me, given_to, recipient_text)
    w.state.giving = None


_FOR_SOMEONE_AT = re.compile(
    r"\s*\bfor\s+(?P<who>(?:the|a|an)\s+(?:[\w-]+\s+)?(?:person|man|woman|guy|lady|boy|girl|"
    r"visitor|guest|kid|child|resident|patient|gentleman|one)(?:\s+(?:who(?:'s|\s+is)\s+)?"
    r"(?:sitting|standing|waiting|lying|working))?\s+(?:at|in|on|by|near|in front of)\s+"
    r"(?:the|my|our|room)\s+[\w' -]+?)\s*$", re.IGNORECASE)
"""A person the thing is for, said by where they are ("for the man at the TV")."""


def _may_describe(w: Writer, word: str) -> bool:
    """Whether ``word``, listed with a thing ("a coffee, black"), may say what the thing is like
    rather than name a second one: one bare word, no verb, nothing a shop sells."""
    return re.fullmatch(r"[a-z][\w-]*", word) is not None and verb_of(word) is None and \
        word not in lexicon.UNCOVERED_VERBS and w.stocked(word, shops=True) is None


_PARTICIPLE = (r"(?:\w+ed|done|seen|eaten|had|been|got|gotten|taken|made|written|read|heard|"
               r"brought|bought|left|lost|found|put|gone)")
_HAS_DONE = frozenset({"got", "gotten", "gone", "been", "had", "left", "arrived", "won", "lost",
                       "come"})
"""Participles that say what someone has done with no object after ("he's left")."""
_AN_OBJECT = (r"(?:the|a|an|his|her|their|your|my|our|some|it|them|him|me|us|this|that|these|"
              r"those)\b|@")
"""How a participle's object opens ("she's lost her keys"): then "has", not "is"."""
_STATES = (r"(?:tired|bored|finished|done|interested|worried|scared|excited|married|engaged|"
           r"stressed|annoyed|surprised|pleased|tied up|booked|stuck|locked|delayed|needed|wanted)")
"""Participles that say how someone is ("she's tired"), not what they have done."""
_ASKED = re.compile(
    r"^(?P<who>he|she|they)(?:(?P<be>'s|\s+is|'re|\s+are)|(?P<aux>'d|\s+would|\s+can|\s+could|"
    r"\s+will|'ll|\s+should)|\s+(?P<have>has|have)(?=\s+" + _PARTICIPLE + r"\b)|"
    r"\s+(?P<past>\w{3,}ed|went|saw|took|ate|drank|gave|wrote|came|rang|got|bought|made|found|"
    r"forgot|heard|read|sent|told|left|paid|met|lost|brought|did|put|hid|kept)(?=\s)|"
    r"\s+(?P<verb>wants?|needs?|likes?|has|"
    r"have|knows?|thinks?|fancies|fancy|remembers?|minds?))\s+(?P<rest>.+)$", re.IGNORECASE)
_PARTICIPLES = {"went": "gone", "saw": "seen", "took": "taken", "ate": "eaten", "drank": "drunk",
                "gave": "given", "wrote": "written", "came": "come", "rang": "rung", "did": "done"}
_AUX = {"'d": "would", "would": "would", "can": "can", "could": "could", "will": "will",
        "'ll": "will", "should": "should"}
_BASE = {"has": "have", "fancies": "fancy"}


_YOU_VERB = {"is": "are", "was": "were", "has": "have", "does": "do", "doesn't": "don't",
             "isn't": "aren't", "wasn't": "weren't", "hasn't": "haven't"}
_YOU_FORM = {"he": "you", "she": "you", "he's": "you're", "she's": "you're", "he'll": "you'll",
             "she'll": "you'll", "he'd": "you'd", "she'd": "you'd", "him": "you", "his": "your",
             "hers": "yours", "himself": "yourself", "herself": "yourself"}
_NOT_A_NOUN = frozenset({"to", "for", "at", "in", "on", "with", "from", "and", "or", "but", "that",
                         "if", "when", "too", "again", "now", "back", "up", "down", "soon",
                         "is", "are", "was", "were", "will", "has", "had", "can", "could",
                         "should", "would", "must", "might", "may", "does", "did", "here",
                         "there", "today", "tomorrow", "yet", "already", "first", "later",
                         "anything", "something", "nothing", "everything", "one", "any",
                         "after", "before", "until", "tonight", "once", "while", "because",
                         "so", "as", "about", "off", "out", "over", "by", "tomorrow's"})
"""Words after "her" that show it is not a possessive ("the delivery for her is waiting", "bring
her anything")."""


_GROUP = re.compile(r"(?:the|my|our|your)\s+(?:kids|children|boys|girls|guests|visitors|students|"
                    r"team|staff|family|twins|grandkids|grandchildren|lads|guys|folks)",
                    re.IGNORECASE)
"""A group told something together ("tell the kids ..."): "they" in the message is them."""
_THEY_YOU = {"they": "you", "them": "you", "their": "your", "theirs": "yours",
             "themselves": "yourselves", "they're": "you're", "they'll": "you'll",
             "they'd": "you'd", "they've": "you've"}


def _to_group(said: str) -> str:
    """``said`` to a group: "they", "their", "them" are the group ("tell the kids to wash their
    hands": "wash your hands"), unless another group the message names may be meant."""
    words = said.split()
    out = []
    for k, word in enumerate(words):
        core = word.rstrip(",.!?;:")
        low = core.lower()
        others = [w for w in words[:k] if re.fullmatch(r"[a-z]{3,}s", w.strip(",.!?").lower())
                  and w.lower() not in {"is", "was", "has", "does", "this", "us", "yes"}]
        if low in _THEY_YOU and not others:
            swapped = _THEY_YOU[low]
            out.append((swapped.capitalize() if core[:1].isupper() else swapped) +
                       word[len(core):])
            continue
        out.append(word)
    return " ".join(out)


def _to_hearer(said: str, hearers: list[str]) -> str:
    """``said`` as said to its hearer: "tell Inaba he has a visitor" says "you have a visitor",
    "tell Mum Ken broke her vase" "... your vase". A pronoun stays as said where someone else
    the message names may be meant, or where the message is for several people."""
    spoken_to = re.search(r"\b(?:you|your|yours|yourself|you're|you'll|you'd|you've)\b", said,
                          re.IGNORECASE) is not None  # before "Ken's desk" below becomes "your"
    if len(hearers) == 1:  # "tell Nakanishi the laptop is on his desk", his read as whose
        said = re.sub(rf"\b{re.escape(hearers[0])}(?:'s|\u2019s)(?=\s)", "your", said)
    if len(hearers) == 1 and _GROUP.fullmatch(hearers[0]) and not re.search(
            r"\b(?:you|your|yours|yourselves|you're|you'll)\b", said, re.IGNORECASE):
        return _to_group(said)
    if len(hearers) != 1 or spoken_to:
        return said  # "tell Ken I'll call you": "you" is Ken already
    hearer = hearers[0]
    if re.search(r"\b(?:she|her|hers|herself|she's|she'll|she'd)\b", said, re.IGNORECASE) and \
            re.search(r"\b(?:he|him|his|himself|he's|he'll|he'd)\b", said, re.IGNORECASE) and \
            lexicon.may_be("her", hearer) and lexicon.may_be("him", hearer) and \
            not re.search(r"\b(?-i:[A-Z])[a-z]", said[1:]):
        # "tell Ken that she is waiting for him": the hearer is one of them, and who the
        # other is, the message does not say
        raise Unparsed("which of he and she the hearer is")
    heard = {lexicon.person_key(hearer)}
    words = said.split()
    out: list[str] = []
    others: list[str] = []  # whom the message named before this word, whom it may stand for
    turned: set[str] = set()  # "her" and "him": the pronouns said of the hearer so far
    for k, word in enumerate(words):
        if k:
            others = others + [name for name in re.findall(r"[A-Za-z][\w-]*", words[k - 1])
                               if _a_name(name, heard)]
        object_form = word.lower() == "him" or word.lower().rstrip(",.!?") in {"him", "her"} and (
            k + 1 >= len(words) or word[-1] in ",.!?" or words[k + 1].lower() in _NOT_A_NOUN)
        candidates = others
        if object_form and others:
            # "Grandma needs her", "Mum is looking for her": not the subject of its own clause
            start = max([j + 1 for j in range(k) if words[j].lower() in {"that", "and", "but",
                                                                         "so", "because"}
                         or words[j].endswith(",")] or [0])
            while start + 1 < k and words[start].lower() in lexicon.DETERMINERS:
                start += 1  # "his dad will pick him up": the subject is "dad"
            subject = words[start].strip(",.!?") if start < k else ""
            candidates = [o for o in others if o.lower() != subject.lower()]
        core = word.rstrip(",.!?;:")
        tail, low = word[len(core):], core.lower()
        pronoun = "her" if low in {"her", "hers", "herself", "she", "she's", "she'll", "she'd"} \
            else "him"
        if (low in _YOU_FORM or low == "her") and lexicon.may_be(pronoun, hearer) and not any(
                lexicon.may_be(pronoun, other) for other in candidates):
            after = words[k + 1].lower().strip(",.!?;:") if k + 1 < len(words) else ""
            later = words[k + 2].lower() if k + 2 < len(words) else ""
            if low in {"he's", "she's"} and re.fullmatch(_PARTICIPLE, after) and (
                    re.match(_AN_OBJECT, later) is not None or
                    after in _HAS_DONE and not re.fullmatch(_STATES, after)):
                low_out = "you've"  # "she's got a parcel", "he's left": has; "he's grounded": is
            elif low == "her":
                low_out = "your" if after and not tail and after not in _NOT_A_NOUN and \
                    after not in lexicon.DETERMINERS else "you"  # "bring her a coffee": you
            else:
                low_out = _YOU_FORM[low]
            turned.add(pronoun)
            if len(turned) > 1:
                # "tell Nakanishi that she is waiting for him": she or he, the hearer is one
                raise Unparsed("which of he and she the hearer is")
            out.append((low_out if core[:1].islower() or k else low_out.capitalize()) + tail)
            continue
        if out and out[-1].lower().rstrip(",.!?;:") == "you" and words[k - 1].lower() in \
                {"he", "she"}:
            if low in _YOU_VERB:
                out.append(_YOU_VERB[low] + tail)
                continue
            if re.fullmatch(r"[a-z]{3,}(?:ches|shes|sses|xes)", low):
                out.append(low[:-2] + tail)  # "she watches" -> "you watch"
                continue
            if re.fullmatch(r"[a-z]{2,}[^su]s", low):
                out.append(low[:-1] + tail)  # "he needs" -> "you need"
                continue
        out.append(word)
    return " ".join(out)


_SENDER = re.compile(r"\b(?:I|I'm|I'll|I'd|I've|me|my|mine|myself)\b", re.IGNORECASE)
_ROBOT_SAYS = re.compile(
    r"^(?P<you>you'll|you will|you're|you are|you've|you have|you can't|you cannot|you can|"
    r"you won't|you(?=\s+(?:just\s+)?(?:\w+ed|found|got|took|brought|left|saw)\b))"
    r"(?!\s+welcome\b)(?!.*\byour(?:s|self)?\b)", re.IGNORECASE)
"""A message said of the robot ("tell Inoue you'll be right back"), the sender naming no one
else who speaks: the robot says it of itself; not one that goes on with "your" ("you need to
take your pills" is said to the hearer)."""
_ROBOT_DOING = re.compile(r"\s+(?:(?:just|almost|nearly|still)\s+)?(?:on (?:my|your|the|its) "
                          r"way|coming|going|here|back|bringing|getting|running|heading|fetching|"
                          r"taking|buying|carrying)\b", re.IGNORECASE)
"""What "you're" goes on with where the robot says it of itself ("tell Ken you're on your
way", "you're bringing the parcel")."""
_SELF = "robotself"
"""The robot's own "I" while a message is turned round: no word of the sender's."""
_ROBOT_FORM = {"you'll": "I'll", "you will": "I will", "you're": "I'm", "you are": "I am",
               "you've": "I've", "you have": "I have", "you can't": "I can't",
               "you cannot": "I cannot", "you can": "I can", "you won't": "I won't", "you": "I"}


def _from_sender(message: str) -> str:
    """A message with the sender's own "I" or "me" in it, passed on as theirs: the robot
    saying "I'm running late" in its own voice would tell the hearer something else. (The
    sender's name is not known to the parser; "the person who sent me" says whose words.)"""
    bare = message.strip('"\u201c\u201d')
    opens = message.startswith(('"', "\u201c"))
    quoted = opens and message.endswith(('"', "\u201d"))
    unquoted = re.sub(r'"[^"]*"|\u201c[^\u201d]*\u201d', " ", message)
    if not _SENDER.search(bare if quoted else unquoted):
        return message  # 'tell Mum that Ken said "I'll be late"': Ken's "I"
    signed = _signed_by_sender(bare)
    if signed is not None:
        return signed  # "tell Inoue hello from me"
    words = message if opens else f'"{message}"'
    return f"a message from the person who sent me: {words}"


def _signed_by_sender(said: str) -> str | None:
    """Words said "from me" with no other word of the sender's ("hello from me"), as the
    sender's: "hello from the person who sent me"; None otherwise."""
    signed = re.fullmatch(r"(?P<said>.+?)\s+from\s+(?:me|us)[.!]?", said, re.IGNORECASE)
    if signed is None or _SENDER.search(signed["said"]):
        return None
    return f"{signed['said']} from the person who sent me"


_WH = re.compile(r"^(?P<wh>what time|what|where|when|why|which [\w-]+|who|how much|how many|how "
                 r"long|how)\s+(?P<rest>.+)$", re.IGNORECASE)


_ASKED_FOR = re.compile(r"(?:his|her|their|your)\s+(?:name|names|phone number|number|email|"
                        r"email address|address|room number|order|choice|birthday|age)",
                        re.IGNORECASE)
"""What a person is asked for by naming it ("ask the visitor their name")."""


def _wh_question(said: str, hearers: list[str]) -> str | None:
    """What "ask Ken where the stapler is" asks him: "Where is the stapler?"; "what he wants
    for dinner": "What do you want for dinner?"; None for any other form."""
    m = _WH.match(said.strip(" ?.!"))
    if m is None:
        return None
    wh, rest = m["wh"][0].upper() + m["wh"][1:], m["rest"]
    put = re.match(r"^(?P<np>.+?)\s+(?P<be>is|are|was|were)$", rest, re.IGNORECASE)
    if put is not None and not re.match(r"(?:he|she|they)\b", put["np"], re.IGNORECASE):
        # "where the stapler is", "when her appointment is": "When is your appointment?"
        return f"{wh} {put['be']} {_to_hearer(put['np'], hearers)}?"
    asked = _as_question(rest, hearers)
    alone = re.fullmatch(r"(?P<who>he|she|they)\s+(?P<verb>wants?|needs?|likes?|thinks?|"
                         r"knows?|means?|prefers?)", rest.strip(), re.IGNORECASE)
    if asked is None and alone is not None and len(hearers) == 1 and \
            lexicon.may_be(alone["who"], hearers[0]) and wh.lower() in {"what", "which", "who",
                                                                         "how much", "how many"}:
        verb = alone["verb"].lower()
        base = verb[:-1] if verb.endswith("s") and alone["who"].lower() != "they" else verb
        return f"{wh} do you {base}?"  # "what they want", asked the visitor: "What do you want?"
    if asked is None:
        return _inverted(wh, rest, hearers)
    # "what he wants for dinner" -> "Do you want for dinner?" -> "What do you want for dinner?"
    return f"{wh} {asked[0].lower()}{asked[1:]}"


_QUESTION_AUX = (r"(?:is|are|was|were|will|would|can|could|should|shall|may|might|must|has|have|"
                 r"had|do|does|did|isn't|aren't|wasn't|weren't|won't|wouldn't|can't|couldn't|"
                 r"shouldn't|hasn't|haven't|don't|doesn't|didn't)")
_SUBJECT = (r"(?P<np>(?:(?:the|a|an|my|his|her|their|our|this|that|these|those)\s+[\w'-]+"
            r"(?:\s+[\w'-]+){0,2}?|(?-i:[A-Z])[\w'-]+(?:'s\s+[\w'-]+)?|it|this|that|there))")
_AUX_LAST = re.compile(rf"^{_SUBJECT}\s+(?P<aux>{_QUESTION_AUX})\s+(?P<tail>.+)$", re.IGNORECASE)
_VERB_LAST = re.compile(rf"^{_SUBJECT}\s+(?P<verb>[a-z]+)\b(?P<tail>.*)$", re.IGNORECASE)


def _inverted(wh: str, rest: str, hearers: list[str]) -> str | None:
    """A reported wh-question about something other than its hearer, asked as a question:
    "when the printer will be fixed" -> "When will the printer be fixed?", "what time the meeting
    starts" -> "What time does the meeting start?", "how the experiment went" -> "How did the
    experiment go?"; "who is presenting" keeps its order. None for any other form."""
    if wh.lower() in {"who", "what"} and re.match(
            rf"(?:{_QUESTION_AUX}|'s|[a-z]+ed|[a-z]+[^su]s)\b", rest, re.IGNORECASE):
        return f"{wh} {_to_hearer(rest, hearers)}?"  # "who is presenting tomorrow"
    aux = _AUX_LAST.match(rest)
    if aux is not None:
        return f"{wh} {aux['aux'].lower()} {_to_hearer(aux['np'], hearers)} {aux['tail']}?"
    said = _VERB_LAST.match(rest)
    if said is None:
        return None
    verb, np, tail = said["verb"].lower(), _to_hearer(said["np"], hearers), said["tail"]
    if verb in lexicon.PAST_BASE:
        return f"{wh} did {np} {lexicon.PAST_BASE[verb]}{tail}?"
    if re.fullmatch(r"[a-z]{2,}(?:ches|shes|sses|xes|oes)", verb):
        return f"{wh} does {np} {verb[:-2]}{tail}?"
    if re.fullmatch(r"[a-z]+[^aeiou]ies", verb):
        return f"{wh} does {np} {verb[:-3]}y{tail}?"
    if re.fullmatch(r"[a-z]{2,}[^su']s", verb) and verb_of(verb) is None or verb in {
            "starts", "ends", "opens", "closes", "leaves", "arrives", "takes", "gets", "comes"}:
        return f"{wh} does {np} {verb[:-1]}{tail}?"
    return None


def _reported(said: str, hearers: list[str]) -> str:
    """A question about someone or something else than its hearer, in a form the questions
    above do not turn: asked as it was put ("ask Inoue whether Inaba is in": "Do you know
    whether Inaba is in?"), never said as the bare clause. Refused where the question speaks of
    the one who sent the robot ("whether I left my keys"): whose keys the robot cannot say."""
    if re.search(r"\b(?:i|me|my|mine|we|us|our|i'm|i've|i'd|i'll)\b", said, re.IGNORECASE):
        raise Unparsed("a question about the one who asked, to be put in the robot's words")
    asked = _to_hearer(said.strip(" ?.!"), hearers)
    if re.search(r"\b(?:you|your|yours|yourself)\b", asked, re.IGNORECASE):
        # "ask her if she slept well": about the hearer, in a form not turned above; "Do you
        # know if you slept well?" would ask something else
        raise Unparsed("a question to its hearer in a form the rules do not turn")
    return f"Do you know {asked}?"


def _direct_question(said: str, hearers: list[str]) -> str | None:
    """A question put to its hearer in the asker's words ("ask Grandma does she want her tea",
    "ask Nakanishi is the printer working"): asked as a question, to the hearer."""
    m = re.match(rf"^(?P<aux>{_QUESTION_AUX})\s+(?P<rest>.+?)[\s?.!]*$", said, re.IGNORECASE)
    if m is None:
        return None
    aux, rest = m["aux"].lower(), _to_hearer(m["rest"], hearers)
    if re.match(r"you\b", rest, re.IGNORECASE) and m["rest"].split()[0].lower() in {"he", "she"}:
        aux = _YOU_VERB.get(aux, aux)  # "does she want" -> "do you want"
    return f"{aux.capitalize()} {rest}?"


def _as_question(said: str, hearers: list[str]) -> str | None:
    """What "ask Mum if she wants tea" asks her, as asked: "Do you want tea?"; None when the
    question is not about its hearer in a form this reads ("if Ken is back"). Several hearers
    asked "if they ..." are each asked "... you ...?"."""
    m = _ASKED.match(said.strip(" ?.!"))
    if m is None:
        return None
    if len(hearers) > 1 and m["who"].lower() == "they":
        hearers = hearers[:1]  # each of them is asked
    elif len(hearers) != 1 or not lexicon.may_be(m["who"], hearers[0]) or \
            (m["who"].lower() == "they" and not lexicon.names_person(hearers[0])):
        return None
    if _names_someone(m["rest"], hearers) and re.search(r"\b(?:his|her|him|their|them)\b",
                                                         m["rest"], re.IGNORECASE):
        return None  # "ask Ken if he's seen Mum's keys and her bag": whose bag, not said
    rest = re.sub(r"\b(?:her|them|him)\b(?=\s+(?:a|an|the|some|this|that|these|those|anything|"
                  r"something|one|any)\b)", "you",
                  m["rest"], flags=re.IGNORECASE)  # "to bring her a blanket": to bring you
    rest = re.sub(r"\b(?:his|her|their)\b", "your", rest, flags=re.IGNORECASE)
    rest = re.sub(r"\b(?:him|them)\b|\bher\b(?=\s*$)", "you", rest, flags=re.IGNORECASE)
    if m["be"] and re.match(rf"{_PARTICIPLE}\b", rest, re.IGNORECASE) and \
            not re.match(rf"{_STATES}\b(?!\s+(?:the|a|an|his|her|their|your|my|some|this|that)\b)",
                         rest, re.IGNORECASE):
        return f"Have you {rest}?"  # "if he's seen the remote", "if he's done his homework"
    if m["be"]:
        return f"Are you {rest}?"
    if m["aux"]:
        return f"{_AUX[m['aux'].strip().lower()].capitalize()} you {rest}?"
    if m["have"]:
        return f"Have you {rest}?"
    if m["past"]:  # "whether he finished his homework": "Have you finished your homework?"
        past = m["past"].lower()
        return f"Have you {_PARTICIPLES.get(past, past)} {rest}?"
    verb = m["verb"].lower()
    base = _BASE.get(verb) or (verb[:-1] if verb.endswith("s") else verb)
    return f"Do you {base} {rest}?"


def _names_someone(message: str, hearers: list[str]) -> list[str]:
    """Whom ``message`` names besides ``hearers`` (a capitalised name, or a word for a person:
    "Ken is coming down", "the plumber is here")."""
    heard = {lexicon.person_key(h) for h in hearers}
    return [word for word in re.findall(r"[A-Za-z][\w-]*", message) if _a_name(word, heard)]


def _a_name(word: str, heard: set[str]) -> bool:
    """Whether ``word`` names a person other than those ``heard`` (see ``_names_someone``)."""
    if word in lexicon.NOT_NAMES or lexicon.person_key(word) in heard:
        return False
    return (word[0].isupper() and not word.isupper() and word.lower() not in
            lexicon.FUNCTION_WORDS and verb_of(word) is None) or \
        word.lower() in lexicon.PERSON_NOUNS


_HANDED_ON = re.compile(r"^(?:put|place|set|leave|drop|give|deliver|hand|bring|take|carry|"
                        r"hang|lay|store|throw|toss|dump|chuck|bin)\s+(?:it|them|this|that|those|"
                        r"these)\b", re.IGNORECASE)
"""The next clause does something with what this one gets ("... and take it to his room")."""
_THEIR_ROOM = re.compile(rf"^{lexicon.OWN_ROOM}$")
"""Someone's own room or desk: a thing brought there is brought to them."""


def _pick_and_pass(w: Writer, c: Clause, concept: str, verb: str, head: str, src: Span | None,
                   dest: Span | None, to_me: bool, given_to: str | None,
                   recipient_text: str | None) -> None:
    """Get one thing of a bring / take / deliver (unless held), then hand it over or put it
    down: the robot carries one thing at a time."""
    thing = w.thing(head or "it")
    handed_on = _HANDED_ON.match(w.state.next) is not None
    locatives = [sp for sp in c.spans if sp.prep in _LOCATIVE and sp.prep not in
                 {"from", "out of", "off"}]
    for_someone = recipient_text is not None and dest is not None and \
        dest.text.lower() in recipient_text.lower() and \
        is_person(person_and_place(recipient_text, c)[0], w.places)
    if given_to is not None and src is None and dest is not None and dest.prep != "to" and \
            w.state.holding != thing and re.match(r"(?:a|an|some)\s|@", head, re.IGNORECASE) and \
            w.stocked(thing) is not None:
        # "bring Mum a cola in the garden": any cola, from where colas are kept, to Mum, who
        # is in the garden (not "the book in the living room": that book is there)
        w.pick(thing, None)
        w.state.person_here = False
        w.hand(given_to, dest.text)
        return
    if (given_to is not None or to_me) and src is None and dest is not None and \
            dest.prep in {"in", "at", "on"} and w.state.holding != thing and \
            re.match(r"(?:a|an|some)\s", head, re.IGNORECASE) and not w.is_store(dest.text) and \
            not w.is_shop(dest.text) and \
            lexicon.kind_of(thing) is not None:
        if to_me and w.stocked(thing) is not None:
            # "bring me a cup of milk in the living room": from the fridge, to me there
            w.pick(thing, None)
            w.go(dest.text)
            w.emit(w.verb("pass").verb)
            w.let_go()
            return
        raise Unparsed("where to get it, or where the one it is for is")  # "bring Mum a cup
        # of tea in the garden": no tea is kept there
    if src is None and dest is not None and dest.prep not in {"to", "into", "onto"} and \
            w.state.holding != thing \
            and not for_someone:  # "to the person at the TV desk": where they are, not it
        to_someone = recipient_text is not None and \
            is_person(person_and_place(recipient_text, c)[0], w.places)
        if to_me or handed_on or to_someone or concept not in {"bring", "take"}:
            src, dest = dest, None  # "bring me the book on the table": where it is
        elif len(locatives) > 1:
            # "take the box on the table to the door", "... on the table on the shelf"
            src, dest = locatives[0], locatives[-1]
        elif concept == "take" and verb in {"take", "move", "carry"}:
            pass  # "take the book on the table" is read as taking it there
        else:
            src, dest = dest, None
    if w.state.holding != thing:
        w.pick(thing, src.text if src else None)
    if given_to is not None and handed_on:
        w.state.recipient = given_to  # "get him @food@ and take it up to his room": there
        return
    if given_to is not None:
        w.state.person_here = False
        w.hand(given_to, None)
        return
    if concept == "take" and not to_me and dest is None and recipient_text is None:
        collected = src is not None and verb.lower() in {"pick up", "collect", "fetch", "pick"} \
            and (re.match(r"^(?:my|our)\s", head, re.IGNORECASE) is not None or
                 w.is_shop(src.text))
        if not handed_on and (verb.lower() in {"get", "grab"} or collected) and \
                not w.state.next.strip(" .,;:!?"):
            # "get a cola from the fridge", "pick up my printout from the lab printer", "pick
            # up some milk from the corner shop", said last: for the asker
            w.state.pending = True
        return
    if handed_on and dest is None and recipient_text is None:
        return
    if to_me:
        w.hand(None, None)
        return
    if recipient_text is not None and (dest is None or dest.prep != "to" or
                                       recipient_text.lower().find(dest.text.lower()) > 0):
        who, room = person_and_place(recipient_text, c)
        owner = re.match(r"^(?:the\s+)?(?P<who>(?-i:[A-Z])[\w-]*)(?:'s|\u2019s)\s", head)
        if who.lower() in {"him", "her"} and owner is not None and \
                is_person(owner["who"], w.places) and lexicon.may_be(who, owner["who"]):
            # "bring Grandma's phone from Ken's room to her": back to its owner, unless the
            # one found before may be meant as well
            earlier = w.state.person  # met, not only the owner of a place gone to
            met = earlier is not None and "find_person" in w.state.actions and any(
                step.startswith(w.verb("find_person").verb) and earlier in step
                for step in w.state.steps)
            if met and earlier is not None and lexicon.person_key(earlier) != \
                    lexicon.person_key(owner["who"]) and lexicon.may_be(who, earlier):
                raise Unparsed("whom the pronoun means")
            who = owner["who"]
        if src is not None and room is not None and room.lower() == src.text.lower():
            room = None  # "to Grandma from the pantry": where it comes from, not where she is
        if is_person(who, w.places):
            w.hand(who, room)
            return
        if dest is None and who.lower() not in _ME:
            # "bring it to the meeting room": a place the world may not know; the checker
            # refuses an unknown one rather than the plan quietly going elsewhere.
            w.hand(who if who.lower().startswith(_DETERMINERS) or _THEIR_ROOM.match(who)
                   else f"the {who}", None)
            return
    if dest is not None:
        who, room = person_and_place(dest.text, c)
        if room is not None and who.split()[0].lower() in _DETERMINERS and \
                is_person(who, w.places):
            w.hand(who, room)  # "to the guy sitting in front of the TV"
            return
        owner = _THEIR_ROOM.match(dest.text)
        if owner is not None and dest.prep == "to" and concept in {"bring", "take"} and \
                verb.lower() in {"bring", "take", "carry", "run", "fetch"} and \
                is_person(owner.group("who"), w.places) and \
                lexicon.person_key(owner.group("who")) not in w.request.absent:
            w.hand(owner.group("who"), dest.text)  # "take it up to Ken's room": to Ken, there
            return
        w.hand(dest.text, None)
        return
    if concept == "deliver":
        w.hand(None, None)
    elif concept == "bring":
        w.state.pending = True


def _count(w: Writer, c: Clause, text: str) -> None:
    """"tell me how many drinks there are on the counter": go, count, come back, tell."""
    body = re.sub(r"^count\s+", "", text, flags=re.IGNORECASE)
    if "?" in body.rstrip("?"):
        raise Unparsed("a question, then more")  # "How many people in 73A3? count them"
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
        if doing:  # "how many chairs are in room 73A3": "in room 73A3" is where, not doing
            doing = re.sub(rf"^(?:on|in|at|inside)\s+{re.escape(where.text)}\b.*$", "", doing,
                           flags=re.IGNORECASE).strip()
        if doing:
            what = f"{what} {doing}"
    what = re.sub(r"\s+(?:there are|are there)$", "", what.strip())
    if not what or what.lower() in {"count", "it", "them", "again"}:
        if w.state.steps and w.state.steps[-1].startswith(w.verb("count").verb):
            return  # "how many chairs are in the lab, you count": the count said already
        raise Unparsed("count what")
    there = re.search(r"\s+(?:in there|over there|there|here)$", what, re.IGNORECASE)
    if there is not None and where is None:
        if w.state.here is None:
            raise Unparsed("'there' with no place said before")
        what = what[: there.start()]  # "go to the pantry and count the cans there": the cans
    if re.match(r"(?:are|is|were|was)\b", what, re.IGNORECASE):
        raise Unparsed("how many of what")  # "check the lunch sets, tell me how many are left"
    if re.fullmatch(r"(?:there (?:are|is)|are there|(?:of )?them|(?:of )?those)", what,
                    re.IGNORECASE):
        # "count the cups and tell me how many there are": the count just made, reported
        if not w.state.steps or not w.state.steps[-1].startswith(w.verb("count").verb):
            raise Unparsed("how many of what")
        w.report("how many there are")
        return
    w.go(where.text if where else None)
    w.emit(f"{w.verb('count').verb} the {strip_det(what)}")
    if re.match(r"^(?:tell|say|report|check|see|find out|work out|let me know|how)\b", text,
                re.IGNORECASE):
        w.report("how many there are")


_EVERYONE = frozenset({"everyone", "everybody", "all", "everyone here", "everybody here",
                       "all of them", "them all"})
"""Hearers who are no one person to find: the robot says it to whoever is here."""


def _said_last(w: Writer) -> str:
    """The words the plan said last, to say again ("... then say the same thing"); refused
    where there are none, or where they were turned for another hearer ("you have a visitor")."""
    say = f"{w.verb('say').verb} "
    said = [step[len(say):] for step in w.state.steps if step.startswith(say)]
    if not said:
        raise Unparsed("the same as what")
    if re.search(r"\b(?:you|your|yours)\b", said[-1], re.IGNORECASE):
        raise Unparsed("words said to another hearer")
    return said[-1]


_NOT_TOLD: tuple[tuple[str, re.Pattern[str], str], ...] = (
    # "tell Inaba the time"
    ("tell", re.compile(r"\S+(?:\s+(?-i:[A-Z])\S+)?\s+(?:the|what)\s+(?:time|date|day|weather)"
                        r"(?:\s+it\s+is)?[.!]?$", re.I), "a fact the robot would have to find out"),
    # "ask Inaba a question"
    ("ask", re.compile(r".*\b(?:a|one|some|a few|another|a couple of)\s+(?:quick\s+|small\s+)?"
                       r"(?:questions?|things?)[.!]?$", re.I | re.S), "asked a question not said"),
    # "tell Inaba the biggest snack"
    ("tell", re.compile(r"(?!.*\b(?:is|are|was|were|has|have|will|can|'s|'re)\b)\S+\s+(?:the\s+)?"
                        r"(?!(?:best|interest)\b)\w{3,}est\s+\w", re.I | re.S),
     "a thing to look at, told as a message"),
    # "..., and don't eat it yourself"
    ("tell", re.compile(r".*\b(?:don't|dont|do not|never)\b[^,;.]*\byourself\b", re.I | re.S),
     "what the robot is not to do, inside a message"),
    ("remind", re.compile(r"(?:me|us)\b", re.I),
     "a reminder for the one who asked, at a time the robot cannot wait for"),
    # "tell her twice, she's a bit deaf", "say it loud", "tell Kurotobi loudly that ...": how to
    # say it, which no skill keeps to, not words to say
    ("tell", re.compile(r"(?:\S+\s+)?(?:it\s+)?(?:twice|loud|loudly|louder|slowly|clearly|quietly|"
                        r"softly|gently|nicely|politely)(?=\s*(?:[,:.!;]|that\b|$))", re.I),
     "how to say it, not what to say"),
    ("say", re.compile(r"(?:it\s+)?(?:twice|loud|loudly|louder|slowly|clearly|quietly|softly|"
                       r"gently|nicely|politely)(?=\s*(?:[,:.!;]|that\b|$))", re.I),
     "how to say it, not what to say"),
    ("speak", re.compile(r"(?:up|twice|again|loud|loudly|louder|slowly|clearly|quietly|softly|"
                         r"gently|nicely|politely)\b", re.I), "how to speak, not what to say"),
    # "speak to Inoue (about the meeting)": whom to, but not the words ("speak to Inoue: ..."
    # says them)
    ("speak", re.compile(r"(?:to|with)\s+(?!.*(?::|\bthat\b))\S", re.I | re.S),
     "whom to speak to, not what to say"),
    # "..., and tell Grandma hers too": the words said to the one before, turned for her
    ("tell", re.compile(r"\S+(?:\s+(?-i:[A-Z])\S+)?\s+(?:(?:his|hers|theirs|yours|mine|ours|the "
                        r"same)\s+)?(?:too|as well|also)[.!]?$", re.I),
     "the words said to someone else, not said for this hearer"),
)
"""Messages the rules do not pass on, by the verb that says them: each a fact to find out, a
question not said, a thing to look at, what the robot itself is not to do, or words said only
of another hearer."""


def _tell(w: Writer, c: Clause, verb: str, rest: str) -> None:
    """tell me what is ..., tell me the pose of ..., say X to someone, say X."""
    if rest.strip().lower() in {"me", "us", "me about it", "me so"}:
        raise Unparsed("'tell me' with nothing to tell")  # never "Say me"
    for said_by, pattern, reason in _NOT_TOLD:
        if verb.lower() == said_by and pattern.match(rest):
            raise Unparsed(reason)
    if verb.lower() == "ask" and w.state.person_here and w.state.person and re.match(
            r"(?:how|what|when|where|why|which|who|whether|if)\b", rest, re.IGNORECASE):
        rest = f"{w.state.person} {rest}"  # "greet Grandma and ask how she's feeling": her
    counted = w.state.steps and "count" in w.state.actions and w.state.steps[-1].startswith(
        w.verb("count").verb)
    if counted and verb.lower() == "tell" and re.fullmatch(
            r"(?:me|us)\s+(?:the\s+(?:number|count|total|result|answer)|how many"
            r"(?:\s+there\s+(?:are|were))?|what you counted)[.!]?", rest.strip(), re.IGNORECASE):
        w.report("what you found")  # "count the people in 73A3 and tell me the number"
        return
    counted_for = re.fullmatch(
        r"(?P<who>(?!(?:me|us)\b)\S+(?:\s+(?-i:[A-Z])\S+)?)\s+(?:the\s+(?:number|count|total|result)|"
        r"how many(?:\s+there\s+(?:are|were))?|what you counted)[.!]?", rest.strip(),
        re.IGNORECASE) if counted and verb.lower() == "tell" else None
    if counted_for is not None and _hearer(w, counted_for["who"]):
        # "count the bottles in the fridge and tell Nakanishi the number": the count, to him
        w.state.person_here = False
        w.find_person(counted_for["who"])
        w.emit(f"{w.verb('say').verb} how many there are")
        return
    if verb.lower() == "say" and re.match(r"that\s+(?:the|a|an|it|he|she|they|we|i|you|"
                                          r"(?-i:[A-Z]))", rest, re.IGNORECASE):
        rest = rest[5:]  # "say that the package arrived": the words after "that"
    if verb.lower() == "say" and re.fullmatch(r"(?:the same(?: thing| message| words)?(?: again)?|"
                                              r"that again|it again)[.!]?", rest, re.I):
        # "go to Kurotobi's desk, say the meeting is at 3, then ... say the same thing"
        w.emit(f"{w.verb('say').verb} {_said_last(w)}")
        return
    said_to = re.match(r"^to\s+(?P<who>[^,;:\"\u201c]+?)(?:\s+that\s+|\s*:\s*)(?P<msg>\S.*)$",
                       rest, re.IGNORECASE) if verb.lower() in {"say", "speak"} else None
    if said_to is not None:  # "say to Nakanishi that ...", "say to him: ...": told, as tell
        verb, rest = "tell", f"{said_to['who']} that {said_to['msg']}"
    elif verb.lower() in {"say", "speak"} and re.match(
            r"^(?:to\s+(?:everyone|everybody|all)\s+(?:in|at)\s|(?:him|her|them)\s+\S)", rest,
            re.IGNORECASE):
        # 'say to everybody in 73A3 "lunch time"', "say him good night": told, as tell
        verb, rest = "tell", re.sub(r"^to\s+", "", rest, flags=re.IGNORECASE)
    alone = rest.strip(" ,.!?")
    if verb.lower() in {"tell", "ask", "remind"} and all(re.fullmatch(
            r"(?:(?:Professor|Prof\.?|Dr\.?|Mr\.?|Mrs\.?|Ms\.?)\s+)?[\w'-]+|(?:my|the) [\w'-]+",
            who) and _hearer(w, who) for who in re.split(r"\s*,\s*(?:and\s+)?|\s+and\s+", alone)):
        raise Unparsed("whom to tell, with nothing to tell them")  # "..., then tell Inaba"
    # "tell Inoue myself that ...": who would have told, not what
    rest = re.sub(r"^(?P<who>\S+(?:\s+\S+)?)\s+(?:myself|ourselves)\b", r"\g<who>", rest)
    everyone = re.match(r"^(?:everyone|everybody|all|anyone|anybody|(?:the\s+)?people|whoever"
                        r"(?:'s|\s+is)|the\s+(?:team|folks|guys|students|staff))\s+(?:(?:who\s+"
                        r"(?:is|are)\s+|working\s+|sitting\s+)?(?:in|at|on|by))\s+(?P<room>.+?)\s+"
                        r"(?:that\s+)?(?P<msg>(?:the|a|an|it|lunch|dinner|there|we|i|you|he|she|"
                        r"they|[A-Z][\w'-]*)\b.*)$", rest) if verb.lower() == "tell" else None
    someone = re.match(r"^(?P<who>the (?:person|man|woman|guy|lady|one)|someone|somebody)\s+"
                       r"(?:who is\s+|sitting\s+|standing\s+)?(?:at|in|by)\s+(?P<room>.+?)\s+"
                       r"(?:that\s+(?P<msg>.+)|(?P<how>to|if|whether)\s+(?P<tail>.+))$", rest,
                       re.IGNORECASE) if verb.lower() in {"tell", "ask"} else None
    present = re.match(r"^(?P<who>whoever(?:'s|\s+is)|everyone|everybody|anyone|anybody|all|"
                       r"the (?:person|people|one|ones))\s+(?:(?:who\s+(?:is|are)\s+)?(?:there|"
                       r"here|in there|around))\s+(?:that\s+)?(?P<msg>\S.*)$", rest,
                       re.IGNORECASE) if verb.lower() == "tell" else None
    if present is not None:  # "go to 31A and tell whoever is there that ...": there, now
        if w.state.here is None:
            raise Unparsed("'there' with no place said before")
        if not re.match(r"every|all|the people|the ones", present["who"], re.IGNORECASE):
            w.find_person("person")
        w.emit(f"{w.verb('say').verb} {_from_sender(present['msg'])}")
        return
    if someone is not None and someone["how"]:
        # "ask the person at the front door to wait in the hallway": there, then asked
        w.go(someone["room"])
        rest = f"{someone['who']} {someone['how']} {someone['tail']}"
        someone = None
    if someone is not None:  # "tell whoever is at Kurotobi's desk that ...": met there
        w.go(someone["room"])
        who = someone["who"].lower()
        w.find_person("person" if who in {"the person", "the one", "someone", "somebody"}
                      else who)  # whoever is there, not the one whose desk it is
        w.emit(f"{w.verb('say').verb} {_from_sender(someone['msg'])}")
        return
    if everyone is None and verb.lower() in {"say", "announce"}:
        # "announce in the lab that the pizza is here": there, the words after "that"
        everyone = re.match(r"^(?:in|at)\s+(?P<room>(?:the|room)\s.+?|\d+[A-Za-z][\w-]*)\s+that\s+"
                            r"(?P<msg>.+)$", rest, re.IGNORECASE)
    if everyone is not None:
        w.go(everyone.group("room"))  # "tell everyone in 73B2 that lunch is here": whoever is there
        w.emit(f"{w.verb('say').verb} {_from_sender(everyone.group('msg'))}")
        return
    text = f"{verb} {rest}"
    what = _WHAT_IS.match(rest) if rest.lower().startswith(("me what", "me which")) else None
    if rest.lower().startswith(("me what", "me which")):
        what = _WHAT_IS.match(rest[3:])
    if what is not None:
        where = c.place("on", "in", "at", "inside")
        thing = what.group("what")
        looked = w.state.steps and w.state.steps[-1].startswith(w.verb("observe").verb)
        if looked and re.fullmatch(r"(?:(?:in|on|inside)\s+)?(?:there|it|them|inside)", thing,
                                   re.IGNORECASE):
            w.report("what it is")  # "check the pantry and tell me what's in there"
            return
        if where is not None:
            thing = re.sub(rf"\s+(?:on|in|at|inside)\s+{re.escape(where.text)}.*$", "", thing,
                           flags=re.IGNORECASE)
        w.go(where.text if where else None)
        w.emit(f"{w.verb('observe').verb} {thing}")
        w.report("what it is")
        return
    info = _INFO_OF.match(text)
    if info is not None:
        who, room = person_and_place(info.group("who"), c)
        w.go(room)
        w.find_person(who)
        w.emit(f"{w.verb('observe').verb} their {info.group('info').split(' ', 1)[1]}")
        if info.group("me"):
            w.report("what you found out")
            return
        target = info.group("to")
        if target is None:
            raise Unparsed("told to nobody")
        sub = Clause("tell", "", target, w.places)
        who2, where2 = person_and_place(target, sub)
        w.state.person = None
        w.go(where2)
        w.find_person(who2)
        w.emit(f"{w.verb('say').verb} what you found out")
        return
    asked = re.match(r"^(?P<who>(?:(?!\s+to\s).)+?)\s+for\s+(?P<what>.+)$", rest, re.IGNORECASE)
    if asked is not None and verb.lower() == "ask" and _hearer(w, asked.group("who")):
        w.find_person(asked.group("who"))  # "ask the barista for an Americano"
        w.emit(f"{w.verb('say').verb} could I have {asked.group('what')}, please")
        return
    answer = re.match(r"^(?P<who>.+?)\s+(?:what|where|when|why|which|who|whose|how)\b"
                      r"(?!\s+(?:you|it is|it's)\b)", rest,  # "what you found": its report
                      re.IGNORECASE) if verb.lower() == "tell" else None
    if answer is not None and (answer["who"].lower() in _ME | {"us"} or _hearer(w, answer["who"])):
        # "tell the visitor where Inaba's desk is", "tell me what Ken is doing": an answer to
        # find out, never the question said aloud
        raise Unparsed("an answer the robot would have to find out")
    # "tell Kurotobi that the meeting moved", "tell Ken to turn his music down", "ask
    # Professor Inaba whether ...", "tell Inoue and Inaba that ...", "tell him the printer ..."
    met = _TOLD_AT.match(rest) if verb.lower() in {"tell", "ask", "remind"} and \
        re.match(_DESCRIBED_AT, rest) is None else None
    if met is not None and _hearer(w, met["who"]):
        spans = find_places(met["place"], w.places)
        if len(spans) == 1 and norm(spans[0].text) == norm(met["place"]):
            # "tell Mum in the garden that the guests have arrived": there, then told
            w.go(spans[0].text, again=True)
            w.state.person_here = False
            rest = f"{met['who']} {met['how']} {met['msg']}"
    told = _TOLD.match(rest)
    if told is not None and verb.lower() in {"tell", "ask", "remind"}:
        two = told.group("who").split()
        known = lexicon.person_key(told.group("who")) in w.request.people
        if len(two) == 2 and (not _hearer(w, told.group("who")) or not known and _hearer(
                w, two[1]) and two[1].lower() not in lexicon.TITLES) and _hearer(w, two[0]) and \
                two[0].lower().rstrip(".") not in {"uncle", "aunt", "auntie", "cousin"} | {
                    t.rstrip(".") for t in lexicon.TITLES}:
            # ("Uncle Bob", "Professor Inaba" are one; "Grandma Mum" is two, the world says)
            # "tell Mum Ken is home": Mum is told that Ken is home
            told = _TOLD.match(f"{two[0]} that {two[1]} {told.group('how') or ''}"
                               f"{told.group('msg')}")
            if told is None:
                raise Unparsed("whom to tell, and what")
        people = [p.strip() for p in re.split(r"\s+and\s+", told.group("who"))]
        if all(_hearer(w, p) for p in people):
            how = (told.group("how") or "").strip().lower()
            message = told.group("msg")
            handed = bool(w.state.steps) and w.state.steps[-1] == w.verb("pass").verb
            if (w.state.holding is not None or handed) and re.match(
                    r"(?:it's|it is|they're|they are|its)\s+(?:on|in|at|by|under|inside|next to)"
                    r"\s+(?!(?:me|us|the house)\b)", message, re.IGNORECASE):  # not "on me"
                # "buy a coffee for Inaba, then tell him it's on his desk": it is still held;
                # put there first, or handed over? Not said
                raise Unparsed("a message saying where the thing held is")
            there = None
            quoted = re.match(r"^[\"\u201c][^\"\u201d]+[\"\u201d]", message)
            if quoted is not None and message[quoted.end():].strip(" .!"):
                # 'tell Inoue "lunch is at noon" at her desk': the words, then where
                at = re.fullmatch(r"\s*,?\s*(?:at|in|by|on|near)\s+(?P<place>.+?)[.!]?",
                                  message[quoted.end():], re.IGNORECASE)
                if at is None:
                    raise Unparsed("words after the quotation")
                there, message = at["place"], quoted.group(0)
            if re.fullmatch(r"(?:nothing|anything)[.!]?", message, re.IGNORECASE):
                raise Unparsed("nothing to say")  # "tell Inoue nothing"
            if re.match(r"the same(?: thing| message| news)? (?:you|as|that) ", message,
                        re.IGNORECASE):
                raise Unparsed("the same as what")  # "the same thing you told Inaba"
            if re.fullmatch(r"(?:the same(?: thing| message| news)?|that too|the same again)"
                            r"[.!]?", message, re.IGNORECASE):
                # "then tell Nakanishi the same thing": the words said last, said again
                last_words = _said_last(w)
                for person in people:
                    w.state.person_here = w.state.person_here and len(people) == 1
                    w.find_person(person)
                    w.emit(f"{w.verb('say').verb} {last_words}")
                return
            along = re.fullmatch(r"(?:follow|come with|go with|come along with)\s+(?:you|the robot)"
                                 r"(?:\s+to\s+(?P<dest>.+?))?[.!]?", message, re.IGNORECASE) \
                if how == "to" else None
            if along is not None:  # "ask the visitor to follow you to room 31A": guided there
                if along["dest"] is None or len(people) != 1:
                    raise Unparsed("followed where?")
                w.find_person(people[0])
                w.emit(f"{w.verb('guide').verb} them to {along['dest']}")
                w.guided(along["dest"])
                return
            if not how and re.match(r"(?:at|in|on|by|near|from|inside|outside)\s+(?:the|my|our|"
                                    r"his|her|their|room)\b", message, re.IGNORECASE):
                raise Unparsed("where the hearer is, read as the message")  # "ask the person
                # at the lab door their name" said "at the lab door their name" to anyone
            earlier = w.state.person
            subject = re.match(r"(?P<p>he|she)(?P<be>'s|\u2019s|\s+is|\s+has|\s+was)?\s", message,
                               re.IGNORECASE) if how in {"that", ""} else None
            if subject is not None and earlier is not None and \
                    lexicon.person_key(earlier) not in {lexicon.person_key(p) for p in people} \
                    and lexicon.may_be(subject["p"], earlier) and earlier.lower() not in \
                    _PERSON_PRONOUNS:
                # "greet the visitor, then tell Kurotobi she has arrived": the visitor has
                who_was = earlier if earlier[:1].isupper() else f"the {strip_det(earlier)}"
                be = (subject["be"] or "").strip()
                be = " is" if be in {"'s", "\u2019s"} else f" {be}" if be else ""
                message = f"{who_was}{be} {message[subject.end():]}"
                how = "said"
            if not re.match(r"^[\"\u201c]", message):
                # "tell Ken to come here": here is where the sender is, not where Ken is told
                message = re.sub(r"\b(?P<v>come|get|go|walk|run|hurry|pop)"
                                 r"(?P<way>(?:\s+(?:back|over|down|up|right|straight))*)\s+here\b",
                                 r"\g<v>\g<way> to me", message, flags=re.IGNORECASE)
            if how == "to":
                message = f"please {_to_hearer(message, people)}"
            elif not how and re.match(r"not to\s", message, re.IGNORECASE):
                message = f"please don't {_to_hearer(message[7:], people)}"  # "not to come"
            elif how in {"whether", "if"} and verb.lower() == "tell":
                looked = w.state.steps and w.state.steps[-1].startswith(w.verb("observe").verb)
                if not looked:
                    raise Unparsed("told whether, with nothing looked at")
                message = "what you found"  # "check 73A3 and tell the guard whether it is
                # empty": what the look found, told to the guard
            elif how in {"whether", "if"}:
                message = _as_question(message, people) or (
                    _reported(f"{how} {message}", people) if verb.lower() == "ask"
                    else f"{how} {message}")
            elif not how and verb.lower() == "ask" and _WH.match(message):
                message = _wh_question(message, people) or _reported(message, people)
            elif not how and verb.lower() == "ask" and (
                    direct := _direct_question(message, people)) is not None:
                message = direct
            elif not how and verb.lower() == "ask" and _ASKED_FOR.fullmatch(message):
                # "ask the visitor his name": "What is your name?", never "your name"
                thing = _to_hearer(message, people)
                be = "are" if re.search(r"s$", thing) and not thing.endswith("ss") else "is"
                message = f"What {be} {thing}?"
            elif how in {"that", ""} and not re.match(r"^[\"\u201c]", message):
                robot = _ROBOT_SAYS.match(message) if len(people) == 1 and \
                    not _SENDER.search(message) else None
                if robot is not None and robot["you"].lower() in {"you're", "you are"} and \
                        not _ROBOT_DOING.match(message[robot.end("you"):]):
                    # "tell inoue you are the best", "tell Ken you're grounded": the hearer,
                    # or the robot ("you're on your way")? Not said
                    raise Unparsed("whom 'you are' means")
                if robot is not None:  # "tell Inoue that you will bring her lunch": I will
                    message = _ROBOT_FORM[robot["you"].lower()].replace("I", _SELF, 1) + \
                        message[robot.end("you"):]
                # "tell Inaba he has a visitor"; "that the meeting moved and that he
                # shouldn't wait": each part, without the second "that"
                message = ", and ".join(_to_hearer(part, people) for part in re.split(
                    r",?\s+and\s+that\s+", message, flags=re.IGNORECASE))
            if verb.lower() == "ask" and re.search(r"\b(?:some|any|one|ones|it|them)\?$", message,
                                                   re.IGNORECASE):
                # "... and ask Nakanishi if she wants some": some of what, the hearer cannot tell
                raise Unparsed("a question about a thing it does not name")
            named = _names_someone(message, people)
            message = _from_sender(message).replace(_SELF, "I")  # the robot's own "I"
            last = re.search(r"\bto\s+(?P<who>\S+(?:\s+\S+)?)$", message) or re.search(
                r"\bto\s.*\s(?P<who>\S+)$", message)  # "you need to come down and help your
            # Mum": the compiler would read "to ... Mum" as whom to say it to
            if last is not None and '"' not in message and (
                    last["who"].lower() in _PERSON_PRONOUNS | _ME or (
                    is_person(last["who"], w.places) and last["who"] not in lexicon.NOT_NAMES
                    and not lexicon.TIME.match(last["who"]))):
                message = f'"{message}"'  # "ask Mum to bring the cola to Ken": said to Mum
            if there is not None:
                w.go(there)
            for person in people:
                w.state.person_here = w.state.person_here and len(people) == 1
                described = re.match(_DESCRIBED_AT, person)
                if described is not None:  # "the man waiting by the 1F elevator": there
                    w.go(person[described.end():])
                    person = " ".join(person.split()[:2])
                if w.state.person_here and w.state.person is not None and \
                        lexicon.person_key(person) == lexicon.person_key(w.state.person):
                    pass  # "greet Grandma and ask how she's feeling": she was just found
                elif person.lower() not in _EVERYONE:  # "tell everyone ...": whoever is here
                    w.find_person(person)
                elif not w.state.steps or not w.state.steps[-1].startswith(w.verb("go").verb):
                    raise Unparsed("everyone, with nowhere said")  # not said to the air
                w.emit(f"{w.verb('say').verb} {message}")
            w.state.others_said = named
            return
    again = re.fullmatch(r"(?:it|that|the same(?: thing| words| message)?)(?: again)?\s+to\s+"
                         r"(?P<who>.+?)(?:\s+(?:too|as well|also))?[.!]?", rest, re.IGNORECASE) \
        if verb.lower() == "say" else None
    if again is not None:  # "say good night to Ken. Then say it to Grandma too": those words
        rest = f"{_said_last(w)} to {again['who']}"
    # "say the time to the person by the window", "tell Suzuki hello"; 'say "go to the lab"
    # to Inaba': not at a "to" inside the quotation
    found = re.match(r"^(?P<say>.+?) to (?P<who>.+?)"
                     r"(?: (?P<why>(?:for|about) .+|from (?:me|us)))?$",
                     mask_quotes(rest), re.IGNORECASE)
    m = {k: unmask(v) for k, v in found.groupdict().items() if v} if found is not None else None
    several = re.split(r"\s*,\s*(?:and\s+)?|\s+and\s+", m["who"]) if m is not None else []
    if m is not None and len(several) > 1 and all(
            is_person(p, w.places) and p.lower() not in _ME | _EVERYONE and _hearer(w, p)
            for p in several):
        for person in several:  # "say good morning to Nakanishi and Kurotobi": to each
            w.state.person_here = False
            w.find_person(person)
            w.emit(f"{w.verb('say').verb} {_from_sender(m['say'])}")
        return
    if m is not None and len(several) > 1:
        raise Unparsed("said to several, not each one a person the rules can find")
    if m is not None:
        sub = Clause("tell", "", m["who"], w.places)
        who, room = person_and_place(m["who"], sub)
        if who.lower() in _EVERYONE:
            w.go(room)  # "say good morning to everyone in room 73B2": whoever is there
            w.emit(f"{w.verb('say').verb} {m['say']}")
            return
        if is_person(who, w.places) and who.lower() not in _ME:
            w.go(room)
            w.find_person(who)
            why = f" {m['why']}" if m.get("why") else ""  # "thanks to Inoue for ..."
            why = re.sub(r"^ for (me|us)$", r" from \1", why)  # "say goodnight to Grandma for me"
            w.emit(f"{w.verb('say').verb} {_from_sender(m['say'] + why)}")
            return
    if re.match(r"^(?:me|us)\s+(?:whether|if)\s", rest, re.IGNORECASE):
        # "tell me whether the Fetch is plugged in": what to look at and where is for the
        # person to say; saying the question back to them would be another errand
        raise Unparsed("asked whether, with nothing said of what to look at")
    words = rest.split()
    if words and words[0].lower() in _ME and len(words) > 1:
        w.report(re.sub(r"^that\s+", "", " ".join(words[1:]), flags=re.IGNORECASE))
        return
    if words and words[0].lower() in {"him", "her", "them"} and verb.lower() in {
            "tell", "ask", "remind"}:
        raise Unparsed("told to someone not found")  # "tell him ..." with no him
    if not rest or re.fullmatch(r"(?:him|her|them\s+)?(?:nothing|anything)", rest, re.I):
        raise Unparsed("nothing to say")  # "tell Inoue nothing"
    if verb.lower() in {"tell", "ask", "remind"} and not w.state.person_here:
        raise Unparsed("told to no one the rules can name")  # not said to the air
    said_at = re.match(r"^(?P<say>.+?)\s+(?:in|at)\s+(?P<place>(?:the|room|my|our|"
                       r"(?-i:[A-Z])[\w-]+(?:'s|\u2019s))\s.+|\d+[A-Za-z][\w-]*)$",
                       mask_quotes(rest), re.IGNORECASE)
    all_quoted = said_at is not None and re.fullmatch(r"[\"\u201c][^\"\u201d]+[\"\u201d]",
                                                  unmask(said_at["say"]).strip()) is not None
    if said_at is not None and (all_quoted or not re.search(
            r"\b(?:is|are|was|were|will|be|'s|'re|can|could|should|would|must|may|might|has|"
            r"have|had|needs?)\b|'s\b", said_at["say"], re.IGNORECASE)):
        # 'say "hello everyone" in the lab', 'say "lunch is ready" in the 3F kitchen': there
        # (unquoted, "say the key is in the lab" is one message)
        w.go(unmask(said_at["place"]))
        spoken = unmask(said_at["say"]).strip()
        w.emit(f"{w.verb('say').verb} {spoken[1:-1] if all_quoted else spoken}")
        return
    if re.search(r"\s(?:at|to|for|in)\s+(?:each|both|every one|all)(?:\s+of\s+them)?[.!]?$", rest,
                 re.IGNORECASE):
        raise Unparsed("words said at each of several places")  # "say hi at each"
    w.emit(f"{w.verb('say').verb} {_signed_by_sender(rest) or rest}")  # "say goodnight from me"


def _go(w: Writer, c: Clause, verb: str, rest: str) -> None:
    """Go to the place the clause names."""
    span = c.place(*_LOCATIVE, direct=True)
    if span is not None and re.match(r"(?:and|then)\s+\S", rest[:span.start].strip(),
                                     re.IGNORECASE):
        raise Unparsed("words before the place")  # "go and see who is at the door": not a trip
    if span is not None:
        left = rest[span.end:].strip(" ,.!?")
        floor = lexicon.FLOOR.match(" " + left) if left else None
        if floor is not None and floor.end() == len(left) + 1 or \
                left.lower() in {"upstairs", "downstairs"} and c.spans[-1] is span:
            w.go(f"{span.text} {left}")  # "the kitchen on the 3rd floor", "... upstairs"
            return
        shopping = re.match(r"^for\s+(?P<things>(?!me\b|us\b).+)$", left, re.IGNORECASE)
        if shopping is not None and c.spans[-1] is span and "buy" in w.state.actions and \
                w.is_shop(span.text):
            # "pop down to the corner shop for bread and eggs": what to buy there
            w.go(span.text)
            _buy(w, Clause("buy", "buy", shopping.group("things"), w.places), "buy",
                 shopping.group("things"))
            if not w.state.next.strip(" .,;:!?"):
                w.state.pending = True  # said last: for the person who asked, as a fetch is
            return
        if left and not _HERE_WORDS.match(left) and c.spans[-1] is span:
            # "go to the study and see if the lamp is on": never read only half a clause
            raise Unparsed(f"words after the place: {left!r}")
        more = re.fullmatch(r"(?:and|then|and then)\s+(?:to\s+)?(?P<next>.+)", left, re.I)
        if more is not None and c.spans[-1] is not span and \
                more["next"].strip().lower() == c.spans[-1].text.lower():
            found = verb_of(w.state.next) if w.state.next else None
            if found is not None and found[0] in {"check", "observe", "count", "find"}:
                # "go to 73A1 and 73A2 and see if anyone's there": a look at each, not at the last
                raise Unparsed("a look after two places")
            w.go(span.text)  # "go to the printer and the fridge": both, in that order
            w.go(c.spans[-1].text)
            return
        if left and re.match(r"\d|(?:and|then)\b", left, re.IGNORECASE):
            raise Unparsed(f"words after the place: {left!r}")  # "Fetch dock 2 and ...": cut
        if re.search(r"\bfor (?:me|us)\b", left, re.IGNORECASE):
            w.state.pending = True  # "run to the Subway for me and get @food@": mine
        if re.search(r"\w\s+(?:next to|beside|behind|opposite|across from|near|close to|by)\s*$",
                     rest[:span.start], re.IGNORECASE):
            raise Unparsed("a place said by another beside it")  # "the room next to 73A3"
        owner = re.search(r"(?:^|\s)(?P<name>(?-i:[A-Z])[\w-]*(?:'s|\u2019s))\s*$",
                          rest[:span.start])
        if owner is not None:  # "Yamamoto's desk", no place the world knows: not "desk"
            w.go(f"{owner.group('name')} {span.text}")
            return
        w.go(span.text)
        return
    target = re.sub(r"^(?:to|into|inside|near|towards|toward)\s+", "", rest, flags=re.I)
    if re.match(r"(?:and|then)\s", target, re.IGNORECASE):
        raise Unparsed("a motion, then what is not read")  # "go and thank him"
    who = re.sub(r"\s+(?:on|at) the \w+ floor$|\s+on \d+f$", "", target, flags=re.I)
    if who and who.lower() not in _ME and lexicon.person_key(who) in w.request.people and \
            is_person(who, w.places):
        w.find_person(who)  # "go to Kurotobi": to where he is, and he is the one found
        return
    if verb.lower() == "come back" and target.lower() in {"up", "down", "in", "inside", "here",
                                                          "upstairs", "downstairs"}:
        target = ""  # "come back up": to the person, wherever that is
    if not target and verb.lower() in {"come back", "come here", "come"} or \
            re.sub(r"\s+to$", "", verb.lower()) in {"come back", "come"} and target.lower() in _ME:
        if w.state.holding is not None and not w.state.next.strip(" .,;:!?"):
            w.hand(None, None)  # "grab @drink@ and come back", last of all: it is for them
            return
        w.go(w.user_place)  # "buy @food@ and come back"
        return
    if target.lower() in _ME or re.fullmatch(
            r"back(?: (?:here|to me|to us))?|back up|back down", target, re.I) and \
            verb.lower().startswith("come"):
        w.go(w.user_place)  # "come back": to the person who asked
        return
    if not target or target.lower() in {"here", "there", "back", "forward", "left", "right",
                                        "ahead", "straight"} or " your " in f" {target} ":
        raise Unparsed("a motion without a place")
    floor = lexicon.FLOOR.fullmatch(f" on {target}") or re.fullmatch(
        r"(?:up|down)?stairs|the (?:top|ground) floor", target, re.IGNORECASE)
    if floor is not None and Clause("go", "", w.state.next, w.places).spans:
        return  # "pop down to 2F and pick up a lunch set at Subway": the next step says where
    w.go(target if target.lower().startswith(_DETERMINERS) else f"the {target}")


def _carry(w: Writer, c: Clause, verb: str, rest: str) -> None:
    """Bring, take or hand over a thing (see ``_fetch``)."""
    concept = c.concept
    _fetch(w, c, concept, verb.lower(), rest)


def _put(w: Writer, c: Clause, verb: str, rest: str) -> None:
    """Put a thing down somewhere."""
    head = c.head()
    if head.lower().startswith(("down", "it down")):
        head = "it"
    thing = w.thing(head or "it")
    src = c.place("from", "out of", "off")
    dest = c.place("on", "in", "into", "onto", "on top of", "inside", "at", "near", "next to",
                   "under", "beside", "behind", "to", "in front of")
    into = re.fullmatch(r"(?P<src>.+?)\s+(?P<prep>in|into|inside)\s+(?P<store>.+)", src.text,
                        re.IGNORECASE) if src is not None else None
    if into is not None and src is not None and w.is_store(into["store"]) and (
            dest is None or dest.text == src.text):
        # "put the milk from my desk in the fridge": from the desk, into the fridge (read as
        # one place, "my desk in the fridge")
        at = src.start + len(into["src"]) + 1
        src = Span(src.start, src.start + len(into["src"]), into["src"], src.prep, src.at)
        dest = Span(at + len(into["prep"]) + 1, at + len(into["prep"]) + 1 + len(into["store"]),
                    into["store"], into["prep"].lower(), at)
    said = re.search(rf"\b{_PUT_AT}\s+(?P<where>(?:the|a|an|my|your|our|his|her|their)\s+.+)$",
                     rest, re.IGNORECASE) if dest is None else None
    if dest is None and said is None and re.search(rf"\b{_PUT_AT}\s+\S", rest, re.IGNORECASE):
        raise Unparsed("put somewhere the rules cannot place")  # "leave it on it"
    if said is not None and head and verb.lower() in {"throw", "chuck", "toss", "dump"} and \
            rest.lower().startswith(head.lower()) and \
            len(head) > said.start():
        # "throw this can in the non-combustible trash": the can, put in a place said as the
        # map may not name it
        thing = w.thing(rest[: said.start()].strip() or "it")
    if w.state.holding != thing:
        # no store is guessed for a named thing: "put the cookies in the pantry" does not fetch
        # them from it; "put @drink@ on the table" fetches @drink@ from the one store of drinks,
        # and "put a can of cola on the table" one of the cans the fridge keeps
        any_one = re.match(r"(?:a|an|one|some|the)\s", head, re.IGNORECASE) is not None and \
            src is None  # "put the painkillers on my bedside table": from where they are kept
        store = w.stocked(thing) if VARIABLE.fullmatch(thing) or any_one else None
        w.pick(thing, src.text if src else None, stock=store is not None and (
            dest is None or norm(store) != norm(dest.text)))
    # "on the washing line", a place the world may not know: kept as said, so the checker
    # refuses it by name rather than the thing being put down wherever the robot is
    w.go(dest.text if dest else said.group("where") if said else None)
    if dest is not None and dest.prep.lower() in {"in", "into", "inside"} and \
            w.is_store(dest.text):
        # "put it in the fridge": opened, put inside, closed; not left in front of it
        w.emit(f"{w.verb('open').verb} {dest.text}")
        w.emit(f"{w.verb('place').verb} it in {dest.text}")
        w.emit(f"{w.verb('close').verb} {dest.text}")
        w.let_go()
        return
    w.emit(w.put_down())
    w.let_go()


def _find(w: Writer, c: Clause, verb: str, rest: str) -> None:
    """Look for a thing or a person."""
    concept = c.concept
    head = re.sub(r"^(?:me|us)\s+(?=\S)", "", c.head(), flags=re.IGNORECASE)  # "find me X"
    sought = re.search(r"\bfor\s+(?!(?:me|us)\b)(.+)$", rest, re.IGNORECASE)
    if concept == "find" and sought is not None:
        head = re.split(r"\s+(?:in|on|at|inside|near|under)\s+", sought.group(1))[0]
        if not c.place("in", "at", "on", "inside", "near", "under"):
            direct = c.place(direct=True)
            if direct is not None:
                w.go(direct.text)
    where = c.place("in", "at", "on", "near", "inside", "next to", "by", "beside", "under",
                    "behind", "in front of", "on top of")
    if concept == "meet" or is_person(head, w.places):
        w.go(where.text if where else None)
        w.find_person(head)
        return
    if not head:
        raise Unparsed("nothing to find")
    thing = w.thing(head)
    if where is None and w.state.context is not None and w.state.context[0] == thing and \
            w.state.context[1] is not None:
        w.go(w.state.context[1])  # "I left my mug in the kitchen, have a look for it": there
    else:
        w.go(where.text if where else None)
    w.emit(f"{w.verb('find').verb} {w.named(thing) if not thing.startswith('@') else thing}"
           if thing != head else f"{w.verb('find').verb} {head}")
    w.state.found = thing


def _find_to_lead(w: Writer, who: str, dest: str | None) -> None:
    """Find ``who`` to lead or follow them to ``dest``; refused where they would be looked
    for at their own place, which is where they are to be taken ("guide Grandma to her
    armchair": she is not there yet)."""
    went = len(w.state.steps)
    w.find_person(who)
    sought_home = any(step.startswith(f"{w.verb('go').verb} ") for step in w.state.steps[went:])
    if sought_home and dest is not None and re.match(
            rf"(?:his|her|their|{re.escape(who)}(?:'s|\u2019s))\s", dest, re.IGNORECASE):
        raise Unparsed("a person taken to their own place, looked for there")


def _accompany(w: Writer, c: Clause, verb: str, rest: str) -> None:
    """Follow or guide a person."""
    concept = c.concept
    head = c.head()
    src = c.place("from", "at", "in", "near", "by", "next to", "beside")
    dest = c.place("to", "into", "towards", "toward", "until", "up to")
    who = head or ("them" if w.state.person else None)
    if who is not None and who.lower() in _ME:
        who = None
    if concept == "guide" and dest is None:
        raise Unparsed("a guide without a destination")
    if who is not None and who.lower() in {"him", "her"} and w.state.person is None:
        raise Unparsed("a pronoun for nobody")  # "guide him to 73B2": whoever is in front?
    w.go(src.text if src else None)
    if who is not None and not (who.lower() in _PERSON_PRONOUNS and w.state.person is None):
        _find_to_lead(w, who, dest.text if dest else None)
    action = w.verb(concept)
    tail = f" to {dest.text}" if dest else ""
    if who is None:
        w.emit(f"{action.verb} me{tail}")
    else:
        w.emit(f"{action.verb} them{tail}")
        if dest is not None:
            w.guided(dest.text)


def _greet(w: Writer, c: Clause, verb: str, rest: str) -> None:
    """Greet a person."""
    who, room = person_and_place(rest, c)
    who = re.sub(r"\s+(?:there|here|again|please)$", "", who, flags=re.IGNORECASE)
    several = re.split(r"\s*,\s*(?:and\s+)?|\s+and\s+", who)
    if len(several) > 1:  # "say hi to Mum and Ken": each where they are, greeted
        if room is not None or not all(_hearer(w, p) and p.lower() not in _EVERYONE
                                       for p in several):
            raise Unparsed("greeted several, not each one a person the rules can find")
        for person in several:
            w.state.person_here = False
            w.find_person(person)
            w.emit(f"{w.verb('greet').verb} them")
        return
    w.go(room)
    if who.lower() not in _EVERYONE:  # "say hello to everyone": whoever is there
        w.find_person(who or "them")
    w.emit(f"{w.verb('greet').verb} them")


def _answer(w: Writer, c: Clause, verb: str, rest: str) -> None:
    """Answer a person's question."""
    m = re.match(r"^(?P<q>(?:the|a|an|their|his|her|my)?\s*(?:[\w'-]+\s+){0,2}?"
                 r"(?:question|quiz|riddle)s?)"
                 r"(?: (?:of|from) (?P<who>.+))?$", rest, re.IGNORECASE)
    whose = re.match(r"^(?P<who>(?-i:[A-Z])[\w-]+|the [\w-]+)(?:'s|\u2019s)\s+(?P<q>(?:[\w'-]+\s+)"
                     r"{0,2}?(?:question|quiz|riddle)s?)$", rest, re.IGNORECASE)
    visitor = re.match(r"^(?:a |the )?(?P<who>[\w-]+)(?:'s|\u2019s)\s+(?P<q>questions?)\s+"
                       r"(?:(?:down|up|over|out)\s+)?(?:at|in|by|near)\s+(?P<place>.+)$", rest,
                       re.IGNORECASE)
    if visitor is not None and lexicon.names_person(f"the {visitor.group('who')}"):
        # "answer a visitor's questions down at the 1F elevator hall"
        w.go(visitor.group("place"))
        w.find_person(f"the {visitor.group('who')}")
        w.emit(f"{w.verb('answer').verb} {visitor.group('q')}")
        return
    if whose is not None and is_person(whose.group("who"), w.places):
        # "answer Grandma's question": hers, where she is
        w.find_person(whose.group("who"))
        w.emit(f"{w.verb('answer').verb} {whose.group('q').strip()}")
        return
    if m is None:
        raise Unparsed("an answer without a question")
    if m.group("who"):
        who, room = person_and_place(m.group("who"), c)
        w.go(room)
        w.find_person(who)
    w.emit(f"{w.verb('answer').verb} {m.group('q').strip()}")


def _count_clause(w: Writer, c: Clause, verb: str, rest: str) -> None:
    """Count things ("how many ... are there")."""
    _count(w, c, f"{verb} {rest}".strip())


def _tell_clause(w: Writer, c: Clause, verb: str, rest: str) -> None:
    """Say something, or tell someone."""
    _tell(w, c, verb, rest)


def _observe(w: Writer, c: Clause, verb: str, rest: str) -> None:
    """Look at something and describe it."""
    head = c.head() or (c.spans[0].text if c.spans else "")
    where = c.place("in", "at", "on", "inside", "near", direct=True)
    if re.fullmatch(r"(?:what|which)(?:'s|\u2019s| is| are)?(?: there)?", head, re.I) and \
            where is not None:
        head = where.text  # "check what's in the fridge": a look at the fridge
    if re.fullmatch(r"who(?:'s|\u2019s| is| are)?(?: there)?", head, re.I) and where is not None:
        head = f"{head} {where.prep} {where.text}".replace("  ", " ")  # who is at the TV
    if not head:
        raise Unparsed("nothing to observe")
    if re.search(r"\band\b", head, re.IGNORECASE) and len(c.spans) >= 2:
        raise Unparsed("a look at two places")  # "check 73A1, then 73A2": the robot looked at
        # both from the first
    state = re.search(rf"{re.escape(head)}\s+(?P<state>off|on)\b", rest, re.IGNORECASE) if \
        re.search(r"\b(?:is|are|was|switched|turned)$", head, re.IGNORECASE) else None
    if state is not None:  # "check the light is off": off is what to see, not a particle
        head = f"{head} {state['state']}"
    said_after = re.search(rf"\b(?P<be>is|are)\s+(?P<st>(?:switched\s+|turned\s+)?"
                           rf"(?:{lexicon.STATES}))[.!?]?$", rest, re.I)
    if said_after is not None and not re.search(r"\b(?:is|are)\b", head, re.IGNORECASE):
        head = f"{head} {said_after['be']} {said_after['st']}"  # "the light in the bathroom
        # is off": how it should be, said after where
    whose = re.fullmatch(r"(?P<name>(?-i:[A-Z])[\w-]+)(?:'s|\u2019s| is)", head)
    if whose is not None and lexicon.person_key(whose["name"]) in w.request.people:
        w.go(where.text if where else None)  # "see if Mum's in the garden": looked for there
        w.find_person(whose["name"])
        return
    it = re.match(r"(?:it's|it\u2019s|it is|it was)\s", head, re.I)
    if it is not None:  # "go to the printer and check if it's on": the printer is
        meant = w.state.holding or w.state.found or (None if where else w.state.here)
        if meant is None:
            raise Unparsed("'it' with nothing said before")
        head = f"{meant} is {head[it.end():]}"
    if where is not None and _door_here(w, where.text):
        where = None  # "go to 31A and see if the door is open": 31A's door
    w.go(where.text if where else None)
    first = head.split()[0]
    if where is None and first[:1].isupper() and lexicon.person_key(first) in w.request.people:
        w.find_person(first)  # "see if Mum needs anything": where Mum is
    look = w.verb("observe").verb
    if w.state.steps and w.state.steps[-1] == f"{look} {w.state.here}":
        w.state.steps.pop()  # "check Ken's room and see if he's in bed": one look, for what
    w.emit(f"{look} {head}")


_DOOR_OF = re.compile(r"(?:the\s+)?(?:doors?|lid)\s+(?:of|on)\s+(?P<of>.+)|"
                      r"(?P<own>.+?)(?:'s|\u2019s)?\s+(?:doors?|lid)", re.IGNORECASE)
"""A door or lid named by what it closes ("the door of the fridge", "the fridge door")."""


def _door_here(w: Writer, place: str | None) -> bool:
    """Whether ``place`` is a bare "the door" said where the robot already went to another
    place: the door there, not the one the map calls "the door"."""
    return place is not None and w.state.here is not None and \
        re.fullmatch(r"(?:the\s+)?doors?", place.strip(), re.IGNORECASE) is not None and \
        norm(w.state.here) != norm(place)


def _open_close(w: Writer, c: Clause, verb: str, rest: str) -> None:
    """Open or close something."""
    concept = c.concept
    head = c.head() or "it"
    where = c.place("", "of", "in", "at", "on", direct=True)
    action = w.verb(concept)
    if head.lower() in _OBJECT_PRONOUNS:
        if not w.state.steps:
            raise Unparsed("'it' with nothing said before")  # "Close it." alone
        if concept == "open" and w.just_handed():
            raise Unparsed("opening what was just handed over")  # "get me a water and open it"
        go = w.verb("go").verb
        moves = [step[len(go) + 1:] for step in w.state.steps if step.startswith(f"{go} ")]
        if concept == "close" and len(moves) > 1 and w.just_handed():
            # "get me a soda from the fridge, and don't forget to close it": the fridge, closed
            # before the robot leaves it, not wherever the delivery ended
            left = [place for place in moves[:-1] if w.is_store(place)]
            if not left or not w.close_after_visit(left[-1]):
                raise Unparsed("closing 'it' somewhere the robot has left")
            return
        w.emit(f"{action.verb} it")
        return
    later = re.search(r"\s+(?:after|afterwards|behind you|when you'?re done|on your way out)$",
                      rest, re.IGNORECASE)
    if later is not None and concept == "close":
        # "bring me a beer and close the fridge after": closed before leaving it
        head = re.sub(later.re.pattern, "", head, flags=re.IGNORECASE)
        go = w.verb("go").verb
        if re.fullmatch(r"(?:the|its) doors?", head.strip(), re.IGNORECASE):
            # "grab @snack@ from the pantry and shut the door after": the pantry's door
            opened = [s[len(go) + 1:] for s in w.state.steps
                      if s.startswith(f"{go} ") and w.is_store(s[len(go) + 1:])]
            if opened:
                head, where = opened[-1], None
        if w.close_after_visit(where.text if where else head):
            return
    if concept == "close" and re.fullmatch(r"(?:the|its) (?:doors?|lid)",
                                           (where.text if where else head).strip(), re.I):
        open_verb = w.verb("open").verb
        last = max((i for i, s in enumerate(w.state.steps) if s.startswith(f"{open_verb} ")),
                   default=None)
        if last is not None and not any(s.startswith(f"{action.verb} ")
                                        for s in w.state.steps[last + 1:]):
            w.emit(f"{action.verb} it")  # "open it, take out a tea, close the door": its door
            return
    joined = re.search(r"\s+and\s+(?P<then>\S+)", head)
    if joined is not None and (verb_of(head[joined.start("then"):]) is not None or
                               joined["then"].lower() in lexicon.UNCOVERED_VERBS | {"let"}):
        raise Unparsed(f"more than one thing in {head!r}")  # "the back door and let the cat out"
    at = where.text if where else None
    door = _DOOR_OF.fullmatch(head)
    if door is not None and norm(head) not in {norm(p) for p in w.places}:
        # "the fridge door", "the door of the fridge": the fridge (not the lab's own door)
        whose = (door["of"] or door["own"]).strip()
        spans = find_places(whose, w.places)
        if len(spans) == 1 and norm(spans[0].text) == norm(whose):
            head = at = spans[0].text
    if at is None and any(re.search(rf"(?<![\w@]){re.escape(strip_det(p))}(?![\w@])", head, re.I)
                          for p in w.places if strip_det(p)):
        # "close the fridge door pls someone left it open": a place named but not read, not
        # closed wherever the robot happens to stand
        raise Unparsed(f"a place in {head!r} not read")
    if _door_here(w, at):
        at = None  # "go to Ken's room and close the door": Ken's door, not the front door
    w.go(at)
    w.emit(f"{action.verb} {head}")


def _buy(w: Writer, c: Clause, verb: str, rest: str) -> None:
    """Buy things at a shop."""
    head = c.head()
    where = c.place("at", "in", "from")
    if not head:
        raise Unparsed("nothing to buy")
    seller = re.match(r"^(?P<thing>.+?)\s+from\s+(?P<who>the\s+[a-z]+)$", head, re.IGNORECASE)
    if where is None and seller is not None and \
            lexicon.person_key(seller["who"]) in w.request.people:
        w.go(w.request.people[lexicon.person_key(seller["who"])])  # "from the barista": there
        head = seller["thing"]
    if re.match(r"^(?:me|us)\s+", head, re.IGNORECASE):
        head = head.split(maxsplit=1)[1]  # "buy me a muffin": for the person who asked
        w.state.pending = True
    if re.search(_TO_ME, rest, re.IGNORECASE):
        w.state.pending = True  # "buy @food@ for me"
    if re.search(r"\bfor\s+(?:everyone|everybody|all of (?:us|them|you)|us all|each of|each\b|"
                 r"the (?:whole|entire)\b)", rest, re.IGNORECASE):
        raise Unparsed("one thing bought for several people")  # "a coffee for everyone"
    for_whom = re.match(rf"^(?P<thing>.+?)\s+for\s+(?P<who>{lexicon.TITLE}?(?-i:[A-Z])[\w'-]+|"
                        r"my \w+|the \w+)$", head, re.IGNORECASE)
    recipient = None
    bought_for = re.match(rf"^(?P<who>him|her|them|{lexicon.TITLE}?(?-i:[A-Z])[\w-]+|"
                          r"(?:my|our) [a-z]+)\s+"
                          r"(?P<thing>(?:a|an|the|some|one|two|three|\d+|@)\S*.*|"
                          r"(?P<bare>(?-i:[a-z])[\w'-]+(?:\s+(?-i:[a-z])[\w'-]+)?))$", head)
    if bought_for is not None and bought_for["bare"] and \
            lexicon.person_key(bought_for["who"]) not in w.request.people:
        bought_for = None  # "buy AA batteries": no one called AA; "buy Grandma flowers": hers
    if bought_for is not None and (bought_for["who"].lower() in {"him", "her", "them"} or
                                   is_person(bought_for["who"], w.places)):
        # "buy Inaba a sandwich": for Inaba, handed to her (by the next clause, if it says how)
        recipient = None if _HANDED_ON.match(w.state.next) else bought_for["who"]
        if recipient is not None and recipient.lower() in {"him", "her", "them"}:
            recipient = w.recipient(recipient)
        head = bought_for["thing"]
    if for_whom is not None and is_person(for_whom.group("who"), w.places) and \
            for_whom.group("who").lower() not in _ME:
        head, recipient = for_whom.group("thing"), for_whom.group("who")  # "for Ken": his
    after_shop = re.fullmatch(rf"\s*for\s+(?P<who>{lexicon.TITLE}?(?-i:[A-Z])[\w'-]+|"
                              r"(?i:my|our) [a-z]+)[.!]?",
                              rest[where.end:]) if where is not None and recipient is None else None
    if after_shop is not None and is_person(after_shop["who"], w.places) and \
            after_shop["who"].lower() not in _ME:
        recipient = after_shop["who"]  # "buy a newspaper at the shop for Grandma": hers
    unknown = _UNKNOWN_PLACE.match(head) if where is None else None
    if unknown is not None:
        # "buy @food@ at the Starbucks": a place the world does not know is kept as said,
        # and the checker refuses it, rather than buying wherever the robot is
        head = unknown.group("thing")
        w.go(unknown.group("place"))
    if where is None and not w.at_shop():
        shop = w.stocked(w.thing(head), shops=True)
        if shop is None and w.state.got_at is not None and w.is_shop(w.state.got_at) and \
                w.just_handed():
            shop = w.state.got_at  # "buy a @snack@ for Ken and a @snack@ for me": back there
        if shop is not None:
            w.go(shop)  # "order two Egg sandwiches": the one shop whose menu has them
    w.go(where.text if where else None)
    several = w.several_bought(head, where.text if where is not None else w.state.here)
    parts = [h.strip() for h in re.split(r"\s+and\s+", head)]
    if several is not None:
        things = [w.thing(h) for h in several]  # "buy a loaf of bread and six eggs"
    elif len(parts) > 1 and not w.sold_as_one(head) and not VARIABLE.search(head) and any(
            _may_describe(w, h) for h in parts):
        raise Unparsed("a word that may say what the thing is like")  # "a coffee, black"
    else:
        things = [w.thing(head)]
    if where is not None:  # "buy @food@ at the Subway and @drink@ too"
        things += [v for v in VARIABLE.findall(rest[where.end:]) if v not in things]
    for thing in things:
        w.emit(f"{w.verb('buy').verb} {thing}")
        w.got(thing)
    if recipient is not None:
        w.state.person_here = False
        w.hand(recipient, None)


_PUT_AT = r"(?:on|in|into|onto|at|inside|under|next to|beside|near|behind|to)"
"""The prepositions that say where a thing is put down."""


HANDLERS: dict[str, Callable[[Writer, Clause, str, str], None]] = {
    "go": _go,
    "bring": _carry,
    "take": _carry,
    "deliver": _carry,
    "put": _put,
    "find": _find,
    "meet": _find,
    "follow": _accompany,
    "guide": _accompany,
    "greet": _greet,
    "answer": _answer,
    "count": _count_clause,
    "tell": _tell_clause,
    "observe": _observe,
    "open": _open_close,
    "close": _open_close,
    "buy": _buy,
}
"""The handler of each concept a clause's verb names; a concept without one is not read."""
