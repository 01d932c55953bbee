"""What an errand asks for, beyond its wording: the actions it names and the words that name things.

Recall by sentence embedding finds instructions that *read* alike; "follow Ken from the desk to
the lab" and "escort Ken from the desk to the lab" read alike and are different errands, and so
are "take the man in the grey jacket to the door" and "... in the grey coat ...".
A ``Gist`` is what recall compares besides the score and the places:

- **actions**: each clause of the instruction (split at punctuation, "and", "then") is read
  through the skills' training phrases: the words before a phrase's first slot are a *lead*
  ("give me", "look for", "take"), and a clause that opens with leads stands for every skill those
  leads belong to ("take" is pick, bring or guide; "follow" is only follow). Two instructions ask
  for the same actions when they have as many acting clauses, in the same order, each pair sharing
  a skill, and each pair either both or neither saying where it ends ("follow them to the office"
  is not "follow them"). Clauses that only move the robot (``go_to``) are left out: the places
  decide those. A clause whose verb no skill knows ("turn on the tv") stands for that verb.
- **words**: what is left once the leads, the words of the skills' phrases ("know", "hello"),
  function words, politeness ("could you please", "for me") and the variables are taken out:
  objects, people, attributes, numbers ("mug", "sitting", "Ken", "grey", "jacket"). Two
  instructions must say the same words, except words that are part of a place name (when the
  caller can tell places): the place check compares those by symbol, so "refrigerator" and
  "fridge" agree.

Design decision: a word-level reading built from the skill library's own phrases, so that a site
that adds a skill or a phrase gets its verbs read as the compiler reads its steps. It does not
decide what a clause means (the compiler does that on the plan's steps); it only has to tell
apart errands that an embedding confuses, and where it cannot tell, recall refuses, which costs a
plan and never a wrong robot action. Rejected alternative: compiling the instruction's clauses
with the ``Compiler``, which needs every place to resolve in the current world (stored tasks may
come from another map) and refuses what it cannot read, so recall would depend on the compiler
reading whole instructions, which it is not built for.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from functools import lru_cache

from errandbot import lexicon
from errandbot.skills import SkillLibrary

MOVE = "go_to"
"""The skill whose clauses are left out of the actions (the places say where the robot goes)."""

Places = Callable[[str], list[str]]
"""A place finder: the place symbols a text mentions."""

_TOKEN = re.compile(r"@[A-Za-z0-9_-]+@|[A-Za-z0-9]+(?:['\u2019`][A-Za-z]+)?|[,;.!?:]")
_BREAK = frozenset({",", ";", ".", "!", "?", ":", "and", "then"})
_POLITE = frozenset({
    "please", "kindly", "robot", "hey", "hi", "ok", "okay", "now", "then", "also", "just", "so",
    "sorry", "first", "could", "can", "would", "will", "may", "might", "you", "i", "i'd", "we",
    "need", "want", "like", "to", "must", "should", "shall", "go", "and", "pls", "do", "me",
    "a", "favor", "favour", "try", "finally", "afterwards", "lastly",
})
"""Words that open a clause without being its action ("could you please", "I need you to")."""
_FUNCTION = frozenset({
    "a", "an", "the", "some", "any", "this", "that", "these", "those", "it", "its", "them",
    "they", "their", "him", "her", "his", "hers", "me", "my", "mine", "you", "your", "yours",
    "us", "our", "we", "i", "i'd", "i'm", "myself", "yourself", "itself", "themselves",
    "to", "from", "in", "into", "on", "onto", "at", "of", "for", "with", "by", "near", "next",
    "towards", "toward", "there", "here", "is", "are", "be", "was", "were", "am",
    "and", "or", "then", "please", "kindly", "robot", "could", "can", "would", "will", "may",
    "might", "shall", "should", "must", "need", "want", "like", "do", "does", "sorry", "hey",
    "hi", "ok", "okay", "now", "also", "just", "so", "too", "again", "thanks", "thank",
    "pls", "favor", "favour", "one", "ones", "where", "what", "which", "who", "whom", "whose",
})
"""Words that name nothing by themselves."""
_PARTICLE = lexicon.PARTICLES
_TO = frozenset({"to", "into", "onto", "towards", "toward"})
_NOT_TO = frozenset({"next", "close", "due", "according"})
_ARTICLES = frozenset({"the", "a", "an", "this", "that", "my", "your", "our", "his", "her",
                       "their"})
_TITLES = lexicon.TITLES
"""Words before a name that do not change whom it names ("Professor Inaba" is Inaba)."""
_SPATIAL = frozenset({"behind", "under", "below", "above", "beside", "between", "across",
                      "outside", "opposite", "front", "top", "bottom", "inside", "underneath",
                      "beneath"})
"""Words of where-relative-to-what that name which thing is meant ("the person behind you"),
even where a skill's phrase uses them too."""
_RELATION = {"on": "on", "onto": "on", "in": "in", "into": "in", "inside": "in",
             "under": "under", "behind": "behind", "beside": "beside"}
"""Prepositions that end a lead before the thing an object goes on, in or under ("put it on
{target}"): the relation is named, so "put it on the table" is not "put it under the table"."""
_BLANK = "zzzz"


@dataclass(frozen=True)
class Action:
    """One acting clause: the skills its leads may stand for, and the text after each "to"
    (from the first word that is not an article), which decides whether it says where it ends."""

    skills: frozenset[str]
    tails: tuple[str, ...] = ()


@dataclass(frozen=True)
class Gist:
    """What an instruction asks for: its acting clauses, and its naming words in the order it says
    them, each once."""

    text: str
    actions: tuple[Action, ...]
    words: tuple[str, ...]


@dataclass(frozen=True)
class _Token:
    text: str
    start: int
    end: int


def _tokens(text: str) -> list[_Token]:
    """Lower-case words (a possessive "'s" dropped), variables and clause punctuation, with where
    they stand in ``text``."""
    out: list[_Token] = []
    for m in _TOKEN.finditer(text):
        word = re.sub(r"[\u2019`]", "'", m.group(0))
        word = word if word.startswith("@") else word.lower()
        if word == "." and out and out[-1].text in _TITLES:
            continue    # "Mr. Tanaka" is one phrase
        if word.endswith("'s"):
            word = word[:-2]
        out.append(_Token(word, m.start(), m.end()))
    return out


def _naming(token: str) -> bool:
    """Whether ``token`` may name something (not a function word, a break or a variable)."""
    return (token not in _FUNCTION and token not in _BREAK and token not in _PARTICLE
            and not token.startswith("@"))


class GistReader:
    """Reads instructions into ``Gist``s with the leads and phrase words of a skill library."""

    def __init__(self, skills: SkillLibrary) -> None:
        """Index the leads (words before the first slot) and the literal words of every phrase."""
        leads: dict[tuple[str, ...], set[str]] = {}
        vocabulary: set[str] = set()
        relational: set[tuple[str, ...]] = set()
        for skill in skills:
            for phrase in skill.phrases:
                words = phrase.lower().split()
                lead: list[str] = []
                slot: str | None = None
                for token in words:
                    if token.startswith("{"):
                        slot = token.strip("{}")
                        break
                    lead.append(token)
                vocabulary.update(t for t in words if not t.startswith("{") and t not in _SPATIAL)
                if lead:
                    leads.setdefault(tuple(lead), set()).add(skill.name)
                    kind = next((p.kind for p in skill.params if p.name == slot), None)
                    if lead[-1] in _RELATION and kind not in {None, "person", "place"}:
                        relational.add(tuple(lead))
        self._relational = frozenset(relational)
        self._leads = {k: frozenset(v) for k, v in leads.items()}
        firsts: dict[str, set[str]] = {}
        for lead_words, names in self._leads.items():
            firsts.setdefault(lead_words[0], set()).update(names)
        self._firsts = {k: frozenset(v) for k, v in firsts.items()}
        self._longest = max((len(k) for k in self._leads), default=0)
        self._vocabulary = frozenset(vocabulary)
        self.read: Callable[[str], Gist] = lru_cache(maxsize=8192)(self._read)

    def _lead(self, words: Sequence[str], at: int) -> tuple[frozenset[str], int, frozenset[str]]:
        """The skills of every lead that starts at ``at``, how many words the longest takes, and
        that longest lead's own skills."""
        skills: set[str] = set()
        taken = 0
        longest: frozenset[str] = frozenset()
        for length in range(1, min(self._longest, len(words) - at) + 1):
            found = self._leads.get(tuple(words[at:at + length]))
            if found:
                skills |= found
                taken, longest = length, found
        return frozenset(skills), taken, longest

    def _relation(self, words: Sequence[str], at: int, taken: int) -> str | None:
        """The relation a lead of ``taken`` words at ``at`` ends with ("on" in "put it on")."""
        lead = tuple(words[at:at + taken])
        return _RELATION[lead[-1]] if lead in self._relational else None

    def _read(self, instruction: str) -> Gist:
        tokens = _tokens(instruction)
        words = [t.text for t in tokens]
        actions: list[Action] = []
        consumed: set[int] = set()
        relations: dict[int, str] = {}
        start = 0
        while start < len(words):
            end = start
            while end < len(words) and words[end] not in _BREAK:
                end += 1
            action = self._clause(words, start, end, consumed, relations)
            if action is not None:
                skills, verb_at = action
                actions.append(Action(skills, _tails(instruction, tokens, verb_at + 1, end,
                                                     relations)))
            start = end + 1
        naming = dict.fromkeys(
            relations.get(i) or w for i, w in enumerate(words)
            if i in relations or (
                i not in consumed and _naming(w) and w not in self._vocabulary
                and not (w in _TITLES and i + 1 < len(words) and _naming(words[i + 1])))
        )
        return Gist(instruction, tuple(actions), tuple(naming))

    def _clause(self, words: Sequence[str], start: int, end: int, consumed: set[int],
                relations: dict[int, str]) -> tuple[frozenset[str], int] | None:
        """The skills that ``words[start:end]`` acts with and where its verb stands: its leads
        after any polite opening ("could you please", "go and"), or its first word when no lead
        opens it; ``None`` for a clause that only moves the robot or does not act."""
        at = start
        while at < end and words[at] in _POLITE:
            if words[at] == "go" and (at + 1 >= end or not self._lead(words, at + 1)[1]):
                break   # "go to the kitchen" moves; "go fetch the cup" fetches
            at += 1
        if at >= end:
            return None
        skills, taken, longest = self._lead(words, at)
        if skills:
            consumed.update(range(at, at + taken))
            relation = self._relation(words, at, taken)
            if relation is not None:
                relations[at + taken - 1] = relation
            return None if longest == {MOVE} else (skills, at)
        word = words[at]
        if not _naming(word) or word.isdigit():
            return None
        consumed.add(at)
        if word in self._firsts:    # a skill's verb with other words after it ("head into")
            return None if self._firsts[word] == {MOVE} else (self._firsts[word], at)
        verb = word
        if at + 1 < end and words[at + 1] in _PARTICLE:
            verb = f"{word} {words[at + 1]}"
            consumed.add(at + 1)
        return frozenset({f"'{verb}'"}), at


def _tails(text: str, tokens: Sequence[_Token], start: int, end: int,
           relations: dict[int, str]) -> tuple[str, ...]:
    """The text after each "to" in ``tokens[start:end]`` (not a lead's relation: "put it into"),
    from its first word that is not an article to the end of the clause."""
    tails: list[str] = []
    for i in range(start, end):
        if tokens[i].text not in _TO or tokens[i - 1].text in _NOT_TO or i in relations:
            continue
        j = i + 1
        while j < end and tokens[j].text in _ARTICLES:
            j += 1
        if j < end:
            tails.append(text[tokens[j].start:tokens[end - 1].end])
    return tuple(tails)


def _blank(text: str, word: str) -> str:
    return re.sub(rf"(?<![A-Za-z0-9]){re.escape(word)}(?![A-Za-z0-9])", _BLANK, text,
                  flags=re.IGNORECASE)


def ends_somewhere(action: Action, places: Places | None) -> bool:
    """Whether the clause says where it ends: a "to" followed by a place name ("to the office";
    "to Hayley in the living room" is a person). Unknown (``False``) without a place finder."""
    if places is None:
        return False
    for tail in action.tails:
        first = _TOKEN.match(tail)
        if first is None:
            continue
        found = places(tail)
        if found and places(_BLANK + tail[first.end():]) != found:
            return True
    return False


def _actions_text(gist: Gist, places: Places | None) -> str:
    return ", ".join("/".join(sorted(a.skills)) + (" to a place" if ends_somewhere(a, places)
                                                   else "")
                     for a in gist.actions) or "none"


def action_difference(stored: Gist, asked: Gist, places: Places | None) -> str | None:
    """Why the two instructions ask for different actions, or ``None`` when they ask for the same
    (as many acting clauses, in order, each pair sharing a skill and both or neither ending at a
    place)."""
    same = len(stored.actions) == len(asked.actions) and all(
        a.skills & b.skills and ends_somewhere(a, places) == ends_somewhere(b, places)
        for a, b in zip(stored.actions, asked.actions, strict=True))
    if same:
        return None
    return (f"actions differ: stored {_actions_text(stored, places)},"
            f" asked {_actions_text(asked, places)}")


def place_words(gist: Gist, words: Iterable[str], places: Places | None) -> set[str]:
    """Those of ``words`` that are part of a place name where ``gist`` says them: taking the word
    out of the instruction changes the places ``places`` finds in it ("living" in "the living
    room", "refrigerator"); none without a place finder."""
    if places is None:
        return set()
    found: set[str] = set()
    before: list[str] | None = None
    for word in words:
        if before is None:
            before = places(gist.text)
        if places(_blank(gist.text, word)) != before:
            found.add(word)
    return found


def word_difference(stored: Gist, asked: Gist, places: Places | None) -> str | None:
    """Why the two instructions name different things (the naming words only one of them says,
    words of place names left out: the place check compares those), or ``None``."""
    only_stored = [w for w in stored.words if w not in asked.words]
    only_asked = [w for w in asked.words if w not in stored.words]
    if not only_stored and not only_asked:
        return None
    in_places = place_words(stored, only_stored, places) | place_words(asked, only_asked, places)
    only_stored = [w for w in only_stored if w not in in_places]
    only_asked = [w for w in only_asked if w not in in_places]
    if not only_stored and not only_asked:
        return None
    return ("words differ: stored says " + (", ".join(only_stored) or "nothing more")
            + ", asked says " + (", ".join(only_asked) or "nothing more"))
