"""A GBNF grammar that lets the local model write only well-formed plans for one request.

Each line is "N. " + an action verb + its argument, where an argument can only be a known place,
``the @user@``, one of the instruction's own ``@variables@``, or a short phrase of words that occur
in the instruction (or in the person's correction). The list ends after at most eight steps or at a
blank line. Decision: the grammar is built per request from small word lists, so an invented
variable or place is impossible by construction and compiling it stays fast. Rejected alternative:
one fixed grammar for free text checked afterwards, which leaves a small model free to invent
variables and steps that the repair loop must then catch one by one.
"""

from __future__ import annotations

import re

from errandbot.planner.base import PlanRequest
from errandbot.template import USER, variables_in

MAX_STEPS = 8
"""The longest plan the grammar allows."""

PHRASE_WORDS = 6
"""The most words a free phrase argument may have."""

_WORD = re.compile(r"@[A-Za-z0-9_-]+@|[A-Za-z0-9][A-Za-z0-9'-]*")
_JOINERS = {"and", "then", "me", "it", "i"}
_USER_PLACE = f"the @{USER}@"


def _lit(text: str) -> str:
    """``text`` as a GBNF string literal."""
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


def _alts(options: list[str]) -> str:
    """Literal alternatives, duplicates removed, order kept."""
    return " | ".join(_lit(o) for o in dict.fromkeys(options))


def _words(request: PlanRequest) -> list[str]:
    """Words a free phrase may use: those of the instruction and correction, not variables."""
    text = request.instruction + " " + (request.correction or "")
    return [
        w for w in dict.fromkeys(_WORD.findall(text))
        if not w.startswith("@") and w.lower() not in _JOINERS
    ]


def _variables(request: PlanRequest) -> list[str]:
    """The ``@name@`` forms the steps may use: the request's variables and ones in its text."""
    names = list(request.variables) + variables_in(request.instruction)
    return [f"@{n}@" for n in dict.fromkeys(names) if n != USER]


def build_grammar(request: PlanRequest) -> str:
    """GBNF text (root rule ``root``) for ``llama_cpp.LlamaGrammar.from_string``."""
    variables = _variables(request)
    places = [p.strip() for p in request.places if p.strip()]
    words = _words(request)
    rules: dict[str, str] = {}
    if variables:
        rules["var"] = _alts(variables)
    if places:
        rules["place"] = _alts(places)
    if words:
        rules["word"] = _alts(words)
        rules["phrase"] = "word" + ' (" " word)?' * (PHRASE_WORDS - 1)
    kinds = {
        "place": ["place", _lit(_USER_PLACE), "phrase"],
        "person": [_lit(_USER_PLACE), "var", "phrase"],
        "object": ["var", "place", "phrase"],
        "item": ["var", "phrase"],
        "text": ["phrase", "var"],
    }
    actions: list[str] = []
    for action in request.actions:
        verb = _lit(action.verb)
        if action.argument is None:
            actions.append(verb)
            continue
        choices = [c for c in kinds.get(action.argument, kinds["object"]) if c in rules or '"' in c]
        if choices:
            actions.append(f'{verb} " " ({" | ".join(choices)})')
    if not actions:
        raise ValueError("a plan grammar needs at least one action")
    lines = [f"root ::= {_lit('1. ')} step {_lit(chr(10))} more2"]
    for n in range(2, MAX_STEPS + 1):
        tail = f"more{n + 1}" if n < MAX_STEPS else _lit("\n")
        lines.append(f'more{n} ::= "\\n" | {_lit(f"{n}. ")} step "\\n" {tail}')
    lines.append("step ::= " + " | ".join(f"({a})" for a in actions))
    lines += [f"{name} ::= {body}" for name, body in rules.items()]
    return "\n".join(lines) + "\n"
