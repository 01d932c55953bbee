"""Typing slips, as people type errands on a phone: "brign me a tea form teh frige".

A word that is not in the planner's vocabulary (the lexicon's words, the verbs the parser reads,
and every word of the world's places, people and items) and not an English word is replaced by
the one vocabulary word it becomes by swapping two neighbouring letters, or else (for words of
four letters or more) by adding or dropping one letter. Substitutions are never made: "mug" is
one letter from "mum", and a slip that turns a thing into a person is worse than a refusal. A
word after a determiner is a noun: it is corrected only towards the world's words ("the soffa",
not "the form"). One slip of a real word is corrected, since errands never need it: a word whose
swap is a preposition, before a determiner ("form the fridge"). Several candidates: nothing is
changed.

English words come from pyspellchecker's word list (MIT; in its wheel, offline), loaded only
when a word is near the vocabulary and not in it, and kept as a plain list in the user cache.
Rejected alternatives: correcting towards the vocabulary alone (it "corrected" "three" to
"there", "water" to "waiter", "know" to "now"), and pyspellchecker's own corrections, which aim
at frequent English words rather than at the words this robot can act on.
"""

from __future__ import annotations

import gzip
import json
import os
import re
import unicodedata
from collections.abc import Iterable
from pathlib import Path

from errandbot import lexicon
from errandbot.planner.parse.clauses import verb_phrases
from errandbot.template import VARIABLE, VARIABLE_PATTERN

_WORD = re.compile(r"(?<![@\w'])[A-Za-z]+(?![@\w'])")
_ALPHABET = "abcdefghijklmnopqrstuvwxyz"


def vocabulary(extra: Iterable[str] = ()) -> frozenset[str]:
    """The words slips are corrected towards: the lexicon's, the verbs', and ``extra`` (the
    world's names, aliases, people and items)."""
    words: set[str] = set()
    for group in (lexicon.DETERMINERS, lexicon.FIRST_PERSON, lexicon.SUBJECTS,
                  lexicon.OBJECT_PRONOUNS, lexicon.PERSON_NOUNS, lexicon.FUNCTION_WORDS,
                  lexicon.PARTICLES, lexicon.PLACE_QUALIFIERS, lexicon.TITLES):
        for phrase in group:
            words.update(lexicon.words(phrase))
    for phrase in (*lexicon.PREPOSITIONS, *verb_phrases(), *extra):
        words.update(lexicon.words(phrase))
    return frozenset(w for w in words if w.isalpha())


def _swapped(word: str) -> set[str]:
    """Words one swap of neighbouring letters away ("teh" -> "the")."""
    return {word[:i] + word[i + 1] + word[i] + word[i + 2:] for i in range(len(word) - 1)} - {word}


def _one_letter(word: str) -> set[str]:
    """Words one letter added or dropped away, for words of four letters or more ("frige"),
    without the plural or singular of ``word`` itself."""
    if len(word) < 4:
        return set()
    out = {word[:i] + word[i + 1:] for i in range(len(word))}
    out |= {word[:i] + c + word[i:] for i in range(len(word) + 1) for c in _ALPHABET}
    return out - {word, word + "s", word[:-1] if word.endswith("s") else word}


_ENGLISH: frozenset[str] | None = None


def _english(word: str) -> bool:
    """Whether ``word`` is an English word (pyspellchecker's list, loaded once per process)."""
    global _ENGLISH
    if _ENGLISH is None:
        _ENGLISH = _english_words()
    return word in _ENGLISH


def _english_words() -> frozenset[str]:
    """pyspellchecker's English words, from a plain list in the user cache (written the first
    time from the package's compressed JSON: 0.4 s to parse on 2 busy cores, the list 0.05 s)."""
    try:
        import spellchecker
    except ImportError as exc:  # pragma: no cover - a dependency of the package
        raise ImportError("pyspellchecker is not installed; install it with "
                          "pip install pyspellchecker") from exc
    from importlib.metadata import version

    from platformdirs import user_cache_dir

    cached = Path(user_cache_dir("errandbot")) / f"words-en-{version('pyspellchecker')}.txt"
    if cached.is_file():
        return frozenset(cached.read_text(encoding="utf-8").split())
    source = Path(spellchecker.__file__).parent / "resources" / "en.json.gz"
    with gzip.open(source, "rt", encoding="utf-8") as f:
        words = frozenset(json.load(f))
    try:
        cached.parent.mkdir(parents=True, exist_ok=True)
        partial = cached.with_suffix(f".{os.getpid()}.tmp")
        partial.write_text("\n".join(sorted(words)), encoding="utf-8")
        partial.replace(cached)
    except OSError:
        pass  # a read-only cache: parse the list each time
    return words


def as_typed(text: str) -> str:
    """``text`` without what a chat app adds and no errand needs: emoji and other pictographs
    ("say hi to Inoue 😀" is not said to "Inoue 😀"), and capitals held down for a whole
    message ("TELL KEN TO TURN OFF THE TV", read as written low)."""
    text = "".join(" " if unicodedata.category(c) in {"So", "Sk", "Cs"} else c for c in text
                   if c not in "\ufe0f\u200d")
    text = re.sub(r"[ \t]{2,}", " ", text).strip()
    letters = [c for c in text if c.isalpha()]
    if len(letters) >= 6 and not any(c.islower() for c in letters):
        # each @VARIABLE@ as written: the template names it so
        text = "".join(part if VARIABLE.fullmatch(part) else part.lower()
                       for part in re.split(f"({VARIABLE_PATTERN})", text))
    return text


def fix_typos(text: str, known: frozenset[str], nouns: frozenset[str] = frozenset()) -> str:
    """``text`` with each slip replaced by the one known word it is near (a swap first, then a
    letter more or less); after a determiner, only by one of ``nouns`` (the world's words), so
    "the form" stays and "the soffa" becomes "the sofa". The rest as typed."""
    for real_words in (False, True):  # "form teh": "teh" first, then "form the"
        words = list(_WORD.finditer(text))
        out: list[str] = []
        end = 0
        for i, match in enumerate(words):
            typed = match.group(0)
            before = words[i - 1].group(0).lower() if i else ""
            after = words[i + 1].group(0).lower() if i + 1 < len(words) else ""
            fixed = (_real_word_slip(typed, after, known) if real_words else
                     _fixed(typed, before, known, nouns))
            out += [text[end:match.start()], fixed]
            end = match.end()
        text = "".join(out) + text[end:]
    return text


def _real_word_slip(typed: str, after: str, known: frozenset[str]) -> str:
    """A preposition typed with two letters swapped into another word, before a determiner
    ("form the fridge"), as the preposition; anything else as typed."""
    low = typed.lower()
    if low in known or after not in lexicon.DETERMINERS:
        return typed
    preposition = {w for w in _swapped(low) if w in _PREPOSITIONS}
    return _as_typed(preposition.pop(), typed) if len(preposition) == 1 else typed


def _fixed(typed: str, before: str, known: frozenset[str], nouns: frozenset[str]) -> str:
    """``typed`` corrected (see the module), or as typed."""
    low = typed.lower()
    if low in known or len(low) < 3:
        return typed
    targets = nouns if before in lexicon.DETERMINERS else known
    for near in (_swapped(low), _one_letter(low)):
        found = near & targets
        if len(found) > 1 or (found and _english(low)):
            return typed
        if found:
            return _as_typed(found.pop(), typed)
    return typed


def _as_typed(word: str, typed: str) -> str:
    """``word`` with the capital ``typed`` had."""
    return word.capitalize() if typed[:1].isupper() else word


_PREPOSITIONS = frozenset(p for p in lexicon.PREPOSITIONS if " " not in p)
