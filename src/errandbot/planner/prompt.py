"""The few-shot completion prompt for a base (not instruction-tuned) language model, and its parser.

The prompt is a list of solved errands in one fixed layout ("Errand: ..." / "Steps:" / "Part:
<clause>" / "1. <step>") that ends with the new errand and an open "Steps:" line, so that
continuing the text is the plan. Decision: the stable part (header and built-in examples) comes
first and the request-specific part (the two built-in examples nearest in wording, retrieved
examples, the errand, a correction or the problems of a rejected attempt) last, so that llama.cpp
reuses the cached prefix between plans and the most similar example sits right before the errand,
where a small model copies from. Rejected alternative: a chat template with instructions, which
the 270M base model does not follow and which would change the whole prompt for every request.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cache
from importlib.resources import files
from typing import Any

import yaml

from errandbot.errors import InputError
from errandbot.planner.base import ActionSpec, PlanRequest
from errandbot.planner.grammar import CUES, PART, USER_CUES, USER_PLACE, clauses, said

_STEP_LINE = re.compile(r"^\s*(?:\d+\s*[.)]|[-*•])\s*(.*?)\s*$")
_LABEL = re.compile(rf"^\s*(?:{PART.strip()}|Steps:|New steps:)", re.IGNORECASE)
_RETRIEVED_LIMIT = 4
_SIMILAR_BUILTIN = 2
_TOKEN = re.compile(r"@[A-Za-z0-9_-]+@|[a-z0-9']+")


@dataclass(frozen=True)
class _Revision:
    """A solved correction or repair: the errand, the rejected plan, what was said, the new plan."""

    instruction: str
    previous: list[str]
    notes: list[str]
    steps: list[str]


def _steps(value: Any, where: str) -> list[str]:
    """Validate a list of step sentences read from the examples file."""
    if not isinstance(value, list) or not value or not all(isinstance(s, str) for s in value):
        raise InputError(f"plan_examples.yaml: {where}: steps must be a non-empty list of text")
    return [s.strip() for s in value]


@cache
def _load() -> dict[str, Any]:
    """Read and cache data/plan_examples.yaml."""
    text = files("errandbot").joinpath("data/plan_examples.yaml").read_text(encoding="utf-8")
    data = yaml.safe_load(text)
    if not isinstance(data, dict) or not isinstance(data.get("examples"), list):
        raise InputError("plan_examples.yaml: a top-level 'examples' list is required")
    return data


def load_builtin_examples() -> list[tuple[str, list[str]]]:
    """The built-in (instruction, steps) examples shipped in data/plan_examples.yaml."""
    out: list[tuple[str, list[str]]] = []
    for i, item in enumerate(_load()["examples"]):
        if not isinstance(item, dict) or not isinstance(item.get("instruction"), str):
            raise InputError(f"plan_examples.yaml: examples[{i}]: 'instruction' is required")
        out.append((item["instruction"].strip(), _steps(item.get("steps"), f"examples[{i}]")))
    return out


def _revisions(key: str, notes_key: str) -> list[_Revision]:
    """The built-in corrections or repairs of data/plan_examples.yaml."""
    out: list[_Revision] = []
    for i, item in enumerate(_load().get(key) or []):
        where = f"{key}[{i}]"
        if not isinstance(item, dict) or not isinstance(item.get("instruction"), str):
            raise InputError(f"plan_examples.yaml: {where}: 'instruction' is required")
        notes = item.get(notes_key)
        notes = [notes] if isinstance(notes, str) else notes
        if not isinstance(notes, list) or not all(isinstance(n, str) for n in notes):
            raise InputError(f"plan_examples.yaml: {where}: '{notes_key}' must be text")
        out.append(
            _Revision(
                instruction=item["instruction"].strip(),
                previous=_steps(item.get("previous"), where),
                notes=[n.strip() for n in notes],
                steps=_steps(item.get("steps"), where),
            )
        )
    return out


def _adapt(steps: list[str], actions: list[ActionSpec]) -> list[str] | None:
    """``steps`` in the forms the request's actions allow, or None if one has no such form.

    A step with an argument whose action takes none is cut to its verb ("Open the cupboard"
    becomes "Open" when Open takes no argument), so an example still teaches the order of steps.
    """
    out: list[str] = []
    for step in steps:
        form: str | None = None
        for a in sorted(actions, key=lambda a: len(a.verb), reverse=True):
            if step == a.verb and a.argument is None:
                form = step
            elif step.startswith(a.verb + " ") and step[len(a.verb) + 1 :].strip():
                form = step if a.argument is not None else a.verb
            if form is not None:
                break
        if form is None:
            return None
        out.append(form)
    return out


def adapt_steps(steps: list[str], actions: list[ActionSpec]) -> list[str] | None:
    """``steps`` rewritten for ``actions`` (see ``_adapt``): how every backend fits an example
    written for the built-in skills to the skills a site has."""
    return _adapt(steps, actions)


def similarity(a: str, b: str) -> float:
    """Word overlap of two instructions (see ``_similarity``), for ordering examples."""
    return _similarity(a, b)


def _bag(instruction: str) -> set[str]:
    """The lowercased words of an instruction, every variable counted as the same word."""
    return {"@" if w.startswith("@") else w for w in _TOKEN.findall(instruction.lower())}


def _similarity(a: str, b: str) -> float:
    """Word overlap (Jaccard) of two instructions; cheap and good enough to order examples."""
    x, y = _bag(a), _bag(b)
    return len(x & y) / len(x | y) if x | y else 0.0


def _numbered(steps: list[str]) -> str:
    """Steps as numbered lines, each ending in a newline."""
    return "".join(f"{i}. {s}\n" for i, s in enumerate(steps, 1))


def _header(actions: list[ActionSpec]) -> str:
    """The fixed opening: what the text is and which actions a step may use."""
    lines = ["A robot plans errands. Each step is one action:"]
    for a in actions:
        shown = a.verb if a.argument is None else f"{a.verb} <{a.argument}>"
        lines.append(f"- {shown}: {a.description}")
    lines.append("@user@ is the person who asked. Every @variable@ is kept as written.")
    return "\n".join(lines) + "\n\n"


_STOP = frozenset("the a an to at from of on in it and".split())


def _fit(step: str, part: str) -> int:
    """How well a step belongs under a clause: shared words, plus one when the clause gives
    the step's verb a reason (a "give me" clause for "Pass", a "me" for "Go to the @user@")."""
    step_words = {w.lower() for w in _TOKEN.findall(step.lower())} - _STOP
    part_words = {w.lower() for w in _TOKEN.findall(part.lower())} - _STOP
    score = 2 * len(step_words & part_words)
    cues = CUES.get(step.split(" ")[0].lower())
    if cues is not None and said(part, cues):
        score += 1
    if USER_PLACE in step and said(part, USER_CUES):
        score += 1
    return score


def align(steps: list[str], parts: list[str]) -> list[list[str]] | None:
    """Share ``steps`` out in order among ``parts``, each part at least one step, so that steps
    sit under the clauses they serve; None when there are fewer steps than parts."""
    n, k = len(steps), len(parts)
    if n < k or k == 0:
        return None
    neg = float("-inf")
    best = [[neg] * (k + 1) for _ in range(n + 1)]
    cut = [[0] * (k + 1) for _ in range(n + 1)]
    best[0][0] = 0.0
    for j in range(1, k + 1):
        for i in range(j, n - (k - j) + 1):
            for start in range(j - 1, i):
                if best[start][j - 1] == neg:
                    continue
                value = best[start][j - 1] + sum(_fit(s, parts[j - 1]) for s in steps[start:i])
                if value >= best[i][j]:
                    best[i][j], cut[i][j] = value, start
    groups: list[list[str]] = []
    i = n
    for j in range(k, 0, -1):
        groups.insert(0, steps[cut[i][j] : i])
        i = cut[i][j]
    return groups


def _parted(instruction: str, steps: list[str]) -> str:
    """Steps under the clauses of ``instruction`` ("Part: ..." lines), numbered throughout."""
    parts = clauses(instruction)
    groups = align(steps, parts) if len(parts) > 1 else None
    if groups is None:
        parts, groups = [instruction.strip().rstrip(".!?")], [steps]
    lines, n = [], 0
    for part, group in zip(parts, groups, strict=True):
        lines.append(f"{PART}{part}\n")
        for step in group:
            n += 1
            lines.append(f"{n}. {step}\n")
    return "".join(lines)


def _block(instruction: str, steps: list[str]) -> str:
    """One solved errand."""
    return f"Errand: {instruction}\nSteps:\n{_parted(instruction, steps)}\n"


def _revision_block(r: _Revision, label: str) -> str:
    """One solved correction ("Correction:", new steps plainly numbered) or repair ("Problem:",
    new steps under the clauses as in a first plan)."""
    notes = "".join(f"{label}: {n}\n" for n in r.notes)
    new = _numbered(r.steps) if label == "Correction" else _parted(r.instruction, r.steps)
    return (
        f"Errand: {r.instruction}\nSteps:\n{_numbered(r.previous)}{notes}New steps:\n{new}\n"
    )


def _revision_blocks(key: str, label: str, request: PlanRequest, heard: str) -> list[str]:
    """The built-in corrections or repairs usable with the request's actions, the one whose
    words are closest to what was ``heard`` last (next to the request, where it counts most)."""
    notes_key = {"corrections": "correction", "repairs": "feedback"}[key]
    usable: list[_Revision] = []
    for r in _revisions(key, notes_key):
        previous, steps = _adapt(r.previous, request.actions), _adapt(r.steps, request.actions)
        if previous is not None and steps is not None and previous != steps:
            usable.append(_Revision(r.instruction, previous, r.notes, steps))
    usable.sort(key=lambda r: _similarity(heard, " ".join(r.notes)))
    return [_revision_block(r, label) for r in usable]


def build_prompt(request: PlanRequest) -> str:
    """The few-shot completion prompt for ``request``; the model continues it with "1. ..."."""
    builtin: list[tuple[str, list[str]]] = []
    for instruction, steps in load_builtin_examples():
        adapted = _adapt(steps, request.actions)
        if adapted is not None:
            builtin.append((instruction, adapted))
    seen = {i for i, _ in builtin} | {request.instruction.strip()}
    retrieved: list[tuple[str, list[str]]] = []
    for instruction, steps in request.retrieved():
        fitted = _adapt(list(steps), request.actions) if steps else None
        if instruction.strip() not in seen and fitted is not None:
            seen.add(instruction.strip())
            retrieved.append((instruction.strip(), fitted))
    retrieved = retrieved[:_RETRIEVED_LIMIT]
    near = sorted(builtin, key=lambda e: -_similarity(request.instruction, e[0]))
    tail = [(e, 0) for e in near[:_SIMILAR_BUILTIN]] + [(e, 1) for e in retrieved]
    tail.sort(key=lambda t: (_similarity(request.instruction, t[0][0]), t[1]))
    parts = [_header(request.actions)]
    parts += [_block(i, s) for i, s in builtin]
    parts += [_block(i, s) for (i, s), _ in tail]
    revising = request.correction is not None or bool(request.feedback)
    if request.correction is not None:
        parts += _revision_blocks("corrections", "Correction", request, request.correction)
    if request.feedback:
        parts += _revision_blocks("repairs", "Problem", request, " ".join(request.feedback))
    query = f"Errand: {request.instruction.strip()}\n"
    if revising and request.previous:
        query += f"Steps:\n{_numbered(request.previous)}"
    if request.correction is not None:
        query += f"Correction: {request.correction.strip()}\n"
    query += "".join(f"Problem: {f.strip()}\n" for f in request.feedback)
    query += "New steps:\n" if revising else "Steps:\n"
    return "".join(parts) + query


def parse_steps(text: str) -> list[str]:
    """The step sentences of a numbered or bulleted list, without numbers or final punctuation.

    "Part: ..." and "Steps:" lines are skipped; the list ends at a blank line or at the first
    other line that is not a step, so whatever the model wrote after its plan is ignored.
    """
    steps: list[str] = []
    for line in text.splitlines():
        if _LABEL.match(line):
            continue
        match = _STEP_LINE.match(line)
        if match is None:
            if steps:
                break
            continue
        step = match.group(1).rstrip(" .;,!")
        if step:
            steps.append(step)
        elif steps:
            break
    return steps
