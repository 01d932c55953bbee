"""A GBNF grammar that lets the local model write only well-formed plans for one request.

The plan is written part by part: the instruction is cut into clauses ("Go to the fridge" /
"open it" / "pick @drink@"), each clause is a fixed "Part: ..." line the model cannot skip, and
under it come one or more numbered steps. A step is one of the action verbs with an argument that
can only be a known place, ``the @user@``, one of the instruction's own ``@variables@``, or a short
run of words from the instruction (or the correction). The plan ends at a blank line, after at most
eight steps. Decision: the grammar is built per request from small word lists, so an invented
variable, a skipped clause or a verb the errand gives no reason for is impossible by construction,
and compiling it stays fast. Rejected alternative: one fixed grammar for free text checked
afterwards, which leaves a small model free to invent steps that the repair loop must then catch.
"""

from __future__ import annotations

import re
from collections import deque
from typing import NamedTuple

from errandbot import lexicon
from errandbot.planner.base import PlanRequest
from errandbot.template import USER, variables_in

MAX_STEPS = 8
"""The longest plan the grammar allows."""

MAX_PARTS = 6
"""Instructions with more clauses than this are planned without "Part:" lines."""

PHRASE_WORDS = 6
"""The most words a free phrase argument may have."""

PART = "Part: "
"""How the line that states a clause begins."""

USER_PLACE = f"the @{USER}@"
"""How a step names the place of the person who asked."""

CUES: dict[str, frozenset[str]] = {
    verb: frozenset(words.split())
    for verb, words in {
        "find": "find found look search locate check see where",
        "pick": "pick take took get got grab bring brought give gave fetch collect retrieve hand"
        " carry deliver remove",
        "place": "put place leave left drop set store bring brought take took carry deliver move"
        " return",
        "pass": "give gave hand pass bring brought deliver me us",
        "buy": "buy bought purchase order get got",
        "open": "open",
        "close": "close shut",
        "say": "say said tell told ask greet announce remind call let hello thank",
    }.items()
}
"""Words (and their -s/-ed/-ing forms) that must occur in the errand for a step verb to be
allowed; verbs not listed here (and "Go to") are always allowed. This keeps the small model from
adding a hand-over or a pick that nobody asked for."""

HANDOVERS = frozenset({"pass", "place"})
"""Verbs that let go of what the robot holds: not before the step that gets it."""

USER_CUES = lexicon.FIRST_PERSON | {"i"}
"""Words that allow ``the @user@`` as a place: the errand comes back to the person."""

_WORD = re.compile(r"@[A-Za-z0-9_-]+@|[A-Za-z0-9][A-Za-z0-9'-]*")
_CLAUSE = re.compile(
    r"\s*(?:,\s*and then|,\s*then|,\s*and|\band then\b|\bthen\b|\band\b|,|;)\s*", re.IGNORECASE
)
_JOINERS = {"and", "then", "me", "it", "i"}
_ENDINGS = ("s", "es", "d", "ed", "ing")
_NL = r'"\n"'


def clauses(instruction: str) -> list[str]:
    """The instruction cut at commas, "and" and "then", final punctuation removed."""
    body = instruction.strip().rstrip(".!?")
    return [c for c in _CLAUSE.split(body) if c]


def part_headers(request: PlanRequest) -> list[str] | None:
    """The clauses the plan is written under, or None for a plain numbered plan (a correction,
    whose new steps need not follow the instruction's clauses, or a very long instruction)."""
    if request.correction is not None:
        return None
    parts = clauses(request.instruction)
    return parts if 0 < len(parts) <= MAX_PARTS else None


def said(text: str, cues: frozenset[str]) -> bool:
    """Whether ``text`` contains one of ``cues``, also with a regular -s/-ed/-ing ending."""
    words = {w.lower() for w in _WORD.findall(text)}
    return any(
        w in cues
        or any(w.endswith(e) and len(w) - len(e) >= 3 and w[: -len(e)] in cues for e in _ENDINGS)
        for w in words
    )


def _lit(text: str) -> str:
    """``text`` as a GBNF string literal."""
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


def _alts(options: list[str]) -> str:
    """Literal alternatives, duplicates removed, order kept."""
    return " | ".join(_lit(o) for o in dict.fromkeys(options))


def _spans(request: PlanRequest) -> list[str]:
    """Phrases a free argument may be: runs of up to ``PHRASE_WORDS`` words inside one clause of
    the instruction or correction, with no variable, "and", "then", "it" or "me", and not starting
    with the first word of an action verb ("Go to the fridge" is a step, not an argument).
    """
    verbs = {a.verb.split()[0].lower() for a in request.actions if a.verb.strip()}
    out: list[str] = []
    for text in (request.instruction, request.correction or ""):
        for clause in clauses(text):
            words = _WORD.findall(clause)
            for i in range(len(words)):
                if words[i].lower() in verbs:
                    continue
                for j in range(i + 1, min(len(words), i + PHRASE_WORDS) + 1):
                    run = words[i:j]
                    if any(w.startswith("@") or w.lower() in _JOINERS for w in run):
                        break
                    out.append(" ".join(run))
    return list(dict.fromkeys(out))


def _variables(request: PlanRequest) -> list[str]:
    """The ``@name@`` forms the steps may use: the request's variables and ones in its text."""
    names = list(request.variables) + variables_in(request.instruction)
    return [f"@{n}@" for n in dict.fromkeys(names) if n != USER]


def correction_goals(request: PlanRequest) -> list[str]:
    """Where a corrected plan must go: the known places the correction names, in the order it
    names them (the longest name where names overlap), then ``the @user@`` if it speaks of the
    person ("bring it to me"). Empty without a correction."""
    if not request.correction:
        return []
    text = request.correction.lower()
    found: list[tuple[int, int, str]] = []
    for place in sorted({p.strip() for p in request.places if p.strip()}, key=len, reverse=True):
        pattern = rf"(?<![\w@]){re.escape(place.lower())}(?![\w@])"
        for m in re.finditer(pattern, text):
            if all(m.end() <= a or m.start() >= b for a, b, _ in found):
                found.append((m.start(), m.end(), place))
    named = [place for _, _, place in sorted(found)]
    return named + ([USER_PLACE] if said(request.correction, USER_CUES) else [])


class _State(NamedTuple):
    """Where the plan is: part index, next step number, whether the last step was a move, whether
    the part has a step yet, whether the part still owes a step with its variable, and whether
    the plan still owes a goal move."""

    part: int
    n: int
    moved: bool
    started: bool
    need: bool
    owe: bool

    def name(self) -> str:
        """The GBNF rule name of this state."""
        flags = "".join(str(int(f)) for f in (self.moved, self.started, self.need, self.owe))
        return f"s{self.part}n{self.n}f{flags}"


def _plan_rules(
    headers: list[str] | None,
    moves: bool,
    acts: bool,
    preps: bool,
    uses: list[str | None],
    goal: bool,
) -> list[str]:
    """The rules for the sequence of parts and numbered steps, only the reachable states.

    Every part gets at least one step, a part with ``@variables@`` a step that uses one of them
    (rule ``uses[part]``; before it only moves and ``prep`` actions, not a hand-over), no two
    moves follow each other (the robot goes where it works), and with a ``goal`` the plan cannot
    end before a goal move.
    """
    parts = headers or [""]
    start = _State(0, 1, False, False, uses[0] is not None, goal)
    root = f"root ::= {_lit(PART + parts[0] + chr(10)) + ' ' if headers else ''}{start.name()}"
    lines = [root]
    todo, seen = deque([start]), {start}
    while todo:
        s = todo.popleft()
        alts: list[tuple[str, _State | None]] = []
        if s.n <= MAX_STEPS:
            num, step = _lit(f"{s.n}. "), s._replace(n=s.n + 1, started=True, moved=False)
            if acts and not s.need:
                alts.append((f"{num} act {_NL}", step))
            elif preps and s.need:
                alts.append((f"{num} prep {_NL}", step))
            use = uses[s.part]
            if s.need and use is not None:
                alts.append((f"{num} {use} {_NL}", step._replace(need=False)))
            if moves and not s.moved:
                alts.append((f"{num} move {_NL}", step._replace(moved=True)))
                if s.owe:
                    alts.append((f"{num} goal {_NL}", step._replace(moved=True, owe=False)))
        if s.n > MAX_STEPS:
            alts.append((_NL, None))
        elif s.started and not s.need:
            if s.part + 1 < len(parts):
                header = _lit(PART + parts[s.part + 1] + "\n")
                nxt = s._replace(part=s.part + 1, started=False, need=uses[s.part + 1] is not None)
                alts.append((header, nxt))
            elif not s.owe:
                alts.append((_NL, None))
        if not alts:
            alts.append((_NL, None))
        bodies = []
        for text, target in alts:
            if target is None:
                bodies.append(text)
                continue
            bodies.append(f"{text} {target.name()}")
            if target not in seen:
                seen.add(target)
                todo.append(target)
        lines.append(f"{s.name()} ::= " + " | ".join(bodies))
    return lines


def build_grammar(request: PlanRequest) -> str:
    """GBNF text (root rule ``root``) for ``llama_cpp.LlamaGrammar.from_string``."""
    variables = _variables(request)
    places = [p.strip() for p in request.places if p.strip()]
    spans = _spans(request)
    words = request.instruction + " " + (request.correction or "")
    user = [_lit(USER_PLACE)] if said(words, USER_CUES) else []
    rules: dict[str, str] = {}
    if variables:
        rules["var"] = _alts(variables)
    if places:
        rules["place"] = _alts(places)
    if spans:
        rules["phrase"] = _alts(spans)
    kinds = {
        "place": ["place", *user, "phrase"],
        "person": [*user, "var", "phrase"],
        "object": ["var", "place", "phrase"],
        "item": ["var", "phrase"],
        "text": ["phrase", "var"],
    }
    groups: dict[str, list[str]] = {"move": [], "act": []}
    act_verbs: list[str] = []
    for action in request.actions:
        cues = CUES.get(action.verb.lower())
        if cues is not None and not said(words, cues):
            continue
        move = action.argument == "place"
        allowed = kinds.get(action.argument, kinds["object"]) if action.argument else []
        choices = [c for c in allowed if c in rules or '"' in c]
        if action.argument is None:
            form = _lit(action.verb)
        elif choices:
            form = f'{_lit(action.verb + " ")} ({" | ".join(choices)})'
        else:
            continue
        groups["move" if move else "act"].append(form)
        if not move:
            act_verbs.append(action.verb)
    if not groups["move"] and not groups["act"]:
        raise ValueError("a plan grammar needs at least one action")
    goals = correction_goals(request)
    if goals and groups["move"]:
        verbs = dict.fromkeys(a.verb for a in request.actions if a.argument == "place")
        groups["goal"] = [f"{_lit(v + ' ')} ({_alts(goals)})" for v in verbs]
    headers = part_headers(request)
    uses: list[str | None] = []
    for k, part in enumerate(headers or [""]):
        own = [f"@{v}@" for v in variables_in(part) if f"@{v}@" in variables]
        takers = [
            a.verb
            for a in request.actions
            if a.argument in {"object", "item", "person", "text"}
            and (CUES.get(a.verb.lower()) is None or said(words, CUES[a.verb.lower()]))
        ]
        if own and takers and headers:
            groups[f"use{k}"] = [f"{_lit(v + ' ')} ({_alts(own)})" for v in dict.fromkeys(takers)]
        uses.append(f"use{k}" if f"use{k}" in groups else None)
    groups["prep"] = [
        a for a, verb in zip(groups["act"], act_verbs, strict=True) if verb.lower() not in HANDOVERS
    ]
    lines = _plan_rules(
        headers,
        bool(groups["move"]),
        bool(groups["act"]),
        bool(groups["prep"]),
        uses,
        "goal" in groups,
    )
    for rule, options in groups.items():
        if options:
            lines.append(f"{rule} ::= " + " | ".join(f"({o})" for o in options))
    lines += [f"{name} ::= {body}" for name, body in rules.items()]
    return "\n".join(lines) + "\n"


_GBNF_TOKEN = re.compile(
    r'"(?:\\.|[^"\\])*"|\[(?:\\.|[^\]\\])*\]|#[^\n]*|::=|[A-Za-z0-9_-]+|\{[^}]*\}|[()|*+?.]|\s+'
)
_ESCAPES = {"n": "\n", "r": "\r", "t": "\t", "\\": "\\", '"': '"', "[": "[", "]": "]"}


def grammar_literals(gbnf: str) -> list[str] | None:
    """The string literals of a GBNF grammar, unescaped, or None when it can also match text
    that is in no literal (a character class ``[...]``, a ``.``, an escape this does not read).

    Every string the grammar allows is then a concatenation of these literals, which is what
    lets ``LocalModel`` run the grammar over only the tokens that can occur in such a string.
    """
    out: list[str] = []
    at = 0
    while at < len(gbnf):
        match = _GBNF_TOKEN.match(gbnf, at)
        if match is None:
            return None
        token, at = match.group(), match.end()
        if token[0] == "[" or token == ".":
            return None
        if token[0] != '"':
            continue
        body, text, i = token[1:-1], [], 0
        while i < len(body):
            if body[i] != "\\":
                text.append(body[i])
                i += 1
            elif body[i + 1] in _ESCAPES:
                text.append(_ESCAPES[body[i + 1]])
                i += 2
            else:
                return None
        out.append("".join(text))
    return out
