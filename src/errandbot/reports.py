"""What the robot tells the person it found: the words of a report step, filled in at run time.

A plan cannot know what the robot will see, so the planner writes a report as one of a few
fixed phrases ("Say how many there are", "Say what you found"), and the runtime says, in their
place, a sentence made from the result of the last look in the run (a count, an observation, a
search). What a look saw is data from the camera: it is only said, never read as a request.
Decision: the runtime fills the words in at the step, from the run's trace. Rejected: the
robot backend speaking its own finding (the words would not be the checked call's) and a
placeholder said as written, which is what the robot did before ("how many there are").
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from typing import Any

REPORT_PHRASES = frozenset({"how many there are", "what it is", "what you found",
                            "what you found out", "what you saw"})
"""The words a planned report is written with, to be replaced by what the robot found."""

LOOKS = frozenset({"count", "observe", "find", "find_person"})
"""The robot actions whose result a report tells."""


def is_report(text: str) -> bool:
    """Whether ``text`` is a report to be filled in rather than words to say as written."""
    return re.sub(r"\s+", " ", text.strip(" .!?").lower()) in REPORT_PHRASES


def _listed(names: Sequence[str]) -> str:
    names = [str(n) for n in names]
    if len(names) < 2:
        return "".join(names)
    return f"{', '.join(names[:-1])} and {names[-1]}"


def _what(entry: Any) -> str:
    """What the look was for, as said ("the cups"; "" for "in there", "it")."""
    value = next((str(v) for v in entry.args.values() if v), "")
    value = re.sub(r"^(?:the|a|an|some)\s+", "", value.strip(), flags=re.IGNORECASE)
    if re.fullmatch(r"(?:(?:in|on|inside)\s+)?(?:there|it|them|inside|here)", value,
                    re.IGNORECASE):
        return ""
    return value


def report_of(entries: Sequence[Any], action_of: Callable[[str], str],
              place_name: Callable[[str], str]) -> str:
    """The sentence telling the result of the last look among ``entries`` (trace entries
    with ``skill``, ``args``, ``status`` and ``detail``). ``action_of`` gives a skill's robot
    action and ``place_name`` a map symbol's name. A look whose result carries no finding, or
    no look at all, is said as such, never made up."""
    for entry in reversed(entries):
        action = action_of(entry.skill)
        if action not in LOOKS or entry.status != "done":
            continue
        detail, what = entry.detail, _what(entry)
        at = detail.get("at")
        where = f" at {place_name(at)}" if isinstance(at, str) and at else ""
        if action == "count":
            count = detail.get("count")
            what = what or "things"
            if isinstance(count, int) and not isinstance(count, bool):
                return f"I counted {count} {what}{where}." if count else \
                    f"I found no {what}{where}."
            return f"I looked for {what}{where}, but could not count them."
        if action == "observe":
            named = set(re.findall(r"\w{4,}", where.lower()))  # "the printer" at "the printer"
            looked = "I looked" if not what or named & set(re.findall(r"\w{4,}", what.lower())) \
                else f"I looked at the {what}"
            seen, said = detail.get("seen"), detail.get("description")
            if isinstance(said, str) and said.strip():
                return f"{looked}{where}: {said.strip()}"
            if isinstance(seen, list) and seen:
                return f"{looked}{where} and saw {_listed(seen)}."
            if isinstance(seen, list):
                return f"{looked}{where} and saw nothing."
            return f"{looked}{where}, but cannot say what I saw."
        sought = what if action == "find_person" else f"the {what}" if what else "it"
        found = detail.get("found")
        if found is True:
            return f"I found {sought}{where}."
        if found is False:
            return f"I did not find {sought}{where}."
        return f"I looked for {sought}{where}, but cannot say whether I found it."
    return "I have nothing to report: I did not look at anything."
