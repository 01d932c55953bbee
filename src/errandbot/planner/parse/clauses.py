"""Clauses of an errand: the parser's verb lexicon, how an instruction is cut into clauses,
and which verb opens each."""

from __future__ import annotations

import re

from errandbot import lexicon
from errandbot.template import USER, USER_VARIABLE, VARIABLE_PATTERN

USER_PLACE = f"the @{USER}@"

# Verb phrases at the start of a clause, and the concept each one names. Longest match wins.
_LEXICON: dict[str, tuple[str, ...]] = {
    "go": ("go to", "go back to", "go into", "go in", "go near", "go inside", "go", "move to",
           "move into", "move near", "move", "navigate to", "navigate", "head to", "come back",
           "come here", "come", "park yourself at", "park yourself by", "park at",
           "head over to", "head", "walk to", "walk into", "walk", "come to", "come back to",
           "come into", "drive to", "proceed to", "get to", "return to", "enter", "reach",
           "approach", "visit", "run to", "get into", "get inside", "get near", "nav to",
           "swing by", "stop by", "drop by", "stop off at", "call in at"),
    "bring": ("bring", "bring me", "bring us", "fetch", "fetch me", "carry", "get me",
              "hand me", "pass me", "give me", "bring back", "go fetch", "go and fetch",
              "go and bring", "go bring", "go get me"),
    "take": ("take", "grab", "get", "pick up", "pick", "grasp", "collect", "retrieve",
             "take out", "take away", "remove", "lift", "catch", "go get", "go grab",
             "go pick up", "go and get", "go and grab", "go and take", "return", "run"),
    "deliver": ("deliver", "give", "hand", "pass", "hand over", "offer"),
    "put": ("put", "place", "set", "leave", "drop", "lay", "hang", "put down", "store",
            "throw", "chuck", "toss", "release", "let go of", "drop off"),
    "find": ("find", "locate", "look for", "search for", "search", "seek", "spot",
             "look around for", "try to find", "go find", "go and find", "look", "have a look",
             "take a look", "have a look for", "take a look for"),
    "meet": ("meet", "meet with", "check on", "look in on", "go check on", "go and check on"),
    "follow": ("follow", "go along with", "come along with", "go after", "come with",
               "go with"),
    "guide": ("guide", "lead", "escort", "accompany", "show the way to", "conduct", "show",
              "walk me", "take me"),
    "greet": ("greet", "salute", "say hello to", "say hi to", "introduce yourself to",
              "welcome", "wave to"),
    "answer": ("answer", "respond to", "reply to"),
    "tell": ("tell", "say", "announce", "speak", "report", "ask", "remind"),
    "count": ("count",),
    "observe": ("inspect", "check", "look at", "observe", "describe", "examine", "identify",
                "see if", "see whether", "check if", "check whether", "find out if",
                "find out whether",
                "watch", "explore"),
    "open": ("open",),
    "close": ("close", "shut"),
    "buy": ("buy", "purchase", "order", "pay for"),
}
_VERBS = sorted(
    ((phrase, concept) for concept, phrases in _LEXICON.items() for phrase in phrases),
    key=lambda p: -len(p[0]),
)


def verb_phrases() -> list[str]:
    """Every verb phrase the parser reads ("bring", "pick up", "look for")."""
    return [phrase for phrase, _concept in _VERBS]


_POLITE = re.compile(
    r"^(?:please|kindly|robot|hey robot|hey|ok|okay|now|then|and|also|first|finally|next|"
    r"(?:can|could|would|will|may|might) you(?: please)?(?: go ahead and)?|"
    r"(?:i|we) (?:really )?(?:want|need|would like|'d like) you to|"
    r"you (?:should|must|have to|need to)|(?:please )?(?:carefully|quickly|just|now)|"
    r"i ask you to|go ahead and|let 's|let's|try to|be so kind to)(?:\s+|$)",
    re.IGNORECASE,
)
_TRAILING = re.compile(r"(?:^|(?<!\bsaid)(?<!\bsays)(?<!\bsay)(?<!\bsend)(?<!\bsends)\s+)"
                       r"(?:please|now|thanks|thank you|right now|robot)$", re.IGNORECASE)
"""A polite ending, not the words of a message ("tell him I said thanks")."""
_SPLIT = re.compile(
    r"\s*(?:,\s*and then|,\s*then|,\s*and|\band then\b|\bafter that\b|\bafterwards\b|"
    r"\bthen\b|\band\b|,|;|\b(?:can|could|would|will|may) you(?: please)?\b)\s*",
    re.IGNORECASE,
)
_PREPS = lexicon.PREPOSITIONS
_LOCATIVE = lexicon.LOCATIVE
_DETERMINERS = tuple(sorted(lexicon.DETERMINERS))
_OBJECT_PRONOUNS = lexicon.OBJECT_PRONOUNS
_PERSON_PRONOUNS = lexicon.PERSON_PRONOUNS
_ME = lexicon.FIRST_PERSON | {f"@{USER}@", f"the @{USER}@"}
_TO_ME = rf"\b(?:to|for) (?:me|us|(?:the )?{USER_VARIABLE})(?![\w@])|\bhere\b"
_PERSON_WORDS = lexicon.PERSON_WORDS
_HOW_MANY = re.compile(
    r"^(?:tell me |say |report |check |see |find out |work out |let me know |count )?"
    r"how many (?P<what>.+?)(?: there are| are there| there is)?"
    r"(?: (?:on|in|at) (?P<where>.+?))?(?: (?:are|is) (?P<doing>.+))?$",
    re.IGNORECASE,
)
_WHAT_IS = re.compile(
    r"^(?:tell me |say )?(?:what|which)(?: is| are|'s|\u2019s| 's) (?P<what>.+?)"
    r"(?: (?:on|in|at|inside) (?P<where>.+))?$",
    re.IGNORECASE,
)
_INFO_OF = re.compile(
    r"^(?:tell|say)(?P<me> me)? (?P<info>the (?:name|pose|gesture|age|shirt color|"
    r"clothes|height)) of (?P<who>.+?)(?: to (?P<to>.+))?$",
    re.IGNORECASE,
)
_WORD = re.compile(rf"{VARIABLE_PATTERN}|[A-Za-z0-9][A-Za-z0-9'-]*")


def norm(text: str) -> str:
    """Lower-case words without determiners, for comparing names."""
    words = [w for w in _WORD.findall(text.lower()) if w not in _DETERMINERS]
    return " ".join(words)


def strip_det(text: str) -> str:
    """``text`` without a leading determiner ("the cup" -> "cup")."""
    words = text.split()
    while words and words[0].lower() in _DETERMINERS:
        words = words[1:]
    return " ".join(words)



_CONTEXT = re.compile(
    r"^(?:there(?: are| is|'s| should be| might be)|(?:i|we) (?:would like|want|need|'d like))"
    r"\s+(?P<thing>(?!to\b).+?)(?:\s+(?P<rest>(?:on|in|at|inside|near|under|next to|in front of|"
    r"behind|beside|by)"
    r"\s+.+))?$"
    r"|^(?P<subject>(?:the|my|your|our|his|her|that|this|(?-i:[A-Z])[\w-]+(?:'s|\u2019s))\s+"
    r"(?!person\b)[\w -]+?)"
    r"(?:'s|'re| is| are| should be| ought to be| must be| might be| will be|'ll be)"
    r"(?:\s+(?:still|just|probably|already))?(?:\s+(?:out|sitting|lying|left))?"
    r"\s+(?P<where>(?:on|in|at|inside|near|under|next to|by|behind|beside|in front of)\s+.+)$",
    re.IGNORECASE,
)
_WISH = re.compile(r"^(?:i|we) (?:want|would like|need|'d like|am|'m|are) to\b", re.IGNORECASE)


_QUOTE_SPAN = re.compile(r'(?:^|(?<=[\s,:]))"[^"\n]+"(?=$|[\s,.!?;:])|\u201c[^\u201d\n]+\u201d')
_MASKED = {c: chr(0xE000 + i) for i, c in enumerate(" ,.;:!?-")}  # private-use characters
_MASK = str.maketrans(_MASKED)
_UNMASK = str.maketrans({v: k for k, v in _MASKED.items()})


def mask_quotes(text: str) -> str:
    """``text`` with each quotation made one word, so that nothing said inside it is cut into
    clauses or read as a request ('tell Mum Ken said "I'll be late, don't wait up"')."""
    return _QUOTE_SPAN.sub(lambda m: m.group(0).translate(_MASK), text)


def quoted_at(text: str, start: int, end: int) -> bool:
    """Whether ``text[start:end]`` lies inside a masked quotation (the words said, as said)."""
    return any(c in _UNMASKED for c in text[max(0, start - 1): end + 1])


_UNMASKED = frozenset(_MASKED.values())


def unmask(text: str) -> str:
    """``text`` with its quotations as they were said (the inverse of ``mask_quotes``)."""
    return text.translate(_UNMASK)


_HOW_NOT_TO_TELL = re.compile(
    r"^(?:but\s+)?(?:please\s+)?(?:don't|dont|do not|never)\s+(?:(?:shout|yell|wake|disturb|"
    r"interrupt|bother|startle|scare|frighten|rush|barge|knock|make a (?:fuss|scene|noise))\b|"
    r".*\bon (?:the|your) way\b)", re.IGNORECASE)
"""After a message, how the robot is not to pass it on ("..., but don't shout", "but don't
disturb Inoue on the way"): for the robot, not more of the message."""


def split(instruction: str) -> list[str]:
    """The clauses of an errand; a piece without a known verb is joined back to the one
    before ("salt and pepper")."""
    body = instruction.strip().rstrip(".!?")
    body = mask_quotes(re.sub(r"\s+", " ", body))
    # "Tell Nakanishi X. Tell Kurotobi Y.": a sentence ends a clause, a message with it
    body = re.sub(r"(?<![A-Z])(?<!\bDr)(?<!\bMr)(?<!\bMrs)(?<!\bMs)(?<!\bSt)(?<!\bProf)[.!?]\s+"
                  r"(?=[A-Z])", lambda m: "; " if verb_of(polite(
                      re.split(r"[,.;!?]", body[m.end():])[0])) is not None else m.group(0), body)
    cut = re.split(f"({_SPLIT.pattern})", body, flags=re.IGNORECASE)
    pieces = [(cut[k], cut[k - 1] if k else "") for k in range(0, len(cut), 2)
              if cut[k] and cut[k].strip()]
    out: list[str] = []
    for piece, sep in pieces:
        clean = polite(piece)
        if not clean:
            continue
        words = clean.split()
        if verb_of(clean) is None and len(words) > 1 and verb_of(" ".join(words[1:])) is not None \
                and words[0].lower() not in _DETERMINERS and not _SUBJECT.fullmatch(words[0]):
            clean = " ".join(words[1:])  # a name the person calls the robot by: "robot, go ..."
        for part in at_verbs(clean):
            if out and sep.strip() and re.match(r"^that\s+\S", part, re.IGNORECASE) and \
                    (verb_of(out[-1]) or ("",))[0] == "tell":
                out[-1] = f"{out[-1]}{sep.rstrip()} {part}"  # "... and that it's in 31A": more
                continue
            if out and sep.strip().lower() == "and" and verb_of(part) is not None and \
                    sends_on(out[-1], part):
                out[-1] = f"{out[-1]} and {part}"  # "tell Ken to go to the shop and buy milk": his
                continue
            if out and verb_of(part) is None and _CONTEXT.match(part) is None and \
                    _WISH.match(part) is None:
                last = verb_of(out[-1])
                if last is not None and last[0] == "go" and re.match(
                        r"^(?:to|in|into|inside|near|at)\b", part, re.IGNORECASE):
                    out.append(f"{last[1]} {part}")
                elif last is not None and last[0] == "go" and last[1].lower() in {
                        "go to", "go", "head to", "walk to", "move to", "navigate to"} and \
                        re.search(r"\bthen\b", sep, re.IGNORECASE) and \
                        re.match(r"^(?:the|room|my|our)\s", part, re.IGNORECASE):
                    out.append(f"go to {part}")  # "go to the dock then the charger": there next
                elif last is not None and last[0] == "tell" and _HOW_NOT_TO_TELL.match(part):
                    out.append(part)
                elif last is not None and last[0] == "tell" and sep.strip() and \
                        part == clean and not re.search(r"you|then|after", sep, re.I):
                    # a message goes on as said, its last words its own where they are all of
                    # it ("tell Inaba and Inoue thank you")
                    out[-1] = lexicon.message_without_ending(
                        f"{out[-1]}{sep.rstrip()} {_POLITE.sub('', piece.strip())}")
                else:
                    out[-1] = f"{out[-1]} and {part}"
            else:
                out.append(part)
    return [unmask(p) for p in out]


_SENT_ON = re.compile(r"^(?:tell|ask|remind)\s+\S+(?:\s+\S+)?\s+(?:to|not to)\s+(?:go|come|run|pop|"
                      r"head|walk|nip)(?:\s+(?:down|up|over|back|round|upstairs|downstairs))?"
                      r"(?:\s+(?:to|into)\s+\S.*)?$", re.IGNORECASE)
"""A message that only sends its hearer somewhere ("tell Ken to go to the shop", "to go"): what
is joined on with "and" is theirs to do there, not the robot's ("tell Ken to come down for
dinner and set the table" is not of this form)."""

_TOLD_TO = re.compile(r"^(?:tell|ask|remind)\s+\S+(?:\s+\S+)?\s+(?:to|not to)\s+\S",
                      re.IGNORECASE)
_COME = re.compile(r"^come\b(?:\s+(?:down|up|over|in|inside|home|round|downstairs|upstairs))?\s+"
                   r"(?:to|for)\s+(?:dinner|lunch|breakfast|supper|tea|bed|eat|the table)\b",
                   re.IGNORECASE)
"""After "tell Ken to wash up", "and come to dinner" is Ken's, as the robot neither eats nor
sleeps; a bare "and come down" may be the robot's way back."""
_SUBJECT = re.compile(r"(?:i|you|we|they|he|she|it)(?:'(?:ll|m|d|ve|re|s))?", re.IGNORECASE)
"""A subject opening a statement ("I'll come down"), not a name the robot is called by."""

_HEARER_AGAIN = re.compile(r"\b(?:him|her|them)\b", re.IGNORECASE)
"""A pronoun that may be the hearer ("tell Ken to come down and give him a cola"): then what
follows "and" is the robot's, for the hearer, not more of the message."""


def sends_on(message: str, part: str) -> bool:
    """Whether ``part``, said after ``message`` with "and", is more for its hearer to do
    (``_SENT_ON``, and ``part`` does not name the hearer again)."""
    return (_SENT_ON.match(message) is not None or _TOLD_TO.match(message) is not None and
            _COME.match(part) is not None) and not _HEARER_AGAIN.search(part)

_BREAK_VERBS = ("go", "take", "find", "bring", "put", "grab", "pick", "search", "give",
                "open", "close", "follow", "place", "fetch", "carry", "come", "move")
_NO_BREAK_AFTER = {"to", "and", "you", "i", "we", "please", "would", "can", "could", "will",
                   "the", "a", "an", "me", "let", "'s", "not", "don't", "or", "then",
                   "should", "must", "might", "may", "also", "just", "go", "come", "really",
                   "want", "need", "like",
                   # "check if the fridge is open": after a copula "open" says how it is
                   "is", "are", "was", "were", "be", "been", "being", "isn't", "aren't",
                   "wasn't", "still", "left", "stays", "stay",
                   # "see if the post has come": after an auxiliary, a participle
                   "has", "have", "had", "hasn't", "haven't", "hadn't",
                   # "tell Inaba I'll bring her a coffee": a subject or modal makes it a
                   # statement, not a command of its own
                   "he", "she", "they", "it", "i'll", "we'll", "you'll", "he'll", "she'll",
                   "they'll", "it'll", "i'd", "we'd", "you'd", "he'd", "she'd", "they'd",
                   "won't", "wouldn't", "can't", "cannot", "couldn't", "shouldn't", "didn't",
                   "doesn't", "shall", "shan't", "did", "does", "do", "never", "always",
                   "usually", "often",
                   # "tell Nakanishi I've put her Pocari in the fridge": what was done, said
                   "i've", "we've", "you've", "they've", "he's", "she's", "i'm", "we're",
                   "you're", "they're"}


_SUBORDINATE = frozenset({"before", "after", "when", "until", "till", "once", "unless",
                          "because", "since", "while", "whenever"})
"""Words that open a clause of their own, whose verb follows its subject ("before the
visitors come"): no new command starts there."""
_TRANSITIVE = frozenset({"take", "find", "bring", "put", "grab", "pick", "give", "open", "close",
                         "place", "fetch", "carry", "move"})
"""Break verbs that need an object: followed by a preposition or nothing, the word is a noun."""
_NOT_AN_OBJECT = frozenset({"on", "in", "at", "near", "by", "of", "upstairs", "downstairs",
                            "next", "beside", "behind", "opposite", "across", "with", "is", "are",
                            "was", "has", "and", "or"})


def at_verbs(clause: str) -> list[str]:
    """Cut a clause where a new command starts without a conjunction ("go to the lab pick up
    the cups"): before a strong verb that follows a noun."""
    words = clause.split()
    parts: list[list[str]] = [[]]
    for i, word in enumerate(words):
        after = words[i + 1].lower() if i + 1 < len(words) else ""
        said_of = [w.lower() for w in parts[-1]]
        opened = [k for k, w in enumerate(said_of) if k and w in _SUBORDINATE]
        if word.lower() in _TRANSITIVE and (not after or after in _NOT_AN_OBJECT):
            pass  # "the sandwich place on 2F": a verb that takes an object has none; a noun
        elif opened and not any(w in _BREAK_VERBS for w in said_of[opened[-1] + 1:]):
            pass  # "tidy your room before your friends come": the verb of "before ..."
        elif i > 1 and word.lower() in _BREAK_VERBS and words[i - 1].lower() not in \
                _NO_BREAK_AFTER and verb_of(" ".join(parts[-1])) is not None or (
                    i > 1 and word.lower() in _BREAK_VERBS and _CONTEXT.match(
                        " ".join(parts[-1])) is not None):
            parts.append([])
        parts[-1].append(word)
    return [" ".join(p) for p in parts if p]


def polite(text: str) -> str:
    """``text`` without polite openings and endings ("could you please ... for me")."""
    prev = None
    text = text.strip()
    while prev != text:
        prev = text
        text = _POLITE.sub("", text).strip()
        if lexicon.MESSAGE_OPENER.match(text):  # "tell Ken the meeting is now": the message's
            text = lexicon.message_without_ending(text)
        else:
            text = _TRAILING.sub("", text).strip()
    return text


def verb_of(clause: str) -> tuple[str, str, str] | None:
    """(concept, verb phrase, rest) for a clause that opens with a known verb."""
    low = clause.lower()
    if _HOW_MANY.match(low):
        return "count", "", clause
    for phrase, concept in _VERBS:
        if low == phrase or low.startswith(phrase + " "):
            rest = _DIRECTION.sub("", clause[len(phrase) :].strip())
            return concept, clause[: len(phrase)], rest
    return None


_DIRECTION = re.compile(r"^(?:over|along|across|round|around)\s+(?=(?:to|into|towards?)\s)",
                        re.IGNORECASE)
"""An adverb between the verb and where to ("walk me over to room 73A3"): it says nothing."""

