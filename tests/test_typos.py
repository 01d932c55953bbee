"""Typing slips corrected towards the words the robot can act on, never away from English."""

from __future__ import annotations

import pytest

from errandbot.planner.parse.typos import fix_typos, vocabulary

KNOWN = vocabulary(["the fridge", "the sofa", "Grandma", "green tea"])
NOUNS = frozenset({"fridge", "sofa", "grandma", "green", "tea"})


@pytest.mark.parametrize("typed,meant", [
    ("brign me a gren tea form teh frige", "bring me a green tea from the fridge"),
    ("tkae the cup to the soffa", "take the cup to the sofa"),
    ("Grab teh juice", "Grab the juice"),
])
def test_slips_are_corrected(typed: str, meant: str) -> None:
    assert fix_typos(typed, KNOWN, NOUNS) == meant


@pytest.mark.parametrize("text", [
    "Tell Ken the meeting moved to three o'clock",  # "three" is not "there"
    "Water the plant and bring me the mug",  # not "waiter", not "mum"
    "Let me know if it's cold",  # not "now", not "could"
    "Fill in the form and bring it here",  # a noun after "the"
    "Bring me @drnik@ from the fridge",  # a variable is the person's own word
])
def test_english_words_and_variables_are_left_as_typed(text: str) -> None:
    assert fix_typos(text, KNOWN, NOUNS) == text
