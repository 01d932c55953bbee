"""The few-shot completion prompt for a base (not instruction-tuned) language model, and its parser.

The prompt is a list of solved errands in one fixed layout ("Errand: ..." / "Steps:" / "1. ...")
that ends with the new errand and an open "Steps:" line, so that continuing the text is the plan.
Decision: the stable part (header and built-in examples) comes first and the request-specific part
(retrieved examples, the errand, a correction or the problems of a rejected attempt) last, so that
llama.cpp reuses the cached prefix between plans and the most similar example sits next to the
errand. Rejected alternative: a chat template with instructions, which the 270M base model does not
follow and which would change the whole prompt, and so the cache, for every request.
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

_STEP_LINE = re.compile(r"^\s*(?:\d+\s*[.)]|[-*•])\s*(.*?)\s*$")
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
        notes = item.get(notes_key)
        notes = [notes] if isinstance(notes, str) else notes
        if not isinstance(notes, list) or not all(isinstance(n, str) for n in notes):
            raise InputError(f"plan_examples.yaml: {where}: '{notes_key}' must be text")
        out.append(
            _Revision(
                instruction=str(item["instruction"]).strip(),
                previous=_steps(item.get("previous"), where),
                notes=[n.strip() for n in notes],
                steps=_steps(item.get("steps"), where),
            )
        )
    return out


def _fits(step: str, actions: list[ActionSpec]) -> bool:
    """Whether a step has the form the grammar allows: a bare verb, or a verb and an argument."""
    for a in actions:
        if a.argument is None and step == a.verb:
            return True
        if a.argument is not None and step.startswith(a.verb + " ") and step[len(a.verb) + 1:]:
            return True
    return False


def _usable(steps: list[str], actions: list[ActionSpec]) -> bool:
    """Whether every step of an example fits one of the request's actions."""
    return all(_fits(s, actions) for s in steps)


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


def _block(instruction: str, steps: list[str]) -> str:
    """One solved errand."""
    return f"Errand: {instruction}\nSteps:\n{_numbered(steps)}\n"


def _revision_block(r: _Revision, label: str) -> str:
    """One solved correction ("Correction:") or repair ("Problem:")."""
    notes = "".join(f"{label}: {n}\n" for n in r.notes)
    return (
        f"Errand: {r.instruction}\nSteps:\n{_numbered(r.previous)}{notes}"
        f"New steps:\n{_numbered(r.steps)}\n"
    )


def build_prompt(request: PlanRequest) -> str:
    """The few-shot completion prompt for ``request``; the model continues it with "1. ..."."""
    builtin = [(i, s) for i, s in load_builtin_examples() if _usable(s, request.actions)]
    seen = {i for i, _ in builtin} | {request.instruction.strip()}
    retrieved: list[tuple[str, list[str]]] = []
    for instruction, steps in request.examples:
        if instruction.strip() not in seen and steps:
            seen.add(instruction.strip())
            retrieved.append((instruction.strip(), list(steps)))
    retrieved = retrieved[:_RETRIEVED_LIMIT]
    near = sorted(builtin, key=lambda e: -_similarity(request.instruction, e[0]))
    tail = [(e, 0) for e in near[:_SIMILAR_BUILTIN]] + [(e, 1) for e in retrieved]
    tail.sort(key=lambda t: (_similarity(request.instruction, t[0][0]), t[1]))
    parts = [_header(request.actions)]
    parts += [_block(i, s) for i, s in builtin]
    parts += [_block(i, s) for (i, s), _ in tail]
    revising = request.correction is not None or bool(request.feedback)
    if request.correction is not None:
        for r in _revisions("corrections", "correction"):
            if _usable(r.previous + r.steps, request.actions):
                parts.append(_revision_block(r, "Correction"))
    if request.feedback:
        for r in _revisions("repairs", "feedback"):
            if _usable(r.previous + r.steps, request.actions):
                parts.append(_revision_block(r, "Problem"))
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

    Text before the first step (a "Steps:" line) is skipped; the list ends at a blank line or at
    the first line that is not a step, so whatever the model wrote after its plan is ignored.
    """
    steps: list[str] = []
    for line in text.splitlines():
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
