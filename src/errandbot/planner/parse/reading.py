"""Reading an instruction before anyone plans it: what is asked, what is taken back, and what
the robot cannot do.

People do not speak in clean imperatives. They take things back ("don't go to the kitchen, go
to the office"), correct themselves ("actually, make it @snack@ instead"), set conditions the
robot cannot check ("unless the door is closed") and ask for things no skill does ("then wash
it"). ``read`` cuts the instruction into clauses and sorts them: clauses the person takes back
are dropped (with their variables), a correction replaces what it corrects, and a condition or
a verb no skill has becomes a ``NotDone`` entry with the reason, shown to the person before they
approve. What is left, the doable errand, is what the parser or the model plans; neither ever
sees a negated clause, so neither can plan it as a step. Decision: this reading is done once,
before any backend, in words from ``errandbot.lexicon``. Rejected alternative: asking the model
to understand negation and conditions, which a 270M model does not, and which would leave the
offline default planning "don't go to the kitchen" as a trip to the kitchen.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field

from errandbot import lexicon
from errandbot.planner.base import NotDone
from errandbot.planner.parse.clauses import (
    _CONTEXT,
    mask_quotes,
    quoted_at,
    sends_on,
    unmask,
    verb_of,
)
from errandbot.planner.parse.handlers import _TOLD
from errandbot.template import USER_VARIABLE, VARIABLE, variables_in

Kinds = Callable[[str], "str | None"]
"""Whether a phrase names a place ("place"), a person ("person"), a capitalised word that may be
a name ("name": "Sally", or "Beer" at the start of a note) or neither (None)."""
_CONDITION_REASON = "the robot cannot act on conditions; it would do the rest regardless"
_LATER_REASON = "the robot does it now; it cannot wait for a time"
_SECOND_CHOICE = ("a second choice if the first is not there: the robot cannot check first; "
                  "it does the first only")
_NOT_CHECKED = "the robot takes one of the kind; it cannot make sure it is not that one"
_PIECES = re.compile(
    r"(\s*(?:[.!?;]+(?:\s+|$)|:\s+|,\s*and then\s+|,\s*then\s+|,\s*and\s+|,\s*but\s+|,\s*or\s+|"
    r"\s+and then\s+|\s+and\s+|\s+then\s+|\s+but\s+|\s+after that\s*,?\s*|"
    r",?\s+afterwards\s*,?\s*|,\s*|\s+-+\s+|\s*[\u2013\u2014]+\s*))",
    re.IGNORECASE,
)
_TEMPORAL = re.compile(
    r"^(?:when|once|after|as soon as) (?:you've|you're|you are|you have|you)\s+"
    r"(?:(?:get|got|arrive|are|reach|reached|gotten|been) )?(?:(?:to|at|in|into) )?(?P<rest>.*)$",
    re.IGNORECASE,
)
_NEEDS_TO_GO = re.compile(
    r"^(?:(?:first|then|and|also|oh|so|right)[\s,]+)*(?P<thing>it|they|(?:the|my|our|his|her|"
    r"this|that|these|those|@)\S*(?:\s+\S+){0,3}?)\s+(?:needs|need|has|have|ought|should|must|wants|"
    r"want)\s+(?:to\s+)?(?:go|be\s+(?:put|taken|brought|moved|carried|returned|placed))\s+"
    r"(?P<back>back\s+)?(?P<prep>in|into|inside|on|onto|to|up to|down to|in the)\s+"
    r"(?P<place>.+)$", re.IGNORECASE)
"""A thing said to need moving ("the milk needs to go back in the fridge", "this box has to be
taken to room 73B2"): a request to move it, not a statement that asks for nothing."""
_TO_BE_DONE = re.compile(
    r"^(?P<thing>.+?)\s+(?:is to|are to|needs to|need to|has to|have to|must)\s+be\s+"
    r"(?P<done>[a-z]+)\b(?P<rest>.*)$", re.IGNORECASE)
"""A request in the passive ("Mum is to be told that the taxi is here", "a newspaper is to
be bought at the corner shop and left on the table"): the same request said actively. Not
"should be", which more often says what is expected ("it should be on the printer")."""
_AND_DONE = re.compile(r"\s+and\s+(?:then\s+)?(?P<done>[a-z]+)\b(?P<rest>.*)$", re.IGNORECASE)
_WANTED_AT = re.compile(
    r"^(?P<thing>.+?)(?:,\s*[^,]+,)?\s+(?:is|are)\s+(?:needed|wanted)\s+(?P<prep>at|in|on|by)\s+"
    r"(?P<place>[^,]+)(?:,.*)?$", re.IGNORECASE)
"""A thing said to be wanted somewhere ("the plasters are needed at my desk"): bring it there."""
_DONE = re.compile(r"^(?:there|here|back|done|finished|(?:done|finished)(?: with)? (?:that|"
                   r"this|it|them|those))$", re.IGNORECASE)
"""The rest of "when you're done", "once you've finished that": nothing more to do first."""
_PARTICIPLES = {"taken": "take", "brought": "bring", "got": "get", "gotten": "get",
                "given": "give", "bought": "buy", "put": "put", "done": "do", "made": "make",
                "fed": "feed", "found": "find", "told": "tell", "shut": "shut", "set": "set",
                "sent": "send", "left": "leave", "thrown": "throw", "swept": "sweep",
                "hung": "hang", "wiped": "wipe", "met": "meet", "shown": "show",
                "led": "lead", "woken": "wake", "held": "hold", "kept": "keep"}
"""Irregular past participles of the verbs people give robots ("once you've taken ...")."""


def _base_verb(word: str) -> list[str]:
    """The present forms a past participle may come from ("taken" -> take, "counted" ->
    count, "left" -> leave), most likely first."""
    low = word.lower()
    candidates = [_PARTICIPLES[low]] if low in _PARTICIPLES else []
    if low.endswith("ed") and len(low) > 4:
        stem = low[:-2]
        candidates += [stem, low[:-1], stem[:-1] if stem[-1:] == stem[-2:-1] else stem,
                       stem[:-1] + "y" if stem.endswith("i") else stem]
    return candidates


def _active(text: str, kinds: Kinds | None) -> str | None:
    """``text``, a request in the passive, said actively ("Mum is to be told that ..." ->
    "tell Mum that ...", "... is to be bought at the shop and left on the table" -> "buy ...
    at the shop and leave it on the table"), or None when it is no such request."""
    wanted = _WANTED_AT.match(text)
    if wanted is not None and kinds is not None and kinds(wanted.group("place")) == "place":
        return f"bring {wanted.group('thing')} to {wanted.group('place')}"
    found = _TO_BE_DONE.match(text)
    if found is None or re.match(r"^(?:it|this|that|there|here|what|which|who)$",
                                 found.group("thing"), re.IGNORECASE):
        return None
    thing, rest = found.group("thing"), found.group("rest")
    if re.match(r"^(?:The|A|An|Some|My|Our|This|That|These|Those)\s", thing):
        thing = thing[0].lower() + thing[1:]  # now inside the sentence
    for base in _base_verb(found.group("done")):
        active = f"{base} {thing}"
        if verb_of(active) is None:
            continue
        more = _AND_DONE.search(rest)
        if more is not None:
            then = next((b for b in _base_verb(more.group("done"))
                         if verb_of(f"{b} it") is not None), None)
            if then is not None:
                tail = more.group("rest")
                person = lexicon.names_person(thing) or (
                    kinds is not None and kinds(thing) in {"person", "name"})
                obj = "" if re.match(r"^\s*(?:back|to me|to us)\b", tail, re.I) else \
                    " them" if person else " it"
                rest = rest[:more.start()] + f" and {then}{obj}{tail}"
        return f"{active}{rest}".strip()
    return None


def _done_first(rest: str) -> str | None:
    """The action of "once you've taken the cola to Grandma", in the present ("take the cola
    to Grandma"), or None when ``rest`` does not open with a verb in the past."""
    word, _, tail = rest.partition(" ")
    for base in _base_verb(word):
        text = f"{base} {tail}".strip()
        if verb_of(text) is not None or base in lexicon.UNCOVERED_VERBS:
            return text
    return None


_FORGET = re.compile(r"^(?:please )?(?:don't|do not|dont) forget to\s+", re.IGNORECASE)
_THEY_WANT = re.compile(
    r"^(?P<who>he|she|they|(?-i:[A-Z])[\w'-]+)(?:'d|\s+would)?\s+(?:rather have|rather|prefers?|"
    r"wants?|like|likes|prefer to have)\s+(?P<thing>(?:(?:a|an|the|some)\s+|@)?"
    r"(?!to\b|it\b|that\b|one\b|them\b)\S+(?:\s+\S+){0,3}?)"
    r"(?:\s+instead)?[.!]?$", re.IGNORECASE)
"""What someone else wants, said as a correction ("actually she'd rather have a latte")."""


def _for_them(clause: str, who: str) -> bool:
    """Whether ``clause`` gets its thing for ``who`` ("bring Ken a beer" for Ken or "he"; not
    for Grandma, and "she" is not the sender's "me")."""
    found = verb_of(clause)
    if found is None:
        return False
    whom = re.match(rf"(?:to\s+)?(?P<p>me|us|him|her|them|{lexicon.TITLE}?(?-i:[A-Z])[\w'-]+)\s+"
                    r"(?=(?:the|a|an|some|my|his|her|their|@))", found[2]) or re.search(
        rf"\b(?:to|for)\s+(?P<p>me|us|him|her|them|{lexicon.TITLE}?(?-i:[A-Z])[\w'-]+)\b",
        found[2])
    if found[1].lower().endswith((" me", " us")) or whom is not None and \
            whom["p"].lower() in {"me", "us"}:
        return who.lower() in {"i", "we"}
    if whom is None:
        return False
    if who.lower() in {"he", "she", "they"}:
        return lexicon.may_be(who, whom["p"])
    return lexicon.person_key(who) == lexicon.person_key(whom["p"])


def _they_want_instead(text: str) -> bool:
    """Whether ``text`` corrects a thing by what someone else wants ("but actually she'd
    rather have a latte"), not a remark ("she wants a latte" alone says why)."""
    said = re.sub(r"^(?:but|and|oh)[,\s]+", "", text.strip(), flags=re.IGNORECASE)
    opener = lexicon.CORRECTION.match(said)
    if opener is None:  # "... She'd rather have a latte": instead, said without "actually"
        return _THEY_WANT.match(said) is not None and re.search(
            r"\b(?:rather|prefers?)\b", said, re.IGNORECASE) is not None
    return _THEY_WANT.match(said[opener.end():].strip(" ,")) is not None
_WANT_THING = re.compile(
    r"^(?:i|we)(?:\s+would like|'d like|\s+want|\s+need|\s+would love|'d love|\s+could use|"
    r"\s+fancy|\s+could do with|'d kill for|\s+would kill for|"
    r"'ll have|\s+will have|'ll take|\s+will take|\s+wouldn't say no to|\s+would not say no to|"
    r"\s+could really use|\s+could really do with|'d really like|\s+really need|\s+really want)"
    r"\s+(?!to\b|you\b|the robot\b|someone\b|somebody\b|help\b)(?P<thing>.+)$"
    r"|^(?:can|could|may) (?:i|we) (?:have|get|please have|please get)\s+(?P<thing2>.+)$"
    r"|^(?:(?:so|and|but|honestly|frankly|really|right now|now)[,\s]+){0,3}"
    r"(?P<thing3>(?:(?:a|an|one|some)\s+\S|@)\S*(?:\s+\S+)*?)(?:\s+would|'d|\s+will|\s+could)\s+"
    r"(?:really\s+)?"
    r"(?:be\s+(?:so\s+|really\s+)?(?:lovely|nice|great|perfect|wonderful|amazing|brilliant|"
    r"welcome|ideal|good|fab|ace)|save my life|keep me (?:alive|going|sane|awake)|hit the spot|"
    r"make my (?:day|week)|go down (?:well|a treat)|help|sort me out)\b[\s,.!]*(?:right now|now)?$"
    r"|^(?P<thing4>(?:(?:a|an|one|some)\s+\S|@)\S*(?:\s+\S+)*?)(?:\s+is|'s|\s+would be|\s+will do|"
    r"\s+works|\s+does)"
    r"(?:\s+(?:fine|ok|okay|good|great|perfect|alright|good enough)(?: by me| for me| too)?)?$",
    re.IGNORECASE,
)
_INSTEAD_OF = re.compile(r"\s*,?\s*\b(?:instead of|rather than|and not|but not)\s+"
                         r"(?P<gone>.+?)(?=$|,)", re.IGNORECASE)
_RESTRICTION = re.compile(
    r"(?P<where>(?:from|out of)\s+.+)|(?:the|any|those|these|that|this)?\s*"
    r"(?:[\w'-]+\s+){0,2}ones?", re.IGNORECASE)
"""What a "but not" leaves out that is a kind of the thing asked for ("the big one", "the
chocolate ones") or where it is not to come from ("from the pantry"; "not on the table" may
be where it goes), not another thing."""

_FETCHES = frozenset({"bring", "take", "deliver"})
"""Concepts whose thing comes from somewhere ("not from the pantry" says where not); "get",
"fetch" and "pick up" are read as bring or take."""


def _a_place_left_out(text: str, kinds: Kinds | None) -> bool:
    """Whether ``text``, said after "not", is where the thing is not to come from: a known
    place ("from the pantry"; "in a glass" is how it comes)."""
    restricted = _RESTRICTION.fullmatch(text.strip())
    return restricted is not None and bool(restricted["where"]) and kinds is not None and \
        not re.search(r",|\s(?:but|and)\s", text) and \
        kinds(re.sub(r"^\S+(?:\s+of)?\s+", "", restricted["where"])) == "place"


def _kind_left_out(text: str) -> bool:
    """Whether ``text``, said after "not", is a kind of the thing asked for ("the big one")."""
    restricted = _RESTRICTION.fullmatch(text.strip())
    return restricted is not None and not restricted["where"]


_FIRST_PERSON = re.compile(
    r"^(?:i|we|you)(?:'ll| will| can| could| should|'d| would)?"
    r"(?:\s+(?:usually|always|normally|often|first|then|just|now))?\s+(?P<rest>.+)$",
    re.IGNORECASE,
)
_WAIT_WHY = re.compile(r"^(?P<sound>(?:(?:oh|ah|um+|uh+|er+|hmm+),?\s+)+)?(?:actually|wait|no|"
                       r"oops|hang on|hold on)\b[\s,]*(?P<why>\S.*)?$", re.IGNORECASE)
"""A correction the person gives a reason for ("oh wait, he's not allowed"), or none after a
sound ("oh wait"; "wait" alone is a step), before what replaces what was asked."""
_SUBJECT_SAYS = re.compile(r"^(?:he|she|they|i|we|it)(?:'s|'re|'m|\s+(?:is|are|was|were|has|"
                           r"have|had|does|do|did|can|could|will|would|should|must|\w+n't|not|"
                           r"never|likes?|hates?|loves?|wants?|needs?|drinks?|eats?))\b",
                           re.IGNORECASE)
"""A clause that a pronoun and its verb open ("she doesn't drink coffee"): said, not asked."""
_PLACED = re.compile(r"\b(?:in|at|on|by|upstairs|downstairs|there|here|out|back|home)\b",
                     re.IGNORECASE)
"""Words that say where someone or something is: a reason that says so is kept."""
_FLOOR_BY = re.compile(r"(?P<floor>\d+\s?f|(?:the\s+)?\w+\s+floor)\s+(?:by|near|next to|beside|"
                       r"close to)\s+(?P<what>.+)", re.IGNORECASE)
"""Where someone is, said by floor and then what they are by ("3F by the kitchen")."""


_MEASURE = re.compile(r"\b(?:big|small|large|little|huge|tiny|giant|family|jumbo|mini|"
                      r"ones?|box|boxes|pack|packs|packet|packets|bottle|bottles|can|cans|bag|"
                      r"bags|carton|cartons|tin|tins|jar|jars|size)\b", re.IGNORECASE)
"""Words that say which of a kind by its size or its pack ("not the big box"): a choice the
robot cannot make sure of, where "not the microwave" only says what was not meant."""


_WISH_BUT_SO = re.compile(
    r"(?:i|we)(?:'d|\s+would)?\s+(?:really\s+)?(?:fancy|like|love|want|feel like|could do with)\s+"
    r"[^,.;!?]+?,?\s+but\s+(?P<why>[^,.;!?]+?),?\s+so\s+(?:(?:just|instead|then)\s+)?"
    r"(?P<then>\S.*)", re.IGNORECASE)
"""A wish turned down with a reason, then what to get ("I fancy a beer but I'm driving, so just
a cola"): the wish is not asked for."""


def _a_reason(text: str) -> bool:
    """Whether ``text`` is a reason said for a correction ("he's allergic", "she doesn't drink
    coffee"), not where someone is ("Ken's in the kitchen") nor a request."""
    return not _PLACED.search(text) and verb_of(_strip_polite(text)) is None and \
        bool(_statement(text) or _SUBJECT_SAYS.match(text))


_HOLD_ON = frozenset({"wait", "hang on", "hold on", "hold on a sec", "wait a sec", "wait a second"})
"""Words a person says before correcting themselves ("wait, no, ..."); alone, "wait" is a step."""
_NOT_THIS = re.compile(r"^not\s+(?P<gone>[^,]+?)\s*,\s*(?:but\s+)?(?P<new>[^,]+?)\s*$",
                       re.IGNORECASE)
"""A negated part and what replaces it: "not for me, for Ken", "not the tea, the coffee"."""
_ARROW = re.compile(r"\s*(?:->|=>|\u2192)\s*")
_THEIR_PLACE = re.compile(
    r"\b(?P<name>[A-Z][\w-]+)(?P<mid>\s+(?:at|in|to|on|from)\s+)(?:his|her|their)\s+(?P<noun>[a-z][\w-]*)")
_NOT_BUT = re.compile(r"^(?P<verb>.+?)\s+not\s+(?P<neg>.+?)\s*,?\s+but\s+(?P<new>.+)$",
                      re.IGNORECASE)
_WHERE_IT_IS = re.compile(
    r"^(?:(?:i think|i guess|i believe|probably|maybe|i'm pretty sure)\s+)?"
    r"(?:(?:he|she|they|(?-i:[A-Z])[\w'-]+)\s+(?:says|said|thinks|thought)\s+(?:that\s+)?)?"
    r"(?:it's|it is|they're|they are|that's|that is|those are|these are|you'll find it|"
    r"you will find it|it should be|they should be|"
    r"(?:i|he|she|they|we|you|someone|somebody)(?:'ve|'s| have| has| had)?\s+"
    r"(?:left|put|dropped) (?:it|them)(?:\s+out)?)"
    r"(?:\s+(?:somewhere|probably|still|maybe|usually|just))?\s+"
    r"(?P<prep>on|in|at|inside|under|by|next to|near|in front of|behind|beside)\s+(?P<place>.+)$",
    re.IGNORECASE,
)
_TITLED = r"(?:(?:professor|prof|dr|mr|mrs|ms)\.?\s+)?"
"""A title before a name ("Professor Inaba", "Dr. Lee"), or none."""
_SOMEONE_IS = re.compile(
    r"^(?P<who>(?i:someone|somebody|(?:a|an|the|some|my|our|your)\s+(?:[\w-]+\s+)?(?:"
    + "|".join(sorted(lexicon.PERSON_NOUNS - {"someone", "somebody"}, key=len, reverse=True))
    + rf"))|(?i:{_TITLED})[A-Z][\w-]+)(?:'s| is| are|'re)(?i:\s+(?:been|still))?\s+"
    r"(?i:(?:waiting|standing|sitting|knocking|ringing|hanging around|working|studying|reading|"
    r"playing|resting|napping|sleeping|doing (?:his|her|their) [\w-]+|watching (?:the )?[\w-]+)"
    r"\s+)?"
    r"(?i:(?:down|up|over|out|upstairs|downstairs|back)\s+)?"
    r"(?P<prep>at|in|on|by|near|outside)\s+(?P<place>.+?)(?<!\bthe)(?<!\bhis)(?<!\bher)"
    r"(?<!\btheir)(?<!\bmy)(?<!\bour)(?:\s+(?i:[a-z]{2,}ing)(?:\s+(?:the|a|an|his|her|their|some)?"
    r"\s*(?i:[a-z]+))?)?"  # "in his room revising", "at the TV watching the match"
    r"(?i:\s+(?:now|right now|at the moment|"
    r"all day|all morning|all afternoon|all evening|since (?:lunch|breakfast|this morning|noon)|"
    r"for hours|today|this morning|this afternoon|again))?$",
)
"""Where a person is, said before what to do with them ("someone's at the door - greet them")."""
_STILL_THERE = re.compile(
    r"\b(?:been|still|working|studying|reading|playing|resting|napping|sleeping|doing|watching|"
    r"all day|all morning|all afternoon|all evening|since|for hours|today|this morning|"
    r"this afternoon|again)\b", re.IGNORECASE)
"""Words of a longer stay ("has been ... all day"): read as where someone is only at a place the
map names."""
_NOW_THERE = re.compile(
    r"^(?:but\s+)?(?:now\s+)?(?P<who>he|she)(?:'s| is)\s+(?:now\s+)?(?:in|at|on)\s+"
    r"(?P<place>.+?)(?:\s+(?:now|right now|at the moment))?$", re.IGNORECASE)
"""Where a person named before is now ("..., but she's in the study now")."""
_ABSENT = re.compile(
    r"^(?P<why>(?:since|as|because)\s+)?(?P<who>he|she|they|(?-i:[A-Z])[\w-]+)(?:'s|\s+is|\s+are|'re|"
    r"\s+has|\s+have)\s+(?:not\s+(?:there|in|here|around|at\s+(?:his|her|their)\s+desk)|out|away|"
    r"gone home|left)(?:\s+(?:today|now|right now|this week|at the moment|for the day|at a "
    r"conference|on holiday))?(?:,?\s*(?:so\s+)?(?:just\s+)?(?P<leave>leave it"
    r"(?:\s+there|\s+on\s+(?:the|his|her|their)\s+desk)?))?$", re.IGNORECASE)
"""Whom a thing is for is away ("she's not there, so just leave it")."""
_BOTH_ARE = re.compile(r"^(?P<a>(?-i:[A-Z])[\w-]+) and (?P<b>(?-i:[A-Z])[\w-]+) are\s+"
                       r"(?:(?:waiting|sitting|standing|both)\s+)?(?:at|in|on|by|near|outside)\s+"
                       r"(?P<place>.+)$", re.IGNORECASE)
"""Where two people are ("Ken and Mum are in the garden")."""
_AWAY = re.compile(r"^(?P<who>(?-i:[A-Z])[\w-]+|he|she)(?:'s|\s+is)\s+(?:(?:probably|still|now|"
                   r"just)\s+)?(?:upstairs|downstairs|outside|out|away|somewhere(?:\s.*)?|in town|"
                   r"at work|at school|not (?:in|here|there|home|at home|at (?:his|her) desk))$",
                   re.IGNORECASE)
"""Someone said to be somewhere the map does not name ("Grandma is upstairs")."""
_NAMED = re.compile(
    r"(?:^|(?<=\s))(?P<name>[A-Z][a-z]+)(?= (?:asked|said|told|wants|needs|is|was|has|had|"
    r"likes|called|hasn't|hadn't|isn't|wasn't|doesn't|didn't|looks|seems|feels|left|forgot|lost|"
    r"dropped|came|went|just|keeps|kept|got|made|did|does|can|could|will|would|should|might|"
    r"must|never|always|really|also|(?-i:[a-z]{2,}ed))(?=\s)|'s\b)|"
    r"\b(?i:for|to|and|give|tell|ask|remind|wake|warn|find|meet|after|follow|with|help|guide|lead|"
    r"bring|take|show|"
    r"fetch|call|check on|look in on|see|get|buy|grab|make|pass|hand|where is|where's) "
    r"(?P<name2>(?:(?:Professor|Prof\.?|Dr\.?|Mr\.?|Mrs\.?|Ms\.?)\s+)?[A-Z][a-z]+)\b")
_THEIR = re.compile(r"\b(?P<pronoun>his|her|their) (?P<noun>place|desk|room|office|seat|table)\b")
_THEY_NEED = re.compile(
    r"^(?P<who>(?-i:[A-Z])[\w-]+|(?:my|our) [\w-]+)(?:'s\s+|\u2019s\s+|\s+)(?:needs|wants|"
    r"would like|'d like|could use|fancies|is asking for|asking for|asked for|asked me for|"
    r"is after|after|has run out of|run out of|ran out of|is out of|out of)\s+(?!to\b)"
    r"(?P<thing>.+)$",
    re.IGNORECASE,
)
_THEIR_WISH = re.compile(
    r"^(?P<who>he|she|they|(?-i:[A-Z])[\w-]+)(?:'d|\s+would|\s+will)?\s+(?:also\s+|really\s+|"
    r"probably\s+)?(?:like|love|fancy|want|need)\s+(?P<thing>(?:a|an|some|the|one|@)\S*(?:\s.*)?)$",
    re.IGNORECASE)
"""Someone's further wish said as a statement after a request ("..., and she'd also like a
yogurt"): a thing for them too, never dropped as chatter."""
_FOR_THEM = re.compile(
    r"^(?:get|take|bring|give|fetch|grab|hand|pass|sort|run|carry|deliver)(?:\s+(?:him|her|them))?"
    r"(?:\s+(?:one|some|it|them|a few))?(?:\s+(?:out|up|down|over))?"
    r"(?:\s+(?P<src>(?:from|out of)\s+.+?))?(?:\s+to\s+(?:him|her|them))?(?:\s+on\s+\S+)?$",
    re.IGNORECASE)
"""What to do about someone's need, said after it ("... take her one", "get him one from the
cafe"): the need already says it; only where from is new."""
_FOR_ME = re.compile(
    r"^(?:get|bring|fetch|grab|pass|hand|give|buy)(?:\s+(?:me|us))?"
    r"\s+(?:one|some|it|them|a few)(?:\s+(?:up|over|back))?"
    r"(?:\s+(?P<src>(?:from|out of)\s+.+?))?(?:\s+to\s+(?:me|us))?$",
    re.IGNORECASE)
"""What to do about the speaker's own wish, said after it ("I need a coffee ... bring me
one"): the wish already says what; only where from is new."""
"""Someone else's need, which is a delivery to them ("Grandma needs her painkillers")."""
_BRING_IT_BACK = re.compile(r"^(?:bring|take|carry)\s+(?:it|them)(?:\s+(?:up|down|over|back))?"
                            r"(?:\s+(?:here|over here|to me|to us))?$", re.IGNORECASE)
"""A delivery to the speaker of what was just got ("bring it up"), said after the wish."""
_RELATIVE = re.compile(
    r"^(?:go|walk|head|move|run|drive|come)(?:\s+(?:up|down|upstairs|downstairs|outside|inside|"
    r"(?<!come )back|forward|forwards|backwards|left|right|straight|around|over there|away|ahead)"
    r"(?:\s+(?:a bit|a little|please))?)?$|"
    r"^(?:pop|nip|dash|hop|zip|scoot)\s+(?:up|down|upstairs|downstairs|over|round|across|in|out|"
    r"outside|inside|back|up there|down there|over there)(?:\s+(?:quickly|please))?$",
    re.IGNORECASE,
)
_AFTER_YOU = re.compile(
    r"^(?P<main>.+?),?\s+(?P<when>after|once|when|before|as soon as) "
    r"(?:you(?:'ve| have)?|you're done)\s+(?P<sub>.+)$",
    re.IGNORECASE,
)
"""A step said after the one it follows ("close the fridge after you take @drink@ out")."""
_DISPOSE = re.compile(r"^(?:throw|chuck|toss)\s+(?:away|out)\b|^(?:get rid of|dispose of|"
                      r"bin|recycle|clean up|tidy up)\b|^(?:put|throw)\s+(?:\S+\s+){0,3}?away$"
                      r"|^(?:take|put)\s+(?:out\s+)?(?:the\s+)?(?:rubbish|trash|garbage|bins?|"
                      r"recycling)(?:\s+out)?$", re.IGNORECASE)
_BIN = re.compile(r"\b(?:the|a)\s+(?:[\w-]+\s+){0,2}?(?:bin|trash\s?box|trash\s?can|"
                  r"dustbin|wastebasket|waste\s?basket|garbage\s?can|recycling)\b",
                  re.IGNORECASE)


def _binned(text: str, instruction: str, kinds: Kinds | None) -> tuple[str, str] | None:
    """``(thing, bin)`` for "throw away the cup" when the errand names a bin the world knows
    ("go to the combustible trash box and throw away the cup"): putting it in that bin is what
    throwing away means there. None when no known bin is named (then no skill does it)."""
    thing = re.sub(r"^(?:(?:throw|chuck|toss|bung)(?:\s+(?:away|out))?|get rid of|dispose of|"
                   r"bin)\s+", "", text, flags=re.IGNORECASE).strip()
    thing = re.sub(r"\s+(?:in|into)\s+" + _BIN.pattern[2:] + r".*$", "", thing,
                   flags=re.IGNORECASE).strip()
    if kinds is None or thing == text or not thing or thing.lower() in {"it", "them"}:
        return None
    for match in _BIN.finditer(instruction):
        phrase = match.group(0)
        if kinds(phrase) == "place":
            return thing, phrase
    return None


_WITHOUT = re.compile(r"^(?:no|without|with no|hold the|not too much|extra)\s+\w+", re.IGNORECASE)
"""How the person wants a thing made ("no sugar", "without ice"): the robot fetches what is
there and cannot make sure of that."""
_TAKE_CARE = re.compile(r"^(?:but\s+|and\s+)?(?:please\s+)?(?:don't|dont|do not|never)\s+(?:let|"
                        r"wake|disturb|bother|interrupt|startle|spill|drop|shake)\b",
                        re.IGNORECASE)
"""A care to take on the way ("don't let Ken see", "don't wake her"): not a step taken back."""
_MANNER = re.compile(r"[,\s]+(?P<how>quietly|silently|softly|without a sound|on tiptoe)$",
                     re.IGNORECASE)
"""How to move that the robot cannot choose ("go to Ken's room quietly")."""
_SWITCH = re.compile(r"^(?:put|set|leave)\s+(?:\S+\s+){1,3}?(?:on|off)$", re.IGNORECASE)
""""Put the kettle on": switching a thing on, which no skill does (not putting it down)."""
_ROUTE = re.compile(r",?\s+(?:through|via|by way of|by crossing|crossing|passing through|past)\s+"
                    r"(?P<way>(?:the|a|an|my|our)\s+[\w' -]+?)(?=$|,|\s+(?:and|then)\b)",
                    re.IGNORECASE)
"""The way to go ("through the main door"): the robot plans its own route."""
_TRAVEL = re.compile(
    r",?\s*(?<![\w'])(?:(?:but|and)\s+)?(?:please\s+)?(?:(?:(?:don't|dont|do not|never)\s+(?:take|"
    r"use|ride|get in)|avoid|without(?:\s+using)?)\s+(?:the\s+)?(?:elevators?|(?:stair\s?)?lifts?)|"
    r"(?:by\s+)?"
    r"(?:taking|using)\s+(?:the\s+)?(?:stairs|staircase|stairwell|escalators?)|by\s+(?:the\s+)?"
    r"(?:stairs|staircase|stairwell|escalators?))(?=$|[,.!;]|\s+(?:and|then)\b)"
    r"|(?<![\w'])(?P<way>(?:take|use)\s+the\s+(?:stairs|escalator))"
    r"(?=\s+(?:up\s+|down\s+)?to\s)",
    re.IGNORECASE)
"""How to get between floors other than the elevator ("but don't take the elevator", "take the
stairs to 3F"): the robot rides the elevator its map gives, so that wish is said as not done,
never dropped."""
_TRAVEL_REASON = "the robot takes the way its map gives between floors"
_REPEAT = re.compile(
    r",?\s+(?:(?:and\s+)?do (?:it|that|this|so)\s+(?P<n>twice|(?:two|three|four|five|several|"
    r"\d+) times|again and again|over and over)(?=$|[,.!;])|(?P<m>twice|(?:two|three|four|five|"
    r"several|\d+) times|again and again|over and over)(?=\s*(?:$|[.!;,]|and\b|then\b)))",
    re.IGNORECASE)
"""How often ("count the chairs, do it twice"): the robot does each step once."""
_ONCE_REASON = "the robot does each step once; it cannot repeat it"
_AVOID = re.compile(
    r",?\s*(?<![\w'])(?:(?:but|and)\s+)?(?:please\s+)?(?:(?:don't|dont|do not|never)\s+(?:go|walk|"
    r"pass|cut)\s+(?:through|past|via|across)|not\s+(?:through|via|past)|"
    r"avoid(?:\s+going\s+through)?)\s+(?:the|my|our|"
    r"[A-Z]\w*'s)\s+[\w' -]+?(?=$|[,.!;]|\s+(?:and|then|on)\b)", re.IGNORECASE)
"""A way not to go ("but don't go through the kitchen"): the robot plans its own route."""
_ROUTE_REASON = "the robot chooses its own way there"
_OR_PLACE = re.compile(
    r"\s+or\s+(?P<alt>(?:on|in|at|from|inside|under|by|near|next to|behind|beside)\s+(?:the|my|"
    r"our|your|his|her|their|(?-i:[A-Z])[\w-]*'s)\s+[\w' -]+?)(?=$|[,.!;?]|\s+(?:and|then)\b)",
    re.IGNORECASE)
"""A second place to look, said as an alternative ("on the lab table or on my desk")."""
_OR_PLACE_REASON = "the robot looks only where it is said first"
_NO_ANSWER_REASON = "the robot asks, but cannot hear the answer to bring it back"
_WHOSE_ROOM = re.compile(r"(?<![\w'])(?P<name>[A-Za-z][a-z]+)\s+(?P<what>desk|room|office|seat)\b")
"""A name right before a desk or room, the possessive left out ("nakanishi desk")."""
_BUT_FIRST = re.compile(
    r"(?P<main>[^.!?;]+?),?\s+(?:but\s+|and\s+)?(?P<first>first(?:\s+of\s+all)?|before that|"
    r"beforehand|before you do(?:\s+that|\s+so)?)\s*,?\s+(?!and\b)(?P<sub>[^.!?;]+)"
    r"(?P<end>[.!?;]|$)",
    re.IGNORECASE)
"""A step said after the ones it must come before ("go to the dock, but first tell Inoue hi")."""
_PAID = re.compile(
    r"\b(?:(?:i|we|he|she|they|(?-i:[A-Z])[a-z]+)(?:'ve|'d| have| has| had)?\s+(?:already\s+)?"
    r"(?:ordered|pre-?ordered|paid|reserved)\b|(?:already|been)\s+paid\b|paid for already\b|"
    r"(?:it's|its|it is|they're|they are)\s+paid(?:\s+for)?\b)", re.IGNORECASE)
"""A thing said as ordered or paid for already ("the lunch set I ordered", "it's already
paid"): picked up, never bought again."""
_WHEN_DONE = re.compile(
    r",?\s+(?:and\s+)?(?:when|once|after)\s+(?:you're|you are|you've|you have|you)\s+(?:done|"
    r"finished|through)(?:\s+(?:with\s+(?:that|this|it|them)|there|here))?\s*,?\s+(?=[a-z])",
    re.IGNORECASE)
"""The errand's next step, said as after the robot is done ("tell Kurotobi lunch is ready, and
when you're done go back to the base"): then."""
_BUT_THAT_FIRST = re.compile(
    r"(?P<main>[^.!?;]+?),?\s+but\s+(?P<sub>(?!first\b|before\b)[^.!?;]+?)\s+(?:first|"
    r"beforehand)(?:\s+of\s+all)?(?P<more>\s+and\s+[^.!?;,]+?)?(?P<end>[.!?;]|$)",
    re.IGNORECASE)
"""The same, "first" said after the step ("bring me the salt, but tell Ken dinner is ready
first")."""
_KIDDING = re.compile(
    r"(?<![\w'])(?P<verb>tell|ask)\s+(?P<rest>[^.!?;]+?),?\s+(?:lol\s+)?(?:jk|j/k|just kidding|"
    r"kidding)[,.!]?\s+(?:(?:no|and|but|then),?\s+)?(?:just|only|instead)\s+(?:say|tell "
    r"(?:him|her|them))\s+(?P<new>[^.!?;]+)", re.IGNORECASE)
"""A message taken back for another ("tell Ken the telly is broken, jk, just say hi")."""
_NOT_IN_PERSON = re.compile(
    r"\bnot\s+(?:to\s+)?(?P<who>(?-i:[A-Z])[\w-]+)\s+(?:himself|herself|themselves|in person|"
    r"personally|directly)(?=$|[,.!;])", re.IGNORECASE)
"""A thing brought to someone's place but not handed to them ("..., not to Inoue herself")."""
_NOT_HANDED = re.compile(
    r"\b(?:don't|dont|do not|never)\s+(?:give|hand|pass)\s+(?:it|them)(?:\s+over)?\s+to\s+"
    r"(?P<who>(?-i:[A-Z])[\w-]+)(?:\s+(?:himself|herself|themselves|in person|directly))?"
    r"(?=$|[,.!;])", re.IGNORECASE)
"""The same, said as what not to do ("..., but don't give it to Inaba")."""
_ARRIVES = re.compile(
    r"^(?:when|once|as soon as|after|if|whenever)\s+(?P<who>(?:the|my|our)\s+[\w-]+|"
    r"(?:(?:Professor|Prof\.?|Dr\.?|Mr\.?|Mrs\.?|Ms\.?)\s+)?(?-i:[A-Z])[\w-]+)\s+(?:arrives?|"
    r"gets?|comes?|turns? up|shows? up|is|appears?)\s+(?:(?:back|here|down|up)\s+)?"
    r"(?:at|in|to|by)\s+(?P<place>.+?)[.!]?$", re.IGNORECASE)
"""A condition saying where someone will be ("when Inaba arrives at the lobby")."""
_JOKE = re.compile(r"(?<![\w'/])(?:jk|j/k|just kidding|only kidding)(?![\w'/])", re.IGNORECASE)
_VOCATIVE = re.compile(r"^(?P<name>[A-Za-z][\w'-]*)\s*,?\s+(?P<rest>.+)$")
_I_AM_AT = re.compile(
    r"^(?:i(?:'m| am)|im|i(?:'ll| will) be|i'?m going to be)\s+(?:now\s+|still\s+|just\s+|over\s+)?"
    r"(?:sitting\s+|standing\s+|lying\s+|"
    r"working\s+)?(?P<prep>at|in|on|by|near|in front of|next to)\s+(?P<place>.+)$",
    re.IGNORECASE,
)
"""Where the person who asked is now ("I'm on the sofa"): deliveries to "me" go there."""
_THEY_ARE_AT = re.compile(
    r"^(?:(?:i think|i guess|i believe|maybe|probably|perhaps)\s+)?"  # "I think she went to ..."
    r"(?P<who>he|she|they|(?-i:[A-Z])[\w-]+)(?:'s| is| are|'re| has|\s+(?:might|may|could|"
    r"should|must)\s+be|(?=\s+went\s))(?:\s+(?:probably|maybe|likely|most likely))?\s+"
    r"(?:now\s+|still\s+|just\s+)?(?:gone\s+|went\s+)?(?:sitting\s+|standing\s+|working\s+|waiting\s+)?"
    r"(?:(?:upstairs|downstairs|back|over|round|up|down)\s+)?"  # "Mum's upstairs in the bedroom"
    r"(?P<prep>at|in|on|by|near|out(?:\s+to)?|to|into|outside)\s+"
    r"(?P<place>.+?)(?<!\bthe)(?<!\bhis)(?<!\bher)(?<!\btheir)(?<!\bmy)(?<!\bour)(?<!\ba)"
    r"(?:\s+(?-i:[a-z]+ing)(?:\s+(?:the|a|an|his|her|their|some)?\s*[a-z]+)?)?"  # "Ken's
    # in his room revising", "... watching the match": there, doing that
    r"(?:\s+(?:now|right now|at the moment|today))?$",
    re.IGNORECASE,
)
_LED = re.compile(r"^(?P<verb>show|take|lead|guide|walk|bring|escort)\s+(?P<who>(?:the|a|an|our|"
                  r"my)\s+[\w -]+?)\s+(?:up\s+|down\s+|over\s+)?to\s+(?P<dest>.+)$", re.IGNORECASE)
"""Someone to be led somewhere ("take the new nurse to Ken's room")."""
_STAFF_MAKE = re.compile(
    r"^(?:get|ask|have)\s+(?P<who>the\s+(?:barista|cashier|clerk|chef|cook|waiter|waitress|"
    r"staff|shopkeeper))\s+(?:to\s+)?(?:make|prepare|pour|brew|fix|do)\s+(?P<for>(?:me|us)\s+)?"
    r"(?P<thing>(?:a|an|some|one|@)\S*.*)$", re.IGNORECASE)
"""Staff asked to make a thing for the person ("get the barista to make me a latte"): it is
bought from them."""
_WISH_TO_GO = re.compile(
    r"^(?P<who>i|we|(?-i:[A-Z])[\w'-]+)(?:'d like|\s+would like|\s+wants?|\s+needs?|\s+has|"
    r"\s+have)\s+to\s+(?:go|get|head|walk)(?:\s+(?:up|down|over|back|\w+))?\s+(?:to|at)\s+"
    r"(?P<place>(?:the|my|our|his|her|room)\s+.+?|(?-i:[A-Z])[\w'-]+(?:\s+\w+)?)(?:\s+now)?"
    r"(?:\s+but\s+.+)?$", re.IGNORECASE)
"""Where someone wishes to go ("I'd like to go up to my bedroom", "Nakanishi wants to get lunch
at Subway but doesn't know the way"), for a request to take them there said after it."""
_LEAD_THERE = re.compile(r"^(?:take|bring|walk|lead|show|guide)\s+(?P<who>me|us|him|her|them)"
                         r"(?:\s+(?:there|the way(?: there)?|how to get there))?[?.!]*$",
                         re.IGNORECASE)
_TO_PRONOUN = re.compile(r"^(?P<verb>tell|ask|remind|give|bring|hand|show|take|get|fetch|pass|"
                         r"find|meet)"
                         r"\s+(?P<pronoun>him|her)\b",
                         re.IGNORECASE)
_TO_THEM = re.compile(
    r"^(?P<head>(?:take|bring|carry|run|hand|give|pass|deliver)\s+(?:it|them|the\s+[\w -]+?|"
    r"(?-i:[A-Z])[\w-]+(?:'s|\u2019s)\s+[\w -]+?)(?:\s+(?:from|out of|off)\s+[\w -]+?)?"
    r"(?:\s+(?:up|down|over|back|round|across))?\s+to)\s+(?P<pronoun>him|her)\b",
    re.IGNORECASE)
"""A thing taken to "him" or "her" ("Ken's book is on the table, take it up to him"): to the
one person said so far whom the pronoun may mean."""
_FALLBACK = re.compile(
    r"^(?:if not|if (?:they|it|that|those)(?:'re| are|'s| is)? (?:out|sold out|gone|not there|"
    r"none left|empty|finished)|if (?:they|you) (?:don't|do not|can't|cannot) (?:have|find|get)|"
    r"if (?:there's|there is|there are) (?:none|no\b)|if there (?:isn't|aren't|is not|are not)|"
    r"if (?:it|they)(?:'s| is|'re| are) not (?:there|in)|if (?:it|that) doesn't work|"
    r"if (?:they|you|it|the [\w' -]+?)\s+(?:have|has|'ve)\s+(?:got\s+)?(?:no|none)\b|"
    r"if (?:they|it|the [\w' -]+?)(?:'re| are|'ve| have| has| is|'s)\s+(?:run\s+)?out\b|"
    r"if (?:the )?[\w' -]+? (?:is|are) sold out)",
    re.IGNORECASE)
"""A condition that the first choice is not there ("if they're out"): what follows is a second
choice, not a second errand."""
_CONDITION_SUBJECT = re.compile(
    r"^(?:when(?:ever)?|once|as soon as|after|if|until)\s+(?P<who>(?:the|a|an|my|our)\s+[\w-]+|"
    r"(?-i:[A-Z])[\w-]+)\s+(?:is|arrives|gets|comes|wakes|'s|shows up|turns up)\b", re.IGNORECASE)
"""Who a condition is about ("once the plumber arrives"), whom "him" after it means."""
_EMOTICON = re.compile(r"(?<!\S)(?::-?[)(DPpO3]|;-?\)|<3+|xD|XD|:'\()(?=\s|$|[,.!?])")
"""A smiley typed in a text message (":)", "<3")."""
_TWO_FOR_TO = re.compile(r"(?P<before>(?<=\w)\s+)2(?=\s+(?P<next>[\w'@-]+))")
""""2" typed for "to": before a verb ("not 2 come in") or a person or place ("2 my friend");
a number before anything else ("2 colas")."""
_DETS_AND_PRONOUNS = frozenset({"the", "my", "your", "his", "her", "their", "our", "me", "him",
                                "them", "us", "mum", "dad", "grandma", "grandpa"})
_TEXT_SPEAK = re.compile(r"(?<![\w@'-])(?:" + "|".join(re.escape(w) for w in lexicon.TEXT_SPEAK)
                         + r")(?![\w@'-])", re.IGNORECASE)
_TOLD_WHEN = re.compile(r"^(?:tell|remind|ask|warn)\s+(?:(?:Professor|Prof\.?|Dr\.?|Mr\.?|Mrs\.?|"
                        r"Ms\.?)\s+)?\S+\s+(?P<rest>.+)$", re.IGNORECASE)
"""Whom to tell, then the rest, which may open with when ("tell Ken at 4:30 that ...")."""
_SORRY = re.compile(r"^(?:(?:er+|erm|um+|uh+|oh|oops|ah)[,\s]+)*sorry(?:[,\s]+sorry)*"
                    r"(?:[,.!\s]+(?P<rest>(?!to\b|for\b|about\b|if\b|but\b).*))?$", re.IGNORECASE)
"""A lone "sorry" between two requests ("go to the base, sorry, go to the fridge"): what
follows corrects what came before; not "sorry to bother you", "sorry, but ..."."""
_KEEP_AS_IS = re.compile(r"^(?:leave|keep) (?:it|them|the \w+) (?:open|closed|shut|as it is|"
                         r"as they are|where it is)$", re.IGNORECASE)
"""Nothing to do: "open the pantry and leave it open"."""
_ADDITION = re.compile(r"[,\s]+(?:as well|too|also)$|^also\s+", re.IGNORECASE)
_ONLY = re.compile(r"[,\s]+(?:only|alone|instead)$", re.IGNORECASE)
"""A correction that names someone else alone ("Actually, tell Inoue only")."""
_FORGET_THING = re.compile(r"^(?:please )?(?:don't|do not|dont) forget\s+(?!to\b)(?P<thing>.+)$",
                           re.IGNORECASE)
_FINITE = re.compile(r"^(?:\S+\s+){0,3}?(?:(?:is|are|was|were|has|have|had)(?:n't)?|am|hurts?|"
                     r"feels?|looks?|seems?|needs?|wants?|likes?|loves?|hates?|forgets?|keeps|"
                     r"kept|says|said|thinks|knows|reckons|mentioned)\b|"
                     # "the sofa's buried under his stuff": is, said short
                     r"^(?:\S+\s+){0,3}?[a-z]+(?:'s|\u2019s|'re)\s+(?:been|got|gone|still|not|"
                     r"never|all|always|just|really|so|too|[a-z]+ed|[a-z]+en|a bit|a little|"
                     r"quite|very|pretty|rather|feeling|killing|out of)\b|"
                     # "Grandma's cold, so ...", not "Grandma's cold tea"
                     r"^(?:\S+\s+){0,3}?[a-z]+(?:'s|\u2019s|'re)\s+(?:out|back|asleep|awake|hungry|"
                     r"thirsty|peckish|cold|hot|tired|sick|ill|busy|late|dead|broken|empty|full|"
                     r"ready|starving|freezing|boiling|knackered)(?=\s*(?:[,.;!?]|$|so\b|and\b|"
                     r"but\b|now\b|today\b|again\b))",
                     re.IGNORECASE)
_STARTS = re.compile(r"^(?:the|a|an|my|your|our|some)\b", re.IGNORECASE)
_IS_THERE = re.compile(
    r"^(?:is|are) there (?:still )?(?:(?:any|some|much|many|enough)\s+)?(?P<thing>.+?)"
    r"(?:\s+(?:left|anymore|any more|still))?(?:\s+(?:in|on|at|inside)\s+(?P<place>"
    r"(?:the|my|our|your)\s+.+?))?[?.!]*$", re.IGNORECASE)
"""A question of whether a thing is there ("Is there any milk left?"): a look for it."""
_TO_ME_AT = re.compile(r"\bto (?:me|us) (?:in|at|on|by|out in|up in|down in) "
                       r"(?P<place>bed|(?:the|my|our|[a-z][\w-]*'s|room)\s+[\w' -]+?)(?=$|[,.!?])",
                       re.IGNORECASE)
"""A delivery to the person at a place they name ("bring it to me in the garden")."""
_FOR_WHILE = re.compile(r"(?<=\S)\s+(?:around|about|round)?\s*(?:for a (?:bit|while|little while|"
                        r"few minutes|minute|moment)|around|about)$", re.IGNORECASE)
"""How long or how loosely to follow ("follow Mum around for a bit"): the follow skill ends
when the person stops; the words ask for nothing else."""
_BEFORE_I = re.compile(r",?\s+(?:before|by the time)\s+(?:i|we)\s+(?!(?:get|come|am|'m|are|'re)\s+"
                       r"back\b|return\b|arrive\b|get (?:home|in|here)\b)(?:\S+\s+){0,5}?\S+$",
                       re.IGNORECASE)
"""A time the person sets by what they will do next ("before I hoover"): the robot does the
errand now, which is before it. Not "before I get back": then the person is away, and what
is for them is not handed to them now."""
_PUT_FOR = re.compile(r"^(?P<main>(?:put|leave|set|place|pop)\s+.+?\s+(?:on|in|at|by|next to)\s+"
                      r".+?)\s+for\s+(?P<who>(?-i:[A-Z])[\w'-]+|the\s+[\w'-]+|him|her|them)$",
                      re.IGNORECASE)
"""A put-down with whom the thing is for ("put it on the table for Mum"): where it goes is
said; whose it is changes nothing the robot does."""
_GO_AND_WAIT = re.compile(r"^(?P<go>go|come|head)\s+(?:and\s+)?(?P<verb>wait|stay|sit|stand|"
                          r"hang around|hang about)\b(?:\s+(?:by|at|near|in|next to|outside|"
                          r"beside)\b)?(?P<rest>.*)$", re.IGNORECASE)
"""Going to wait somewhere ("go wait by the charging dock"): the going, and a part no skill
does."""
_LEFT_OPEN = re.compile(r"^(?P<thing>(?:the|my|our)\s+[\w -]+?)(?:\s+doors?)?(?:'s|\s+is|\s+has|"
                        r"\s+was)(?:\s+been)?(?:\s+left)?\s+(?:wide\s+)?(?:open|ajar)"
                        r"(?:\s+again)?$",
                        re.IGNORECASE)
"""A thing left open, said before asking to close it ("the fridge door's been left open")."""
_THE_ONE = re.compile(r"^the one(?: (?:i|you|we|he|she|they|someone)(?:'d| had)? "
                      r"(?:left|put|dropped|forgot))? (?:on|in|at|by|next to|from) "
                      r"(?P<place>.+?)(?:,? i mean)?$",
                      re.IGNORECASE)
"""Which thing, said after the errand ("The one I left on the TV desk, I mean"): its place."""
_WHETHER_IN = re.compile(r"^(?:check|see|find out|look|ask)\s+(?:whether|if)\s+(?P<who>(?:(?:"
                         r"professor|prof|dr|mr|mrs|ms)\.?\s+)?(?-i:[A-Z])[\w'-]+)\s+(?:is|'s)\s+"
                         r"(?:still\s+)?(?P<rest>(?:in|at|on|by|near)\s+.+?)[?.!]*$", re.IGNORECASE)
"""Whether someone is at a place ("check whether Inaba is in his office"): find them there."""
_WHERE_Q = re.compile(r"^(?:is|are)\s+(?P<who>he|she|they|(?-i:[A-Z])[\w'-]+)\s+"
                      r"(?P<rest>(?:still\s+)?(?:in|at|on|by|near|outside)\s+.+?)[?.!]*$",
                      re.IGNORECASE)
"""A question of where a person is ("is he in his room?"): where to look for them."""
_LOOK_IN = re.compile(r"^(?:check|look in|look inside|have a look in|have a look inside|"
                      r"check in|check inside|search)\s+(?:the|my|our|your)\s+\S",
                      re.IGNORECASE)
"""A look at a place that says what for only in the question before ("check the fridge")."""
_PAST = re.compile(
    r"^(?:so\s+|well\s+|oh\s+|um+\s+|uh+\s+)?(?:i|we|he|she|they|you|it|someone|somebody|"
    r"(?:my|our|his|her|their)\s+[\w-]+|(?-i:[A-Z])[a-z]+)"
    r"(?:'ve|'s|\s+have|\s+has)?(?:\s+(?:just|already|accidentally|finally|again))?\s+"
    r"(?:\w{3,}ed|left|lost|broke|broken|forgot|forgotten|spilt|spelt|made|went|gone|came|"
    r"took|taken|ran|run|fell|fallen|had|got|gotten|cut|hurt|burnt|met|saw|seen|spoke|"
    r"bought|brought|sent|told|said|thought|found|woke|slept|ate|drank|wrote)\b", re.IGNORECASE)
"""A subject and a verb in the past: an account of what happened ("I knocked my coffee
over", "we've just finished"), which asks for nothing by itself."""


@dataclass
class Reading:
    """An instruction read for planning: the doable clauses, what is not done and why, and the
    variables of parts the person took back (no step need use them)."""

    instruction: str
    clauses: list[str] = field(default_factory=list)
    not_done: list[NotDone] = field(default_factory=list)
    released: list[str] = field(default_factory=list)
    changed: bool = False
    user_at: str | None = None
    """Where the person says they are now ("I'm on the sofa"), as said."""
    people_at: dict[str, str] = field(default_factory=dict)
    """Where the person says others are ("he's at his desk"), by name (lower case)."""
    avoided: list[str] = field(default_factory=list)
    """Places the person said a thing is not to come from ("not from the pantry"): a plan that
    goes there for it is refused."""
    absent: list[str] = field(default_factory=list)
    """People (lower case) the person said are not to be handed the thing ("not to Inoue
    herself"): it is left at their place."""
    no_buying: bool = False
    """Whether the person said not to buy ("don't buy it, just pick it up")."""
    shopping: bool = False
    """Whether the errand is said to be done out shopping ("pick up some milk while you're
    out"): a plan that buys nothing is refused, as the milk at home is not meant."""
    unclear: list[str] = field(default_factory=list)
    """Corrections the reading cannot apply ("no, not that one, the other one" with no other
    one): the errand is refused, as a plan could do what the person took back."""

    @property
    def text(self) -> str:
        """The doable errand as one instruction: the original when nothing was changed."""
        if not self.changed:
            return self.instruction
        return ", then ".join(self.clauses)


def _strip_polite(text: str) -> str:
    """``text`` without polite openings and endings, an opening "-ing" verb in its base form."""
    prev = None
    text = text.strip(" ,")
    while prev != text:
        prev = text
        text = lexicon.POLITE_OPENERS.sub("", text).strip(" ,")
        text = lexicon.message_without_ending(text) if lexicon.MESSAGE_OPENER.match(text) \
            else lexicon.POLITE_ENDINGS.sub("", text).strip(" ,")
    return _base_form(text)


_PARTICLE = re.compile(
    r"(?<=\S)\s+(?:up|down|over|out|across|round|along|back down|back up|on over)"
    r"(?=\s+(?:to|into|onto|towards?)\s)", re.IGNORECASE)
_WHOEVER = re.compile(r"\bwhoever(?:'s|\u2019s| is)\s+(?=(?:at|on|in|by|near|sitting|standing|"
                      r"waiting|there|here)\b)",
                      re.IGNORECASE)


_REPORT_BACK = re.compile(
    r"^(?:tell me|report back|report|get back to me|come back and tell me)(?: to (?:me|us))?"
    r"(?: what you (?:find|see|found|saw))?(?:\s+(?:in|at|up in|down in)\s+(?:the|my|our)\s+\S+"
    r"(?:\s+\S+)?)?$", re.IGNORECASE)
"""A request to report with nothing more to say: after a look, come back and say what it found."""
_ANSWER_BACK = re.compile(
    r"^(?:(?:come|get|go) back and |then |and )?(?:(?:tell|let|give|bring) (?:me|us)(?: know)?"
    r"(?: back)?\s+(?:what (?:he|she|they|it) (?:said|says|answered|answers|replied|replies|"
    r"tells? you|told you|wants?)|(?:(?:the|his|her|their)\s+)?(?:answer|reply|response)|"
    r"(?:if|whether|when|what|how) \S+.*)|"
    r"(?:tell|let|give|pass|bring) (?:(?-i:[A-Z])[\w'-]+|him|her|them|the \w+)(?: know)?"
    r"(?: back)?\s+(?:what (?:he|she|they|it) (?:said|says|answered|answers|replied|replies|"
    r"wants?)|(?:the|his|her|their) (?:answer|reply|response))"
    r"(?:\s+(?:in|at|on)\s+.+)?)$", re.IGNORECASE)
"""A report of an answer ("tell me what he said", "let me know the answer", "tell Grandma her
answer"): after a question, what the robot would have to hear."""
_PAST_SAID = re.compile(
    r"\b(?:i|we|you|he|she|they|it|someone|somebody)\s+(?:just\s+|already\s+)?(?:\w+ed|ran|ate|"
    r"had|was|were|did|left|went|came|got|took|forgot|lost|broke|made|said|told|bought|drank|"
    r"threw|spilt|spilled)\b", re.IGNORECASE)
"""A clause telling what happened ("we ran out", "she called"), not what to do."""
_LET_KNOW = re.compile(r"^let\s+(?P<who>.+?)\s+know(?:\s+that)?(?=\s|$)", re.IGNORECASE)
_PICK_ME_UP = re.compile(r"^pick\s+(?P<who>me|us)\s+up\s+", re.IGNORECASE)
_GO_AND = re.compile(r"^(?:go|come|run)\s+(?:and\s+)?(?=(?:buy|order|fetch|grab|tell|ask|greet|"
                     r"collect|deliver|purchase|pay for|remind)\b)", re.IGNORECASE)
_HAVE_IT = re.compile(r"\bhave\s+(?P<it>it|them)\s+(?:brought|taken|delivered|sent)\s+(?:up\s+"
                      r"|down\s+|over\s+)?to\b", re.IGNORECASE)
_HELP_TO = re.compile(r"^(?:help\s+(?P<who>(?:the\s+)?\S+)\s+(?:(?:get|walk|go)\s+)?(?:over\s+)?|"
                      r"walk\s+(?P<walked>(?-i:[A-Z])[\w'-]+|him|her|them|the\s+(?!way\b)\w+)"
                      r"\s+(?:out\s+|over\s+|back\s+|down\s+|up\s+|round\s+|across\s+)?)"
                      r"to\s+", re.IGNORECASE)
"""Helping or walking someone to a place is guiding them ("walk Grandma out to the garden")."""
_PEEK = re.compile(r"^(?:have|take|grab)\s+a\s+(?:quick\s+)?(?:peek|look|squint|gander|glance)\s+"
                   r"(?:at|in|inside)\s+(?=(?:the|my|our|your|his|her)\s)", re.IGNORECASE)
"""A look at a place said as a noun ("have a peek at the bedside table"): check it."""
_SEE_WHO = re.compile(r"^(?:(?:go|come|pop|nip|run|head)(?:\s+(?:in|up|down|over|out|round))?\s+"
                      r"(?:and\s+)?)?(?:see|find out|look and see)\s+"
                      r"(?=(?:who|what)(?:'s|\u2019s|\s+is|\s+are)\s)", re.IGNORECASE)
"""A look said as what it should find out ("go and see who is at the front door"): a check of
who or what is there, never a bare trip."""
_IS_IT_THERE = re.compile(r"^(?:is|are)\s+(?P<thing>(?:my|the|our|your|his|her|their)\s+.+?)\s+"
                          r"(?:there|in there|on there|in it|on it)[?.!]*$", re.IGNORECASE)
"""A question after a look of whether a thing is there ("are my glasses there?")."""
_FRONTED_THERE = re.compile(
    r"^(?P<where>(?:in|on|at|inside|under|behind|beside|next to|in front of)\s+[^,]+?),?\s+"
    r"there(?:'s| is| are)\s+(?P<thing>.+)$", re.IGNORECASE)
"""Where a thing is, said first ("in the pantry there's a granola bar")."""
_FRONTED = re.compile(r"^(?!.*\b(?:is|are|was|were|be|has|have|had|left|put|dropped|been|got|"
                      r"goes|went|needs|wants|there|here|still|should|would|could|must|might|may|"
                      r"will|fell|fallen|slipped|rolled|chewed|broke|spilled|spilt|so|because|"
                      r"since|week|yesterday)\b)(?:the|my|your|his|her|our|their|this|that|(?-i:[A-Z])[\w-]+'s"
                      r"(?!\s+(?:at|in|on|by|near|outside|out)\b))\s+[\w -]+$", re.IGNORECASE)
"""A thing said first, on its own ("The juice, bring it to Mum")."""
_WAIT_FOR = re.compile(r"^wait\s+(?:for|on)\s+(?P<who>.+?)\s+(?P<where>(?:at|in|by|outside|near|"
                       r"down at|downstairs at)\s+.+)$", re.IGNORECASE)
"""Someone to wait for somewhere ("wait for the guest at the front door")."""
_WAIT_AT_FOR = re.compile(r"^wait\s+(?P<where>(?:at|in|by|outside|near|down at|downstairs at)\s+"
                          r".+?)\s+(?:for|on)\s+(?P<who>.+)$", re.IGNORECASE)
"""The same said the other way round ("wait at the lab door for Inaba")."""
_SHOW_THE_WAY = re.compile(r"^show\s+(?P<who>.+?)\s+(?:the way|how to get)\s+to\s+(?P<dest>.+)$",
                           re.IGNORECASE)
"""Someone shown the way somewhere ("show the plumber the way to the bathroom"): led there."""
_MAY_I_HAVE = re.compile(r"^(?:any chance (?:of|i could (?:get|have))|could i (?:get|have)|can i "
                         r"(?:get|have)|may i (?:get|have))\s+(?P<thing>(?:a|an|some|the|my|@)\S*"
                         r"(?:\s.*)?)$", re.IGNORECASE)
"""A request put as a question about the speaker ("any chance of a coffee?"): a wish."""
_CHECK_FOR = re.compile(
    r"^(?:just\s+)?(?:check|search)\s+(?P<place>(?:the|my|our|his|her|their|"
    r"(?-i:[A-Z])[\w-]+'s)\s+[\w -]+?)\s+for\s+(?P<thing>(?!(?:me|us|you|him|her|them)\b)"
    r"(?:the|my|our|his|her|their|a|an|any|some|(?-i:[A-Z])[\w-]+'s)\s+.+)$", re.IGNORECASE)
"""A place searched for a thing ("check the living room for Ken's phone"): a look for it
there."""
_RUN_ON_WHERE = re.compile(
    r"(?<=[a-z])\s+(?:it|they)(?:'s|'re|\s+is|\s+are|\s+should\s+be|\s+might\s+be|"
    r"\s+must\s+be)(?:\s+(?:probably|still|usually))?\s+(?=(?:in|on|inside|under|behind|beside|"
    r"next to|on top of)\s+(?:the|my|our|your|his|her|their)\s)", re.IGNORECASE)
"""Where a thing is, said on without a pause after naming it ("find the scissors they should
be in the blue drawer"): where to look, as "the scissors in the blue drawer"."""
_POP_OVER = re.compile(
    r"^(?:pop|nip|dash|hop|zip|scoot|run)(?:\s+(?:over|down|up|out|across|round|back))?"
    r"\s+(?=(?:to|into|in to|by)\s)", re.IGNORECASE)


_FELL = re.compile(
    r"^(?P<thing>(?:the|a|an|his|her|their|my|our|(?-i:[A-Z])[\w-]+'s)\s+[\w -]+?)\s+"
    r"(?:fell|has fallen|have fallen|slipped|rolled|dropped|blew)\s+(?:down\s+|off\s+|out\s+)?"
    r"(?P<prep>in|on|at|by|under|next to|near|inside|behind|beside|in front of|into|onto)\s+"
    r"(?P<place>[^,;.!?]+?)(?:\s+(?:again|earlier|this morning|last night))?$", re.IGNORECASE)
"""Where a thing ended up ("Grandma's glasses fell behind the sofa")."""
_LEFT_THING = re.compile(
    r"^(?P<who>(?-i:[A-Z])[\w'-]+|he|she|they|i|we|someone|somebody)(?:'s|'ve| has| have| had)?"
    r"\s+(?:left|put|dropped|forgotten|forgot|forget|leave)\s+(?P<thing>(?:the|a|an|his|her|their|"
    r"my|our|some)"
    r"\s+.+?)\s+(?P<prep>in|on|at|by|under|next to|near|inside|behind|beside|in front of)\s+"
    r"(?P<place>.+?)"
    r"(?:\s+again|\s+earlier|\s+this morning|\s+last night)?$", re.IGNORECASE)
"""Someone left a thing somewhere ("Ken's left his dirty plate in his room again"): where the
thing is, for what follows ("take it down to the sink")."""
_SOMEBODY = frozenset({"someone", "somebody", "anyone", "anybody", "everyone", "everybody"})
_FETCH_IT_FROM = re.compile(
    r"^(?:so\s+|and\s+)?(?:grab|get|take|fetch|pick up)\s+(?:it|them)(?:\s+(?:straight|directly|"
    r"right))?\s+(?:from|out of)\s+(?P<place>.+)$", re.IGNORECASE)
"""Where to get what was just asked for, said after it ("... so grab it from the fridge")."""
_OWNED = re.compile(
    r"^(?:that|this|the)\s+(?P<thing>.+?)\s+(?P<prep>on|in|at|by|next to)\s+(?P<place>.+?)\s+"
    r"(?:is|are)\s+(?P<owner>(?-i:[A-Z])[\w'-]+)(?:'s|\u2019s)$", re.IGNORECASE)
"""Whose a thing is, and where ("That parcel on the counter is Inoue's"): a delivery to them."""
_TRANSITION = re.compile(r"^(?:come|go|get|head) (?:back|home|back home)(?: (?:in|inside|up|"
                         r"down|here|home|downstairs|upstairs))?$", re.IGNORECASE)
"""A return said only on the way to the next step ("then come back in and open the door")."""
_KIN_NAMED = re.compile(
    r"\b(?:my|our|your)\s+(?:little\s+|big\s+|older\s+|younger\s+)?(?:brother|sister|son|"
    r"daughter|friend|colleague|boss|flatmate|roommate|cousin|uncle|aunt|neighbour|neighbor|"
    r"husband|wife|partner)\s+(?P<name>(?-i:[A-Z])[\w'-]+)", re.IGNORECASE)
_WHO_DID = re.compile(
    r"\s+(?:that\s+|which\s+)?(?:i|we|you|he|she|they)(?:'ve|'d| have| had)?\s+(?:just\s+)?"
    r"(?:ordered|asked for|wanted|bought|paid for|mentioned|left|put|dropped|forgot)"
    r"(?=\s+(?:on|in|at|by|under|next to|near|inside)\s|\s*$)", re.IGNORECASE)
"""A relative clause that only says whose a thing is ("the @food@ I ordered"): kept as the
place it names, if any ("the tea I left on the counter" -> "the tea on the counter")."""
_FOR_A_MEAL = re.compile(r"\s+for (?:breakfast|lunch|dinner|supper|later|tonight|the morning|"
                        r"the evening|the afternoon|the weekend|school|work|the (?:meeting|trip|"
                        r"journey|party|road|train|bus|guests|visitors|seminar|talk|lecture|"
                        r"workshop|presentation|picnic|team|office|lab))$", re.IGNORECASE)
"""What a thing is for ("for breakfast", "for school"): it changes nothing the robot does."""
_LYING = re.compile(
    r"(?P<before>\w+)\s+(?:sitting|lying|left|kept|stored|standing)(?:\s+(?:out|around|about))?"
    r"(?=\s+(?:on|in|at|by|next to|under|inside|near)\s)", re.IGNORECASE)


def _where_a_thing_lies(m: re.Match[str]) -> str:
    """"the printout sitting on the printer" -> "the printout on the printer"; a person's
    posture stays ("the man sitting on the sofa"), and so does who left it ("the mug Ken left
    on the table" is no "mug Ken")."""
    ahead = m.string[: m.start()].split()[-1:]  # "mug Ken", not "the Coke"
    named = m.group("before")[:1].isupper() and re.search(r"\bleft\b", m.group(0)) is not None \
        and bool(ahead) and ahead[0].islower() and ahead[0] not in lexicon.DETERMINERS
    return m.group(0) if named or m.group("before").lower() in lexicon.PERSON_NOUNS \
        else m.group("before")


_ON_IT = re.compile(r"^(?P<keep>(?:bring|get|fetch|grab|pick up|take)\s+(?:back\s+)?"
                    r"(?:me\s+|us\s+)?(?:the|a|an|my|some)\s+[a-z]+)\s+(?:on|in|inside|off|from)\s+(?:it|there)\b"
                    r"(?=\s*(?:[,.!?;]|$|\s(?:and|then|to|for)\b))", re.IGNORECASE)
"""Where a thing lies said as the place just named ("... and bring back the folder on it"): the
fetch is from where the robot is, and "on it" is no part of the thing's name."""


_WHOM_FIRST = re.compile(
    r"^(?P<verb>bring|buy|get|fetch|give|take|hand|pass)\s+(?P<prep>to|for)\s+"
    r"(?P<who>me|us|him|her|them|(?:(?i:professor|dr|mr|mrs|ms)\.?\s+)?(?-i:[A-Z])[\w'-]+)\s+"
    r"(?P<thing>(?:a|an|the|some|my|his|her|their|this|that|one|two|three|@)\S*(?:\s.*)?)$",
    re.IGNORECASE)
"""Whom for said before the thing ("buy for me a sandwich", "bring to Inoue the report"): the
thing, then whom it is for, as the rest of the parser reads it."""


def _plain(text: str) -> str:
    """``text`` with what a direction adverb adds to "to" dropped ("take it down to the sink",
    "bring them up to me", "walk over to the shop"), "whoever is at X" as the person at X, "let
    X know" as "tell X", and "pop down to" as "go to"."""
    text = _PARTICLE.sub("", text)
    text = _WHOM_FIRST.sub(r"\g<verb> \g<thing> \g<prep> \g<who>", text)  # "buy for me a ..."
    text = re.sub(r"^(?P<v>tell|remind)\s+(?P<who>(?-i:[A-Z])[\w'-]+)\s+again\s+(?=that\s)",
                  r"\g<v> \g<who> ", text, flags=re.IGNORECASE)  # "tell Grandma again that"
    text = _ON_IT.sub(r"\g<keep>", text)  # "... and bring back the folder on it": from there
    text = _HEDGE.sub("", text)  # "I think I left it in the kitchen": what was said, hedged
    text = _FRONTED_THERE.sub(r"there's \g<thing> \g<where>", text)  # "in the pantry there's"
    text = _RUN_ON_WHERE.sub(lambda m: m.group(0) if _in_a_message(text, m.start()) else " ",
                             text)  # "search for the scissors they should be in the drawer";
    # "tell Ken it's in the fridge" is what Ken is told
    text = re.sub(r"\s+(?:that|which)(?:'s|\s+is|\s+are)\s+(?=(?:in|on|at|under|by|next to|inside|"
                  r"behind|beside|near)\s)", " ", text, flags=re.IGNORECASE)  # "the cup that's on"
    text = _CHECK_FOR.sub(r"look for \g<thing> at \g<place>", text)  # "check X for Y"
    text = _SHOW_THE_WAY.sub(r"take \g<who> to \g<dest>", text)  # "show the plumber the way to"
    text = _MAY_I_HAVE.sub(r"I'd like \g<thing>", text)  # "any chance of a coffee?"
    # "let Inoue know ...", "let Ken know Mum wants him": Ken is told that Mum wants him
    text = _LET_KNOW.sub(lambda m: f"tell {m.group('who')}" + (
        "" if m.group("who").lower() in {"me", "us"} or re.match(
            r"\s*(?:$|whether|if|about|to|what|when|where|how|who|why|which)\b",
            m.string[m.end():], re.IGNORECASE) else " that"), text)
    text = re.sub(r"^(?:inform|notify)\s+(?=\S+\s+(?:that|about)\b)", "tell ", text,
                  flags=re.IGNORECASE)  # "inform Inoue that the seminar moved"
    text = _POP_OVER.sub("go ", text)  # "pop down to the corner shop"
    text = _PEEK.sub("check ", text)  # "have a peek at the bedside table"
    if not re.search(r",\s*(?:could|can|would|will)\s+you\b", text, re.IGNORECASE):
        # "I want Ken to know we're proud of him", but not "..., could you pop up": where the
        # message ends is not said
        text = _WANT_KNOW.sub(lambda m: f"tell {m['who']} that ", text)
    text = _PICK_UP_SOMEONE.sub(lambda m: f"meet {m['who']} at " if
                                lexicon.names_person(m["who"]) else m.group(0), text)
    text = _SEE_WHO.sub("check ", text)  # "go and see who is at the door": look who is
    text = re.sub(r"^(?:i|we) (?:need|want|would like|'d like) (?:someone|somebody|you) to\s+", "",
                  text, flags=re.IGNORECASE)  # "I need someone to answer a visitor's questions"
    great = re.match(r"^it(?:'d| would) be (?:great|nice|lovely|good|awesome|brilliant) if "
                     r"(?:you|someone|somebody) (?:could )?"
                     r"(?P<verb>got|brought|fetched|bought|took)\s+(?P<rest>.+)$", text,
                     re.IGNORECASE)
    if great is not None:  # "it would be lovely if you fetched me a tea from the cafe"
        base = {"got": "get", "brought": "bring", "fetched": "fetch", "bought": "buy",
                "took": "take"}[great.group("verb").lower()]
        text = f"{base} {great.group('rest')}"
    text = re.sub(r"^(pick|grab|fetch)\s+(it|them|this|that|those)\s+up\b", r"\1 \2", text,
                  flags=re.IGNORECASE)  # "pick it up and put it on the table"
    text = re.sub(r"^(?:tell|say)\s+to\s+(?=(?-i:[A-Z])\w+\s)", "tell ", text,
                  flags=re.IGNORECASE)  # "please tell to Grandma dinner is ready"
    text = re.sub(r"^(bring|take|carry)\s+(it|them)\s+(?=(?:my|his|her|our|your)\s+\w+$)",
                  r"\1 \2 to ", text, flags=re.IGNORECASE)  # "bring it my desk"
    text = re.sub(r"^(?:show|take|bring)\s+me\s+(?:where|to where)\s+(?P<place>(?:the|my|our)\s+"
                  r".+?)\s+is$", r"guide me to \g<place>", text, flags=re.IGNORECASE)
    text = re.sub(r"^ask\s+(?P<shop>the\s+(?:cafe|café|shop|corner cafe|corner shop|bakery|"
                  r"canteen|subway))\s+for\s+(?P<thing>.+)$", r"buy \g<thing> at \g<shop>", text,
                  flags=re.IGNORECASE)  # "ask the cafe for a @coffee@"
    text = re.sub(r"^(?:say|send|give)\s+(?P<what>hello|hi|good morning|good night|goodnight)\s+to"
                  r"\s+(?P<who>(?:\S+\s+){0,2}?\S+)\s+(?:from|for)\s+(?P<me>me|us)$",
                  r"tell \g<who> \g<what> from \g<me>", text,
                  flags=re.IGNORECASE)  # "say hi to Professor Inaba for me": from the sender
    text = re.sub(r"^go\s+(?:and\s+)?(?:see|visit)\s+(?=(?-i:[A-Z]))", "go to ", text,
                  flags=re.IGNORECASE)  # "go see Inoue on the third floor"
    text = re.sub(r"^(bring|get|fetch|grab)\s+(me|us|him|her)\s+back\s+", r"\1 \2 ", text,
                  flags=re.IGNORECASE)  # "bring me back an egg sandwich"
    text = _HELP_TO.sub(lambda m: f"guide {m.group('who') or m.group('walked')} to ", text)
    text = _PICK_ME_UP.sub(lambda m: f"get {m.group('who')} ", text)  # "pick me up a sandwich"
    text = _GO_AND.sub("", text)  # "go buy me @food@"
    text = re.sub(r"^(?:take|ride|use|catch|get in|get into)\s+(?:the\s+)?(?:elevator|lift|stairs"
                  r"|escalator)\s+(?:(?:up|down)\s+)?(?=to\s)", "go ", text,
                  flags=re.IGNORECASE)  # "take the elevator to 2F": the way there, not a thing
    going = re.match(r"^(?:go|come|run)\s+(?:and\s+)?(?P<rest>\S.*)$", text, re.IGNORECASE)
    then = verb_of(going.group("rest")) if going is not None else None
    if going is not None and not _GO_AND_WAIT.match(text) and (
            _uncovered(going.group("rest")) is not None or
            (then is not None and then[0] != "go" and
             not re.match(r"(?:to|by|up|down|into|onto)\b", then[2], re.IGNORECASE))):
        # "go check the fridge", "go charge yourself": what to do there, not where to go
        # ("go close to the window" goes)
        text = going.group("rest")
    text = _HAVE_IT.sub(lambda m: f"bring {m.group('it')} to", text)  # "have it brought to"
    if not re.match(r"^(?:tell|ask|say|remind|let)\b", text, re.IGNORECASE):
        text = _FOR_A_MEAL.sub("", text)  # "put @drink@ on the table for breakfast"
    text = _KIN_NAMED.sub(lambda m: m.group("name"), text)  # "my brother Ken": Ken
    text = re.sub(r"\b((?:this|that|these|those)\s+[\w-]+(?:\s+[\w-]+)?)\s+of (?:mine|ours)\b",
                  r"\1", text, flags=re.IGNORECASE)  # "this mug of mine": this mug
    text = _WHO_DID.sub("", text)  # "the cup of tea I left on the counter"
    text = _LYING.sub(_where_a_thing_lies, text)
    return _WHOEVER.sub("the person ", text)


def _base_form(text: str) -> str:
    """``text`` with an opening "-ing" verb in its base form when that is a verb the parser or
    the lexicon knows ("getting me a coffee" -> "get me a coffee", after "would you mind")."""
    parts = text.split(maxsplit=1)
    if not parts or not parts[0].lower().endswith("ing") or len(parts[0]) < 5:
        return text
    stem = parts[0][:-3]
    rest = f" {parts[1]}" if len(parts) > 1 else ""
    for base in (stem, stem + "e", stem[:-1] if stem[-1:] == stem[-2:-1] else None):
        if base and (verb_of(base + rest) is not None or base.lower() in lexicon.UNCOVERED_VERBS):
            return base + rest
    return text


def _visitor(text: str, upcoming: str) -> str:
    """``text`` as a find when it says a person is somewhere and what comes next acts on them
    ("there's a visitor at the lab door, please take them to ..."); else ``text``: "there's a
    man at the door, tell Mum" is news for Mum, not a visit to the door."""
    visitor = re.match(r"^there(?:'s| is)\s+(?P<who>(?:a|an|some)\s+(?:[\w-]+\s+)?[\w-]+)\s+"
                       r"(?P<where>(?:at|in|by|near|outside)\s+.+)$", text, re.IGNORECASE)
    if visitor is None or not lexicon.names_person(visitor.group("who")):
        return text
    if not re.search(r"\b(?:them|him|her)\b", upcoming, re.IGNORECASE) and not re.match(
            r"^(?:greet|welcome|guide|show|let)\b", upcoming, re.IGNORECASE):
        return text
    return f"find the {visitor.group('who').split(maxsplit=1)[1]} {visitor.group('where')}"


def _is_vocative(word: str, rest: str) -> bool:
    """Whether ``word`` is what the person calls the robot ("Michael, follow ..."): not a word
    of the lexicon or of a verb, and what follows opens with a verb."""
    low = word.lower()
    if word.rstrip(",").capitalize() in lexicon.NOT_NAMES or "'" in word:
        return False
    if low in lexicon.FUNCTION_WORDS or low in lexicon.DETERMINERS or low in lexicon.SUBJECTS \
            or low in lexicon.UNCOVERED_VERBS or low in lexicon.PERSON_NOUNS:
        return False
    if verb_of(word) is not None or lexicon.NEGATION.match(word) or lexicon.CANCEL.match(word):
        return False
    if lexicon.CORRECTION.match(word) or lexicon.POLITE_OPENERS.match(word + " "):
        return False
    return verb_of(_strip_polite(rest)) is not None


def _names_in(text: str) -> list[str]:
    """The people ``text`` names ("Ken asked ...", "give it to Inoue")."""
    return [n for m in _NAMED.finditer(text) for n in [m.group("name") or m.group("name2")]
            if n not in lexicon.NOT_NAMES and verb_of(n) is None]


def _one_name(names: list[str], pronoun: str) -> str | None:
    """The one name said so far that ``pronoun`` may stand for, or None (nobody, or several:
    "Mum said Ken is thirsty, bring her a cola" does not say whom "her" means)."""
    fits = {n for n in names if lexicon.may_be(pronoun, n)}
    return fits.pop() if len(fits) == 1 else None


def _someone_else(instruction: str, pronoun: str, name: str) -> bool:
    """Whether ``instruction`` names anyone but ``name`` whom ``pronoun`` may mean: a kin word
    ("my son", "Dad") or a capitalised word that is no verb or word of the lexicon."""
    for m in re.finditer(r"\b(?P<word>[A-Za-z][\w-]*)", instruction):
        word = m.group("word")
        low = word.lower()
        if low == name.lower() or word in lexicon.NOT_NAMES or \
                low in {"he", "him", "his", "she", "her", "hers", "they", "them", "their"}:
            continue
        kin = low in lexicon.MALE or low in lexicon.FEMALE
        if (kin or word[0].isupper() and low not in lexicon.FUNCTION_WORDS and
                low not in lexicon.DETERMINERS and low not in lexicon.SUBJECTS and
                not lexicon.POLITE_OPENERS.match(word + " ") and verb_of(word) is None) and \
                lexicon.may_be(pronoun, word):
            return True
    return False


def _theirs(text: str, name: str) -> str:
    """``text`` with "his place" as ``name`` and "her desk" as "NAME's desk"."""
    return _THEIR.sub(lambda m: name if m["noun"] == "place" else f"{name}'s {m['noun']}", text)


def _starts_account(text: str) -> bool:
    """Whether ``text`` is a first-person account of a step ("I go to the kitchen", "I'd walk
    over to the shop"): a subject, then a verb the parser or the lexicon knows."""
    m = _FIRST_PERSON.match(text)
    return m is not None and (verb_of(m.group("rest")) is not None or
                              _uncovered(m.group("rest")) is not None)


_TELL = r"^(?:tell|let\s+(?:\S+\s+){1,2}?know|inform|remind|warn)\s+\S+"
_TELL_WHOM = re.compile(r"^(?:(?:go|please)\s+)*(?:tell|inform|remind|warn)\s+(?:(?:Professor|"
                        r"Prof\.?|Dr\.?|Mr\.?|Mrs\.?|Ms\.?)\s+)?\S+\s+", re.IGNORECASE)
"""A message's opening up to whom it is for, to tell a new hearer from new words."""
_MESSAGE = re.compile(rf"{_TELL}\s+\S", re.IGNORECASE)
_TOLD_ALONE = re.compile(rf"{_TELL}(?:\s+\S+)?$", re.IGNORECASE)
"""Whom a message is for, its words still to come ("Tell Mum... that the doctor rang")."""
_LINKED = re.compile(r"^(?:so|because|cause|'cause|since|as|given that|seeing as|though|although|"
                     r"which|that|and that|"
                     r"but that)\s+", re.IGNORECASE)
_STATED = re.compile(r"^(?:i|we|you|he|she|they|it|there|that|this|(?:the|my|our|his|her|their)"
                     r"\s+[\w-]+)(?:'s|'re|'m|'ll|'d|'ve|\s+(?:is|are|was|were|will|would|can|"
                     r"could|should|must|might|may|has|have|had|won't|can't|isn't|aren't|"
                     r"doesn't|don't|didn't|needs?|wants?))\b", re.IGNORECASE)
_ASKED_TO = re.compile(r"^(?:tell|remind|warn|ask)\s+\S+(?:\s+\S+)?\s+(?:to|not to)\s+\S|"
                       r"\b(?:needs? to|has to|have to|should|must|ought to)\s+\S", re.IGNORECASE)
"""A message that asks its hearer to do something ("tell Mum to call me", "he needs to ...")."""
_SOMEONE_THERE = re.compile(r"^(?:he|she|they)(?:'s|'re|\s+is|\s+are)\s+(?:still\s+|probably\s+|"
                            r"just\s+)?(?:in|at|on|by|near|upstairs|downstairs|outside|out)\b",
                            re.IGNORECASE)


def _message_goes_on(previous: str, piece: str, sep: str) -> bool:
    """Whether ``piece`` goes on with the message ``previous`` asks to pass on ("tell Inaba the
    package is here and she should pick it up", "..., so he can use it"): no request of its own,
    and linked to it ("and", "so", "because") or said as a statement. Where the person is
    ("she's in the garden") is for the robot, not the message."""
    said = _strip_polite(previous)
    if _MESSAGE.match(said) is None and not (
            _TOLD_ALONE.match(said) and re.match(r"^that\s", piece.strip(), re.IGNORECASE)):
        return False
    if re.match(r"^(?:but|and)?\s*(?:don't|do not|dont|never)\s+(?:tell|mention|let|ask)\b",
                piece.strip(" ,"), re.IGNORECASE):
        return False  # "..., but don't tell Kurotobi": for the robot, not the message
    if re.match(r"^that\s+\S", piece.strip(" ,"), re.IGNORECASE) and re.search(
            r"\band\b", sep, re.IGNORECASE):
        return True  # "tell Inaba the seminar starts at 3 and that it's in 31A": more of it
    if sep.strip().lower() == "and" and (
            verb_of(piece.strip()) is not None or _uncovered(piece.strip()) is not None) and \
            sends_on(said, piece):
        return True  # "tell Ken to go to the shop and buy milk": his to do, with no pause
    linked = _LINKED.match(piece.strip(" ,")) is not None
    body = _strip_polite(_LINKED.sub("", piece.strip(" ,"))).strip(" ,.!?")
    hearer = re.match(r"^(?:tell|remind|warn|ask)\s+(?P<who>[\w'-]+)", said, re.IGNORECASE)
    there = _SOMEONE_THERE.match(body)
    pronoun = re.split(r"['\s]", body, maxsplit=1)[0]
    told_of = [n for n in lexicon.words(said[hearer.end():]) if n in lexicon.KIN_NAMES or
               n in lexicon.PERSON_NOUNS] if hearer is not None else []
    if there is not None and hearer is not None and re.search(r"\band\b", sep, re.I) and \
            any(lexicon.may_be(pronoun, n) for n in told_of):
        return True  # "tell Mum that Grandma is looking for her and she's in the living
        # room": she may be Grandma, named in it, so it is told (turned where it is the hearer)
    if re.fullmatch(r"not\s+(?:at\s+|on\s+)?(?:\d{1,2}(?::\d\d)?(?:\s*[ap]m)?|one|two|three|"
                    r"four|five|six|seven|eight|nine|ten|eleven|twelve|noon|monday|tuesday|"
                    r"wednesday|thursday|friday|saturday|sunday)", body, re.IGNORECASE) and \
            re.search(r"\d|\b(?:at|on)\s", said):
        return True  # "tell Inoue that the meeting is at 3, not 2": the hearer's correction
    if sep.strip().lower() == "and" and verb_of(body) is None and _uncovered(body) is not None \
            and _ASKED_TO.search(said) and not re.match(r"^(?:also|then|please|now)\b",
                                                        piece.strip(), re.IGNORECASE) and \
            not re.search(r"\b(?:too|as well|yourself)\b", piece, re.IGNORECASE):
        return True  # "tell Ken he needs to come down and help his mum": his to do ("and
        # also book room 31A" is the robot's, which it cannot do)
    if re.match(r"^(?:it's|it is|they're|they are|its)\s+(?:on|in|at|by|under|next to|near|"
                r"inside|outside|behind)\s", body, re.IGNORECASE) and (
            linked or re.search(r"\b(?:and|but)\b|,", sep, re.IGNORECASE)):
        return True  # "tell Ken his package arrived and it's on his desk": where it is, told
    if not body or verb_of(body) is not None or _uncovered(body) is not None or \
            lexicon.CORRECTION.match(body) or lexicon.CANCEL.match(body) or \
            _SOMEONE_THERE.match(body) or _WHERE_IT_IS.match(body) or \
            lexicon.CONDITION.match(body) or lexicon.POLITE_ENDINGS.fullmatch(body):
        return False
    if linked or re.search(r"\b(?:and|but|or)\b", sep, re.IGNORECASE):
        return True
    return _STATED.match(body) is not None or (
        re.match(r"^(?-i:[A-Z])[a-z]+\s+(?:is|was|has|needs|wants|can't|isn't)\s", body) is not None
        and _THEY_ARE_AT.match(body) is None)  # "..., Grandma is resting": why, told too


def _opens_clause(piece: str) -> bool:
    """Whether a piece after "and" or a comma starts a clause of its own (a verb, a subject and
    a verb, a negation, a condition, a correction), rather than continuing a list of things."""
    text = _plain(_strip_polite(piece))
    if not text:
        return True
    sorry = _SORRY.match(piece.strip())
    if sorry is not None and sorry["rest"] and verb_of(_strip_polite(sorry["rest"])) is not None:
        return True  # "go to the base, sorry go to the fridge"
    first = text.split()[0].lower().strip(",")
    if verb_of(text) is not None or first in lexicon.UNCOVERED_VERBS:
        return True
    if lexicon.NEGATION.match(text) or lexicon.CANCEL.match(text) or _FORGET.match(text) or \
            _WITHOUT.match(text):
        return True
    when = lexicon.TIME.match(text)
    if when is not None and verb_of(text[when.end():].strip(" ,")) is not None:
        return True  # "... and at 3 pm bring her a green tea"
    if lexicon.CORRECTION.match(text) or re.match(r"^(?:if|unless|only|when|once|in case|as long|"
                                                  r"provided|until|instead|not)\b", text, re.I):
        return True
    m = _FIRST_PERSON.match(text)
    if m is not None and (verb_of(m.group("rest")) is not None or
                          m.group("rest").split()[0].lower() in lexicon.UNCOVERED_VERBS):
        return True
    return _WANT_THING.match(text) is not None or _WHERE_IT_IS.match(text) is not None or \
        lexicon.CHATTER.match(text) is not None or _WHERE_Q.match(text) is not None or \
        re.match(r"^so (?:that )?(?:it|they|he|she|i|we|you) ", piece, re.I) is not None or \
        _IS_IT_THERE.match(text) is not None


_NO_BREAK = frozenset({"to", "and", "or", "then", "please", "you", "can", "could", "would",
                       "will", "go", "come", "me", "us", "him", "her", "i", "let",
                       "help", "make", "have", "so", "just", "also", "pls",
                       # "but don't tell her", "never give him": the verb is negated, not new
                       "don't", "dont", "do", "not", "never", "didn't", "won't", "can't",
                       # "tell Inaba I'll bring her a coffee": the verb of a subject, said
                       "he", "she", "they", "we", "it", "i'll", "we'll", "you'll", "he'll",
                       "she'll", "they'll", "i'd", "we'd", "you'd", "he'd", "she'd", "they'd",
                       "wouldn't", "couldn't", "shouldn't", "doesn't", "does", "did"})
_JOINS_CLAUSE = frozenset({"if", "whether", "what", "when", "where", "why", "how", "who", "that",
                           "because", "cause", "since", "time", "as", "unless", "until",
                           "though", "although", "whatever", "wherever", "while"})
"""Words after which "he's" goes on the clause they open ("ask Grandma if she's hungry")."""


_HANDLING = frozenset({"get", "give", "bring", "take", "buy", "grab", "fetch", "hand", "put",
                       "pass", "tell", "ask"})
_NEXT_OBJECT = re.compile(r"^(?:it|them|me|us|him|her|a|an|the|some|my|his|her|@\S+@|"
                          r"(?-i:[A-Z])\S*)$", re.IGNORECASE)


_REPORTING = frozenset("says said thinks thought think knows know hope hopes guess believe "
                       "believes sorry heard hears feel feels bet reckon reckons mean means sure "
                       "glad afraid worried that".split())
"""Words after which a message goes on with what someone says or thinks ("Ken says he's
hungry")."""


def _run_on(body: str) -> str:
    """A spoken errand with no punctuation, cut where its next clause starts ("go to the shop
    get a chocolate bar give it to ken", "go to the cafe get mum a latte"): before a verb of
    handling that follows a finished phrase (not "to", "and", "help", ...) and comes before its
    object or a person, once a clause with a verb has begun."""
    words = body.split()
    out: list[str] = []
    for i, word in enumerate(words):
        if i >= 2 and word.lower() in _HANDLING and words[i - 1].lower() not in _NO_BREAK and \
                i + 1 < len(words) and (_NEXT_OBJECT.match(words[i + 1]) or
                                        words[i + 1].lower() in lexicon.PERSON_NOUNS) and \
                verb_of(" ".join(out)) is not None:
            out[-1] += ","
        elif i >= 3 and re.fullmatch(r"(?:he|she|they|i|we|it)(?:'s|'re|'m)", word.lower()) and \
                words[i - 1].lower() not in _NO_BREAK | _JOINS_CLAUSE and \
                verb_of(" ".join(out)) is not None and not (
                    words[i - 1].lower() in _REPORTING and
                    _in_a_message(" ".join(out), len(" ".join(out)))):
            out[-1] += "."  # "... from the pantry she's hungry": why, said after; "tell Mum
            # that Ken says he's hungry" is the message's own
        out.append(word)
    return " ".join(out)


_WHICHEVER_NEAR = re.compile(r"\bwhichever(?:'s|\s+is|\s+one\s+is)?\s+(?:closer|nearer|nearest|"
                             r"closest|quicker|faster|easier)\b", re.IGNORECASE)
_WANTS_TOO = re.compile(r"\b(?:wants?|needs?|likes?|would like|'d like|asked|asks|too|also|"
                        r"as well|either)\b", re.IGNORECASE)
"""A remark that asks for more ("get me a coke, Ken wants one too"): not only why."""


_MEANT_FOR = re.compile(r"^(?:it's|it is|its|that's|that is|this is|they're|they are|these "
                        r"are|those are)\s+(?:for|4)\s+(?P<who>[^,]+?)[.!]?$", re.IGNORECASE)
"""Whose a thing got is, said after ("..., it's for Ken")."""


def _for_someone(clause: str, who: str) -> str:
    """``clause`` getting a thing for ``who`` instead of the one who asked: "bring me the milk"
    becomes "bring Ken the milk"; one that says where it goes keeps it."""
    if who.lower() in {"me", "us", "myself"}:
        return clause
    to_me = re.match(r"^(?P<verb>\S+(?:\s+up)?)\s+(?:me|us)\s+(?P<rest>.+)$", clause,
                     re.IGNORECASE)
    if to_me is not None:
        return f"{to_me['verb']} {who} {to_me['rest']}"
    found = verb_of(clause)
    if re.search(r"\s(?:to|for|into|onto)\s", f" {found[2] if found else clause}"):
        return clause  # "bring the cookies to the living room, they're for the guests"
    return f"{clause} for {who}"


def _put_down_there(clause: str) -> str:
    """``clause`` delivering its thing to the place it names, put down there rather than
    handed to whoever the place belongs to ("bring it to Nakanishi's desk": he is out)."""
    return re.sub(r"^(?:bring|take|carry|run)\b", "deliver", clause, count=1, flags=re.IGNORECASE)


def _numbered_steps(text: str) -> str:
    """A numbered list typed on one line ("1. tell Ken dinner is ready 2. go to the dock", "1
    tell Inaba hi 2 go to the base"): each number before a verb starts the next step."""
    if re.match(r"^1[.)]?\s+\S", text) is None:
        return text
    words = text.split()
    out: list[str] = []
    for k, word in enumerate(words):
        if re.fullmatch(r"\d{1,2}[.)]?", word) and \
                verb_of(_strip_polite(" ".join(words[k + 1:]))) is not None:
            if out:
                out[-1] = out[-1].rstrip(".,;") + ";"
            continue
        out.append(word)
    return " ".join(out)


def _instead_said_first(body: str) -> str:
    """A comma after what not to do, said before the command ("instead of going to the cafe
    go to the shop"), so the command is a piece of its own and not dropped with it."""
    for lead in reversed(list(re.finditer(r"\b(?:instead of|rather than)\s+\w+ing\b", body,
                                          re.IGNORECASE))):
        words = re.split(r"[,.;:!?]", body[lead.end():])[0].split()
        for i in range(1, len(words)):
            if not words[i].lower().endswith("ing") and words[i - 1].lower() not in _NO_BREAK \
                    and verb_of(" ".join(words[i:])) is not None:
                head = f"{body[: lead.end()]} {' '.join(words[:i])}"
                return f"{head}, {body[len(head):].lstrip()}"
    return body


def _pieces(instruction: str) -> list[str]:
    """The instruction cut at sentence ends, commas and conjunctions, with a piece that does not
    open a clause joined back to the one before ("salt and pepper", "the red, the blue")."""
    body = " ".join(instruction.split())
    body = re.sub(r"\b(Dr|Mr|Mrs|Ms|Prof|St)\.(?=\s)", r"\1", body)  # "Dr. Okafor": no full stop
    body = _instead_said_first(body)
    for dash in reversed(list(re.finditer(r"\s+[-\u2013\u2014]+\s+", body))):
        after = re.split(r"[,.;:!?]|\s+[-\u2013\u2014]+\s+", body[dash.end():])[0]
        if verb_of(_strip_polite(after)) is not None:  # "say good morning - go to 73A2": a list
            body = f"{body[: dash.start()]}; {body[dash.end():]}"
    if not re.search(r"[,.;:!?]", body):
        body = _run_on(body)
    parts = _PIECES.split(body)
    out: list[str] = []
    for i in range(0, len(parts), 2):
        piece = parts[i].strip()
        sep = parts[i - 1] if i else ""
        if not piece:
            continue
        also = re.fullmatch(r"(?:also\s+)?(?P<who>(?-i:[A-Z])[\w'-]+(?:\s+(?-i:[A-Z])[\w'-]+)?)\s+"
                            r"(?:too|as well)[.!]?", piece)
        if out and also is not None and verb_of(also["who"]) is None and \
                _MESSAGE.match(_strip_polite(out[-1])):
            out.append(f"tell {also['who']} too")  # "tell Inoue lunch is here, and Nakanishi too"
            continue
        if out and not re.search(r"(?<!\.)\.(?!\.)|[!?;:]|\bthen\b|\bafter", sep, re.IGNORECASE) \
                and _message_goes_on(out[-1], piece, sep):
            out[-1] = f"{out[-1]}{sep or ' '}{piece}"  # "tell Ken X, so he can Y": one message
            continue
        if out and not _opens_clause(piece) and not re.search(r"[.!?;]", sep) and \
                not _REASON.match(piece.strip()) and not (
                "," in sep and _statement(piece) and not _WANTS_TOO.search(piece) and
                verb_of(_strip_polite(out[-1])) is not None and
                not _in_a_message(out[-1], len(out[-1]))):
            # "close the fridge, Ken left it open": why, said after; not part of the thing
            gapped = _gapped(out[-1], piece) if re.search(r"\b(?:and|then)\b|,", sep, re.I) \
                else None  # "bring me the cream from the cabinet, then a yogurt from the fridge"
            if gapped is not None:
                out.extend(_shared_destination(out.pop(), gapped))
                continue
            out[-1] = f"{out[-1]}{sep or ' '}{piece}".replace("  ", " ")
        else:
            out.append(piece)
    return out


_ONE_MORE = re.compile(
    r"^(?P<first>.+?)(?:,\s*|\s+)and\s+(?:(?:another|one more)(?:\s+one)?|one|"
    r"the same(?:\s+thing)?)\s+(?:for|to)\s+(?P<who>me|us|him|her|them|(?:my|our)\s+\w+|"
    rf"{lexicon.TITLE}?(?-i:[A-Z])[\w'-]+)(?:\s+(?:too|as well|also))?"
    r"[.!]?$", re.IGNORECASE)


def _one_more(piece: str) -> list[str]:
    """A request and one more of its thing for someone else, as two requests ("bring me a cola,
    and one for Grandma too": a cola for each, one trip each); the piece itself otherwise."""
    m = _ONE_MORE.match(piece)
    first = _strip_polite(m.group("first")) if m is not None else ""
    found = verb_of(first) if m is not None else None
    if m is None or found is None or found[0] not in {"bring", "take", "buy"}:
        return [piece]
    thing = _object_of(first)
    if thing is None:
        return [piece]
    # "get Ken a yogurt": the yogurt, not "Ken a yogurt"
    thing = re.sub(r"^(?-i:[A-Z])[\w'-]+\s+(?=(?:a|an|the|some|@))", "", thing)
    if re.search(r"\b(?:and|or)\b", thing, re.IGNORECASE):
        return [piece]
    thing = re.sub(r"^one\s+", "a ", thing, flags=re.IGNORECASE)  # "one green tea, and one
    # for Inaba": a green tea each
    source = re.search(r"\s(?:from|out of|at)\s+.+?(?=\s+(?:to|for)\s|$)", found[2], re.IGNORECASE)
    where = source.group(0) if source is not None else ""
    who = m.group("who")
    if found[0] == "buy":
        again = f"buy {thing}{where} for {who}"
    elif who.lower() in {"me", "us"}:
        again = f"bring {who} {thing}{where}"
    else:
        again = f"bring {thing}{where} to {who}"
    return [m.group("first"), again]


_OBJECT_THEN_PLACE = re.compile(
    r"^(?:(?:the|a|an|some|my|his|her|their|our|two|three)\s+\S.*?|@[\w-]+@|[\w-]+(?:\s[\w-]+)?)"
    r"\s+(?:from|to|into|onto|at|in|on|for|out of)\s+\S", re.IGNORECASE)


_ON_THE_WAY = re.compile(r"[,\s]+on (?:the|your) way(?: back| there| home| up| down)?$",
                         re.IGNORECASE)
_SOMETHING_THEN_PLACE = re.compile(r"^\S.*?\s+(?:from|to|into|onto|at|in|on|for|out of)\s+\S",
                                   re.IGNORECASE)


def _gapped(previous: str, piece: str) -> str | None:
    """``piece`` with the verb of ``previous`` when it repeats its shape without the verb
    ("take the tea to Grandma and the juice to Ken": "take the juice to Ken"), else None: a
    thing and where, after a clause that has a thing and where. "The cola and the beer from
    the fridge" is one list, since "the cola" says no where."""
    found = verb_of(_strip_polite(previous))
    piece = _ON_THE_WAY.sub("", piece)
    if re.match(r"^the (?:one|ones)\b", piece, re.IGNORECASE):
        return None  # "..., the one next to the pantry" says which, of what was said: no new thing
    whom = re.match(r"^(?:me|us|him|her|(?-i:[A-Z])[\w'-]+)\s+(?=(?:the|a|an|some|my|@)\S*)",
                    piece, re.IGNORECASE)
    if found is None:
        return None
    concept, verb, rest = found
    lead = re.match(r"^(?:me|us|him|her|(?-i:[A-Z])[\w'-]+)\s+(?=(?:the|a|an|some|my|his|her|"
                    r"their|@)\S*)", rest, re.IGNORECASE)
    if whom is not None and (lead is not None or verb.lower().endswith((" me", " us"))) and \
            concept in {"bring", "take", "buy", "deliver"} and \
            re.fullmatch(r"(?:the|a|an|some|my|his|her|their|@)\S*(?:\s+[\w'-]+){0,3}"
                         r"(?:\s+(?:from|out of|at)\s+\S.*)?", piece[whom.end():], re.I) and \
            whom.group(0).strip().lower() not in lexicon.DETERMINERS:
        base = re.sub(r"\s+(?:me|us)$", "", verb, flags=re.IGNORECASE)
        return f"{_GAP_MARK}{base} {piece}"  # "get Inoue a green tea and Kurotobi a Pocari"
    if not _OBJECT_THEN_PLACE.match(piece[whom.end():] if whom else piece):
        return None
    if not _SOMETHING_THEN_PLACE.match(rest[lead.end():] if lead else rest):
        return None
    carried = lead.group(0) if lead is not None and whom is None else ""
    # "take Ken a juice from the fridge and a biscuit from the pantry": his too
    return f"{_GAP_MARK}{verb} {carried}{piece}"  # its own "Ken" kept


_DESTINATION = re.compile(r"\s+(?P<dest>(?:back\s+|over\s+|up\s+|down\s+)?(?:to|into|onto)\s+"
                          r"(?!me\b|us\b)[^,]+?)(?:\s+(?:too|as well))?$", re.IGNORECASE)
_TO_SOMEONE = re.compile(r"^\S+\s+(?:me|us|him|her|them|(?-i:[A-Z])[\w'-]+)\s+(?=(?:the|a|an|some|"
                         r"my|@))|\b(?:to|for)\s+(?:me|us)\b", re.IGNORECASE)


def _shared_destination(previous: str, gapped: str) -> list[str]:
    """Two things sent to one place, the place said once: "the bread from the pantry to the
    table and the butter from the fridge too", "the milk from the fridge and the cereal from
    the pantry to the table" (the first went to the person who asked)."""
    before, after = _DESTINATION.search(previous), _DESTINATION.search(gapped)
    if before is not None and after is None and not _TO_SOMEONE.search(gapped.lstrip(_GAP_MARK)):
        bare = re.sub(r"\s+(?:too|as well)$", "", gapped, flags=re.IGNORECASE)
        return [previous, f"{bare} {before['dest']}"]
    if after is not None and before is None and re.search(r"\bfrom\s", previous, re.I) and \
            not _TO_SOMEONE.search(previous):
        return [f"{previous} {after['dest']}", gapped]
    source = _SHARED_SOURCE.search(gapped)
    if source is not None and re.search(r"\sfor\s+\S", previous, re.IGNORECASE) and \
            not re.search(r"\s(?:from|at|out of|in|on)\s", previous, re.IGNORECASE):
        # "get a sandwich for Mum and a juice for Ken at the corner shop": both there
        return [f"{previous} {source['src']}", gapped]
    return [previous, gapped]


_SHARED_SOURCE = re.compile(r"\sfor\s+\S+(?:\s+\S+)?\s+(?P<src>(?:at|from)\s+[^,]+?)$",
                            re.IGNORECASE)
"""Where a list of things, each for someone, is got, said once at its end."""


_GAP_MARK = "\x00"
"""Marks a piece whose verb was supplied, so the reading counts the instruction as changed."""


_AS_WELL_AS = re.compile(r",?\s+as well as\s+(?![a-z]+ing\b)(?=[\w@])", re.IGNORECASE)
""""A @food@ as well as a Pocari": one more thing, as "and" says."""
_MEANWHILE = re.compile(r"(?P<lead>,\s*|\s+)?\b(?:while you(?:'re| are)\s+(?:at it|there|here|up|"
                        r"out)|"
                        r"on (?:your|the) way(?:\s+back|\s+home)?)\b"
                        r"(?!\s+(?:back|home|to|from|out)\b)(?:\s*,)?", re.IGNORECASE)
"""A step said to be done on the way, or while the robot is out ("and while you're at it grab
the peanuts", "on your way back, get a latte"): the steps are done in the order said anyway."""
_IS_SAID_SHORT = re.compile(rf"(?P<ask>\b(?:see|check|find out|look)\s+(?:if|whether)\s+)"
                            rf"(?P<np>(?:the\s+)?(?:[a-z]+\s+){{0,2}}[\w-]+)(?:'s|\u2019s)\s+(?=(?:{lexicon.STATES}|"
                            r"asleep|awake|in|out|home|back|there|here|up|down|ready|busy|free|"
                            r"okay|ok|alright)(?:\W|$))", re.IGNORECASE)
"""A look at how someone or something is, "is" said short ("see if Grandma's asleep", "check
if the telly's on"), not a possessive."""
_AN_OUTING = re.compile(r"\b(?:buy|purchase|order|shop|store|cafe|market)\b", re.IGNORECASE)
"""What says the errand takes the robot out ("go to the shop and ..., and while you're out
..."): "while you're out" said with none of it does not say where the robot goes."""
_GOT_THEN_TAKEN = re.compile(
    r"\b(?P<verb>get|bring|fetch|grab|buy)\s+(?P<who>(?-i:[A-Z])[\w'-]+)\s+(?P<thing>(?:a|an|the|"
    r"some|his|her|their|@)\S*(?:\s+(?!and\b|from\b|at\b)[\w'-]+){0,3}?)"
    r"(?P<src>\s+(?:from|at|out of)\s+[^,.;!?]+?)?,?\s+and\s+(?:take|bring|give|hand|carry)\s+"
    r"(?:it|them)\s+(?:(?:up|over|down|out|round)\s+)?to\s+(?P<pronoun>him|her|them)"
    r"(?P<rest>\s+(?:in|at|on)\s+[^,.;!?]+?)?(?=\s*(?:[,.;!?]|$))", re.IGNORECASE)
"""A thing got for someone, then taken to them by a pronoun ("get Grandma a yogurt and take it
to her"): one delivery to that person."""
_RAN_OUT = re.compile(r"\b(?:we|i)(?:'re|'m|'ve| are| am| have| had)?\s+(?:run |ran |just )?"
                      r"out of\s+(?P<thing>[a-z][\w' -]*?)(?=\s*[,.;!?]|\s+(?:so|could|can)\b)",
                      re.IGNORECASE)
_GET_SOME = re.compile(r"\b(?:get|buy|grab|pick up|fetch)\s+(?:us\s+|me\s+)?(?:some|more)"
                       r"(?=\s+(?:from|at|for)\b|\s*[,.!?]|\s*$)", re.IGNORECASE)
"""What has run out, then "get some" ("we're out of milk, could you get some from the shop?"):
some of it."""
_WHILE_AT = re.compile(r"\bwhile you(?:'re| are)\s+(?:at|in)\s+(?P<place>(?:the|a|an|my|our)\s+"
                       r"[^,.;!?]+?|\S*\d\S*),\s*", re.IGNORECASE)
"""A step said to be done where the robot will be ("while you're at the shop, grab me a
newspaper"): there, then the step."""
_NOTE_THEN_THING = re.compile(r"(?P<way>[^@,.;!?]+?\s+to\s+[^@,.;!?]+?)\s+(?P<thing>@[\w-]+@)"
                              r"(?P<end>(?:\s+(?:please|pls|plz|thanks|thx|ty))?[.!]*)",
                              re.IGNORECASE)
"""A note of the way, then the thing chosen on site, with no comma ("fridge to desk @drink@")."""
_LOOK_ON = re.compile(r"^(?:have a look|take a look|look|check|search)\s+(?P<prep>on|in|at|under|"
                      r"inside|behind)\s+(?P<place>(?:the|my|our|his|her|their)\s+[^,]+)$",
                      re.IGNORECASE)
"""A look at a place that says what for only in the fetch after it."""
_FETCHED = re.compile(r"^(?:bring|get|fetch|grab)\s+(?:me\s+|us\s+)?(?:(?:my|the|our|his|her|"
                      r"their|a|an|some)\s+)?[\w'-]+(?:\s+[\w'-]+)?(?:\s+(?:here|back|over))?$",
                      re.IGNORECASE)
"""A fetch that says no place: got from where the look before it was."""
_PICK_UP_SOMEONE = re.compile(r"^(?:pick\s+up|collect)\s+(?P<who>(?:the|my|our|a)\s+[a-z]+)\s+"
                              r"at\s+(?=the\s)", re.IGNORECASE)
"""Someone picked up at a place ("pick up the visitor at the elevator hall"): met there."""
_BARE_TELL = re.compile(rf"^(?:tell|inform|warn)\s+(?P<who>{_TITLED}[A-Za-z][\w'-]*)"
                        r"(?:\s+(?:that|about (?:it|that|this)))?$", re.IGNORECASE)
"""A hearer with nothing said to tell them ("could you tell Ken?", "let Inaba know")."""
_WANT_KNOW = re.compile(r"^(?:i|we)(?:\s+really)?(?:\s+want|'d like|\s+would like|\s+need)\s+"
                        rf"(?P<who>{_TITLED}[A-Za-z][\w'-]*)\s+to know(?:\s+that)?\s+(?=\S)",
                        re.IGNORECASE)
"""A message said as a wish that someone know it ("I want Ken to know we're proud of him")."""
_TOLD_OF = re.compile(r"^(?:tell|remind|warn)\s+(?P<who>(?-i:[A-Z])[\w'-]+)\s+(?:that\s+)?"
                      r"(?P<said>\S.*)$", re.IGNORECASE)
"""A message to a named hearer, whose "he" or "she" may be them or someone said before."""
_ASKED_WHO = re.compile(r"^(?P<wh>who|what)(?:'s|\u2019s|\s+is|\s+are)\s+(?P<rest>(?:still\s+)?"
                        r"(?:at|in|on|inside|by|outside|out in|up in|down in)\s+\S.*|there)$",
                        re.IGNORECASE)
_ASKED_WHETHER = re.compile(rf"^(?P<be>is|are)\s+(?P<who>{_TITLED}"
                            r"(?-i:[A-Z])[\w'-]+|(?:the|my|our|your)\s+[\w'-]+(?:\s+[\w'-]+)?)"
                            r"\s+(?P<how>(?:still\s+)?[a-z]+)$", re.IGNORECASE)
_ASKED_WHERE = re.compile(r"^where(?:'s|\u2019s|\s+is|\s+are)\s+(?P<place>(?:the|a|an)\s+.+)$",
                          re.IGNORECASE)
_JUST_GO = re.compile(r"^(?:go|pop|nip|run|come|head|hop)(?:\s+(?:in|up|down|over|out|round|"
                      r"along|upstairs|downstairs|over there|out there))?$", re.IGNORECASE)
_JUST_LOOK = re.compile(r"^(?:look|check|see|have a look|take a look|have a peek|take a peek|"
                        r"check it out|look and see|find out|go look|go and look|go check|"
                        r"go and check|go see|go and see)(?P<rest>\s+(?:and|then)\s+\S.*)?$",
                        re.IGNORECASE)
_TAKE_ME_THERE = re.compile(r"^(?:take|bring|walk|lead|show|guide)\s+(?:me|us)\s+(?:there|to it)$",
                            re.IGNORECASE)


def _question_looked(text: str, upcoming: list[str], kinds: Kinds | None
                     ) -> tuple[int, str] | None:
    """A question the next pieces answer by a look or a trip, as one request: "Who is at the
    front door? Go and look" checks who is there, "Is Grandma awake? Pop in and check" checks
    whether she is, "Where is the toilet? Take me there" takes the person there. Returns how
    many bare motions ("pop in") to drop before the piece, and the piece as rewritten; None
    when the question is not of these kinds or nothing after it looks."""
    ahead = [_plain(_strip_polite(p)) for p in upcoming[:2]]  # a motion, then the look
    skip = 1 if ahead and _JUST_GO.match(ahead[0]) and len(ahead) > 1 else 0
    if len(ahead) <= skip:
        return None
    where = _ASKED_WHERE.match(text)
    if where is not None and _TAKE_ME_THERE.match(ahead[skip]) and kinds is not None and \
            kinds(where["place"]) == "place":
        return skip, f"take me to {where['place']}"
    look = _JUST_LOOK.match(ahead[skip])
    if look is None:
        return None
    rest = look["rest"] or ""
    who = _ASKED_WHO.match(text)
    if who is not None:
        return skip, f"check {who['wh'].lower()} is {who['rest']}{rest}"
    whether = _ASKED_WHETHER.match(text)
    if whether is None or whether["who"][:1].isupper() and kinds is not None and \
            kinds(whether["who"]) not in {"person", "name"}:
        return None
    if whether["how"].lower() in {"in", "around", "about", "here"}:
        return skip, f"find {whether['who']}{rest}"  # "Is Ken in? Go and see": look for him
    return skip, f"check whether {whether['who']} {whether['be'].lower()} {whether['how']}{rest}"


_ASKED = re.compile(r"^(?:is|are|was|were|has|have|does|do|did|can|will|should|isn't|aren't|"
                    r"hasn't|doesn't)\s+(?:the|a|an|my|our|his|her|their|this|that|these|those|"
                    r"it|there|he|she|they|(?-i:[A-Z])[\w'-]+)\b", re.IGNORECASE)
"""A question ("Is the oven on?"), which asks something: never dropped as a statement, so what
looks for its answer does, or the errand is refused."""


_REASON = re.compile(r"^(?:because|'?cause|since|as|so that|seeing as|given that)\s+(?:i|we|he|she|"
                     r"they|it|there|(?-i:[A-Z])[\w'-]+|(?:the|my|our|his|her)\s+[\w'-]+)"
                     r"(?:'\w+)?\s+\S", re.IGNORECASE)
"""Why, said after or before what is asked ("..., because I want to bake a cake"): a reason,
whatever verb it has, not a task."""
_REASON_AFTER = re.compile(r"(?<=[\w'@])\s+(?=(?:because|'cause|since|so that)\s+(?:i|we|he|she|"
                           r"they|it|there)\b[^,.;!?]*[.!?]?$)", re.IGNORECASE)
"""A reason said at the end with no comma before it ("bring me a cola because I'm thirsty")."""


def _statement(text: str) -> bool:
    """A sentence that asks for nothing and names no thing to fetch ("My head hurts", "The
    cold one" is not a statement: it has no verb, and is kept for the parser to refuse)."""
    if _REASON.match(text):  # "because Ken wants one too", "because I need you to carry
        # the shopping" ask for more: not only why
        return not VARIABLE.search(text) and not _asks_after(text) and \
            _ABSENT.match(text) is None and \
            not re.search(r"\b(?:too|also|as well|either|you)\b", text, re.IGNORECASE)
    return verb_of(text) is None and _uncovered(text) is None \
        and bool(_FINITE.search(text) or _PAST.match(text)) and not _ASKED.match(text) \
        and not VARIABLE.search(text) and _condition(text) is None and not _TEMPORAL.match(text) \
        and not re.match(r"^there(?:'s| is| are)\b", text, re.IGNORECASE) \
        and not _asks_after(text)  # "there's ..." is the parser's context


def _asks_after(text: str) -> bool:
    """Whether a later part of ``text`` opens with a request ("whichever one you like, and
    have them toast it"): then it is not a statement that asks for nothing."""
    parts = re.split(r",\s*(?:and|but|then|so)?\s*|\s+(?:and|but|then)\s+", text,
                     flags=re.IGNORECASE)
    first = re.sub(r"^(?:and|but|then|so)\s+", "", parts[0], flags=re.IGNORECASE)
    return _CAUSATIVE.match(first) is not None or any(
        part and (verb_of(part) is not None or _uncovered(part) is not None or
                  _CAUSATIVE.match(part)) for part in parts[1:])


_WHICH_ONE = re.compile(
    r"\b(?P<det>the|a|an|my|your|his|her|our|their|that|this|some)\s+"
    r"(?P<thing>(?:[\w'-]+\s+){0,2}[\w'-]+?)"
    r"(?P<where>\s+(?:from|on|in|at|off|out of|under|by)\s+[^,;.!?]+?)?\s*,\s*"
    r"(?:the|that|those)\s+(?P<which>[\w'-]+(?:\s+[\w'-]+)?)\s+ones?\b"
    r"(?P<end>\s*(?:[,.;!?]|and\b|$))", re.IGNORECASE)
"""A thing, then which one after a comma: "the yoghurt from the fridge, the strawberry one",
"some crisps, the salted ones"."""

_SAID_AGAIN = re.compile(
    r"\b(?P<det>a|an|some|the)\s+(?P<thing>(?:[\w'-]+\s+){0,2}?[\w'-]+)\s*(?P<sep>,|\.)\s*"
    r"(?P<again>(?!(?:no|not|never|without)\b)(?:(?:a|an|some|the)\s+)?(?:[\w'-]+\s+){0,2}?"
    r"[\w'-]+)"
    r"(?P<end>\s*,\s*(?=(?:from|at|in|on|out of)\s)|\s+(?=(?:from|at|out of)\s)|\s*(?:[.!?]|$))",
    re.IGNORECASE)
"""A thing, then the same thing said again after a comma: by its own noun ("a latte, a latte
from the cafe") or, set between commas before where it is, by the name of the one meant ("some
bread, the sliced loaf, from the shop")."""


_THE_ONE_BESIDE = re.compile(
    r"\b(?P<det>the|a|an|my|your|his|her|our|their)\s+(?P<thing>[\w'-]+(?:\s+[\w'-]+)?)"
    r"(?P<where>\s+(?:from|on|in|at|off|out of)\s+[^,;.!?]+?)?\s*,\s*the one\s+"
    r"(?P<rel>next to|beside|near|behind|in front of|under|on top of)\s+"
    r"(?P<mark>(?:the|a|an|my|your|his|her|our)\s+[^,;.!?]+?)(?P<end>\s*(?:[,.;!?]|and\b|$))",
    re.IGNORECASE)
"""A thing, then which one by what is beside it ("the bottle from the fridge, the one next to
the milk")."""


_GENERAL = frozenset({"drink", "drinks", "beverage", "food", "meal", "snack", "snacks", "lunch",
                      "breakfast", "dinner", "sandwich", "something", "thing"})
"""Nouns that name only a kind: "a drink, the green tea, from the fridge" says which one."""


def _which_one(plain: str, kinds: Kinds | None, unclear: list[str]) -> str:
    """"the yoghurt from the fridge, the strawberry one" as "the strawberry yoghurt from the
    fridge": the words after the comma say which thing, not another one to fetch. Left as it
    is where they could say which place ("the mug from the kitchen, the small one" where the
    small kitchen is a place) or inside a message."""
    def fold(m: re.Match[str]) -> str:
        words = m["thing"].split()
        if (words[-1].lower() == "one" or m["which"].split()[-1].lower() in ("other", "same")
                or m.group(0).lower().rstrip(" ,.;!?").endswith("ones") and re.search(
                    r"(?:\band|\bor|,)\s*$", plain[:m.start()], re.IGNORECASE)
                or lexicon.DETERMINERS & {w.lower() for w in words}
                or re.search(r"\b(?:not|no|nor)\s*$", plain[:m.start()], re.IGNORECASE)
                or _in_a_message(plain, m.start())):
            return m.group(0)
        where = m["where"] or ""
        if not where and kinds is not None and kinds(f"{m['det']} {m['thing']}") == "place":
            return m.group(0)  # "from the pantry, the biggest one": which thing, or which place?
        if where and kinds is not None:
            place = where.split(None, 1)[1]
            noun = place.split()[-1]
            if kinds(f"the {m['which']} {noun}") == "place" or kinds(
                    f"{m['which']} {noun}") == "place":
                return m.group(0)
        return f"{m['det']} {m['which']} {m['thing']}{where}{m['end']}"
    def beside(m: re.Match[str]) -> str:
        if kinds is None or kinds(f"{m['det']} {m['thing']}") is not None or \
                m["where"] and kinds(m["mark"]) == "place" or _in_a_message(plain, m.start()):
            # "the fridge in the kitchen, the one next to the pantry", "a coke from the fridge,
            # the one next to the microwave": which place, more likely than which thing
            return m.group(0)
        return f"{m['det']} {m['thing']} {m['rel']} {m['mark']}{m['where'] or ''}{m['end']}"

    def again(m: re.Match[str]) -> str:
        before = plain[: m.start()]
        said = m["again"].split()
        first = f"{m['det']} {m['thing']}"
        if re.search(r"(?:\band|\bor|,)\s*$", before, re.IGNORECASE) or \
                _in_a_message(plain, m.start()) or \
                {w.lower() for w in said + m["thing"].split()} & lexicon.PERSON_NOUNS or \
                kinds is not None and (kinds(first) is not None or kinds(m["again"]) is not None):
            return m.group(0)  # "a cola, the beer and ...": a list; "a friend, the guest"
        same = said[-1].lower().rstrip("s") == m["thing"].split()[-1].lower().rstrip("s")
        named = said[0].lower() == "the" and "," in m["end"] and m["sep"] == "," and \
            m["det"].lower() != "the"
        if named and m["thing"].split()[-1].lower() not in _GENERAL:
            unclear.append(m.group(0).strip(" ,"))  # "some milk, the bread, from the shop":
            return m.group(0)  # two things, or the one said again by its name? Not said
        if m["sep"] == "." and (not same or verb_of(m["again"]) is not None):
            return m.group(0)  # "... the tea. The tea is hot": a sentence of its own
        if not same and not named:
            return m.group(0)  # "get bread, milk from the shop": two things
        again_det = said[0].lower() in {"a", "an", "some", "the"}
        thing = m["again"] if again_det else f"{m['det']} {m['again']}"
        return f"{thing}{' ' if m['end'].strip() in ('', ',') else m['end']}"

    folded = _THE_ONE_BESIDE.sub(beside, _WHICH_ONE.sub(fold, plain))
    return _SAID_AGAIN.sub(again, folded)


def _without_sign_off(text: str) -> str:
    """``text`` without its sentences that only thank the robot ("... has arrived? Many
    thanks."); the courtesy would otherwise end a message or the name of a thing."""
    text = re.sub(r"(?<=[.!?,])\s*(?:-|--|~|\u2013|\u2014)\s*(?-i:[A-Z])[\w'-]*\.?\s*$", "",
                  text.strip())  # "... grab a coke. Thx! -Ken": a signature
    sentences = re.split(r"(?<=[.!?])\s+", text.strip())
    kept = [s for s in sentences if not lexicon.SIGN_OFF.fullmatch(s.strip().rstrip(".!?").strip())]
    return " ".join(kept) if kept and len(kept) < len(sentences) else text


_BACK_TO_IT = re.compile(r"(?:(?:to\s+)?(?:him|her|them|it|that|this|there)(?:\s+there)?)?",
                        re.IGNORECASE)
"""What a negation points back with ("don't tell him", "no need to go there", "skip it")."""


_DET = re.compile(r"^(?:the|a|an|some|any|my|his|her|their|your|our)\s+", re.IGNORECASE)
_WHOM_BEFORE = re.compile(r"^(?:me|us|him|her|them|(?-i:[A-Z])[\w'-]+)\s+(?=(?:the|a|an|some|any|"
                          r"my|his|her|their|your|our)\s)", re.IGNORECASE)
"""Whom a thing is for, said before it ("Grandma her pills")."""


def _negated_body(negated: str) -> str:
    """What a negation is of, its "don't", "skip" or "not" left off ("skip the beer": "the
    beer")."""
    if lexicon.NEGATION.match(negated):
        return lexicon.NEGATION.sub("", negated, count=1)
    return re.sub(r"^(?:instead of|not)\s+", "", negated, flags=re.IGNORECASE)


def _all_of(clause: str, thing: str) -> bool:
    """Whether ``thing`` is all a clause acts on ("bring me a beer" and "a beer"): taking it
    back takes back the clause, it does not say which one of a kind."""
    whole = _object_of(clause)
    return whole is not None and _DET.sub("", _WHOM_BEFORE.sub("", whole)).lower() == \
        _DET.sub("", thing.strip(" ,.!?")).lower()


def _points_back(kept: list[str], negated: str) -> bool:
    """Whether a negation names a thing or person of a clause already kept ("..., but don't
    give Ken the beer" after "get Ken a beer"): one that cannot be applied is then refused,
    never dropped as if it named nothing said."""
    body = _negated_body(negated)
    found = verb_of(body.strip(" ,.!?"))
    said = found[2] if found is not None else body
    if re.match(r"(?:give|bring|get|hand|buy)\s+(?:him|her|them)\s+(?:one|any)\b", body.strip(),
                re.IGNORECASE):
        return True  # "Ken wants a beer but don't give him one": the one just asked for
    thing = _DET.sub("", said.strip(" ,.!?"))
    return bool(thing) and len(thing.split()) <= 3 and any(
        re.search(rf"(?<![\w'-]){re.escape(thing)}(?![\w'-])", clause, re.IGNORECASE)
        for clause in kept)


def _person_taken_back(kept: list[str], who: str) -> str | None:
    """A person taken back ("..., and Grandma a yogurt. Never mind Grandma"; "tell Ken and Mum
    ..., but don't tell Mum"): the one clause for them removed, or them from its hearers;
    "unclear" where they are in several clauses or in one for others too; None where no clause
    names them."""
    named = re.compile(rf"(?<![\w'-]){re.escape(who)}(?![\w'-])", re.IGNORECASE)
    where = [k for k, clause in enumerate(kept) if named.search(clause)]
    if not where:
        return None
    if len(where) > 1:
        return "unclear"
    clause = kept[where[0]]
    hearers = re.match(r"^(?P<verb>tell|remind|ask|warn)\s+(?P<who>.+?)\s+(?P<rest>(?:that|to|"
                       r"whether|if)\s.+)$", clause, re.IGNORECASE)
    if hearers is not None and re.search(r"\s+and\s+", hearers["who"]):
        listed = [h for h in re.split(r"\s*,\s*|\s+and\s+", hearers["who"]) if h]
        left = [h for h in listed if not named.search(h)]
        if not left or len(left) != len(listed) - 1 or len(named.findall(clause)) > 1:
            return "unclear"
        kept[where[0]] = f"{hearers['verb']} {' and '.join(left)} {hearers['rest']}"
        return "removed"
    found = verb_of(clause)
    if found is not None and re.match(rf"(?:to\s+)?{re.escape(who)}\b", found[2].strip(), re.I) \
            and len(named.findall(clause)) == 1:
        del kept[where[0]]  # "bring Grandma a yogurt", "tell Nakanishi lunch is ready"
        return "removed"
    return "unclear"


def _taken_back(kept: list[str], negated: str) -> str | None:
    """A negation that takes back a clause said before it ("Go to the printer. Actually, no
    need to go there."; "..., skip the water"): that clause is removed from ``kept``
    ("removed"); "unclear" where what it takes back is one of several things in a clause or
    a way back ("don't come back"); None where it points at nothing said before."""
    body = _negated_body(negated).strip(" ,.!?")
    body = re.split(r"\s*,\s*(?=(?:she|he|they|i|we|it|(?-i:[A-Z])[\w'-]+)(?:'\w+)?\s)", body,
                    maxsplit=1)[0]  # "skip the pills, she already had them": why, after
    found = verb_of(body)
    if found is not None:
        if found[0] in {"buy", "pay"}:
            return None  # "don't buy it, I paid": what to buy is kept, buying is not
        rest = found[2].strip(" ,.!?")
        if re.search(r"\bback\b", f"{found[1]} {rest}", re.IGNORECASE):
            return "unclear"  # "buy me a sandwich, don't come back": then what?
        if found[0] in {"deliver", "bring", "take"} and re.match(
                r"(?:it|them|that|those)\s+(?:over\s+)?(?:to\s+)?(?:him|her|them)\b", rest) and \
                (verb_of(kept[-1]) or ("",))[0] in {"bring", "take", "deliver", "buy"}:
            return "unclear"  # "buy sweets for Ken but don't give them to him": kept where?
        if not _BACK_TO_IT.fullmatch(rest):
            told = re.match(r"(?P<who>(?-i:[A-Z])[\w'-]+)(?:\s+(?:that|about it|anything))?$",
                            rest) if found[0] in {"tell", "remind"} else None
            if told is not None:  # "... and tell Nakanishi lunch is ready. Actually don't tell
                return _person_taken_back(kept, told["who"])  # Nakanishi": that message
            if found[0] not in {"bring", "take", "deliver"}:
                return None
            body = rest  # "don't bring the beer": the beer
        else:
            for back in range(1, len(kept) + 1):
                if _same_kind(verb_of(kept[-back]), found):
                    del kept[-back]
                    return "removed"
            return None
    if re.fullmatch(rf"{lexicon.TITLE}?(?-i:[A-Z])[\w'-]+|(?i:{lexicon.KIN_WORDS})", body):
        return _person_taken_back(kept, body)  # "never mind Grandma", "don't tell Mum"
    thing = _DET.sub("", body)
    if not thing or not re.fullmatch(r"[\w' -]+", thing) or len(thing.split()) > 3:
        return None
    said = re.compile(rf"\b{re.escape(thing)}\b", re.IGNORECASE)
    for back in range(1, len(kept) + 1):
        if said.search(kept[-back]) is None:
            continue
        whole = _object_of(kept[-back])
        bare = _WHOM_BEFORE.sub("", whole) if whole is not None else ""
        if whole is not None and _DET.sub("", bare).lower() == thing.lower():
            del kept[-back]
            return "removed"
        listed = [p.strip() for p in re.split(r"\s*,\s*(?:and\s+)?|\s+and\s+", bare)]
        left = [p for p in listed if _DET.sub("", p).lower() != thing.lower()]
        if whole is not None and len(listed) > 1 and len(left) == len(listed) - 1:
            # "bring me a cola and a beer. Actually, forget the beer": the cola alone
            at = kept[-back].find(bare)
            kept[-back] = kept[-back][:at] + " and ".join(left) + kept[-back][at + len(bare):]
            return "removed"
        return "unclear"
    return None


def _in_a_message(text: str, at: int) -> bool:
    """Whether position ``at`` of ``text`` is inside a message the robot is to pass on ("tell
    Ken the answer is no sorry"), where words may be the message's own."""
    sentence = re.split(r"[.!?;]", text[:at])[-1]
    return re.search(r"\b(?:tell|say|ask|remind|let \S+ know|inform)\b", sentence,
                     re.IGNORECASE) is not None


def _kept_for_that(kept: list[str], undone: str) -> None:
    """A thing got for what is not done with it ("get the empty cans from my desk and throw
    them away"): picked up, not brought to the person as if it were for them."""
    if kept and re.search(r"\b(?:it|them|those|these)\b", undone, re.IGNORECASE):
        got = re.match(r"^(?:get|grab)\s+(?!me\b|us\b)", kept[-1], re.IGNORECASE)
        if got is not None:
            kept[-1] = f"pick up {kept[-1][got.end():]}"


def _said_often(text: str, at: int) -> bool:
    """Whether what ends at ``at`` is a few words said straight out, with no one doing
    anything in them ("say hello twice"): how often follows them, it is not theirs."""
    sentence = re.split(r"[.!?;]", text[:at])[-1]
    words = re.search(r"\b(?:say|shout|repeat|(?:tell|wish)\s+(?-i:[A-Z])[\w-]+)\s+"
                      r"(?P<words>[^,]+)$", sentence, re.IGNORECASE)
    return words is not None and len(words["words"].split()) <= 3 and not re.search(
        r"\b(?:i|we|he|she|they|it|is|are|was|were|has|have|had|the|a|an|my|your|his|her|"
        r"their|our|\w+ed)\b", words["words"], re.IGNORECASE)


def _readdressed(said: tuple[str, str, str], who: str, kinds: Kinds | None) -> str | None:
    """"tell Ken lunch is ready" said again to ``who`` ("No wait, tell Grandma"): the same
    message, the person it opens with swapped; None unless ``who`` is one person and the
    message opens with one."""
    if kinds is None or kinds(who) not in {"person", "name"}:
        return None
    _concept, verb, rest = said
    words = rest.split()
    n = 2 if words and re.fullmatch(r"(?:Professor|Prof\.?|Dr\.?|Mr\.?|Mrs\.?|Ms\.?)", words[0]) \
        else 1
    if len(words) <= n or kinds(" ".join(words[:n])) not in {"person", "name"}:
        return None
    if re.search(r"\b(?:he|him|his|she|her|hers|he's|she's|they|them|their)\b",
                 " ".join(words[n:]), re.IGNORECASE):
        return None  # "tell Ken his dinner is ready, and tell Grandma too": whose, to her?
    return f"{verb} {who} {' '.join(words[n:])}"


def _asks_for_kind(wished: str, then: str) -> bool:
    """Whether ``wished`` names only a kind ("food", "something to drink") and ``then`` asks
    for a thing of that kind ("get me @sandwich@ from Subway"): the wish says why, not what."""
    said = [w for w in lexicon.words(wished)
            if w not in lexicon.DETERMINERS and w not in {"some", "something", "proper", "real"}]
    kind = next((members for name, members in lexicon.KINDS.items()
                 if said in ([name], [name + "s"], ["to", "eat" if name == "food" else name])),
                None)
    asked = verb_of(then)
    if kind is None or asked is None:
        return False
    # for the speaker unless it names someone else ("get Grandma a cola", "... for Ken")
    someone_else = re.match(r"^(?:him|her|them|(?-i:[A-Z])[\w'-]+)\b", asked[2]) or re.search(
        r"\b(?:for|to)\s+(?:him|her|them|(?-i:[A-Z])[\w'-]+)", asked[2])
    return someone_else is None and lexicon.kind_of(asked[2]) == kind


def _past_chatter(piece: str) -> str:
    """``piece`` without the chatter said before its comma ("Ugh, what a day, my laptop
    crashed": "my laptop crashed"), so what follows is read as said; a correction's "sorry,"
    or "no," is kept."""
    while True:
        head, comma, rest = piece.partition(",")
        if not comma or not rest.strip() or not lexicon.CHATTER.match(head.strip()) or \
                lexicon.CHATTER.match(piece.strip()) or _statement(piece.strip()) or \
                lexicon.CORRECTION.match(piece.strip()) or lexicon.CANCEL.match(piece.strip()):
            return piece
        piece = rest.strip()


def _which_one_meant(previous: str, mod: str, kinds: Kinds | None) -> str | None:
    """``previous`` with "the MOD one" put where it fits: a place of that kind ("a coffee from
    the 3F kitchen. No, the 7F one": the 7F kitchen), a place it names ("... from the fridge.
    Actually, the counter one": from the counter), else a thing of that kind ("the red mug ...
    the blue one": the blue mug); None where none fits."""
    if kinds is None or re.search(r"est$", mod, re.IGNORECASE):
        return None  # "the biggest one": of the thing, never a place "the biggest pantry"
    for m in reversed(list(re.finditer(r"\b(?:from|to|in|at|on|into|out of)\s+(?P<np>(?:the|my|"
                                       r"our)\s+[^,;.!?]+?)(?=\s+(?:and|then|to|from|for)\s|"
                                       r"[,;.!?]|$)", previous, re.IGNORECASE))):
        noun = re.sub(r"\s+(?:on|in|at)\s+.*$", "", m["np"]).split()[-1]
        if kinds(f"the {mod} {noun}") == "place":
            return f"{previous[:m.start('np')]}the {mod} {noun}{previous[m.end('np'):]}"
        if m.group(0).split()[0].lower() in {"from", "out"} and kinds(f"the {mod}") == "place":
            return f"{previous[:m.start('np')]}the {mod}{previous[m.end('np'):]}"
    thing = _object_of(previous)
    if thing is None or kinds(f"the {mod}") is not None:
        return None
    words = thing.split()
    head = re.sub(r"^(?:me|us|him|her)\s+", "", thing, flags=re.IGNORECASE).split()
    det = head[0] if head and head[0].lower() in lexicon.DETERMINERS else ""
    said = head[1:] if det else head
    at = previous.find(thing)
    if at < 0 or not words or len(said) != 2:
        return None  # "the book ... the bedside one": which book, or which place? Not said
    lead = thing[: len(thing) - len(" ".join(head))]
    # "the red mug ... the blue one": the blue mug (the modifier said again, changed)
    return previous[:at] + f"{lead}{det + ' ' if det else ''}{mod} {said[-1]}" + \
        previous[at + len(thing):]


def _replace_in(previous: str, new: str, kinds: Kinds | None = None) -> str | None:
    """``previous`` with the part ``new`` replaces: a variable for its last variable (or, with
    none there, for the thing after its verb), a place
    phrase ("to the office") for the phrase with the same preposition, a place ("the armchair")
    for the last place, a person ("Mum") for the last person, a thing ("the coffee") for the
    thing after its verb; None when it cannot tell. ``kinds`` says whether a phrase is a place
    or a person where the world knows."""
    new = new.strip(" ,")
    one = re.fullmatch(r"the (?P<mod>[\w'-]+(?: [\w'-]+)?) one", new, re.IGNORECASE)
    if one is not None:
        return _which_one_meant(previous, one["mod"], kinds)
    kind = kinds(new) if kinds is not None and new.split()[0].lower() not in lexicon.LOCATIVE \
        else None
    if kind is not None:
        kind = "person" if kind == "name" else kind
        spans = [m for m in _AFTER_PREP.finditer(previous) if kinds is not None and
                 kinds(m.group("what")) in {kind, "name" if kind == "person" else kind}]
        if kind == "person":
            spans += [m for m in _NAME.finditer(previous) if kinds is not None and
                      kinds(m.group("what")) in {"person", "name"}]
        if not spans:
            return None
        last = max(spans, key=lambda m: m.start("what"))
        return previous[: last.start("what")] + new + previous[last.end("what"):]
    new_vars = variables_in(new)
    if new_vars and len(new.split()) == 1:
        old = VARIABLE.findall(previous)
        if old:
            at = previous.rfind(old[-1])
            return previous[:at] + new + previous[at + len(old[-1]):]
    first = new.split()[0].lower()
    if first in lexicon.LOCATIVE:
        m = re.search(rf"\b{re.escape(first)}\s+.+?(?=\s+(?:and|then|from|to|on|in|at)\s|$)",
                      previous, re.IGNORECASE)
        if m is not None:
            return previous[: m.start()] + new + previous[m.end():]
        return None
    if _STARTS.match(new) or new_vars or len(new.split()) <= 3:  # "no wait, juice"
        found = verb_of(previous)
        if found is None:
            return None
        concept, verb, rest = found
        m = re.match(rf"^(?:(?:me|us|him|her|them|{lexicon.TITLE}?(?-i:[A-Z])[\w'-]+) "
                     r"(?=(?:the|a|an|some|my|his|her|their|your|our|@)\S*))?"
                     r"(?P<obj>.+?)(?=\s+(?:from|to|on|in|at|into|for)\s|$)", rest,
                     re.IGNORECASE)  # "bring Ken the crisps": Ken keeps them
        if m is None:
            return None
        head = rest[: m.start("obj")]
        return f"{verb} {head}{new}{rest[m.end('obj'):]}"
    return None


_AFTER_PREP = re.compile(
    r"\b(?:to|into|onto|in|on|at|by|near|from)\s+(?P<what>.+?)"
    r"(?=\s+(?:and|then|from|to|on|in|at|for)\s|[,.;]|$)", re.IGNORECASE)
_NAME = re.compile(r"(?<=\S\s)(?P<what>(?-i:[A-Z])[\w'-]+)")
_STOP_AND_CORRECT = re.compile(r"^(?:no,? wait|wait,? no|no no)\b", re.IGNORECASE)


def _one_swap(gone: str, new: str) -> tuple[str, str]:
    """What "not GONE, NEW" replaces and with what: "not the red one, the blue one" replaces
    "red" with "blue" (the one is the thing already named)."""
    a, b = gone.lower().split(), new.lower().split()
    if len(b) > 1 and b[-1] == "one" and a[-1:] != ["one"]:
        # "a canned coffee, not the Georgia, the Wonda one": the Wonda, not the Georgia
        return gone, " ".join(new.split()[:-1])
    if len(a) > 1 and len(b) > 1 and a[-1] == b[-1] == "one":
        def strip(words: list[str]) -> list[str]:
            return [w for w in words[:-1] if w not in lexicon.DETERMINERS]
        old_mod, new_mod = strip(gone.split()), strip(new.split())
        if old_mod and new_mod:
            return " ".join(old_mod), " ".join(new_mod)
    return gone, new


def _same_kind(earlier: tuple[str, str, str] | None, found: tuple[str, str, str]) -> bool:
    """Whether a clause read as ``earlier`` has the same kind of verb as ``found``."""
    return earlier is not None and (earlier[0] == found[0] or
                                    {earlier[0], found[0]} <= {"bring", "deliver", "take"})


_SAID_TO = re.compile(r"\sto\s+(?P<who>(?:(?:Professor|Dr\.?|Mr\.?|Mrs\.?|Ms\.?)\s+)?"
                      r"(?-i:[A-Z])[\w'-]+|(?:the|my|our)\s+[\w-]+)\s*[.!]?$", re.IGNORECASE)
"""Whom words were said to, at the end of a "say" clause ("say good night to Grandma")."""


def _same_kind_of_clause(kept: list[str], text: str) -> int:
    """Which kept clause a whole-clause correction replaces, counted from the end: the latest
    with the same kind of verb ("no, go to the cafe instead" replaces the last "go"), else the
    last one (-1)."""
    found = verb_of(text)
    if found is not None:
        for back in range(1, len(kept) + 1):
            if _same_kind(verb_of(kept[-back]), found):
                return -back
    return -1


def _open_choice(clause: str) -> bool:
    """Whether ``clause`` leaves the robot to take any one of a kind ("a drink", "some
    snacks"), which a "not X" after it narrows; not ``@drink@``, which the person picks."""
    thing = _object_of(clause)
    if thing is None or VARIABLE.search(thing) is not None:
        return False
    bare = re.sub(r"^(?:me|us|him|her|them|(?-i:[A-Z])[\w-]+)\s+", "", thing).lower()
    return re.match(r"^(?:a|an|some|any|something|anything)\b", bare) is not None or \
        bare.removesuffix("s") in lexicon.KINDS  # "bring me snack, not chocolate"


def _narrows(clause: str, gone: str) -> bool:
    """Whether ``gone`` is a kind of the thing ``clause`` acts on ("tea, but not green tea"):
    the same noun with words before it, so the robot cannot tell them apart."""
    thing = _object_of(clause)
    if thing is None:
        return False
    said, left = ([w for w in lexicon.words(t) if w not in lexicon.DETERMINERS]
                  for t in (thing, gone))
    return bool(said) and len(left) > len(said) and left[-len(said):] == said


def _object_of(clause: str) -> str | None:
    """The thing a clause acts on ("give me @drink@ from the fridge" -> "@drink@")."""
    found = verb_of(clause)
    if found is None:
        return None
    m = re.match(r"^(?:me |us )?(?P<obj>.+?)(?=\s+(?:from|to|on|in|at|into|for|out of)\s|$)",
                 found[2], re.IGNORECASE)
    return m.group("obj") if m is not None else None


def _moved_source(clause: str, place: str) -> str | None:
    """``clause`` fetching from ``place`` instead of where it said ("... from the bedroom.
    No, they're in the bathroom"); None when it named no place to fetch from."""
    m = re.search(r"\b(?:from|out of|in|on)\s+(?P<what>.+?)(?=\s+(?:and|then|to|for)\s|$)",
                  clause, re.IGNORECASE)
    if m is None:
        return _with_source(clause, place)
    return clause[: m.start("what")] + place + clause[m.end("what"):]


def _with_source(clause: str, place: str) -> str | None:
    """``clause`` with "from PLACE" after its object, or None if it has no verb and object."""
    found = verb_of(clause)
    if found is None:
        return None
    concept, verb, rest = found
    m = re.match(r"^(?P<obj>.+?)(?=\s+(?:to|on|in|at|into|onto|for|over to|back to)\s|$)", rest,
                 re.IGNORECASE)
    if m is None or not m.group("obj").strip():
        return None
    if concept in {"find", "observe", "count"}:
        return f"{verb} {m.group('obj')} in {place}{rest[m.end():]}"
    # fetched first, then handed on: "take the remote from the coffee table, then hand it
    # over to Grandma" (one clause would leave "from" to qualify the destination)
    obj = re.sub(r"\s+(?:over|back|down|up|out|away)$", "", m.group("obj"))
    return f"take {obj} from {place}, then {verb} it{rest[len(obj):]}"


def _condition(text: str) -> tuple[str, str] | None:
    """(the action part, the condition part) when ``text`` sets a condition; the action part is
    empty when the clause is only a condition."""
    if lexicon.EMBEDDED_QUESTION.search(text):
        return None
    m = lexicon.CONDITION.search(text)
    if m is not None and quoted_at(text, m.start(), m.end()):
        return None  # 'tell Ken "no games until homework is done"': inside the words said
    if m is None:
        return None
    if re.fullmatch(r"(?:tell|remind|warn|let\s+\S+(?:\s+\S+)?\s+know)\s+(?:\S+\s+){1,3}?that\s*",
                    text[: m.start()], re.IGNORECASE):
        return None  # "tell Kurotobi that if it rains, the picnic is off": the message's own
    if _MESSAGE.match(_strip_polite(text[: m.start()])) and _HEARERS_TIME.match(text[m.start():]):
        return None  # "tell Inoue to come when she gets a chance": when she is to come
    return text[: m.start()].strip(" ,"), text[m.start():].strip(" ,")


_HEARERS_TIME = re.compile(
    r"(?:until|till)\s+(?:tomorrow|tonight|next|later|the\s+(?:morning|afternoon|evening|end)|"
    r"monday|tuesday|wednesday|thursday|friday|saturday|sunday|\d)|"
    r"(?:when|whenever|once)\s+(?:he|she|they|you)(?:'s|'re|\s+is|\s+are)?\s*(?:gets?\s+|has\s+|"
    r"have\s+)?(?:a\s+)?(?:chance|minute|moment|sec|second|free|time|a\s+break)\b", re.IGNORECASE)
"""A time in a message that is the hearer's, not a condition for the robot: "tell Inoue to come
when she gets a chance", "that the delivery was delayed until tomorrow morning"."""


_CHORES = re.compile(r"^(?:give\s+(?:\S+\s+)?(?:a|an)\s+(?:big\s+|little\s+|quick\s+|good\s+)?"
                     r"(?:hug|kiss|cuddle|call|ring|hand|wave|massage|lift|push|break|bath)\b|"
                     r"(?:set|lay|clear|wipe|make|do|strip|change|air)\s+(?:the|my|our|"
                     r"his|her|their|your)\s+(?:table|bed|beds|dishes|washing up|washing|"
                     r"laundry|ironing|hoovering|shopping list|sheets|room)\b|run\s+(?:(?:me|us|"
                     r"him|her|them)\s+)?a\s+bath\b|"
                     # "take a photo of the printer": no photo to pick up
                     r"(?:take|snap|grab|get|shoot)\s+(?:(?:me|us)\s+)?(?:a|an|some|a\s+few)\s+"
                     r"(?:quick\s+|good\s+|couple\s+of\s+)?(?:photos?|pictures?|pics?|"
                     r"snapshots?|snaps|selfies?|videos?|shots?)\b)", re.IGNORECASE)


def _uncovered(text: str) -> str | None:
    """The verb no skill has that opens ``text``, or None. A set phrase whose verb a skill
    has in other uses ("set the table", "make the bed") is no errand of that skill."""
    idiom = _CHORES.match(text)
    if idiom is not None:
        return idiom.group(0).lower()
    if verb_of(text) is not None:
        return None
    first = re.sub(r"[^a-z'-]", "", text.split()[0].lower()) if text.split() else ""
    if first.endswith("ing") and first[:-3] in lexicon.UNCOVERED_VERBS:
        return first[:-3]
    return first if first in lexicon.UNCOVERED_VERBS else None


_NOTE_PART = re.compile(
    r"^(?P<thing>.+?)(?:\s+from\s+(?P<src>.+?))?(?:\s+(?:to|for)\s+(?P<dest>.+?))?"
    r"(?:\s+from\s+(?P<src2>.+?))?$", re.IGNORECASE)
_ROUTE_NOTE = re.compile(r"^(?P<src>(?:the\s+)?[\w' -]+?)\s+to\s+(?P<dest>[\w' -]+)$",
                         re.IGNORECASE)
"""A note's way from one place to another ("fridge to my desk")."""
_POLITE_WORD = re.compile(r"\b(?:please|pls|plz|thanks|thank you|cheers|ta)\b", re.IGNORECASE)


def _telegram(pieces: list[str], kinds: Kinds | None, said: str) -> list[str] | None:
    """Clauses for an errand said in nouns alone, as a note or a text message: "subway. chili
    chicken. my desk" (where from, what, where to), "Beer. Sofa.", "Milk to the sofa", "Tea for
    Grandma, from the counter", "Latte for me, cocoa for Mum", "Beer, please".
    Each thing is brought from the place said before it (or with "from") to the place or person
    said after it (or with "to"/"for"), else to the person who asked. None when any piece has a
    verb, when a thing comes with nothing to say it is asked for (a place, a person, "please"),
    or when two things share one place or person (whose is which is not said)."""
    if kinds is None or not pieces or any(verb_of(p) or _uncovered(p) for p in pieces):
        return None
    parts = [part.strip() for p in pieces for part in p.split(",") if part.strip()]
    merged: list[str] = []
    for part in parts:  # "Tea for Grandma, from the counter": one thing, where from
        if merged and re.match(r"^(?:from|to|for)\s", part, re.IGNORECASE):
            merged[-1] = f"{merged[-1]} {part}"
        else:
            merged.append(part)

    def kind(text: str) -> str | None:
        if text.lower() in {"me", "us", "here"}:
            return "person"
        found = kinds(text)
        return None if found == "name" else found

    def head_kind(text: str) -> str | None:
        m = _NOTE_PART.match(text)
        if m is None or not (m.group("src") or m.group("dest") or m.group("src2")):
            return kind(text)
        return None if kind(m.group("thing")) is None else "mixed"

    routes = [m for m in (_ROUTE_NOTE.match(p) for p in merged) if m is not None and
              kind(m.group("src")) == "place" and kind(m.group("dest")) in {"place", "person"}]
    if len(routes) == 1 and len(merged) == 2:
        # "fridge to my desk, @drink@": the way, then what goes along it
        thing = next(p for p in merged if p != routes[0].group(0))
        merged = [f"{thing} from {routes[0].group('src')} to {routes[0].group('dest')}"]
    items = [(p, head_kind(p)) for p in merged]
    if any(k == "mixed" for _p, k in items):
        return None
    things = [i for i, (_p, k) in enumerate(items) if k is None]
    if not things or len(merged) > 4 or any(len(merged[i].split()) > 6 for i in things):
        return None
    out = []
    used = set(things)
    for n, at in enumerate(things):
        m = _NOTE_PART.match(merged[at])
        assert m is not None
        thing, src = m.group("thing"), m.group("src") or m.group("src2")
        dest = m.group("dest")
        lo = things[n - 1] + 1 if n else 0
        hi = things[n + 1] if n + 1 < len(things) else len(items)
        before = [i for i in range(lo, at) if items[i][1] == "place"]
        after = [i for i in range(at + 1, hi) if items[i][1] in {"place", "person"}]
        if len(before) > 1 or len(after) > 1 or (src and before) or (dest and after):
            return None
        used |= set(before) | set(after)
        src = src or (items[before[0]][0] if before else None)
        dest = dest or (items[after[0]][0] if after else None)
        if len(things) > 1 and dest is None:
            return None  # "beer, crisps": one errand or two, for whom
        if src is None and dest is None and len(merged) == 1 and not _POLITE_WORD.search(said):
            return None  # "The cold one." asks for nothing by itself
        if not (_STARTS.match(thing) or VARIABLE.search(thing)):
            thing = f"some {thing}"  # "Beer." is a thing here, not someone called Beer;
            # and one of a kind, bought where it is sold ("Americano for me")
        to = "me" if dest is None else dest
        out.append(f"bring {thing}{f' from {src}' if src else ''} to {to}")
    return out if len(used) == len(items) else None  # "Ken. Beer.": for whom is not said


_SPOKEN = re.compile(
    r"(?P<pause>\s*(?:\.{3}|…)\s*(?=(?:a|an|the|some|my|your|@)\b|@))"
    r"|(?P<filler>(?<![\w'-])(?:u+m+|u+h+|e+r+m*|e+r+|h+m+|uhm|oh(?!,?\s+(?:wait|no)\b)|omg|rn|"
    r"asap|yeah|"
    r"ple{2,}a*s+e+|pl[sz]{2,}|lol|lmao|(?:ha){2,}|(?:he){2,}|thx|thanx|innit|tbh|ngl|"
    r"fr(?=\s*[.!?]*\s*$))(?![\w'-]),?\s*)"
    r"|(?P<name>(?<![\w'-])[a-z]+)[- ](?:sensei|san|kun|chan|sama)\b"
    r"|\bthe (?P<what>desk|room|office|place|seat|chair) of (?P<who>(?:(?:professor|prof|dr|"
    r"mr|mrs|ms)\.? )?(?-i:[A-Z])[\w'-]+)", re.IGNORECASE)
"""What speech adds that the errand does not need: fillers ("um", "er", a text's "lol" or a
last "fr"; not the "oh" of "oh wait", which opens a correction), a Japanese honorific after a
name ("Inaba-sensei": Inaba), and "the desk of Professor Inaba" for "Professor Inaba's desk"."""


_OPENER = re.compile(r"^(?:(?:ok(?:ay)?|right|so|well|like|alright|yeah|hey)\b[,\s]*)+",
                     re.IGNORECASE)
"""A word a spoken errand opens with before its first verb ("okay so go to ...")."""


_NOT_A_NAME = frozenset({"the", "a", "an", "in", "at", "to", "of", "for", "and", "or", "go",
                         "from", "with", "on", "by", "near", "my", "your", "our"})
"""Words before "san" or "sensei" that are no name ("the san francisco office")."""


_THANKS_SAID = re.compile(r"(?P<told>\b(?:tell|say|send)\s+(?!me\b)[\w'-]+)\s+(?:thx|thanx)\b",
                          re.IGNORECASE)
"""Thanks typed short as the words of a message ("tell inoue thx for the coffee")."""
_PLEASE_TOLD = re.compile(r"(?P<told>\b(?:tell|ask|remind)\s+(?:(?-i:[A-Z])[\w'-]+|him|her|them))"
                          r"\s+(?:pls|plz|please)\s+(?=(?-i:[a-z]))", re.IGNORECASE)
"""A request passed on with "please" after the hearer ("tell Inoue pls bring his laptop"):
what the hearer is asked to do, as "tell Inoue to bring his laptop"."""
_NAMED_AS = re.compile(r"\b(?:my|our|your|the)\s+(?:grandson|granddaughter|grandchild|son|"
                       r"daughter|nephew|niece|cousin|student|colleague|assistant|boss|friend|"
                       r"husband|wife|partner|brother|sister|neighbour|neighbor|intern|guest)\s+"
                       r"(?P<name>(?-i:[A-Z])[\w'-]+)\b", re.IGNORECASE)
"""A person said with who they are to the speaker ("my grandson Ken"): the name."""


def _spoken(m: re.Match[str]) -> str:
    """The replacement for one ``_SPOKEN`` match."""
    if m.group("pause"):
        return " "  # "could you bring me... a glass of @drink@": a pause, not a full stop
    if m.group("filler"):
        return ""
    if m.group("name"):
        if m.group("name").lower() in _NOT_A_NAME:
            return m.group(0)  # "the san francisco office"
        return m.group("name")
    return f"{m.group('who')}'s {m.group('what')}"


_ASIDE_NOT = re.compile(
    r",\s*(?:and\s+)?not\s+(?P<gone>[^,.;!?]{1,40}?),\s*(?=(?:that|to|from|in|on|at|for|"
    r"and|with|please|into|out of)\b)", re.IGNORECASE)
"""A contrast set between commas inside a clause ("Tell Inaba, not Inoue, that ..."; "the
tea, not the coffee, from the fridge"): the clause goes on after it, so it replaces nothing."""


_NOT_AFTER_DOING = re.compile(
    r"(?P<neg>\b(?:do not|don't|dont|never)\s+[^,;.!?]+?)\s+after\s+(?P<ing>[a-z]+ing)\s+"
    r"(?P<obj>[^,;.!?]+)", re.IGNORECASE)
"""A "don't" said with what comes before it ("don't close it after picking a drink")."""


def _not_after_doing(m: re.Match[str]) -> str:
    """"don't close it after picking a drink" as "pick a drink, don't close it": the picking
    is asked for, only the closing is not."""
    ing = m["ing"].lower()[:-3]
    for base in (ing, f"{ing}e", ing[:-1] if ing[-1:] == ing[-2:-1] else ing):
        if verb_of(f"{base} {m['obj']}") is not None:
            return f"{base} {m['obj']}, {m['neg']}"
    return m.group(0)


_AFTER_GOING = re.compile(
    r"^(?P<act>(?:say|tell|ask|announce|greet|call)\b[^,;.!?]*?)\s+(?:after|once|when)\s+"
    r"(?:going|you(?:'ve| have)? (?:go|gone|get|got)"
    r"|getting|you(?:'re| are) back)\s+(?:back\s+)?(?:to\s+)(?P<place>[^,;.!?]+?)\s*$",
    re.IGNORECASE)
""""say 'bye' after going to the charger": going there comes first (words to say, not a thing
to get, whose place the going would seem to be)."""
_IDENTIFIER = re.compile(r"(?<![@/\w])([a-z]+)_([a-z]+)(?![\w@/])", re.IGNORECASE)
"""A skill's name typed as its identifier ("go_to", "hand_over", "pick_up"), read as the words;
an ``@a_variable@`` and a map symbol are left as they are."""
_HANDOVER = re.compile(r"\b(?:do|make|complete|perform) (?:the|a) hand-?over\b", re.IGNORECASE)


_ANY_BODY = (
    r"(?:like\s+|just\s+|oh\s+)?(?:whatever(?:'s|\u2019s| is)?(?: cold| there is| is left|"
    r" looks good| they have| you (?:find|like|want|see|pick|choose))?|"
    r"whichever(?: one)?(?: you like| you want)?|"
    r"any (?:kind|one|of them|flavou?r|brand)|anything(?: cold| is fine| will do| goes)?|"
    r"something cold|any(?:one)? will do|"
    r"(?:it's |its )?your (?:choice|call|pick)|you (?:choose|pick|decide)|"
    r"(?:i'm|i am|im) not (?:picky|fussy)|i trust your (?:taste|judgement|judgment)|"
    r"(?:it )?doesn't matter which|surprise me|brand irrelevant|no preference)"
    r"(?:,?\s*(?:you choose|you pick|really|honestly|thanks|thx|cheers))?")
_ANY_WILL_DO = re.compile(rf"^{_ANY_BODY}$", re.IGNORECASE)
"""Words that leave the choice open ("whatever's cold", "your choice", "I'm not picky"): what
is chosen is chosen on site, so they ask for no step of their own."""
_ANY_AFTER = re.compile(rf"(?:(?<=\S)\s+(?:whichever(?: one)?|whatever(?: one)?|any kind)"
                        rf"|(?:,\s*|\s+(?=like\s)){_ANY_BODY})+$", re.IGNORECASE)
_ITEM = re.compile(
    r"^(?P<thing>(?:(?:a|an|one|two|three|some|the|my|@)\S*|(?-i:[A-Z])[\w'-]*)(?:\s+[\w'-]+)"
    r"{0,3}?)\s+(?:from|out of)\s+(?P<src>.+?)(?:,?\s+(?:for|to|onto|on|into)\s+"
    r"(?P<dst>.+))?$", re.IGNORECASE)
"""A thing and where it comes from, with no verb ("@coffee@ from the fridge for Kurotobi"): an
item of a list of errands, or the thing of the clause after it."""
_GO_FOR = re.compile(
    r"^(?:go|going|pop|popping|nip|nipping|run|running|dash|dashing|hop|hopping|head|heading)"
    r"\s+(?:(?:down|up|over|out|round|across|back)\s+)?to\s+(?P<place>.+?)\s+for\s+"
    r"(?P<thing>(?:(?:a|an|some|the|one|two|three|@)\S*|(?!(?:me|us|him|her|them|now|later|"
    r"a bit|a while|ever)\b)(?-i:[a-z])[\w'-]*)(?:\s+\S+)*?)$", re.IGNORECASE)
"""Going somewhere for a thing ("nip to the fridge for a Pocari", "pop to the corner shop for a
pint of milk"): fetching it from there."""
_SAY_TO = re.compile(
    r"^(?P<lead>(?:please\s+|could you\s+|can you\s+|would you\s+)*)(?P<verb>say|tell|ask)\s+"
    r"(?:to\s+)?(?P<who>(?-i:[A-Z])[\w'-]+(?:\s+(?-i:[A-Z])[\w'-]+)?|him|her|them)"
    r"(?P<where>\s+(?:in|at)\s+(?:the|his|her|their|my|our|room)\s[^:,\"\u201c]*?)?"
    r"(?:\s*[:,]\s*(?P<msg>[\"\u201c])|\s*:\s*(?=\S))", re.IGNORECASE)
"""A message quoted after whom it is for ('Say to Grandma: "..."', 'Tell Inoue, "..."')."""
_HEADING = re.compile(r"^(?P<label>(?-i:[A-Z])[\w'-]*(?:\s+[\w'-]+){0,2})\s*:\s+")
"""A list's label before its first item ("Errands: ...", "To do: ..."): not a request."""
_INLINE_CORRECTION = re.compile(
    r"(?<=[a-z0-9@])\s+(?P<first>no,? sorry|sorry,? no|no,? wait|no,? actually|actually,? no|"
    r"(?<=\d\s)sorry(?=,?\s*\d))\b,?\s*(?=[\w@])", re.IGNORECASE)
"""A correction said without a pause, before what replaces ("to the big table no sorry to my
desk", "at 5 sorry 6"); not "no, sorry" inside a message ("tell Ken the answer is no, sorry,
...")."""
_HEDGE = re.compile(r"^(?:i think|i guess|i believe|i reckon|i'm (?:pretty|fairly|quite) sure|"
                    r"pretty sure)\s+(?=(?:i|we|he|she|they)(?:'ve|'d|\s+have|\s+had)?\s+"
                    r"(?:left|put|dropped|lost|forgot)\b|(?:it|they)(?:'s|'re|\s+is|\s+are)\s+"
                    r"(?:in|on|at|by|under|behind|next to|inside)\b)", re.IGNORECASE)
"""How sure the speaker is, said before where a thing is ("I think I left it ...", "I think
it's in the kitchen"); not before a wish ("maybe Ken would like a beer" stays unread)."""
_MINE_LATER = re.compile(
    r"^(?:i|we)(?:(?:'ll|\s+will|\s+can|\s+could)\s+(?:just\s+|then\s+)?(?:grab|get|take|"
    r"collect|pick up|fetch|have)\s+(?:it|them)\b|(?:'ll|\s+will)\s+(?:just\s+|then\s+)?"
    r"(?!have\b|take\b|need\b|want\b|like\b|be\b|wait\b|stay\b|sit\b)[a-z]+\b"
    r"(?!.*\b(?:in|at|on|by|near|inside|outside|upstairs|downstairs|here|there)\b))",
    re.IGNORECASE)
"""What the speaker will do themselves, after the robot ("I'll grab it on my way past", "I'll
eat later")."""
_FOUND_IT = re.compile(
    r"^(?:if|once|when)\s+(?:you\s+(?:find|see|spot|locate|get|have|can find|can see)\s+"
    r"(?:it|them|him|her)|(?:it|they|he|she)(?:'s|'re|\s+is|\s+are)(?:\s+there)?)[\s,]*$",
    re.IGNORECASE)
"""A condition that is only the success of the look before it ("if you find it", "if he is")."""
_TAKE_BACK = re.compile(
    rf"^(?:(?:no|oh|actually|sorry|wait|um+|uh+)[,\s]+)*(?:{lexicon.TAKE_BACK_WORDS})"
    r"(?:[,\s]+(?:actually|instead|then))?(?:\s*[,.!;]+\s*|\s*$)", re.IGNORECASE)
"""A sentence that opens by taking back the one before ("No, actually, forget that, ...")."""
_CAUSATIVE = re.compile(r"^(?:have|get|make|let)\s+(?:them|him|her|someone|somebody|the|it)\b",
                        re.IGNORECASE)
"""A request that someone else do a thing ("have them toast it")."""
_FILLERS = re.compile(r"(?<![\w@])(?:u+m+|u+h+|e+r+m*|hmm+|mm+)(?![\w@])[,.]?\s*",
                      re.IGNORECASE)
_REPEATED = re.compile(r"\b(?P<word>[a-z]+)(?:\s+(?P=word)\b)+", re.IGNORECASE)
_LIKE = re.compile(r"(?<!\bwould)(?<!'d)(?<!\bi)(?<!\byou)(?<!\bwe)(?<!\bthey)(?<!\bto)"
                   r"(?<!\bhe)(?<!\bshe)(?<!\balso)(?<!\breally)(?<!\bprobably)(?<!\bdoes)"
                   r"(?<!\bdo)(?<!\bn't)\s+like,?(?=\s+(?:a|an|the|some|two|three|@|\d))",
                   re.IGNORECASE)


def _asks_more(later: list[str]) -> bool:
    """Whether any of the pieces ``later`` asks for something (opens with a verb): "get my
    printout, thanks a lot" asks for nothing after the printout."""
    return any(verb_of(_plain(_strip_polite(piece))) for piece in later)


def _disfluent(text: str) -> str:
    """``text`` without what speech-to-text keeps of speaking: fillers ("um", "uh"), a word
    said twice ("a a sandwich"), and a filler "like" before a thing ("get like a coffee"; not
    "I'd like a coffee"); a word said twice in words to pass on stays ("say knock knock")
    unless it is a little word ("tell Ken the the meeting is at 3")."""
    text = _FILLERS.sub("", text)
    text = _REPEATED.sub(
        lambda m: m.group(0) if len(m.group(0).split()) == 2 and (
            m.group("word").lower() == "her" or _in_a_message(text, m.start()) and
            m.group("word").lower() not in lexicon.FUNCTION_WORDS | lexicon.DETERMINERS)
        else m.group("word"), text)  # "tell her her son called": whom, then whose
    text = _REPAIR.sub(",", text)
    # "can you, um, can you get me a, uh, a beer": a restart, once the fillers are gone
    text = re.sub(r"\b(?P<w>a|an|the|some|to|for|me|can you|could you)\s*,\s+(?P=w)\b",
                  r"\g<w>", text, flags=re.IGNORECASE)
    # "could you tell, um, Professor Inaba that ...": the pause was the filler's
    text = re.sub(r"\b(?P<v>tell|ask|remind|bring|fetch|give)\s*,\s+(?=(?-i:[A-Z])|(?:me|us|him|"
                  r"her|them|the|a|an|some|my)\b)", r"\g<v> ", text, flags=re.IGNORECASE)
    # "come over here", "go upstairs to 8F", "come to my desk for a sec": how, not where
    text = re.sub(r"\bover\s+(?=(?:here|there)\b)|\b(?:upstairs|downstairs)\s+(?=to\s)", "",
                  text, flags=re.IGNORECASE)
    for moment in reversed(list(re.finditer(r"\s+for (?:a|one) (?:sec|second|minute|moment|"
                                            r"tick|mo)\b", text, re.IGNORECASE))):
        if not _in_a_message(text, moment.start()):
            text = text[: moment.start()] + text[moment.end():]
    # "find my glasses, probably on the bedside table, ...": where they are, hedged
    text = re.sub(r"(?<=[\w'@]),\s*(?:probably|maybe|perhaps|possibly|most likely|i think)\s+"
                  r"(?=(?:on|in|at|under|by|near|next to|beside|behind|inside)\s)", " ", text,
                  flags=re.IGNORECASE)
    # "go to the charger and then no wait go to the sink": spoken, the repair starts a sentence
    text = re.sub(r"(?<=[\w'@])\s+(?:and\s+(?:then\s+)?|then\s+)?(?P<r>no,?\s+wait|wait,?\s+no)"
                  r"\s+(?=[a-z@])", lambda m: f". {m['r'].capitalize()}, ", text,
                  flags=re.IGNORECASE)
    # "but like dont buy it", "like bring the lunch set ...": a filler before what is asked
    text = re.sub(r"\b(but|and|so)\s+like,?\s+(?=(?:don't|dont|do not|never|just|please)\b)",
                  r"\1 ", text, flags=re.IGNORECASE)
    opening = re.match(r"^\s*like,?\s+", text, re.IGNORECASE)
    if opening is not None and verb_of(text[opening.end():]) is not None:
        text = text[opening.end():]
    return _LIKE.sub("", text)


_REPAIR = re.compile(r"(?<=[\w'@])(?<!\bwhat)(?<!\bif)(?<!\bknow)(?=\s+(?:(?:no|sorry|oh|oops)\s+)?"
                     r"i\s+(?:mean|meant)\b(?!\s+(?:it|that|to)\b))", re.IGNORECASE)
"""Where a spoken self-repair starts with nothing to mark it ("tell Kurotobi i mean Nakanishi",
"the bedroom no i mean the bathroom"): a comma, so that the correction is read as one."""


_PLACE_AGAIN = re.compile(
    r",\s*the one\s+(?:(?:that's|that is|which is|that|which|right|just|directly|over)\s+)*"
    r"(?:above|below|next to|near|by|beside|across from|opposite|behind|in front of|past|"
    r"upstairs|downstairs)\b[^,.;!?]*(?=[,.;!?]|$)", re.IGNORECASE)
"""A place said again by where it is from others ("the sandwich shop on 2F, the one right
above the lobby", "the fridge in the kitchen, the one next to the pantry"); not "the one on
the TV desk", which is where a thing lies."""


def _without_restated_place(text: str, kinds: Kinds | None) -> str:
    """``text`` without a ``_PLACE_AGAIN`` aside right after a place the world knows: it says
    which place again, and the name before it already does (an aside after a thing stays)."""
    if kinds is None:
        return text
    for m in reversed(list(_PLACE_AGAIN.finditer(text))):
        words = text[: m.start()].split()
        said = [" ".join(words[-n:]) for n in range(1, min(8, len(words)) + 1)]
        # "the sandwich shop on the second floor": the place, then where it is
        said += [re.split(r"\s+(?:on|in|at|upstairs|downstairs)\b", s, maxsplit=1)[0]
                 for s in said]
        if any(kinds(s) == "place" for s in said if s):
            text = text[: m.start()] + text[m.end():]
    return text


def read(instruction: str, kinds: Kinds | None = None) -> Reading:
    """Read ``instruction``: the clauses to plan, the parts not done, the released variables.
    ``kinds`` (from the world) tells places and people apart where a correction names one.
    A quotation is read as one word: what is said inside it is a message, never a request."""
    reading = _read(mask_quotes(instruction), kinds)
    reading.instruction = unmask(reading.instruction)
    reading.clauses = [unmask(c) for c in reading.clauses]
    reading.not_done = [NotDone(unmask(n.text), n.reason) for n in reading.not_done]
    reading.unclear = [unmask(u) for u in reading.unclear]
    return reading


def _said_to(plain: str) -> str:
    """Each message given after whom it is for, as a message to them: 'Say to Grandma: "..."',
    'Say to Nakanishi: I'll be back soon.' (the sentence after the colon, quoted), and the next
    sentence's own ('Tell Inoue: X. Tell Kurotobi: Y.': Kurotobi is told Y, not Inoue)."""
    said_to = _SAY_TO.match(plain)
    if said_to is None:
        return plain
    asks = "ask" if said_to["verb"].lower() == "ask" else "tell"
    whom = f"{said_to['who']}{said_to['where']} that" if said_to["where"] else said_to["who"]
    if said_to["msg"]:
        return f"{said_to['lead']}{asks} {whom} {plain[said_to.start('msg'):]}"
    end = re.search(r"[.!?](?:\s|$)", plain[said_to.end():])
    cut = said_to.end() + (end.start() if end else len(plain) - said_to.end())
    rest = plain[cut:]
    after = re.match(r"^[.!?]+\s+", rest)
    if after is not None and _SAY_TO.match(rest[after.end():]):
        rest = rest[:after.end()] + _said_to(rest[after.end():])
    message = mask_quotes(f'"{plain[said_to.end():cut].strip()}"') + rest
    return f"{said_to['lead']}{asks} {whom} {message}"


def _read(instruction: str, kinds: Kinds | None) -> Reading:
    """``read`` with quotations masked."""
    reading = Reading(instruction.strip())
    parts = [p for p in _ARROW.split(instruction.strip().rstrip(".!?")) if p.strip()]
    got = re.match(r"^(?:grab|get|take|pick up|fetch|collect)\s+(?P<thing>\S.*)$", parts[1],
                   re.IGNORECASE) if len(parts) == 3 else None
    if got is not None:
        parts[1] = got["thing"]  # "microwave -> grab my bento -> my desk": the bento
    if len(parts) in (2, 3):
        # "juice -> Grandma", "the fridge -> @drink@ -> Nakanishi"
        instruction = (f"bring {parts[0]} to {parts[1]}" if len(parts) == 2 else
                       f"bring {parts[1]} from {parts[0]} to {parts[2]}")
        reading.changed = True
    vocative = _VOCATIVE.match(instruction.strip())
    if vocative is not None and _is_vocative(vocative.group("name"), vocative.group("rest")):
        if kinds is not None and kinds(vocative.group("name")) == "person":
            # "Ken, could you come to the kitchen?": said to Ken, or for the robot to pass on?
            reading.unclear.append(vocative.group(0))
        instruction = vocative.group("rest")  # "Michael, follow the guy ...": the robot's name
        reading.changed = True
    signed = _without_sign_off(instruction)
    reading.changed |= signed != instruction
    signed = _THANKS_SAID.sub(r"\g<told> thanks", signed)  # "tell inoue thx for the coffee"
    plain = _said_to(_disfluent(_SPOKEN.sub(_spoken, signed)).strip())
    plain = _PLEASE_TOLD.sub(r"\g<told> to ", plain)  # "tell inoue pls bring his laptop"
    if kinds is not None:  # "bring my grandson Ken a juice": Ken
        plain = _NAMED_AS.sub(lambda m: m["name"] if kinds(m["name"]) == "person" else m[0],
                              plain)
    as_well = _AS_WELL_AS.sub(lambda m: m.group(0) if _in_a_message(plain, m.start()) else
                              " and ", plain)  # "a @food@ as well as a Pocari": and
    reading.changed |= as_well != plain
    plain = as_well
    plain = _IS_SAID_SHORT.sub(r"\g<ask>\g<np> is ", plain)
    for handed in reversed(list(_GOT_THEN_TAKEN.finditer(plain))):
        other = {"him": "her", "her": "him"}.get(handed["pronoun"].lower())
        if _in_a_message(plain, handed.start()) or other is None or \
                not lexicon.may_be(handed["pronoun"], handed["who"]) or \
                lexicon.may_be(other, handed["who"]):
            continue  # "get Grandma a yogurt and take it to her": one delivery, to Grandma
            # (where "her" is known to be her; "get Ken a cola and take it to her" is not)
        whose = "for" if handed["verb"].lower() == "buy" else "to"
        got_by = "buy" if handed["verb"].lower() == "buy" else "bring"
        plain = (f"{plain[: handed.start()]}{got_by} {handed['thing']}{handed['src'] or ''} "
                 f"{whose} {handed['who']}{handed['rest'] or ''}{plain[handed.end():]}")
        reading.changed = True
    said_why = _REASON_AFTER.search(plain)
    if said_why is not None and not _in_a_message(plain, said_why.start()) and \
            not re.search(r"\b(?:if|whether)\b", plain[: said_why.start()], re.IGNORECASE):
        plain = f"{plain[: said_why.start()]},{plain[said_why.start():]}"  # "... because I'm"
    ran_out = _RAN_OUT.search(plain)
    if ran_out is not None and not _in_a_message(plain, ran_out.start()):
        more = _GET_SOME.search(plain, ran_out.end())
        if more is not None:  # "we're out of milk, could you get some from the shop?"
            plain = f"{plain[: more.end()]} {ran_out['thing']}{plain[more.end():]}"
            reading.changed = True
    out_and_about = re.search(r"\bwhile you(?:'re| are) out\b", plain, re.IGNORECASE)
    if out_and_about is not None and not _in_a_message(plain, out_and_about.start()) and \
            not _AN_OUTING.search(plain):
        reading.shopping = True  # "pick up some milk while you're out": bought, not the
        # fridge's milk
    for meanwhile in sorted([*_MEANWHILE.finditer(plain), *_WHILE_AT.finditer(plain)],
                            key=lambda m: m.start(), reverse=True):
        if _in_a_message(plain, meanwhile.start()):
            continue  # "tell Ken to get milk on his way back": his way
        if meanwhile.re is _WHILE_AT:
            between = f"go to {meanwhile['place']}, then "
        else:
            between = ", " if meanwhile["lead"] and "," in meanwhile["lead"] and \
                plain[meanwhile.end():].strip(" .!?") else " "
        plain = f"{plain[: meanwhile.start()]}{between}{plain[meanwhile.end():]}".strip(" ,")
        plain = re.sub(r"\s+([,.!?])", r"\1", plain)
        reading.changed = True
    turned_down = _WISH_BUT_SO.fullmatch(plain)
    if turned_down is not None and (_statement(turned_down["why"]) or
                                    _SUBJECT_SAYS.match(turned_down["why"])):
        instead = turned_down["then"]
        plain = instead if verb_of(_strip_polite(instead)) is not None else f"bring me {instead}"
        reading.changed = True  # "I fancy a beer but I'm driving, so just a cola": the cola
    trailing = _NOTE_THEN_THING.fullmatch(plain)
    if trailing is not None and verb_of(_strip_polite(plain)) is None:
        plain = f"{trailing['way']}, {trailing['thing']}{trailing['end']}"  # "fridge to desk
        # @drink@": a note
        reading.changed = True
    for nearest in _WHICHEVER_NEAR.finditer(plain):
        said = re.split(r"[.!?;]", plain[: nearest.start()])[-1]
        if re.search(r"\band\b", said, re.I) and not re.search(r"\bor\b", said, re.I):
            reading.unclear.append(nearest.group(0))  # "the fridge and the pantry, whichever
            # is closer": both would be visited ("the kitchen, whichever is closest" is one)
    if _WHICH_ONE.search(plain) or _THE_ONE_BESIDE.search(plain) or _SAID_AGAIN.search(plain):
        folded = _which_one(plain, kinds, reading.unclear)
        reading.changed |= folded != plain
        plain = folded
    if kinds is not None:  # "go to nakanishi desk": Nakanishi's desk, a possessive left out
        plain = _WHOSE_ROOM.sub(lambda m: f"{m['name']}'s {m['what']}" if m["name"].lower()
                                not in _NOT_A_NAME and kinds(m["name"]) == "person"
                                else m.group(0), plain)
    paid = _PAID.search(plain)
    if paid is not None and not _in_a_message(plain, paid.start()) and not re.search(
            r"(?<!don't )(?<!dont )(?<!not )\b(?:pay|buy|purchase)\b", plain, re.IGNORECASE):
        reading.no_buying = True  # "pick up the lunch set I ordered at the Subway": not again
    for when_done in reversed(list(_WHEN_DONE.finditer(plain))):
        if when_done.start() > 0 and verb_of(_strip_polite(plain[when_done.end():])) is not None:
            plain = f"{plain[: when_done.start()]}, then {plain[when_done.end():]}"
            reading.changed = True
    for said_first in [*reversed(list(_BUT_FIRST.finditer(plain))),
                       *reversed(list(_BUT_THAT_FIRST.finditer(plain)))]:
        if said_first.re is _BUT_THAT_FIRST and _BUT_FIRST.search(plain):
            break  # both ways at once: the places found for one are gone
        sub = said_first["sub"].strip()
        if said_first.groupdict().get("more"):  # "but go to the fridge first and get a Boss
            sub = f"{sub}{said_first['more']}"  # Coffee": both before the Subway
        main = re.sub(r"^(?:first(?:\s+of\s+all)?|to start with)\s*,?\s*", "",
                      said_first["main"].strip(), flags=re.IGNORECASE)
        step = verb_of(sub)
        # a message goes on past "but first" only with no pause before it ("tell Ken to come
        # down but first wash up"); "..., but first bring him his socks" is the robot's
        if step is None or verb_of(main) is None or (
                _in_a_message(plain, said_first.start("sub")) and not re.match(
                    r",\s*but\b", plain[said_first.end("main"):], re.IGNORECASE)):
            continue
        if step[0] in {"tell", "say", "ask", "remind"} and re.search(r"\bthat\b", sub, re.I) \
                and said_first.re is _BUT_THAT_FIRST:
            continue  # "tell Inoue that I'm coming first": the message's own "first", maybe
        if step[0] == "close":
            reading.unclear.append(said_first.group(0).strip(" ,"))  # closed before what?
            continue
        plain = (f"{plain[: said_first.start()]}{sub}, then "
                 f"{main}{said_first['end']}{plain[said_first.end():]}")
        reading.changed = True
    for kidding in reversed(list(_KIDDING.finditer(plain))):
        told = _TOLD.match(kidding["rest"])
        if told is None:
            continue
        plain = (f"{plain[: kidding.start()]}tell {told['who']} {kidding['new'].strip()}"
                 f"{plain[kidding.end():]}")
        reading.changed = True
    for in_person in [*_NOT_IN_PERSON.finditer(plain), *_NOT_HANDED.finditer(plain)]:
        reading.absent.append(lexicon.person_key(in_person["who"]))
    joke = _JOKE.search(plain)
    if joke is not None:
        reading.unclear.append(joke.group(0))  # a joke: which part is meant?
    for avoided in reversed(list(_AVOID.finditer(plain))):
        if _in_a_message(plain, avoided.start()):
            continue
        way = re.sub(r"^(?:but|and)\s+", "", avoided.group(0).strip(" ,"), flags=re.IGNORECASE)
        reading.not_done.append(NotDone(way, _ROUTE_REASON))
        plain = (plain[: avoided.start()] + plain[avoided.end():]).strip(" ,")
        reading.changed = True
    for alternative in reversed(list(_OR_PLACE.finditer(plain))):
        if _in_a_message(plain, alternative.start()):
            continue
        reading.not_done.append(NotDone(f"or {alternative['alt']}", _OR_PLACE_REASON))
        plain = (plain[: alternative.start()] + plain[alternative.end():]).strip(" ,")
        reading.changed = True
    for repeat_m in reversed(list(_REPEAT.finditer(plain))):
        if (_in_a_message(plain, repeat_m.start()) and not _said_often(plain, repeat_m.start())) \
                or _statement(plain[: repeat_m.start()]) or \
                _statement(re.split(r"[,.!?;]", plain[: repeat_m.start()])[-1].strip()):
            continue  # "tell Ken I called twice", "my build broke twice": what happened
        reading.not_done.append(NotDone(repeat_m["n"] or repeat_m["m"], _ONCE_REASON))
        plain = (plain[: repeat_m.start()] + plain[repeat_m.end():]).strip(" ,")
        reading.changed = True
    for travel in reversed(list(_TRAVEL.finditer(plain))):
        if _in_a_message(plain, travel.start()):
            continue
        way = re.sub(r"^(?:but|and)\s+", "", travel.group(0).strip(" ,"), flags=re.IGNORECASE)
        reading.not_done.append(NotDone(way, _TRAVEL_REASON))
        plain = plain[: travel.start()] + (" go" if travel["way"] else "") + plain[travel.end():]
        plain = plain.strip(" ,")  # "take the stairs to 3F kitchen": going there
        reading.changed = True
    heading = _HEADING.match(plain)
    if heading is not None and lexicon.TIME.fullmatch(heading.group("label")):
        # "Tonight: - get my printout ...": when, which the robot cannot wait for
        reading.not_done.append(NotDone(heading.group("label"), _LATER_REASON))
        plain = plain[heading.end():]
    elif heading is not None and not lexicon.TIME.match(heading.group("label")) and \
            verb_of(heading.group("label")) is None and \
            (kinds is None or kinds(heading.group("label")) != "place"):
        plain = plain[heading.end():]  # "Lunch: go to Subway; buy one BLT": a list's label
    for unpaused in reversed(list(_INLINE_CORRECTION.finditer(plain))):
        if _in_a_message(plain, unpaused.start()):
            # "tell Ken the answer is no sorry ...": part of the message, or a correction of it?
            reading.unclear.append(unpaused.group("first"))
            continue
        paused = ", ".join(re.split(r",?\s+", unpaused.group("first")))
        plain = f"{plain[: unpaused.start()]}, {paused}, {plain[unpaused.end():]}"
    plain = re.sub(r"\s+of (?:your|ur) (?:choosing|choice)\b", "", plain,
                   flags=re.IGNORECASE)  # "@snack@ of your choosing": the person picks on site
    plain = re.sub(r"(?:(?<=\byou)|(?<=\bplease))\s*(?:\.{2,}|\u2026)\s*(?=[a-z])|"
                   r"\s*(?:\.{2,}|\u2026)\s*(?=(?:that|and that)\s)", " ", plain,
                   flags=re.IGNORECASE)  # "Tell Mum... that", "could you... let him know"
    plain = _TEXT_SPEAK.sub(lambda m: m.group(0) if m.group(0) == "N" else  # "row N"
                            lexicon.TEXT_SPEAK[m.group(0).lower()], plain)
    plain = _EMOTICON.sub("", plain).strip()  # "tell grandma i love her :)": no word of it
    plain = re.sub(r"\b(?P<v>ask|tell)\s+(?P<who>(?:the|a)\s+[\w-]+|(?-i:[A-Z])[\w-]+)\s+"
                   r"(?:there|here)\s+(?=(?:to|not to|that|if|whether|what|when|where|how)\b)",
                   r"\g<v> \g<who> ", plain, flags=re.IGNORECASE)  # "ask the visitor there to
    # wait": there is where the robot is, not a word of what it says
    plain = _numbered_steps(plain)
    plain = _TWO_FOR_TO.sub(lambda m: f"{m['before']}to" if verb_of(m["next"]) is not None or
                            m["next"].lower() in lexicon.UNCOVERED_VERBS or
                            m["next"].lower() in _DETS_AND_PRONOUNS or m["next"][:1].isupper()
                            else m.group(0), plain)  # "tell ken not 2 come in": not to
    plain = re.sub(r"\bits(?=\s+(?:in|on|at|under|behind|next to|by)\s+(?:the|my|his|her)\b)",
                   "it's", plain)  # "its in the bathroom cabinet", typed without the apostrophe
    # "1) buy bread 2) put it away": a list on one line
    plain = re.sub(r"^\d{1,2}\)\s+", "", re.sub(r"(?<=\S)\s+\d{1,2}\)\s+(?=\S)", "; ", plain))
    plain = re.sub(r"\bfind_person\s+(?=(?-i:[A-Z])|the\s|a\s)", "find ", plain,
                   flags=re.IGNORECASE)  # "find_person Inoue in 31A": find her, a person
    plain = _IDENTIFIER.sub(r"\1 \2", plain)  # "go_to the desk and hand_over", as typed in a lab
    plain = _NOT_AFTER_DOING.sub(_not_after_doing, plain)
    plain = _AFTER_GOING.sub(lambda m: m.group(0) if _in_a_message(plain, m.start("place"))
                             and not re.search(r"[\"'\u201d]$", m["act"].strip())
                             else f"go to {m['place']}, then {m['act']}", plain)
    plain = _HANDOVER.sub("hand it over", plain)  # "then do the handover"
    plain = re.sub(r"(?<=\s)4\s+(?P<who>[\w-]+)", lambda m: (
        f"for {m.group('who')}" if m.group("who").lower() in {"me", "us", "him", "her", "them"}
        or (kinds is not None and kinds(m.group("who")) == "person") else m.group(0)),
        plain)  # "a tea 4 me", "@drink@ 4 Inaba": not "4 colas"
    plain = _without_restated_place(plain, kinds)
    opener = _OPENER.match(plain)
    if opener is not None and verb_of(_strip_polite(plain[opener.end():])) is not None:
        plain = plain[opener.end():]  # "okay so go to subway ...", "so like go to the cafe"
    if plain != instruction:
        instruction, reading.changed = plain, True
    kept: list[str] = []
    released: list[str] = []
    sentences = re.split(r"(?<!\bDr\.)(?<!\bMr\.)(?<!\bMs\.)(?<!\bMrs\.)(?<!\bProf\.)(?<!\bSt\.)"
                         r"(?<=[.!?])\s+", instruction.strip())
    took_back = False
    for k in range(1, len(sentences)):
        back = _TAKE_BACK.match(sentences[k])
        if back is not None:
            # "Go to the door and wait for the courier. No, forget that, just bring me ...":
            # the whole sentence before is taken back, what it could not do included
            released += variables_in(sentences[k - 1])
            sentences[k - 1], sentences[k] = "", sentences[k][back.end():]
            took_back = reading.changed = True
    if took_back:  # (otherwise as said: a list's line breaks are kept)
        instruction = " ".join(part for part in sentences if part.strip())
    for aside in reversed(list(_ASIDE_NOT.finditer(instruction))):
        # "Tell Professor Inaba, not Inoue, that ...": who it is not, said on the way. Not
        # "not for me, for Ken" (the same preposition again: a swap), nor after "no" or "wait"
        gone, after = aside.group("gone").split(), instruction[aside.end():].split()
        before = instruction[: aside.start()].rstrip().lower()
        if gone and after and gone[0].lower() == after[0].lower().strip(",") or \
                re.search(r"\b(?:no|wait|sorry|actually|hang on|hold on)$", before):
            continue
        released += variables_in(aside.group("gone"))
        instruction = f"{instruction[: aside.start()]} {instruction[aside.end():]}"
        reading.changed = True
    negated_last = False
    pending = False
    conditioned_at = -1  # the piece after a condition said alone ("if it's warm, ...")
    names: list[str] = []
    called: dict[str, str] = {}  # whom "her" or "him" has meant so far, by name
    away_first: str | None = None  # who was said first to be away
    source: str | None = None
    later_from = 0  # the not-done entry of a time the whole errand opened with, plus one
    stated: tuple[int, str] | None = None  # the statement just said, and after which piece
    pieces = _pieces(instruction)
    dashes = re.compile(r"\s[-\u2013\u2014]+\s")
    if len(dashes.findall(instruction)) > sum(len(dashes.findall(p)) for p in pieces):
        reading.changed = True  # "say good morning - go to 73A2": a dash cut a list
    if not re.search(r"[,.;:!?]", instruction) and len(pieces) > 1:
        reading.changed = True  # "go to the cafe get Mum a latte": a run-on, cut where said
    split = [part for piece in pieces for part in _one_more(piece)]
    if split != pieces:  # "bring me a cola, and one for Grandma too": two requests
        pieces, reading.changed = split, True
    if any(_GAP_MARK in p for p in pieces):
        pieces = [p.replace(_GAP_MARK, "") for p in pieces]
        reading.changed = True
    i = 0
    while i < len(pieces):
        raw = _past_chatter(pieces[i])
        i += 1
        sorry = _SORRY.match(raw.strip())
        if sorry is not None and kept:
            after_sorry = (sorry.group("rest") or "").strip(" ,")
            corrects = verb_of(_strip_polite(after_sorry if after_sorry else
                                          pieces[i] if i < len(pieces) else ""))
            if corrects is not None and not _ADDITION.search(after_sorry or pieces[i]):
                # "go to the base, sorry, go to the fridge": the fridge instead; "take it to
                # Ken. Sorry, tell him it's from me": instead, or as well? Not said
                if not any(_same_kind(verb_of(k), corrects) for k in kept):
                    reading.unclear.append(raw.strip(" ,"))
                if after_sorry:
                    pieces.insert(i, after_sorry)
                pending = reading.changed = True
                continue
        why = _WAIT_WHY.match(raw.strip(" ,"))
        if why is not None and kept and i < len(pieces) and (
                why["sound"] and not why["why"] or why["why"] and _a_reason(why["why"])):
            why_after = int(not why["why"] and i + 1 < len(pieces) and _a_reason(pieces[i]))
            corrects = verb_of(_strip_polite(pieces[i + why_after]))
            if corrects is not None:
                # "get Ken a cola, oh wait, he's not allowed, get him a juice": the juice instead
                if not any(_same_kind(verb_of(k), corrects) for k in kept):
                    reading.unclear.append(raw.strip(" ,"))
                del pieces[i: i + why_after]
                pending = reading.changed = True
                continue
        text = _plain(_strip_polite(raw))
        if re.match(r"^so (?:that )?(?:it|they|he|she|i|we|you) (?!(?:'ll|will) (?:have|need) to\b|"
                    r"(?:must|should|need to|have to|'d better|had better)\b)", raw.strip(" ,"),
                    re.I) and \
                verb_of(text) is None and kept:
            reading.changed = True  # "..., so it warms a little": why, not a step
            continue
        original = text
        if not text:
            reading.changed = reading.changed or bool(raw.strip(" .,!?"))  # "Be a star, ..."
            continue
        if kept and _REASON.match(text) and not _statement(text) and verb_of(text) is None and \
                not VARIABLE.search(text) and _ABSENT.match(text) is None:
            reading.unclear.append(original)  # "get me a cola, because Ken wants one too":
            reading.changed = True  # why, and more asked in it
            continue
        text = _FORGET.sub("", text)
        if kept and _ANY_WILL_DO.match(text):
            reading.changed = True  # "@drink@ from the fridge, whatever's cold": the choice
            continue
        text = _ANY_AFTER.sub("", text)  # "a @sandwich@ from Subway whichever one"
        passive = _NEEDS_TO_GO.match(text)
        if passive is not None and kinds is not None and kinds(passive.group("thing")) is None:
            # "the milk needs to go back in the fridge": put it there
            move = "take" if passive.group("prep").lower() in {"to", "up to", "down to"} else "put"
            text = (f"{move} {passive.group('thing')} {passive.group('back') or ''}"
                    f"{passive.group('prep')} {passive.group('place')}").replace("  ", " ")
            reading.changed = True
        elif verb_of(text) is None:
            active = _active(_strip_polite(raw), kinds)  # (before "left" is read as a way)
            if active is not None:  # "Mum is to be told that the taxi has arrived": read
                pieces[i - 1:i] = _pieces(active)  # again as said actively, in its pieces
                i -= 1
                reading.changed = True
                continue
        item = _ITEM.match(text) if verb_of(text) is None else None
        if item is not None and kinds is not None and kinds(item.group("src")) == "place" and \
                kinds(item.group("thing")) is None:
            thing, src, dst = item.group("thing"), item.group("src"), item.group("dst")
            later = _plain(_strip_polite(pieces[i])) if i < len(pieces) else ""
            then = re.match(r"^(?P<verb>take|bring|carry|put|give)\s+(?:it|them)\b(?P<rest>.*)$",
                            later, re.IGNORECASE)
            if dst is not None:
                # "@coffee@ from the fridge for Kurotobi", "Pocari out of the fridge, onto the
                # counter": a list's item, the verb left out
                text = f"bring {thing} from {src} to {dst}"
                reading.changed = True
            elif then is not None:
                # "@snack@ from the pantry, take it up to his room": one errand
                pieces[i] = f"{then.group('verb')} {thing} from {src}{then.group('rest')}"
                reading.changed = True
                continue
        going_for = _GO_FOR.match(text)
        if going_for is not None and (kinds is None or kinds(going_for.group("thing")) is None):
            # "nip to the fridge for a Pocari": fetch it from there, for the person if last
            last = not _asks_more(pieces[i:])
            text = (f"get {'me ' if last else ''}{going_for.group('thing')} from "
                    f"{going_for.group('place')}")
            reading.changed = True
        got = re.match(r"^(?:get|grab|pick up)\s+(?!(?:me|us|him|her|them|it)\b)(?=(?-i:[a-z@]))",
                       text, re.IGNORECASE)
        if got is not None and not re.search(r"\s(?:to|for|into|onto)\s", text, re.I) and any(
                re.match(r"^(?:bring|get|grab|fetch)\s+(?:me|us)\s", _plain(_strip_polite(p)),
                         re.IGNORECASE) for p in pieces[i:]):
            # "get a newspaper at the shop, then bring me a juice": the newspaper is theirs too
            text = f"get me {text[got.end():]}"
            reading.changed = True
        mine = re.match(r"^(?:get|grab)\s+(?=(?:my|our)\s)", text, re.IGNORECASE)
        if mine is not None and not _asks_more(pieces[i:]):
            # "get my printout from the printer", said last: it is brought to them
            text = f"bring me {text[mine.end():]}"
            reading.changed = True
        text = _visitor(text, _plain(_strip_polite(pieces[i])) if i < len(pieces) else "")
        to_me_at = _TO_ME_AT.search(text)
        if to_me_at is not None and kinds is not None:
            place = to_me_at.group("place")
            place = "the bedroom" if place.lower() == "bed" else place  # "to me in bed"
            if kinds(place) == "place":
                reading.user_at = place  # "bring it to me in the garden": where I am
                text = f"{text[: to_me_at.start()]} to me{text[to_me_at.end():]}".strip()
                reading.changed = True
        text = _FOR_WHILE.sub("", text)  # "follow Mum around for a bit"
        before_i = _BEFORE_I.search(text)
        if before_i is not None and before_i.start() > 0 and \
                not _in_a_message(text, before_i.start()):
            text = text[:before_i.start()]  # "check the bedroom before I hoover": done now,
            reading.changed = True  # which is before
        put_for = _PUT_FOR.match(text)
        if put_for is not None and (kinds is None or kinds(put_for.group("who")) == "person" or
                                    lexicon.names_person(put_for.group("who")) or
                                    put_for.group("who").lower() in {"him", "her", "them"}):
            text = put_for.group("main")  # "put it on the dining table for Mum": whose it is
        is_it = _IS_IT_THERE.match(text)
        if is_it is not None and kept and _LOOK_IN.match(kept[-1]) and \
                not re.search(r"\bfor\b", kept[-1]):
            kept[-1] = f"{kept[-1]} for {is_it.group('thing')}"  # "... : are my glasses there?"
            reading.changed = True
            continue
        left_there = bool(kept) and re.fullmatch(
            r"(?:leave|put|drop|set|pop) (?:it|them)(?: down)? there", text,
            re.IGNORECASE) is not None
        if left_there and (verb_of(kept[-1]) or ("",))[0] == "go":
            text = f"{text.split()[0]} {text.split()[1]} down"  # "go to the kitchen and put it
            # there": where the robot went
        elif left_there and re.search(r"\bto\s", kept[-1]) and \
                re.match(r"^(?:bring|take|carry|run)\b", kept[-1], re.IGNORECASE):
            # "bring @drink@ to Nakanishi's desk and leave it there": put down there, not
            # handed to Nakanishi
            kept[-1] = _put_down_there(kept[-1])
            reading.changed = True
            continue
        left_with = re.fullmatch(r"(?:leave|give|hand) (?:it|them)(?: over)? (?:with|to) "
                                 r"(?P<pronoun>him|her|them)", text, re.IGNORECASE)
        their_room = re.search(rf"\bto\s+{lexicon.OWN_ROOM}\b", kept[-1]) if kept else None
        if their_room is not None and (verb_of(kept[-1]) or ("",))[0] == "go" and re.fullmatch(
                r"(?:hand|give|pass)(?: (?:it|them))?(?: over)?(?: there)?|hand over (?:it|them)",
                text, re.IGNORECASE):
            # "go to Inoue's desk and hand it over": to Inoue, not to the person who asked
            text = f"give it to {their_room.group('who')}"
            reading.changed = True
        if left_with is not None and their_room is not None and lexicon.may_be(
                left_with.group("pronoun").lower(), their_room.group("who")):
            reading.changed = True
            if (verb_of(kept[-1]) or ("",))[0] != "go":
                continue  # "take it up to Ken's room and leave it with him": to Ken
            # "go to Inaba's desk and give it to her": what is held is handed to Inaba there
            text = f"give it to {their_room.group('who')}"
        go_wait = _GO_AND_WAIT.match(text)
        if go_wait is not None:
            # "go wait by the charging dock": the going is done, the waiting is not
            reading.not_done.append(NotDone(go_wait.group("verb"), "no skill waits or stays"))
            reading.changed = True
            where = go_wait.group("rest").strip()
            if not where:
                continue
            # "come sit with me": where the person is
            where = re.sub(r"^with\s+(?:me|us)\b", f"the {USER_VARIABLE}", where,
                           flags=re.IGNORECASE)
            text = f"{go_wait.group('go')} to {where}"
        ajar = _LEFT_OPEN.match(text)
        if ajar is not None and i < len(pieces):
            after_it = _strip_polite(pieces[i])
            shut = re.match(r"^(?:shut|close|shut up|close up)\s+(?:it|that|them)\b(?P<rest>.*)$",
                            after_it, re.IGNORECASE)
            if shut is not None:
                # "the pantry is open again, close it please": the pantry
                thing = ajar.group("thing")
                pieces[i] = f"close {thing[:1].lower()}{thing[1:]}{shut.group('rest')}"
                reading.changed = True
                continue
        the_one = _THE_ONE.match(text)
        if the_one is not None and kept and not re.search(r"\b(?:from|out of)\b", kept[-1]):
            sourced = _with_source(kept[-1], the_one.group("place"))
            if sourced is not None:
                kept[-1] = sourced  # "Put the Pocari back in the fridge. The one on the TV desk"
                reading.changed = True
                continue
        staff = _STAFF_MAKE.match(text)
        if staff is not None:  # "get the barista to make me a latte": buy it from them
            text = f"buy {staff.group('for') or ''}{staff.group('thing')} from {staff.group('who')}"
            reading.changed = True
        going = _WISH_TO_GO.match(text)
        led = _LEAD_THERE.match(_plain(_strip_polite(pieces[i]))) \
            if going is not None and i < len(pieces) else None
        if going is not None and led is not None:
            who, them = going.group("who"), led.group("who").lower()
            if who.lower() in {"i", "we"} and them in {"me", "us"}:
                pieces[i] = f"take me to {going.group('place')}"  # "... would you take me there?"
                reading.changed = True
                continue
            if who.lower() not in {"i", "we"} and them in {"him", "her", "them"}:
                pieces[i] = f"show {who} the way to {going.group('place')}"  # "could you show her?"
                reading.changed = True
                continue
        bare_tell = _BARE_TELL.match(text)
        if bare_tell is not None and stated is not None and stated[0] == i - 1:
            # "The printer is out of paper. Could you tell Ken?": that is what to tell him
            text = f"tell {bare_tell['who']} that {stated[1]}"
            reading.changed = True
        elif bare_tell is not None and re.search(r"\s(?:that|about (?:it|that|this))$", text,
                                                 re.IGNORECASE):
            reading.unclear.append(original)  # "let Inaba know", with nothing said to tell
            continue
        elif bare_tell is not None and kept and re.match(
                r"^(?:tell|remind|warn)\s", kept[-1], re.IGNORECASE) and (
                    bare_tell["who"].lower() in {"him", "her", "them"} or
                    kept[-1].lower().startswith(f"tell {bare_tell['who'].lower()} ")):
            reading.changed = True  # "I want Ken to know ..., could you tell him?": said once
            continue
        look_on = _LOOK_ON.match(text)
        fetched = _FETCHED.match(_plain(_strip_polite(pieces[i]))) if look_on is not None and \
            i < len(pieces) else None
        if look_on is not None and fetched is not None and (
                kinds is None or kinds(look_on["place"]) == "place"):
            # "have a look on the bedside table and bring me my glasses": from there
            pieces[i] = f"{fetched.group(0)} {look_on['prep']} {look_on['place']}"
            reading.changed = True
            continue
        looked_for = _question_looked(text, pieces[i:], kinds)
        if looked_for is not None:
            # "Who is at the front door? Go and look": the look is for what was asked
            skipped, for_that = looked_for
            pieces[i:i + skipped + 1] = [for_that]
            reading.changed = True
            continue
        where_is = re.match(r"^where(?:'s|\s+is|\s+has)\s+(?P<who>(?:(?:professor|prof|dr|mr|mrs|"
                            r"ms)\.?\s+)?[A-Za-z][\w'-]+)(?:\s+gone|\s+got to)?[?.!]*$", text,
                            re.IGNORECASE)
        if where_is is not None and kinds is not None and i < len(pieces) and \
                kinds(where_is.group("who")) in {"person", "name"}:
            who = where_is.group("who")
            names.append(who[:1].upper() + who[1:])  # "Where's Grandma? Find her": Grandma
            reading.changed = True
            continue
        is_in = re.match(r"^(?:is|are)\s+(?P<who>(?:(?:professor|prof|dr|mr|mrs|ms)\.?\s+)?"
                         r"[A-Za-z][\w'-]+)\s+(?:in|around|here|about|in today|at (?:his|her|their)"
                         r" desk)(?:\s+or (?:not|nah|no))?[?.!]*$", text, re.IGNORECASE)
        if is_in is not None and kinds is not None and kinds(is_in.group("who")) in {
                "person", "name"} and not kept:
            text = f"find {is_in.group('who')}"  # "is nakanishi in or nah": look for her
            reading.changed = True
        if kept and re.match(r"^(?:i'll |i will |i |let me |i want to |i wanna |so i can )?show "
                             r"you\b", text, re.IGNORECASE) and \
                (verb_of(kept[-1]) or ("",))[0] == "follow":
            reading.changed = True  # "follow me, I show you where my new desk is": why
            continue
        whether_in = _WHETHER_IN.match(text)
        if whether_in is not None and (kinds is None or kinds(whether_in.group("who")) in {
                "person", "name"}):
            # "check whether Professor Inaba is in his office": look for him there
            spot = re.sub(r"^\S+\s+", "", whether_in.group("rest"))
            known = kinds is None or kinds(spot) == "place"
            text = f"find {whether_in.group('who')}" + (
                f" {whether_in.group('rest')}" if known else "")  # "his office": where he is
            reading.changed = True
        where_q = _WHERE_Q.match(text)
        if where_q is not None:
            # "look in on Mum, is she in the garden?": where to look for her
            text = f"{where_q.group('who')} is {where_q.group('rest')}"
        asked = _IS_THERE.match(text)
        if asked is not None and verb_of(text) is None and not VARIABLE.search(text):
            # "Is there any milk left? Check the fridge": what the look is for
            upcoming = _plain(_strip_polite(pieces[i])) if i < len(pieces) else ""
            if _LOOK_IN.match(upcoming) and not re.search(r"\bfor\b", upcoming):
                pieces[i] = f"{upcoming} for {asked.group('thing')}"
                reading.changed = True
                continue
            if asked.group("place"):
                text = f"check {asked.group('place')} for {asked.group('thing')}"
                reading.changed = True
        forgot = _FORGET_THING.match(text)
        if forgot is not None:
            reading.changed = True
            if kept and verb_of(forgot.group("thing")) is None:
                kept[-1] = f"{kept[-1]} and {forgot.group('thing')}"  # "... and the beer"
                continue
            text = forgot.group("thing")
        when = lexicon.TIME.search(text)
        told = re.match(r"^(?:tell|say|ask|remind|inform|notify|announce|warn|let \S+ know)\b"
                        r"\s*\S", text, re.IGNORECASE)
        said_at = re.match(r"^(?:say|announce|warn)\s+", text, re.IGNORECASE)
        said_when = lexicon.TIME.match(text[said_at.end():]) if said_at is not None else None
        if said_at is not None and said_when is not None and re.match(
                r"(?:that\b|:)", text[said_at.end() + said_when.end():]):
            reading.not_done.append(NotDone(text, _LATER_REASON))  # "announce in five
            reading.changed = True  # minutes that lunch is here": when to say it
            continue
        if when is not None and told is not None and when.start() >= told.end() - 1:
            when = None  # "ask Inaba whether he has time this afternoon": what to ask
        cut = text.rfind(",", 0, when.start()) if when is not None else -1
        if when is not None and cut > 0 and _PAST_SAID.search(text[cut + 1: when.start()]) and \
                not text[when.end():].strip(" ,.!"):
            # "buy some milk, we ran out this morning": when something happened, not when to go
            text, when = text[:cut].strip(), None
            reading.changed = True
        joined = re.search(r",?\s+(?:and|then|and then)$", text[: when.start()], re.I) \
            if when is not None and not text[when.end():].strip(" ,.!") else None
        if when is not None and joined is not None and i < len(pieces) and \
                verb_of(_strip_polite(pieces[i])) is not None:
            # "go to the lab and at 3 pm bring Inoue a tea": the time is the next clause's
            pieces[i] = f"{text[when.start():].strip(' ,')} {pieces[i]}"
            text, when = text[: joined.start()].strip(), None
            reading.changed = True
        if when is not None and not (text[: when.start()] + text[when.end():]).strip(" ,"):
            if i < len(pieces) and verb_of(_strip_polite(pieces[i])) is not None:
                pieces[i] = f"{text} {pieces[i]}"  # "This evening, bring Mum ...": then
                continue
            reading.not_done.append(NotDone(text, _LATER_REASON))  # "Tomorrow, bring me ..."
            reading.changed = True
            continue
        told_when = _TOLD_WHEN.match(text)
        said_when = lexicon.TIME.match(told_when["rest"]) if told_when is not None else None
        if told_when is not None and said_when is not None and re.match(
                r"(?:that|to|about)\s", told_when["rest"][said_when.end():]):
            # "tell Nakanishi at 4:30 that ...": said now, it would be another errand
            reading.not_done.append(NotDone(text, _LATER_REASON))
            reading.changed = True
            continue
        if when is not None and when.start() > 0 and re.match(
                r"[,\s]+(?:before|by|no later than)\s", when.group(0), re.IGNORECASE) and \
                (verb_of(text) or ("tell",))[0] not in {"tell", "say", "ask", "remind"}:
            text = text[: when.start()].strip(" ,")  # "bring it to my desk before 12": done now
            # it is done before then
            reading.changed = True
            when = None
        if when is not None and verb_of(text[when.end():] if when.start() == 0 else text):
            # "at 3 pm bring her a green tea": done now it would be another errand than asked
            reading.not_done.append(NotDone(text, _LATER_REASON))
            released += variables_in(text)
            reading.changed = True
            if when.start() == 0 and not kept:
                later_from = len(reading.not_done)  # "At 2, go to the hall and meet ...": all
            continue
        if later_from:
            # the rest of an errand that opened with its time: all of it for then
            reading.not_done[later_from - 1] = NotDone(
                f"{reading.not_done[later_from - 1].text}, {text}", _LATER_REASON)
            released += variables_in(text)
            continue
        prior = list(names)
        names += _names_in(raw)
        told_of = _TOLD_OF.match(text)
        if told_of is not None and any(
                lexicon.may_be(p.lower(), told_of["who"]) and any(
                    n.lower() != told_of["who"].lower() and lexicon.may_be(p.lower(), n)
                    for n in prior)
                for p in re.findall(r"\b(?:he|she)\b", told_of["said"], re.I)):
            # "Nakanishi asked for the iron. Tell Kurotobi she needs it back": Nakanishi, or
            # Kurotobi told "you"? Not said
            reading.unclear.append(original)
            continue
        their = _THEIR.search(text)
        owner_of = _one_name(names, their.group("pronoun")) if their else None
        if owner_of is not None and not _THEIR_PLACE.search(text):
            # "take it over to his place" after "Nakanishi asked me": Nakanishi's
            text = _theirs(text, owner_of)
            reading.changed = True
        owned = _OWNED.match(text)
        if owned is not None and i < len(pieces) and re.search(
                r"\bto (?:him|her|them)\b", pieces[i], re.IGNORECASE):
            # "That box by the door is Ken's, take it to him"
            text = f"take the {owned.group('thing')} {owned.group('prep')} " \
                   f"{owned.group('place')} to {owned.group('owner')}"
            del pieces[i]
            reading.changed = True
        if _FRONTED.match(text) and verb_of(text) is None and i < len(pieces) and \
                text.split("'")[0] not in lexicon.NOT_NAMES and (
                kinds is None or kinds(text) not in {"person", "place"}) and \
                not lexicon.names_person(text):
            said_next = verb_of(_strip_polite(pieces[i]))
            if said_next is not None and re.match(r"(?:it|them)\b", said_next[2], re.I):
                text = f"there's {text}"  # "the juice, bring it to Mum": the thing said first
                reading.changed = True
        fell = _FELL.match(text)
        if fell is not None and verb_of(text) is None:
            # "Grandma's glasses fell behind the sofa": where the glasses are, for "pick them up"
            text = f"there's {fell.group('thing')} {fell.group('prep')} {fell.group('place')}"
            reading.changed = True
        left = _LEFT_THING.match(text)
        if left is not None and verb_of(text) is None:
            # "Ken's left his plate in his room": where the plate is, for "take it to the sink"
            text = f"there's {left.group('thing')} {left.group('prep')} {left.group('place')}"
            reading.changed = True
        account = _FIRST_PERSON.match(text)
        if (_TRANSITION.match(text) or account is not None and
                _TRANSITION.match(account.group("rest"))) and i < len(pieces):
            reading.changed = True  # "come back in and open the back door": the door says where
            continue
        wish = _THEIR_WISH.match(text) if kept and re.search(
            r"\b(?:also|too|as well)\b", text, re.IGNORECASE) else None
        if wish is not None and verb_of(text) is None:
            wisher: str | None = wish.group("who")
            if wisher is not None and wisher.lower() in {"he", "she", "they"}:
                wisher = _one_name(names, wisher)  # "Grandma wants her pills; she'd like a yogurt"
            if wisher is None:
                reading.unclear.append(text)  # a wish of someone not named: whose?
                reading.changed = True
                continue
            text = f"bring {wish.group('thing')} to {wisher}"
            reading.changed = True
        need = _THEY_NEED.match(text)
        if need is not None and need.group("who").lower() in {"he", "she", "they", "it", "i",
                                                               "we", "you"}:
            need = None  # "She would like a yogurt": whose wish is read above, not a "She"
        after_where = i
        while after_where < len(pieces) and (
                _WHERE_IT_IS.match(_strip_polite(pieces[after_where])) or
                lexicon.CHATTER.match(pieces[after_where].strip(" ,.!?:;")) or
                not _strip_polite(pieces[after_where]).strip(" ,.!?:;")):
            after_where += 1  # "Nakanishi needs his charger, it's on my desk, run it to him"
        follow = _plain(_strip_polite(pieces[after_where])) if after_where < len(pieces) else ""
        asked_next = verb_of(follow)
        another = after_where < len(pieces) and (
            _ADDITION.search(pieces[after_where]) is not None or
            re.match(r"^(?:\S+\s+)?(?:me|us)\b|.*\b(?:for|to) (?:me|us)\b",
                     asked_next[2] if asked_next else "", re.IGNORECASE) is not None)
        if need is not None and verb_of(text) is None and verb_of(follow) is not None and \
                _FOR_THEM.match(follow) is None and not another:
            reading.changed = True  # "my gran wants her crossword, buy a newspaper and ...":
            wanted = re.sub(r"^(?:his|her|their)\s+", "the ", need.group("thing"), flags=re.I)
            pieces[after_where] = re.sub(  # "Kurotobi asked for an egg sandwich, buy one": that
                r"^(?P<asked>(?:(?:please|could you|can you|would you)\s+)?(?:buy|get|grab|fetch|"
                r"order|pick up)(?:\s+(?:him|her|them))?)\s+one\b", rf"\g<asked> {wanted}",
                pieces[after_where], count=1, flags=re.IGNORECASE)
            for k in range(after_where, len(pieces)):  # why, not what: what follows says what
                told_to = re.sub(r"\b(to|give|hand|pass|bring|take|for)\s+(?:him|her|them)\b",
                               rf"\1 {need.group('who')}", pieces[k], count=1, flags=re.I)
                if told_to != pieces[k]:
                    pieces[k] = told_to  # "... and give it to her": to Grandma
                    break
            continue
        if need is not None and verb_of(text) is None:
            wanted = re.sub(r"^(?:his|her|their)\s+", "the ", need.group("thing"), flags=re.I)
            text = f"bring {wanted} to {need.group('who')}"  # "her phone": the phone
            reading.changed = True
            then = _FOR_THEM.match(follow) if follow else None
            if then is not None:  # "Mum fancies an oat bar, take her one"
                if then.group("src"):
                    text = f"bring {wanted} {then.group('src')} to {need.group('who')}"
                    for k in range(i, after_where):
                        if re.search(r"\bthem\b", follow, re.IGNORECASE) and \
                                _THEY_NEED.match(_strip_polite(pieces[k])):
                            # "Inaba wants a coffee and Inoue a tea, bring them from the 3F
                            # kitchen": both from there
                            pieces[k] = f"{pieces[k].rstrip(' .,')} {then.group('src')}"
                del pieces[after_where]
        if re.fullmatch(r"(?:go|head|walk|run|get)\s+back", text, re.IGNORECASE) and kept and \
                not _asks_more(pieces[i:]):
            text = "come back"  # "grab @drink@ and head back": to the person, last of all
        if _RELATIVE.match(text):
            # "go upstairs and tell Ken ...", "go and check on Grandma": the rest says where
            reading.changed = True
            if kept and re.match(r"^(?:tell|ask|remind)\s+\S+(?:\s+\S+)?\s+(?:to|not to)\s",
                                 kept[-1], re.IGNORECASE) and \
                    re.match(r"^(?:come|go)\s+\S", original.strip(), re.IGNORECASE):
                # "tell him to turn off the TV and come down for dinner": his to do as well,
                # or the robot's; not dropped as a way to go
                reading.unclear.append(original)
                continue
            if i >= len(pieces) and not kept and text.lower() not in {"go", "come"}:
                reading.not_done.append(NotDone(text, "it names no place the robot knows"))
            continue
        here = _I_AM_AT.match(text)
        if here is not None:
            # "I'm in room 31A with Inaba": where, without whom with
            place = re.sub(r"\s+(?:with|together with|along with)\s+\S.*$", "", here["place"],
                           flags=re.IGNORECASE)
            beside = _FLOOR_BY.fullmatch(place)
            if beside is not None and kinds is not None and kinds(place) != "place":
                place = f"{beside['what']} on {beside['floor']}"  # "on 3F by the kitchen"
            if kinds is None or kinds(place) == "place":
                reading.user_at = place  # "I'm on the sofa, bring @snack@ here"
            reading.changed = True  # "I'll be in a meeting": where no robot goes; nothing asked
            continue
        there = _THEY_ARE_AT.match(text)
        if there is not None and there.group("who") in lexicon.NOT_NAMES - {"He", "She", "They"}:
            there = None  # "It's on the sofa" is where a thing is
        if there is not None and re.fullmatch(r"(?:the\s+)?(?:\d+(?:st|nd|rd|th)?\s*f(?:loor)?|"
                                              r"\w+\s+floor)", there.group("place"), re.I):
            there = None  # "she's downstairs on 3F": a floor, not where on it
        if there is not None and there.group("who").lower() == "they" and kept and \
                _WHERE_IT_IS.match(text) and (verb_of(kept[-1]) or ("",))[0] in {
                    "bring", "take", "deliver", "put"}:
            there = None  # "Ken needs his keys, they're in the hallway": the keys are
        led = _LED.match(kept[-1]) if there is not None and kept else None
        if led is not None and there is not None and lexicon.names_person(led["who"]) and \
                there.group("who").lower() in {"he", "she", "they"} and \
                lexicon.may_be(there.group("who"), led["who"]):
            # "lead the electrician to the laundry room, he's waiting at the front door": where
            # the one led is found, not where someone else named is
            kept[-1] = f"{led['verb']} {led['who']} from {there.group('place')} to {led['dest']}"
            reading.changed = True
            continue
        if there is not None and kept:
            who = there.group("who")
            name = _one_name(prior, who) if who.lower() in {"he", "she", "they"} else who
            if name is not None:
                # "he's in the garden"
                reading.people_at[lexicon.person_key(name)] = there.group("place")
                reading.changed = True
                continue
        absent = _ABSENT.match(text)
        if absent is not None and kept and re.search(r"\bto\s+\S+(?:'s|\u2019s)\s+(?:desk|room|"
                                                     r"place|office)\b", kept[-1], re.I):
            leave_next = i < len(pieces) and re.fullmatch(
                r"(?:so\s+)?(?:just\s+)?leave it(?:\s+there|\s+on\s+(?:the|his|her|their)\s+desk)?"
                r"[.!]?", pieces[i].strip(), re.IGNORECASE)
            if absent["leave"] or leave_next or absent["why"]:  # "... to Inaba's desk, she's not
                if leave_next:  # there so just leave it": put down there, not handed over
                    del pieces[i]
                pieces.insert(i, "leave it there")
                reading.changed = True
            else:
                reading.unclear.append(text)  # handed to someone said to be away?
            continue
        if absent is not None and absent["why"] and not kept and i < len(pieces):
            away_first = absent["who"]  # "Since Kurotobi has gone home, take the parcel to
            reading.changed = True  # Kurotobi's desk": put down there, not handed over
            continue
        both = _BOTH_ARE.match(text)
        if both is not None and kept == [] and i < len(pieces):
            # "Ken and Mum are in the garden; bring Ken a cola": where each of them is
            for name in (both["a"], both["b"]):
                reading.people_at[lexicon.person_key(name)] = both["place"]
            reading.changed = True
            continue
        away = _AWAY.match(text)
        if away is not None and i < len(pieces) and (
                away["who"].lower() in {"he", "she"} or away["who"] not in lexicon.NOT_NAMES):
            # "Grandma is upstairs; bring her ...": not where the map keeps her, nor a place
            reading.unclear.append(text)
            continue
        moved = _NOW_THERE.match(text)
        if moved is not None and kinds is not None and not kept:
            # "Ken was in the garden earlier but he's in the living room now": there now
            said_before = [n for n in re.findall(r"\b(?-i:[A-Z])[\w-]+\b", instruction[
                :instruction.find(text)] if text in instruction else "")
                if n not in lexicon.NOT_NAMES and kinds(n) == "person"
                and lexicon.may_be(moved["who"].lower(), n)]
            if said_before:
                reading.people_at[lexicon.person_key(said_before[-1])] = moved.group("place")
                reading.changed = True
                continue
        someone = _SOMEONE_IS.match(text)
        if someone is not None and someone.group("who") in lexicon.NOT_NAMES:
            someone = None  # "What's in the fridge?"
        if someone is not None and _STILL_THERE.search(text) and (
                kinds is None or kinds(someone.group("place")) != "place"):
            someone = None  # "Ken's been studying in his room": where the map already has him
        if someone is not None and someone.group("who")[:1].isupper() and \
                not re.match(r"(?:a|an|the|some|my|our|your)\s", someone.group("who"),
                             re.IGNORECASE) and (
                    someone.group("who").lower() not in lexicon.PERSON_NOUNS or (
                        kinds is not None and kinds(someone.group("who")) == "person" and
                        someone.group("who").lower() not in _SOMEBODY)):
            # "Ken is in the garden. Bring him a cola": where Ken is, not a step
            reading.people_at[lexicon.person_key(someone.group("who"))] = someone.group("place")
            reading.changed = True
            continue
        meant_for = _MEANT_FOR.match(text)
        if meant_for is not None and kept and (verb_of(kept[-1]) or ("",))[0] in _FETCHES | {
                "buy"}:
            # "bring me the milk, it's for Ken": Ken's, so his to be handed
            kept[-1] = _for_someone(kept[-1], meant_for["who"])
            reading.changed = True
            continue
        if someone is not None and not kept:
            # then "greet them" greets that person there
            who = someone.group("who")
            who = who.lower() if who.lower() in lexicon.PERSON_NOUNS else who
            text = f"find {who} {someone.group('prep')} {someone.group('place')}"
            reading.changed = True
        elif kept and (pending or re.match(r"^(?:no|wait|oh wait|actually|sorry)\b[,\s]", text,
                                           re.IGNORECASE)) and \
                _statement(lexicon.CORRECTION.sub("", text).strip(" ,")) and \
                verb_of(text) is None and not _WAIT_WHY.match(text) and \
                not _THEY_WANT.match(lexicon.CORRECTION.sub("", text).strip(" ,")) and \
                not lexicon.NEGATION.match(lexicon.CORRECTION.sub("", text).strip(" ,")):
            # "bring Ken the peanuts. No, he can't have nuts": what was asked is wrong, and
            # what instead is not said
            if pending and i < len(pieces) and verb_of(_strip_polite(pieces[i])) is not None \
                    and _a_reason(text):
                reading.changed = True  # "Wait, he's allergic, bring him crisps": why, then
                continue  # what instead (still a correction)
            reading.unclear.append(original)
            reading.changed = True
            continue
        elif (lexicon.CHATTER.match(text) or _statement(text)) and verb_of(text) is None and \
                not _WHERE_IT_IS.match(text) and not (_CONTEXT.match(text) and i < len(pieces)) \
                and not (kept and lexicon.NEGATION.match(text)) and \
                not _WANT_THING.match(text) and not _starts_account(text) and \
                not (kept and (_they_want_instead(text) or
                               pending and _THEY_WANT.match(text) is not None)):
            reading.changed = True  # "Morning!", "he's at his desk": nothing asked
            if _statement(text):
                stated = (i, original)  # "The printer is jammed. Tell Ken?": what to tell
            request_said = re.search(r"\byou\s+(?:might|could|would|can|will)\s+(?:please\s+|"
                                     r"kindly\s+)?(?P<rest>\S.*)$", text, re.IGNORECASE)
            if request_said is not None and verb_of(request_said["rest"]) is not None or \
                    kept and (verb_of(kept[-1]) or ("",))[0] == "observe" and \
                    re.search(rf"\b(?:are|is)\s+(?:both\s+|all\s+)?(?:{lexicon.STATES})\b", text,
                              re.IGNORECASE):
                # a request said in a way not read as one; "check the front door and the back
                # door are locked": what the look is for, of two places
                reading.unclear.append(original)
            continue

        if kept and re.match(r"ask\s", kept[-1], re.IGNORECASE) and (
                _ANSWER_BACK.match(text) or _REPORT_BACK.match(text) or
                _REPORT_BACK.match(original)):
            # "ask Ken whether he wants lunch and tell me (what he said)": the robot asks, but
            # hears no answer to bring back (no skill listens for one)
            reading.not_done.append(NotDone(original.strip(" ,.!?"), _NO_ANSWER_REASON))
            reading.changed = True
            continue
        looked = kept and (verb_of(kept[-1]) or ("",))[0] in {"observe", "find", "count", "answer"}
        if looked and (_REPORT_BACK.match(text) or _REPORT_BACK.match(original)):
            reading.changed = True
            if re.match(r"^(?:how many|how much)\b", kept[-1], re.IGNORECASE):
                continue  # "how many people are in 31A? tell me": the count is the report
            # "check the fridge and let me know": come back and say what the look found
            text = "tell me what you found"
        if lexicon.CANCEL.match(text):
            # "never mind" takes back what came before; "never mind the coffee", the coffee
            rest = lexicon.CANCEL.sub("", text).strip(" ,")
            reading.changed = True
            if not rest and _STOP_AND_CORRECT.match(text) and kept and i < len(pieces) and \
                    verb_of(_strip_polite(pieces[i])) is not None:
                # "Tell Ken ... No wait, tell Grandma": what follows corrects; "... tell
                # Grandma too" adds (read below)
                pending = not _ADDITION.search(pieces[i])
                continue
            if not rest and kept and i < len(pieces) and \
                    re.match(r"^(?:just|only|instead)\s", pieces[i].strip(), re.IGNORECASE):
                # "go to the printer and get my printout, no scratch that, just go to the
                # charger": all of it, where it was all one sentence; else what is taken back?
                cancel_at = instruction.lower().find(text.lower())
                if len(kept) > 1 and (cancel_at < 0 or re.search(r"[.!?;]",
                                                                  instruction[:cancel_at])):
                    reading.unclear.append(text)
                    continue
                released += [v for clause in kept for v in variables_in(clause)]
                kept.clear()
                continue
            if not rest:
                if kept and conditioned_at != i - 1:  # "if it's warm, don't bother": named
                    released += variables_in(kept.pop())
                continue
            if _STOP_AND_CORRECT.match(text):
                text, pending = _strip_polite(rest), True  # "tea, no wait, juice": a correction
            elif verb_of(rest) is None and kept and \
                    (taken_now := _taken_back(kept, f"skip {rest}")) is not None:
                if taken_now == "unclear":  # "never mind the beer", "never mind Grandma"
                    reading.unclear.append(original)
                continue
            elif verb_of(rest) is None:
                replaces = False
                for k, clause in enumerate(kept):
                    dropped = re.sub(rf"\s*(?:,|\band\b)?\s*{re.escape(rest)}", "", clause,
                                     count=1, flags=re.IGNORECASE)
                    if dropped != clause and verb_of(dropped) is not None:
                        kept[k] = dropped  # "the cola and the beer. Never mind the beer"
                        break
                else:
                    # "the crackers, never mind, the cookies": what replaces them
                    replaces = bool(kept) and re.match(r"^[^,]+,", text) is not None
                if not replaces:
                    released += variables_in(rest)
                    continue
                text, pending = _strip_polite(rest), True
            else:
                text = _strip_polite(rest)
        correction = pending
        pending = False
        no_more = re.fullmatch(r"no\s+(?!wait\b|need\b|problem\b|worries\b|rush\b|hurry\b|"
                               r"thanks\b|one\b|more\b)(?P<thing>(?:[\w'-]+\s*){1,3})", text,
                               re.IGNORECASE) if kept and not correction else None
        if no_more is not None and _points_back(kept, f"skip {no_more['thing'].strip()}"):
            text = f"skip {no_more['thing'].strip()}"  # "a cola and crisps, no crisps"
        if kept and (re.fullmatch(r"(?:oh|ah|no|oh no|ah no)[,\s]+wait[,.!]*", raw.strip(),
                                  re.IGNORECASE) or
                     text.lower() in _HOLD_ON and i + 1 < len(pieces) and
                     _a_reason(_strip_polite(pieces[i])) and
                     verb_of(_strip_polite(pieces[i + 1])) is not None):
            pending = True  # "..., oh wait, she wants an americano": what follows corrects
            if i >= len(pieces):
                reading.unclear.append(raw.strip())  # "bring me a cola. Oh wait": then what?
            reading.changed = True
            continue
        if lexicon.CORRECTION.match(text) and not _WANT_THING.match(text):
            stripped = text
            while lexicon.CORRECTION.match(stripped):  # "actually no, ..."
                shorter = lexicon.CORRECTION.sub("", stripped, count=1).strip(" ,")
                if shorter == stripped:
                    break
                stripped = shorter
            if not stripped:
                pending = True  # "Actually, ...": the next piece corrects
                reading.changed = True
                continue
            if stripped != text:
                text, correction = _strip_polite(stripped), True
            no_more = re.match(r"^no\s+(?!wait\b|need\b|problem\b|worries\b|rush\b|hurry\b|"
                               r"thanks\b|one\b|more\b)(?P<thing>(?:[\w'-]+\s*){1,3})$", text,
                               re.IGNORECASE)
            if no_more is not None and kept:
                text = f"skip the {no_more['thing'].strip()}"  # "actually no beer": not it
        if lexicon.INSTEAD.search(text):
            text, correction = lexicon.INSTEAD.sub("", text).strip(" ,"), True
            if not text:
                reading.changed = True
                continue
        gone = _INSTEAD_OF.search(text)
        if gone is not None:
            released += variables_in(gone.group("gone"))
            text = (text[: gone.start()] + text[gone.end():]).strip(" ,")
            reading.changed = True
            if _a_place_left_out(gone.group("gone"), kinds) and \
                    (verb_of(text) or ("",))[0] in _FETCHES:
                reading.avoided.append(re.sub(r"^(?:from|out of)\s+", "", gone.group("gone"),
                                              flags=re.IGNORECASE))  # where else, then?
            elif _kind_left_out(gone.group("gone")) or _narrows(text, gone.group("gone")) or (
                    _open_choice(text) and re.match(r"\s*,?\s*but not", gone.group(0), re.I)):
                # "a drink from the fridge but not coffee": which drink is left to the robot;
                # "the snack from the counter but not the big one": which snack, too
                reading.not_done.append(NotDone(f"not {gone.group('gone')}", _NOT_CHECKED))
        if text.lower() in _HOLD_ON and i < len(pieces) and (
                lexicon.CORRECTION.match(pieces[i]) or lexicon.NEGATION.match(pieces[i]) or
                re.match(r"^not\b", pieces[i], re.IGNORECASE)):
            reading.changed = True  # "wait, no, ...": the person stops to correct
            continue
        swap = _NOT_THIS.match(text)
        if swap is not None and kept and verb_of(swap.group("new")) is None:
            # "get @snack@ for me, not for me, for Ken": the second part replaces the first
            old_part, new_part = _one_swap(swap.group("gone"), swap.group("new"))
            at = re.search(rf"\b{re.escape(old_part)}\b", kept[-1], re.IGNORECASE)
            reading.changed = True
            named = _replace_in(kept[-1], new_part, kinds) if at is None and \
                new_part != swap.group("new") else None
            if named is not None:
                released += [v for v in variables_in(kept[-1]) if v not in variables_in(named)]
                kept[-1] = named
                continue
            if at is None:
                reading.unclear.append(original)
                released += variables_in(swap.group("new"))
                continue
            released += variables_in(old_part)
            kept[-1] = kept[-1][: at.start()] + new_part + kept[-1][at.end():]
            negated_last = False
            continue
        if re.match(r"^not\s", text, re.IGNORECASE) and kept and \
                _a_place_left_out(text[4:], kinds) and (verb_of(kept[-1]) or ("",))[0] in _FETCHES:
            # "bring me chocolate, not from the pantry": anywhere the plan gets it but there
            reading.avoided.append(re.sub(r"^not\s+(?:from|out of)\s+", "", text, flags=re.I))
            reading.changed = True
            continue
        if re.match(r"^not\s", text, re.IGNORECASE) and kept and (
                _open_choice(kept[-1]) or _kind_left_out(text[4:]) or
                _narrows(kept[-1], text[4:])) and not _all_of(kept[-1], text[4:]) and \
                verb_of(text[4:]) is None and (i == len(pieces) or _opens_clause(pieces[i])):
            # "bring me a drink, not a coffee": which drink is left to the robot
            reading.not_done.append(NotDone(text, _NOT_CHECKED))
            reading.changed = True
            continue
        if re.match(r"^(?:but\s+)?(?:don't|dont|do not|never)\s+(?:pay|spend)\s+(?:more|over)\b",
                    text, re.IGNORECASE) and kept:
            # "get me a sandwich, but don't pay more than 600 yen": a price it cannot keep to
            reading.not_done.append(NotDone(text, "the robot pays what the shop asks; it "
                                                  "cannot keep to a price"))
            reading.changed = True
            continue
        if re.match(r"^not\s+(?:if|when|while|unless|in case)\b", text, re.IGNORECASE) and kept:
            # "bring the book to Kurotobi, but not if he's on the phone": a condition
            reading.not_done.append(NotDone(text, _CONDITION_REASON))
            reading.changed = True
            continue
        if kept and lexicon.NEGATION.match(text) and re.search(
                r"\s(?:if|when|while|unless|in case)\s", text, re.IGNORECASE) and \
                not _in_a_message(text, len(text)):
            # "..., but don't go in if he is asleep": what not to do on a condition the robot
            # cannot check; said, not dropped as a step taken back
            reading.not_done.append(NotDone(text, _CONDITION_REASON))
            reading.changed = True
            continue
        if kept and _TAKE_CARE.match(text):
            # "..., and don't let Ken see", "but don't wake her": how, which no skill keeps to
            reading.not_done.append(NotDone(text, "the robot cannot make sure of that as it goes"))
            reading.changed = True
            continue
        if re.match(r"^instead of\b", text, re.IGNORECASE) or lexicon.NEGATION.match(text) or \
                re.match(r"^not\b", text, re.IGNORECASE):
            # "don't go to the kitchen", "not the tea", "instead of going to the kitchen"
            released += variables_in(text)
            reading.changed = True
            negated_last = True
            taken = _taken_back(kept, text) if kept else None
            if taken == "unclear" or taken is None and _points_back(kept, text):
                # "bring Ken the peanuts. No, he can't have nuts": taken back, but which part?
                reading.unclear.append(original)
            elif kept and taken is None and re.match(r"^not\s", text, re.IGNORECASE) and \
                    verb_of(text[4:]) is None and _MEASURE.search(text[4:]):
                # "buy eggs at the shop, not the big box": which ones, never dropped unsaid
                reading.not_done.append(NotDone(text, _NOT_CHECKED))
            if re.match(r"^(?:don't|dont|do not|never|no need to)\s+(?:buy|pay(?:\s+for)?|"
                        r"purchase)(?:\s+(?:it|them|that|this|one|anything))?(?:\s+(?:there|"
                        r"here))?(?:$|\s+(?:it's|its|it is|they're|they are|because|since|as|"
                        r"we|i|it|already)\b)", text, re.IGNORECASE):
                reading.no_buying = True  # "don't buy it, just pick it up": a plan that buys
                # is refused ("don't buy milk, get me the paper" buys the paper)
            continue
        but = _NOT_BUT.match(text)
        but_verb = verb_of(but.group("verb")) if but is not None else None
        if but is not None and but_verb is not None and \
                but_verb[0] not in {"tell", "say", "ask", "remind"} and \
                not re.match(r"(?:don't|dont|do not|never|not)\b", but.group("new"), re.I):
            # "tell him not to forget, but don't disturb Ken": a message, then what not to do
            # "go not to the kitchen but to the office"
            released += variables_in(but.group("neg"))
            text = f"{but.group('verb')} {but.group('new')}"
            reading.changed = True
        temporal = _TEMPORAL.match(text)
        if temporal is not None:
            rest = temporal.group("rest").strip(" ,")
            reading.changed = True
            if not rest or _DONE.match(rest):
                continue
            done = rest if verb_of(rest) is not None else _done_first(rest)
            if done is None and re.match(r"^(?:\w+ed|\w+en|seen|been|met|had|\w+ought)\s",
                                         rest, re.IGNORECASE):
                reading.not_done.append(NotDone(text, "the robot cannot tell what it is to do "
                                                      "first"))
                continue
            # "once you've put the milk away, ...": that is done first; "when you get to
            # the kitchen, ...": going there is
            text = done if done is not None else f"go to {rest}"
        only = _ONLY.search(text) if kept and correction else None
        told_only = verb_of(text[:only.start()].strip(" ,")) if only is not None else None
        if told_only is not None and told_only[0] in {"tell", "remind"}:
            for told_at in range(len(kept) - 1, -1, -1):  # "Actually, tell Inoue only"
                said = verb_of(kept[told_at])
                if said is not None and said[0] == told_only[0]:
                    again = _readdressed(said, told_only[2].strip(" ,"), kinds)
                    if again is None:
                        reading.unclear.append(original)
                    else:
                        kept[told_at] = again
                    break
            else:
                reading.unclear.append(original)
            reading.changed = True
            continue
        told_too = verb_of(_ADDITION.sub("", text).strip(" ,")) \
            if kept and _ADDITION.search(text) else None
        told_first = verb_of(kept[-1]) if told_too is not None else None
        if told_too is not None and told_first is not None and \
                told_too[0] in {"tell", "remind"} and told_first[0] == told_too[0]:
            again = _readdressed(told_first, told_too[2].strip(" ,"), kinds)
            if again is not None:
                kept.append(again)  # "Tell Ken dinner is ready. Tell Grandma too": the same
                reading.changed = True
                continue
        if kept and _MINE_LATER.match(text) and not _WANT_THING.match(text):
            reading.changed = True  # "leave it on the landing, I'll grab it on my way past"
            if correction:
                reading.unclear.append(original)  # "No wait, I'll get it myself": undone how?
            continue
        person = _FIRST_PERSON.match(text)
        if person is not None and (verb_of(person.group("rest")) is not None or
                                   _uncovered(person.group("rest")) is not None):
            text = person.group("rest")
            if re.match(r"^(?:i|we)\s+(?:usually|always|normally|often)\b", person.group(0),
                        re.IGNORECASE):
                # "I usually get my tea from the cafe": the tea of the habit, bought there,
                # not a tea of mine waiting at the cafe
                text = re.sub(r"^(?P<v>get|grab|buy|fetch|pick up)\s+(?:my|our)\s+", r"\g<v> ",
                              text, flags=re.IGNORECASE)
            reading.changed = True
        want = _WANT_THING.match(text)
        wished = (want.group("thing") or want.group("thing2") or want.group("thing3") or
                  want.group("thing4")) \
            if want is not None else ""
        first = wished.split()[0].lower() if wished.split() else ""
        if want is not None and first in lexicon.UNCOVERED_VERBS and \
                not any(first in kind for kind in lexicon.KINDS.values()):
            want = None  # "I want sit on the bench": what the person will do, not a thing
            if kept:
                reading.changed = True
                continue
        if want is not None and verb_of(text) is None and i < len(pieces) and \
                _asks_for_kind(wished, _plain(_strip_polite(pieces[i]))):
            reading.changed = True  # "I need food, get me @sandwich@": why, then what
            continue
        if want is not None and verb_of(text) is None:
            text = f"bring me {wished}"
            reading.changed = True
            ahead = i
            while ahead < len(pieces) and (
                    _WHERE_IT_IS.match(_strip_polite(pieces[ahead])) or
                    re.match(r"^there(?:'s| is| are)\s", pieces[ahead], re.IGNORECASE) or
                    not _strip_polite(pieces[ahead]).strip(" ,.?!")):
                ahead += 1  # "I need a coffee. There's a fridge here, right? Bring me one"
            then = _FOR_ME.match(_plain(_strip_polite(pieces[ahead]))) \
                if ahead < len(pieces) else None
            if then is not None:
                if then.group("src"):
                    text = f"{text} {then.group('src')}"
                del pieces[ahead]
                if ahead < len(pieces) and _BRING_IT_BACK.match(_plain(_strip_polite(
                        pieces[ahead]))):
                    del pieces[ahead]  # "... get one from Luna and bring it up": that delivery
        if correction and _ADDITION.search(text):
            # "actually, bring Ken a beer as well": more, not instead
            text = _ADDITION.sub("", text).strip(" ,")
            correction = False
        if correction and kept and not negated_last and re.search(
                r"\s(?:first|before that)$", text, re.IGNORECASE) and verb_of(text) is not None:
            # "go to the charger, no wait, go to the sink first": instead, or before it?
            reading.unclear.append(original)
        rather = _THEY_WANT.match(text) if correction and want is None else None
        if rather is not None and kept and not _for_them(kept[-1], rather["who"]):
            reading.unclear.append(original)  # "bring Ken a beer, but actually Grandma would
            reading.changed = True  # rather have a juice": hers, or his instead?
            continue
        if rather is not None and kept and not negated_last:
            want, wished = rather, rather["thing"]  # "..., but actually she'd rather have a
            # latte": the latte, for whom the cappuccino was for
        if correction and want is not None and kept and not negated_last:
            swapped = _replace_in(kept[-1], wished, kinds)
            if swapped is not None:
                # "a chocolate bar at the corner shop, actually no, @snack@ is fine": the thing
                released += [v for v in variables_in(kept[-1]) if v not in variables_in(swapped)]
                kept[-1] = swapped
                reading.changed = True
                continue
        if correction:
            reading.changed = True
            if negated_last or not kept:
                pass
            elif verb_of(text) is not None or _uncovered(text) is not None:
                same = _same_kind_of_clause(kept, text)
                replaced_clause = kept[same]
                thing = _object_of(replaced_clause)
                said = verb_of(text)
                earlier = verb_of(replaced_clause)
                retold = _readdressed(earlier, said[2].strip(" ,"), kinds) if (
                    said is not None and earlier is not None and said[0] == earlier[0] and
                    said[0] in {"tell", "ask", "remind"}) else None
                if retold is not None:
                    text = retold  # "tell Ken lunch is ready. No wait, tell Grandma": the same
                elif thing is not None and said is not None and re.match(
                        r"^(?:it|them)\b", said[2], re.IGNORECASE) and \
                        verb_of(replaced_clause) is not None:
                    # "give me @drink@. Actually, no, bring it to Inaba's desk": the drink
                    old_from = re.search(r"\s(?:from|out of)\s.+?(?=\s+(?:to|into|for)\s|$)",
                                         replaced_clause)
                    kept_from = old_from.group(0) if old_from is not None and not re.search(
                        r"\b(?:from|out of)\b", said[2]) else ""
                    if re.search(r"\b(?:to|for)\s", said[2], re.IGNORECASE):
                        # "bring Inaba a coke ... On second thought, bring it to me": mine
                        thing = re.sub(r"^(?:me|us|him|her|them|(?-i:[A-Z])[\w'-]+)\s+(?=(?:a|"
                                       r"an|the|some|@))", "", thing)
                    text = f"{said[1]} {thing}{kept_from}{said[2][len(said[2].split()[0]):]}"
                    earlier = verb_of(replaced_clause)
                    if earlier is not None and (earlier[1].lower().endswith((" me", " us")) or
                                                re.search(r"\bto (?:me|us)\b", replaced_clause)) \
                            and not re.search(r"\b(?:to|for|into|onto)\s", said[2]):
                        text += " for me"  # "give me @drink@" corrected to "get it from ..."
                    new_source = re.search(r"\b(?:from|out of)\s", said[2])
                    went = len(kept) + same - 1
                    if new_source and went >= 0 and (verb_of(kept[went]) or ("",))[0] == "go":
                        del kept[went]  # "go to the fridge and give me @drink@": not the fridge
                elif said is not None and earlier is not None and said[1].lower() == "say" \
                        and earlier[1].lower().startswith("say") and \
                        (hearer := _SAID_TO.search(f"{earlier[1]} {earlier[2]}")) is not None \
                        and not re.search(r"\bto\s", said[2], re.IGNORECASE):
                    # "say hello to Inaba. Actually, say good morning": still to Inaba
                    text = f"{text.rstrip(' ,.')} to {hearer['who']}"
                elif said is not None and earlier is not None and \
                        earlier[0] in {"take", "bring", "deliver"} and \
                        said[0] in {"take", "bring", "deliver", "buy"} and \
                        not re.search(r"\b(?:to|into|onto|for)\s|\b(?:me|us)\b", said[2], re.I):
                    # "take the beer to Mum; no wait, take the orange juice instead": to Mum
                    # still; "fetch the milk, no wait, buy milk at the shop": still for me
                    old_to = re.search(r"\s(?:to|into|onto|for)\s(?!.*\s(?:from|out of)\s).+$",
                                       replaced_clause)
                    if old_to is not None:
                        text = f"{text.rstrip(' ,.')}{old_to.group(0)}"
                    elif earlier[0] == "bring" or earlier[1].lower().endswith((" me", " us")):
                        text = f"{text.rstrip(' ,.')} for me"
                released += [v for v in variables_in(kept.pop(same)) if v not in
                             variables_in(text)]
                if same != -1:  # "go to the shop, buy bread. No, go to the cafe instead"
                    kept.insert(len(kept) + 1 + same, text)
                    continue
            else:
                where_now = _WHERE_IT_IS.match(text)
                replaced = (_moved_source(kept[-1], where_now.group("place"))
                            if where_now is not None else _replace_in(kept[-1], text, kinds))
                told = _MESSAGE.match(_strip_polite(kept[-1]))
                prep = re.match(r"^(at|on|in|to|by|from|for|before|after)\s", text, re.I)
                if replaced is not None and told is not None and (
                        _TELL_WHOM.sub("", replaced) == _TELL_WHOM.sub("", kept[-1]) or
                        prep is not None and len(re.findall(rf"\b{prep[1]}\s", kept[-1],
                                                            re.IGNORECASE)) == 1):
                    # "tell Kurotobi ... Sorry, I mean Nakanishi": whom, not what; "the meeting
                    # is at 2, sorry, at 3": the one "at" of the message
                    told = None
                if told is not None or re.fullmatch(
                        r"(?:just\s+)?(?:one|two|three|four|five|six|a couple|a few|\d+)"
                        r"(?:\s+of (?:them|those))?", text, re.IGNORECASE):
                    # "tell Inaba the meeting is tomorrow, no, make that Thursday": which word
                    # of the message? "buy a sandwich, actually make it two": two of what?
                    replaced = None
                if replaced is None:
                    reading.unclear.append(original)
                    released += variables_in(text)
                    continue
                released += [v for v in variables_in(kept[-1]) if v not in variables_in(replaced)]
                kept[-1] = replaced
                negated_last = False
                continue
        negated_last = False
        fetched = _FETCH_IT_FROM.match(text)
        if fetched is not None and kept and not re.search(r"\b(?:from|out of)\b", kept[-1]):
            sourced = _with_source(kept[-1], fetched.group("place"))
            if sourced is not None:
                # "put the Boss Coffee on his desk; ... so grab it straight from the fridge"
                kept[-1] = sourced
                reading.changed = True
                continue
        where = _WHERE_IT_IS.match(text)
        if where is not None and not kept:
            source = where.group("place")  # "I left it on my desk, ... take it to Ken"
            reading.changed = True
            continue
        if where is not None:
            sourced = _with_source(kept[-1], where.group("place"))
            if sourced is not None:
                # "hand the remote to Grandma, it's on the coffee table": where it is fetched
                kept[-1] = sourced
                reading.changed = True
                continue
        route = _ROUTE.search(text)
        if route is not None and verb_of(text) is not None:
            reading.not_done.append(NotDone(route.group(0).strip(" ,"), _ROUTE_REASON))
            text = (text[: route.start()] + text[route.end():]).strip()
            reading.changed = True
        order = _AFTER_YOU.match(text)
        if order is not None and verb_of(order.group("sub")) is not None and \
                verb_of(order.group("main")) is not None:
            first, second = ((order.group("main"), order.group("sub"))
                             if order.group("when").lower() == "before" else
                             (order.group("sub"), order.group("main")))
            kept.append(first)
            text = second
            reading.changed = True
        if _KEEP_AS_IS.match(text):
            reading.changed = True
            continue
        if _WITHOUT.match(text) and verb_of(text) is None and kept:
            reading.not_done.append(NotDone(text, "the robot fetches what is there; it cannot "
                                                  "make sure of that"))
            reading.changed = True
            continue
        how = _MANNER.search(text)
        if how is not None and verb_of(text) is not None:
            reading.not_done.append(NotDone(how.group("how"), "the robot cannot choose how it "
                                                              "moves"))
            text = text[: how.start()].strip()
            reading.changed = True
        binned = _binned(text, instruction, kinds) if _DISPOSE.match(text) or (
            re.match(r"^(?:chuck|toss|throw|bung)\s", text, re.IGNORECASE) and
            _BIN.search(text)) else None
        if binned is not None:
            thing, bin_place = binned
            if kept and re.fullmatch(rf"(?:go|head|walk)\s+(?:over\s+)?to\s+"
                                     rf"{re.escape(bin_place)}", kept[-1], re.IGNORECASE):
                kept.pop()  # "go to the bin and throw away the cup on my desk": the cup first
            where = re.match(r"^(?P<thing>.+?)\s+(?:on|in|at|from|by|next to)\s+(?P<src>(?:the|"
                             r"my|our|his|her|their)\s+.+)$", thing, re.IGNORECASE)
            if where is not None and kinds is not None and kinds(where.group("src")) == "place":
                text = f"take {where.group('thing')} from {where.group('src')} to {bin_place}"
            else:
                text = f"put {thing} in {bin_place}"
            reading.changed = True
        elif _DISPOSE.match(text) or _SWITCH.match(text):
            reason = ("the robot has no skill to switch things on or off" if _SWITCH.match(text)
                      else "the robot has no skill to throw or put things away")
            reading.not_done.append(NotDone(text, reason))
            released += variables_in(text)
            reading.changed = True
            _kept_for_that(kept, text)
            continue
        opened = verb_of(text)
        if source is not None and opened is not None and not re.search(
                r"\b(?:from|out of)\b", text, re.I) and opened[0] in {"take", "bring", "deliver",
                                                                      "put"}:
            text = _with_source(text, source) or text
            source = None
        cond = _condition(text)
        if cond is not None and kept and _FOUND_IT.match(cond[1]) and \
                (verb_of(kept[-1]) or ("",))[0] in {"find", "observe", "meet"} and not (
                    (verb_of(kept[-1]) or ("",))[0] == "observe" and
                    re.search(r"\b(?:whether|if)\s", kept[-1], re.IGNORECASE) and
                    re.search(r"\b(?:it|they)(?:'s|'re|\s+is|\s+are)", cond[1], re.I)):
            # ("check whether the back door is open; if it is, close it": what the look sees,
            # not whether it found the door, is the condition)
            # "look for the remote; if you find it, bring it": the look's own outcome, which
            # the plan already waits on (a failed look stops the run before the next step)
            reading.changed = True
            if not cond[0]:
                continue
            text, cond = cond[0], None
        if cond is not None and (re.match(
                r"^(?:please\s+)?(?:tell|ask|remind)\s+\S+(?:\s+\S+)?\s+(?:to|not to)\s", cond[0],
                re.IGNORECASE) and re.match(r"^(?:when|once|after|as soon as|before|until|till)"
                                            r"\s+(?!you\b|you'|the robot\b)\S", cond[1],
                                            re.IGNORECASE) or
                lexicon.MESSAGE_OPENER.match(cond[0]) and re.match(
                    r"^(?:until|till)\s+\S+(?:\s+(?:o'clock|pm|am|today|tonight))?$", cond[1],
                    re.IGNORECASE)):
            # "tell Ken to come down when he's ready", "tell the visitor that Inoue is in a
            # meeting until four": the message's own condition, passed on with the rest
            text, cond = f"{cond[0]} {cond[1]}", None
        if cond is not None and re.search(r"\b(?:not|isn't|aren't|wasn't|doesn't|don't|can't|"
                                          r"won't)\s*$|^(?:if not|otherwise|or else)\b",
                                          cond[1], re.IGNORECASE) and any(
                n.reason == _CONDITION_REASON for n in reading.not_done):
            # "if he's there, give him the letter; if he's not, bring it back": both ways,
            # done one after the other, would be neither
            reading.unclear.append(original)
            reading.changed = True
            continue
        if cond is not None and kept and (lexicon.INSTEAD.search(cond[0]) or (
                not cond[0] and i < len(pieces) and lexicon.INSTEAD.search(pieces[i]))):
            # "go to the shop; if it is closed, go to the cafe instead": the second choice,
            # which done outright would drop the first
            reading.unclear.append(original)
            reading.changed = True
            continue
        if cond is not None:
            action, condition = cond
            reading.not_done.append(NotDone(condition, _CONDITION_REASON))
            reading.changed = True
            coming = _ARRIVES.match(condition)
            if coming is not None and (kinds is None or kinds(coming["place"]) == "place"):
                # "when Inaba arrives at the 7F elevator hall, greet him": met there, not at
                # his desk (the waiting is what is not done)
                reading.people_at[lexicon.person_key(coming["who"])] = coming["place"]
            if not action and _FALLBACK.match(condition) and not kept and i < len(pieces):
                # "if the cafe has no latte, get a cappuccino": the first choice is not said
                # as a request; buying the second outright does something else
                reading.unclear.append(original)
                i += 1
                continue
            if not action and _FALLBACK.match(condition) and kept and i < len(pieces) and \
                    verb_of(_strip_polite(pieces[i])) is not None:
                # "get me a croissant; if they're out, get a muffin": a second choice, which
                # the robot cannot weigh; it does the first only
                reading.not_done[-1] = NotDone(f"{condition}, {pieces[i].strip(' ,.')}",
                                               _SECOND_CHOICE)
                released += variables_in(pieces[i])
                i += 1
                continue
            if not action:
                conditioned_at = i
                who = _CONDITION_SUBJECT.match(condition)
                if who is not None and i < len(pieces) and (
                        lexicon.names_person(who["who"]) or who["who"][0].isupper()):
                    # "once the plumber arrives, show him to the bathroom": him is the plumber
                    pieces[i] = re.sub(r"\b(?:him|her|them)\b", who["who"], pieces[i], count=1)
                continue
            text = action
        awaited = _WAIT_FOR.match(text) or _WAIT_AT_FOR.match(text)
        if awaited is not None and (lexicon.names_person(awaited["who"]) or kinds is not None
                                    and kinds(awaited["who"]) in {"person", "name"}) and \
                i < len(pieces) and \
                re.search(r"\b(?:them|him|her)\b", pieces[i], re.IGNORECASE):
            # "wait for the guest at the front door and take them up": met there, and the
            # waiting, which no skill does, named
            reading.not_done.append(NotDone(f"wait for {awaited['who']}",
                                            "the robot looks for them once; it cannot wait"))
            text = f"meet {awaited['who']} {awaited['where']}"
        wait_at = re.match(r"^(?:wait|stand|stay)\s+(?:at|in|by|outside|near|next to)\s+"
                           r"(?P<place>.+)$", text, re.IGNORECASE)
        if wait_at is not None and i < len(pieces) and kinds is not None and \
                kinds(wait_at["place"]) == "place":
            # "wait at the lab door and greet anyone who comes in": there, without the wait
            reading.not_done.append(NotDone(text, f"the robot has no skill to "
                                                  f"{text.split()[0].lower()}"))
            text = f"go to {wait_at['place']}"
            reading.changed = True
        verb = _uncovered(text)
        if verb is not None:
            reading.not_done.append(
                NotDone(text, f"the robot has no skill to {verb}"))
            released += variables_in(text)
            reading.changed = True
            _kept_for_that(kept, text)
            continue
        pronoun = _TO_PRONOUN.match(text)
        # only a name said before the pronoun: "greet the guest and take her to Professor
        # Inaba's desk" does not take Inaba to her own desk
        meant = _one_name(prior, pronoun["pronoun"]) if pronoun is not None else None
        if pronoun is None:
            pronoun = _TO_THEM.match(text)
            meant = _one_name(prior + _names_in(text[: pronoun.start("pronoun")]),
                              pronoun["pronoun"]) if pronoun is not None else None
            if pronoun is not None and meant is not None and (
                    _someone_else(reading.instruction, pronoun["pronoun"], meant) or any(
                        re.search(rf"\b{re.escape(meant)}\b(?!'s|\u2019s)", k) for k in kept)):
                # "Ken and Dad are upstairs; take Ken's book to him": which? "Take it to Inoue
                # and hand it to her": the plan already knows her
                meant = None
        if pronoun is not None and meant is not None and not any(
                (m.group("name") or m.group("name2")) != meant
                for k in kept for m in _NAMED.finditer(k)):
            # "water Mum's tomatoes and tell her ...": her is Mum (and only if no one else fits)
            said = pronoun["pronoun"].lower()
            if said in {"him", "her"} and called.setdefault(meant, said) != said:
                # "Tell her Nakanishi will be late. Then tell him ...": not her again
                reading.unclear.append(original)
                continue
            lead = pronoun["verb"] if "verb" in pronoun.re.groupindex else pronoun["head"]
            text = f"{lead} {meant}{text[pronoun.end():]}"
            reading.changed = True
        owner = _THEIR_PLACE.sub(
            lambda m: m.group(0) if m["name"] in lexicon.NOT_NAMES or verb_of(m["name"])
            else f"{m['name']}{m['mid']}{m['name']}'s {m['noun']}", text)
        if owner != text:
            text = owner  # "hand it to Nakanishi at his desk": Nakanishi's desk
        if text != raw.strip(" .!?"):
            reading.changed = True
        first_said = re.search(r",?\s+(?:first|before that|beforehand)[.!]?$", text, re.I)
        if kept and first_said is not None and (verb_of(text) or ("",))[0] not in {
                "tell", "say", "ask", "remind"}:
            # "go to the charger, then go to the sink first": before the one step said; before
            # which of several, not said
            if len(kept) > 1:
                reading.unclear.append(original)
            kept.insert(0, text[: first_said.start()])
            reading.changed = True
            continue
        if away_first is not None and re.search(
                rf"\bto\s+(?:{re.escape(away_first)}(?:'s|\u2019s)|his|her|their)\s+(?:desk|room|"
                r"place|office)\b", text, re.IGNORECASE):
            text = _put_down_there(text)
        kept.append(text)
    telegram = _telegram(kept, kinds, reading.instruction)
    if telegram is not None:
        kept, reading.changed = telegram, True
    reading.clauses = kept
    still = {v for c in kept for v in variables_in(c)}
    reading.released = [v for v in dict.fromkeys(released) if v not in still]
    return reading
