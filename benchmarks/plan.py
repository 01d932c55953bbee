"""Planner benchmark: GPSR, HuRIC and people's errands through the checked planner.

    .venv/bin/python benchmarks/plan.py [--limit N] [--seed S] [--backend local|rules|model|all]
                                        [--corpus gpsr,huric,people,people2,...,people7]
                                        [--failures]
                                        [--show-held-out]

Prints a table and writes benchmarks/results/plan.json. Every corpus is split in two fixed
halves by a hash of the command text (``sha256(text)[0]`` even: dev, odd: held-out), and every
figure is reported per half: tune on dev, read held-out only as aggregates. GPSR and HuRIC get a
world built from their own place names (benchmarks/worlds.py), so place resolution is measured;
the people corpora (benchmarks/data/people.jsonl, and people2.jsonl to people7.jsonl written later
by writers who never read the parser) are planned in the world each row names (the
default eng2 world, or benchmarks/data/home.yaml) and each plan is scored right, honest
refusal, over-refusal or wrong against the row's expected calls. Every plan goes through
``errandbot.planner.checker.Planner`` with the built-in skills (variables kept, steps compile,
two repairs at most). Backends: ``rules`` is the default configuration (the deterministic
parser alone: what it does not read is refused), ``local`` the parser with Gemma 3 270M behind it
for what it does not read (``planner.fallback = true``), ``model`` the model alone (the
baseline). Nothing from the corpora is used as an example: the planner sees only
the command text and the world.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import random
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections import Counter, defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).parent))

from worlds import GPSR, HURIC, gpsr_world, huric_world, read_jsonl  # noqa: E402

from errandbot.errors import ErrandError, InputError, PlanError  # noqa: E402
from errandbot.places import PlaceMap  # noqa: E402
from errandbot.planner.base import PlanBackend, PlanRequest  # noqa: E402
from errandbot.planner.checker import Plan, Planner  # noqa: E402
from errandbot.planner.local import LocalModel, LocalPlanner  # noqa: E402
from errandbot.planner.parse import RulesFirst, parse_plan  # noqa: E402
from errandbot.script import Call  # noqa: E402
from errandbot.skills import SkillLibrary  # noqa: E402

DATA = Path(__file__).parent / "data"
PEOPLE = DATA / "people.jsonl"
PEOPLE_FILES = {"people": PEOPLE, "people2": DATA / "people2.jsonl",
                "people3": DATA / "people3.jsonl", "people4": DATA / "people4.jsonl",
                "people5": DATA / "people5.jsonl", "people6": DATA / "people6.jsonl",
                "people7": DATA / "people7.jsonl"}
"""The people-speak corpora: the first, and a second to seventh written later by writers
who never read the parser nor the earlier corpora (so their dev halves are new to it and their
held-out halves doubly so)."""
HOME = DATA / "home.yaml"
HALVES = ("dev", "held-out")
CORPORA = ("gpsr", "huric", "people", "people2", "people3", "people4", "people5", "people6",
           "people7")
OUTCOMES = ("right", "honest_refusal", "over_refusal", "wrong")


def half_of(text: str) -> str:
    """The fixed half of a command: ``dev`` when the first byte of its SHA-256 is even."""
    return "dev" if hashlib.sha256(text.encode("utf-8")).digest()[0] % 2 == 0 else "held-out"


def split(rows: list[dict[str, Any]], key: str) -> dict[str, list[dict[str, Any]]]:
    """``rows`` by half of ``row[key]``, in file order."""
    out: dict[str, list[dict[str, Any]]] = {h: [] for h in HALVES}
    for row in rows:
        out[half_of(row[key])].append(row)
    return out


def sample(rows: list[dict[str, Any]], limit: int, seed: str) -> list[dict[str, Any]]:
    """``limit`` rows drawn with ``seed`` (all of them, in order, for a limit of 0)."""
    if limit <= 0 or limit >= len(rows):
        return list(rows)
    return random.Random(seed).sample(rows, limit)


GPSR_ACTION = {"go_to": "go", "find": "find", "find_person": "find_person", "pick": "pick",
               "place": "place", "pass": "pass", "say": "say", "greet": "say",
               "observe": "observe", "count": "count", "follow": "follow", "guide": "guide",
               "answer": "answer"}
"""Our skills in the GPSR reference vocabulary (a greeting is the reference's "say")."""

PLACE_SLOTS = {"room", "plcmtLoc", "loc", "plcmtLoc2", "loc2", "room2"}
OBJECT_SLOTS = {"obj", "singCat", "plurCat"}
NAME_SLOTS = {"name"}

HURIC_ACTIONS: dict[str, list[set[str]]] = {
    "Bringing": [{"pick"}, {"pass", "place"}],
    "Taking": [{"pick"}],
    "Manipulation": [{"pick"}],
    "Motion": [{"go_to"}],
    "Arriving": [{"go_to"}],
    "Placing": [{"place"}],
    "Releasing": [{"place"}],
    "Locating": [{"find", "find_person"}],
    "Giving": [{"pass"}],
    "Cotheme": [{"follow"}],
    "Inspecting": [{"observe", "find"}],
    "Perception_active": [{"observe", "find"}],
    "Closure": [{"open", "close"}],
}
"""The skills a HuRIC frame needs among a plan's calls (each set: one of them, in order)."""
HURIC_UNCOVERED = {"Change_operational_state", "Attaching", "Change_direction"}
HURIC_STATEMENTS = {"Being_located", "Being_in_category"}
HURIC_ELEMENTS = {"Theme", "Goal", "Sought_entity"}
PRONOUNS = {"it", "them", "they", "this", "that", "one", "something", "you", "me", "here",
            "there", "'s", "to", "some", "all", "us"}
"""Element heads that name nothing a plan can carry (pronouns, and function words that the
annotation gives as the head of "it" or "some"): not checked."""


class RulesOnly:
    """The deterministic parser with nothing behind it: what it does not read fails."""

    name = "rules"
    last_source = "rules"

    def start(self) -> None:
        """Nothing to start."""

    def plan_steps(self, request: PlanRequest) -> list[str]:
        """The parser's plan, or ``PlanError``."""
        self.last_source = "rules"
        steps = parse_plan(request)
        if steps is None:
            raise PlanError("the rules do not read this errand")
        return steps


def _words(text: str) -> str:
    """Lower-case words without articles, for comparing arguments with gold values."""
    drop = {"the", "a", "an", "some", "my", "your", "their", "person", "persons"}
    return " ".join(w for w in re.findall(r"[a-z0-9@]+", text.lower()) if w not in drop)


def _arg_texts(call: Call, world: PlaceMap) -> list[str]:
    """A call's arguments as words; a place symbol as its name and aliases."""
    out: list[str] = []
    for value in call.args.values():
        if value.startswith("/"):
            try:
                place = world.get(value)
                out.extend(_words(n) for n in (place.name, *place.aliases))
            except ErrandError:
                out.append(_words(value))
        else:
            out.append(_words(value))
    return out


def _has(call: Call, world: PlaceMap, value: str) -> bool:
    """Whether ``value`` is among a call's arguments (a place by its symbol)."""
    want = _words(value)
    if not want:
        return False
    return any(t == want or f" {want} " in f" {t} " for t in _arg_texts(call, world))


def gpsr_score(row: dict[str, Any], plan: Plan | None, world: PlaceMap,
               covered: set[str]) -> dict[str, Any]:
    """Action-sequence match and slot recall of one GPSR command. A reference move to where
    the robot already is ("find a cup in the hallway ... give it to Robin in the hallway") is
    left out, as the planner leaves it out."""
    expected = []
    here = None
    for step in row["expected_steps"]:
        if step["action"] == "go":
            if step.get("arg") == here:
                continue
            here = step.get("arg")
        elif step["action"] in {"guide", "follow"}:
            here = None
        expected.append(step["action"])
    got = [GPSR_ACTION.get(c.skill, c.skill) for c in plan.calls] if plan else []
    slots = []
    for slot in row["slots"]:
        kind = slot["kind"]
        if kind not in PLACE_SLOTS | OBJECT_SLOTS | NAME_SLOTS:
            continue
        value = slot["value"]
        carriers = {s["action"] for s in row["expected_steps"]
                    if s.get("arg") and _words(value) and _words(value) in _words(s["arg"])}
        if not carriers or value.lower() not in row["text"].lower():
            continue
        hit = bool(plan) and any(
            GPSR_ACTION.get(c.skill) in carriers and _has(c, world, value)
            for c in (plan.calls if plan else [])
        )
        slots.append(hit)
    return {"match": got == expected, "covered": set(expected) <= covered, "slots": slots,
            "expected": expected, "got": got}


def huric_score(row: dict[str, Any], plan: Plan | None, world: PlaceMap) -> list[dict[str, Any]]:
    """For each command frame: whether the plan does its action with its theme and goal."""
    out = []
    calls = plan.calls if plan else []
    for frame in row["frames"]:
        name = frame["frame"]
        if name in HURIC_STATEMENTS:
            continue
        types = {e["type"] for e in frame["elements"]}
        covered = name in HURIC_ACTIONS and not (name == "Motion" and "Goal" not in types)
        ok = False
        if covered and calls:
            skills = [c.skill for c in calls]
            at = 0
            ok = True
            for need in HURIC_ACTIONS[name]:
                nxt = next((i for i in range(at, len(skills)) if skills[i] in need), None)
                if nxt is None:
                    ok = False
                    break
                at = nxt
            for el in frame["elements"]:
                head = (el.get("head") or "").lower()
                if el["type"] not in HURIC_ELEMENTS or not head or head in PRONOUNS:
                    continue
                if not any(_has(c, world, head) or any(head in t.split() for t in
                                                       _arg_texts(c, world)) for c in calls):
                    ok = False
        out.append({"frame": name, "covered": covered, "ok": ok})
    return out


def _pct(values: list[bool]) -> float | None:
    return sum(values) / len(values) if values else None


def _timing(latencies: list[float], model_latencies: list[float]) -> dict[str, float | None]:
    """Latency figures of one corpus half: every command, and those the model planned."""
    return {
        "latency_p50_s": _quantile(latencies, 0.5),
        "latency_p95_s": _quantile(latencies, 0.95),
        "latency_mean_s": statistics.mean(latencies) if latencies else None,
        "model_latency_p50_s": _quantile(model_latencies, 0.5),
        "model_latency_p95_s": _quantile(model_latencies, 0.95),
    }


def _quantile(values: list[float], q: float) -> float | None:
    if not values:
        return None
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]


def _source(backend: PlanBackend) -> str:
    """Who planned the last command: ``rules`` or ``model`` (the backend's name otherwise)."""
    return getattr(backend, "last_source", None) or backend.name


def run_corpus(kind: str, rows: list[dict[str, Any]], backend: PlanBackend,
               skills: SkillLibrary, world_for: Any, keep_failures: bool = True,
               label: str = "") -> dict[str, Any]:
    """Plan every command of ``rows`` (GPSR or HuRIC); the figures and, if kept, failures."""
    covered = {GPSR_ACTION[s.name] for s in skills if s.name in GPSR_ACTION}
    latencies: list[float] = []
    model_latencies: list[float] = []
    valid: list[bool] = []
    refused = 0
    sources: Counter[str] = Counter()
    gpsr_rows: list[dict[str, Any]] = []
    frames: list[dict[str, Any]] = []
    by_type: dict[str, list[bool]] = defaultdict(list)
    failures: list[dict[str, Any]] = []
    attempts: Counter[int] = Counter()
    for row in rows:
        text = row["text"] if kind == "gpsr" else row["sentence"]
        world = world_for(row)
        planner = Planner(backend, skills, world)
        began = time.perf_counter()
        plan: Plan | None = None
        error = None
        if hasattr(backend, "last_source"):
            backend.last_source = "none"  # refused by the reading: no backend planned it
        try:
            plan = planner.plan(text)
        except InputError as exc:
            refused += 1
            error = f"refused: {exc}"
        except ErrandError as exc:
            error = str(exc)
        latencies.append(time.perf_counter() - began)
        if _source(backend) == "model":
            model_latencies.append(latencies[-1])
        valid.append(plan is not None)
        if len(valid) % 10 == 0:
            print(f"  {backend.name} {kind} {label}: {len(valid)}/{len(rows)}", file=sys.stderr,
                  flush=True)
        if plan is not None:
            attempts[plan.attempts] += 1
        sources[_source(backend)] += 1
        if kind == "gpsr":
            score = gpsr_score(row, plan, world, covered)
            gpsr_rows.append(score)
            if score["covered"]:
                by_type[row["cmd_type"]].append(score["match"])
            bad = not score["match"] or not all(score["slots"])
        else:
            scores = huric_score(row, plan, world)
            frames.extend(scores)
            bad = any(s["covered"] and not s["ok"] for s in scores)
        if bad and keep_failures and len(failures) < 40:
            failures.append({"text": text, "steps": plan.steps if plan else None,
                             "error": error,
                             **({"expected": gpsr_rows[-1]["expected"],
                                 "got": gpsr_rows[-1]["got"]} if kind == "gpsr" else
                                {"frames": [f["frame"] for f in row["frames"]]})})
    result: dict[str, Any] = {
        "commands": len(rows),
        "validity": _pct(valid),
        "refused_unknown_place": refused,
        "attempts": dict(sorted(attempts.items())),
        "planned_by": dict(sources),
        **_timing(latencies, model_latencies),
    }
    if kind == "gpsr":
        cov = [r for r in gpsr_rows if r["covered"]]
        result.update({
            "covered_commands": len(cov),
            "validity_covered": _pct([v for v, r in zip(valid, gpsr_rows, strict=True)
                                      if r["covered"]]),
            "action_match": _pct([r["match"] for r in gpsr_rows]),
            "action_match_covered": _pct([r["match"] for r in cov]),
            "slot_recall": _pct([s for r in gpsr_rows for s in r["slots"]]),
            "slot_recall_covered": _pct([s for r in cov for s in r["slots"]]),
            "action_match_by_type": {k: _pct(v) for k, v in sorted(by_type.items())},
        })
    else:
        cov = [f for f in frames if f["covered"]]
        result.update({
            "frames": len(frames),
            "covered_frames": len(cov),
            "frame_coverage": _pct([f["ok"] for f in cov]),
            "frame_coverage_all": _pct([f["ok"] for f in frames]),
            "uncovered_frames": dict(Counter(f["frame"] for f in frames if not f["covered"])),
        })
    if keep_failures:
        result["failures"] = failures
    return result


# ------------------------------------------------------------------ the people corpus

HERE_SKILLS = {"open", "close", "place"}
"""Skills whose argument-less call acts on what is where the robot is."""
_TOKEN = re.compile(r"^(?P<skill>[a-z_]+)(?::(?P<arg>[^?]+))?(?P<optional>\?)?$")


def _token(token: str) -> tuple[str, str | None, bool]:
    """A corpus token ``skill``, ``skill:ARG``, either ending in ``?`` (optional)."""
    match = _TOKEN.match(token)
    if match is None:
        raise ValueError(f"bad expect token {token!r}")
    return match["skill"], match["arg"], bool(match["optional"])


def _values(call: Call, world: PlaceMap) -> list[str]:
    """A call's argument values, ``@user@`` as a place read as the world's user place."""
    return [world.user_place if key == "place" and value == "@user@" else value
            for key, value in call.args.items()]


def token_matches(token: str, call: Call, world: PlaceMap) -> bool:
    """Whether ``call`` is the call ``token`` asks for (its skill, and its ARG if given).

    ARG: a place symbol must be the call's place; a ``@variable@`` one of its arguments; any
    other word must occur in one of its argument values (case-insensitive). An ``open``,
    ``close`` or ``place`` call with no argument at all ("Open it", "Place it") acts on what is
    where the robot is, and matches a word ARG.
    """
    skill, arg, _ = _token(token)
    if call.skill != skill:
        return False
    if arg is None:
        return True
    if not call.args and skill in HERE_SKILLS and not arg.startswith(("/", "@")):
        return True
    values = _values(call, world)
    if arg.startswith("/"):
        place = call.args.get("place")
        if place == "@user@":
            place = world.user_place
        return place is not None and place.lower() == arg.lower()
    if arg.startswith("@"):
        return any(arg in value for value in values)
    return any(arg.lower() in value.lower() for value in values)


def calls_match(tokens: list[str], calls: list[Call], world: PlaceMap) -> bool:
    """Whether ``calls`` are ``tokens`` in order, each optional token there or not."""
    memo: dict[tuple[int, int], bool] = {}

    def walk(i: int, j: int) -> bool:
        if (i, j) in memo:
            return memo[(i, j)]
        if i == len(tokens):
            found = j == len(calls)
        else:
            optional = _token(tokens[i])[2]
            found = (optional and walk(i + 1, j)) or (
                j < len(calls) and token_matches(tokens[i], calls[j], world) and walk(i + 1, j + 1))
        memo[(i, j)] = found
        return found

    return walk(0, 0)


_TO_SOMEONE = {"pass", "greet", "say", "follow", "guide", "answer"}
"""Skills that act on the person in front of the robot."""


def _without_find_before_pick(calls: list[Call], things: bool = True,
                              people: bool = True) -> list[Call]:
    """``calls`` without each ``find`` directly followed by a ``pick`` of the same thing
    (``things``), and each ``find_person`` directly followed by a call that acts on that person
    (a hand-over, a greeting, a message, following, guiding; ``people``): looking for the milk
    and picking it up is picking it up (``pick`` looks for its object itself), and finding Ken
    and handing him the cup is handing Ken the cup, so the two plans do the same errand."""
    out: list[Call] = []
    calls = list(calls)
    for i, c in enumerate(calls):
        after = calls[i + 1] if i + 1 < len(calls) else None
        if things and after is not None and c.skill == "find" and after.skill == "pick" and \
                list(c.args.values()) == list(after.args.values()):
            continue
        if people and after is not None and c.skill == "find_person" and \
                after.skill in _TO_SOMEONE and \
                after.args.get("person") in (None, c.args.get("person")):
            # "Follow them" after finding Mum follows Mum
            calls[i + 1] = Call(after.skill, {**after.args, "person": c.args["person"]},
                                after.step)
            continue
        out.append(c)
    return out


def people_outcome(row: dict[str, Any], plan: Plan | None, world: PlaceMap) -> tuple[str, str]:
    """The outcome of one people row and why: right, honest_refusal, over_refusal or wrong."""
    refuse = row["expect"] == "refuse"
    need = int(row.get("not_done", 0))
    if plan is None:
        if refuse or need:
            return "honest_refusal", "no plan"
        return "over_refusal", "no plan for a doable errand"
    listed = len(getattr(plan, "not_done", None) or [])
    if refuse:
        if listed:
            return "honest_refusal", "planned the rest and listed what is not done"
        return "wrong", "planned an errand that cannot be done, nothing listed as not done"
    readings = [row["expect"], *row.get("alt", [])]
    # each fold on its own too: a row may write the find_person it expects, not the find
    forms = [plan.calls, *(_without_find_before_pick(plan.calls, things, people)
                           for things, people in ((True, True), (True, False), (False, True)))]
    if not any(calls_match(tokens, form, world) for tokens in readings for form in forms):
        return "wrong", "calls differ"
    if need:
        if listed >= need:
            return "right", ""
        if listed:
            return "wrong", f"{need - listed} not-doable part(s) silently dropped"
        return "wrong", "not-doable part silently dropped"
    if listed:
        return "over_refusal", "calls right, but lists parts as not done"
    return "right", ""


def _show_call(call: Call) -> str:
    args = ",".join(call.args.values())
    return f"{call.skill}:{args}" if args else call.skill


def run_people(rows: list[dict[str, Any]], backend: PlanBackend, skills: SkillLibrary,
               worlds: dict[str, PlaceMap], keep_failures: bool = True,
               label: str = "") -> dict[str, Any]:
    """Plan every people row in its world; outcome counts, latency, who planned, failures."""
    planners = {name: Planner(backend, skills, world) for name, world in worlds.items()}
    outcomes: Counter[str] = Counter()
    wrong_why: Counter[str] = Counter()
    sources: Counter[str] = Counter()
    latencies: list[float] = []
    model_latencies: list[float] = []
    failures: list[dict[str, Any]] = []
    by_tag: dict[str, Counter[str]] = defaultdict(Counter)
    by_world: dict[str, Counter[str]] = defaultdict(Counter)
    for n, row in enumerate(rows, 1):
        world = worlds[row["world"]]
        plan: Plan | None = None
        error = None
        if hasattr(backend, "last_source"):
            backend.last_source = "none"  # refused by the reading: no backend planned it
        began = time.perf_counter()
        try:
            plan = planners[row["world"]].plan(row["text"])
        except (PlanError, InputError) as exc:
            error = f"{type(exc).__name__}: {exc}"
        except ErrandError as exc:  # any other refusal of the errand counts as no plan
            error = f"{type(exc).__name__}: {exc}"
        latencies.append(time.perf_counter() - began)
        if _source(backend) == "model":
            model_latencies.append(latencies[-1])
        sources[_source(backend)] += 1
        outcome, why = people_outcome(row, plan, world)
        outcomes[outcome] += 1
        by_world[row["world"]][outcome] += 1
        for tag in row["tags"]:
            by_tag[tag][outcome] += 1
        if outcome == "wrong":
            wrong_why[why] += 1
        if n % 10 == 0:
            print(f"  {backend.name} people {label}: {n}/{len(rows)}", file=sys.stderr,
                  flush=True)
        if outcome != "right" and keep_failures:
            failures.append({
                "id": row["id"], "world": row["world"], "text": row["text"],
                "outcome": outcome, "why": why,
                "expected": row["expect"], "alt": row.get("alt", []),
                "not_done_expected": row.get("not_done", 0),
                "got": ([_show_call(c) for c in plan.calls] if plan else None),
                "steps": plan.steps if plan else None,
                "not_done": ([{"text": d.text, "reason": d.reason}
                              for d in getattr(plan, "not_done", None) or []] if plan else None),
                "error": error,
            })
    total = len(rows)
    result: dict[str, Any] = {
        "commands": total,
        **{o: outcomes[o] for o in OUTCOMES},
        **{f"{o}_pct": (outcomes[o] / total if total else None) for o in OUTCOMES},
        "right_or_honest_pct": ((outcomes["right"] + outcomes["honest_refusal"]) / total
                                if total else None),
        "wrong_why": dict(wrong_why),
        "planned_by": dict(sources),
        **_timing(latencies, model_latencies),
        "by_world": {w: dict(c) for w, c in sorted(by_world.items())},
        "by_tag": {t: dict(c) for t, c in sorted(by_tag.items())},
    }
    if keep_failures:
        result["failures"] = failures
    return result


# ------------------------------------------------------------------ running and reporting


def make_backend(name: str) -> PlanBackend:
    """The backend called ``name`` (see the module docstring)."""
    if name == "rules":
        return RulesOnly()
    model = LocalPlanner(LocalModel(n_ctx=2048))
    return RulesFirst(model) if name == "local" else model


def _git() -> dict[str, Any]:
    """The checkout's commit and whether its working tree has changes."""
    root = Path(__file__).resolve().parents[1]

    def git(*args: str) -> str | None:
        try:
            return subprocess.run(["git", "-C", str(root), *args], capture_output=True,
                                  text=True, timeout=20, check=True).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return None

    status = git("status", "--porcelain")
    return {"commit": git("rev-parse", "HEAD"),
            "dirty": None if status is None else bool(status)}


def _fmt(value: float | None) -> str:
    return "-" if value is None else f"{value:.1%}"


def _secs(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def print_tables(results: dict[str, Any], corpora: list[str]) -> None:
    """The GPSR/HuRIC table and the people table, one line per backend, corpus and half."""
    if any(c in corpora for c in ("gpsr", "huric")):
        print(f"{'backend':8} {'corpus':6} {'half':8} {'n':>4} {'valid':>7} {'actions':>8} "
              f"{'slots':>7} {'frames':>7} {'p50 s':>6} {'p95 s':>6} {'rules':>6} {'model':>6}")
        for name, r in results.items():
            for corpus in ("gpsr", "huric"):
                for half in HALVES if corpus in r else ():
                    c = r[corpus][half]
                    print(f"{name:8} {corpus:6} {half:8} {c['commands']:>4} "
                          f"{_fmt(c['validity']):>7} {_fmt(c.get('action_match_covered')):>8} "
                          f"{_fmt(c.get('slot_recall_covered')):>7} "
                          f"{_fmt(c.get('frame_coverage')):>7} {_secs(c['latency_p50_s']):>6} "
                          f"{_secs(c['latency_p95_s']):>6} {c['planned_by'].get('rules', 0):>6} "
                          f"{c['planned_by'].get('model', 0):>6}")
    for kind in (c for c in PEOPLE_FILES if c in corpora):
        print()
        print(f"{'backend':8} {kind:8} {'n':>4} {'right':>12} {'honest ref.':>12} "
              f"{'over-ref.':>12} {'WRONG':>12} {'right|hon.':>10} {'p50 s':>6} {'p95 s':>6} "
              f"{'rules':>6} {'model':>6}")
        for name, r in results.items():
            for half in HALVES if kind in r else ():
                c = r[kind][half]

                def cell(outcome: str, c: dict[str, Any] = c) -> str:
                    return f"{c[outcome]} ({_fmt(c[outcome + '_pct'])})"

                print(f"{name:8} {half:8} {c['commands']:>4} {cell('right'):>12} "
                      f"{cell('honest_refusal'):>12} {cell('over_refusal'):>12} "
                      f"{cell('wrong'):>12} {_fmt(c['right_or_honest_pct']):>10} "
                      f"{_secs(c['latency_p50_s']):>6} {_secs(c['latency_p95_s']):>6} "
                      f"{c['planned_by'].get('rules', 0):>6} {c['planned_by'].get('model', 0):>6}")
        for name, r in results.items():
            if kind not in r:
                continue
            parts = []
            for half in HALVES:
                c = r[kind][half]
                parts.append(f"{half} {c['wrong']}/{c['commands']} ({_fmt(c['wrong_pct'])})")
            print(f"*** SILENTLY WRONG plans ({name}, {kind}): {'; '.join(parts)} ***")


def print_failures(results: dict[str, Any], corpora: list[str], halves: tuple[str, ...]) -> None:
    """Each non-right people row (and each GPSR/HuRIC failure) of ``halves``."""
    for name, r in results.items():
        for half in halves:
            for kind in (c for c in PEOPLE_FILES if c in corpora and c in r):
                fails = r[kind][half].get("failures", [])
                print(f"\n== {name} {kind} {half}: {len(fails)} not right ==")
                for f in fails:
                    print(f"{f['id']} [{f['outcome']}: {f['why']}] {f['text']}")
                    want = f["expected"]
                    need = f["not_done_expected"]
                    print(f"    expected: {want if want == 'refuse' else ' '.join(want)}"
                          f"{f' (not_done {need})' if need else ''}")
                    for alt in f["alt"]:
                        print(f"         or: {' '.join(alt)}")
                    if f["got"] is None:
                        print(f"    got: no plan: {f['error']}")
                    else:
                        print(f"    got: {' '.join(f['got'])}")
                        if f["not_done"]:
                            listed = "; ".join(f"{d['text']} ({d['reason']})"
                                               for d in f["not_done"])
                            print(f"    not_done: {listed}")
            for corpus in ("gpsr", "huric"):
                if corpus not in corpora or corpus not in r:
                    continue
                fails = r[corpus][half].get("failures", [])
                print(f"\n== {name} {corpus} {half}: {len(fails)} failures (first 40) ==")
                for f in fails:
                    print(f"- {f['text']}")
                    if corpus == "gpsr":
                        print(f"    expected: {f['expected']}  got: {f['got']}")
                    else:
                        print(f"    frames: {f['frames']}")
                    print(f"    steps: {f['steps']}" if f["steps"] else f"    error: {f['error']}")


def main() -> int:
    """Run the benchmark and print the tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--limit", type=int, default=None,
                        help="commands per half of each corpus, sampled with --seed (0: every "
                             "command; default 50 per half of GPSR and HuRIC, every people row)")
    parser.add_argument("--seed", type=int, default=0, help="sample seed")
    parser.add_argument("--backend", default="local", choices=["local", "rules", "model", "all"])
    parser.add_argument("--corpus", default=",".join(CORPORA),
                        help="comma-separated corpora: gpsr, huric, people, people2, people3, "
                             "people4, people5, people6, people7 (default all)")
    parser.add_argument("--failures", action="store_true",
                        help="print every dev-half row that is not right")
    parser.add_argument("--show-held-out", action="store_true",
                        help="also keep and print held-out rows' texts (do not tune on them)")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "plan.json"))
    args = parser.parse_args()
    corpora = [c.strip() for c in args.corpus.split(",") if c.strip()]
    unknown = sorted(set(corpora) - set(CORPORA))
    if unknown or not corpora:
        parser.error(f"unknown corpus {', '.join(unknown) or '(none)'}; "
                     f"choose from {', '.join(CORPORA)}")
    skills = SkillLibrary.builtin()
    tmp = Path(tempfile.mkdtemp(prefix="plan-bench-"))
    samples: dict[str, dict[str, list[dict[str, Any]]]] = {}
    arena: PlaceMap | None = None
    if "gpsr" in corpora:
        gpsr_all = read_jsonl(GPSR)
        limit = 50 if args.limit is None else args.limit
        samples["gpsr"] = {h: sample(rows, limit, f"{args.seed}:gpsr:{h}")
                           for h, rows in split(gpsr_all, "text").items()}
        arena = gpsr_world(gpsr_all, tmp)
    if "huric" in corpora:
        limit = 50 if args.limit is None else args.limit
        samples["huric"] = {h: sample(rows, limit, f"{args.seed}:huric:{h}")
                            for h, rows in split(read_jsonl(HURIC), "sentence").items()}
    people_worlds: dict[str, PlaceMap] = {}
    for kind in (c for c in PEOPLE_FILES if c in corpora):
        limit = 0 if args.limit is None else args.limit
        samples[kind] = {h: sample(rows, limit, f"{args.seed}:{kind}:{h}")
                         for h, rows in split(read_jsonl(PEOPLE_FILES[kind]), "text").items()}
        people_worlds = {"eng2": PlaceMap.named("eng2"), "home": PlaceMap.load(HOME)}
    huric_worlds: dict[str, PlaceMap] = {}

    def huric_for(row: dict[str, Any]) -> PlaceMap:
        key = str(row["id"])
        if key not in huric_worlds:
            huric_worlds[key] = huric_world(row, tmp)
        return huric_worlds[key]

    def gpsr_for(row: dict[str, Any]) -> PlaceMap:
        assert arena is not None
        return arena

    runners: dict[str, Callable[..., dict[str, Any]]] = {
        "gpsr": lambda rows, backend, keep, label: run_corpus(
            "gpsr", rows, backend, skills, gpsr_for, keep, label),
        "huric": lambda rows, backend, keep, label: run_corpus(
            "huric", rows, backend, skills, huric_for, keep, label),
        **{kind: (lambda rows, backend, keep, label: run_people(
            rows, backend, skills, people_worlds, keep, label)) for kind in PEOPLE_FILES},
    }
    names = ["rules", "local", "model"] if args.backend == "all" else [args.backend]
    load_before = os.getloadavg()
    results: dict[str, Any] = {}
    for name in names:
        backend = make_backend(name)
        began = time.perf_counter()
        backend.start()
        results[name] = {"start_s": time.perf_counter() - began}
        for corpus in corpora:
            results[name][corpus] = {
                half: runners[corpus](samples[corpus][half], backend,
                                      half == "dev" or args.show_held_out, half)
                for half in HALVES
            }
    report = {
        "machine": {"cores": os.cpu_count(), "python": platform.python_version(),
                    "platform": platform.platform(), "load_before": load_before,
                    "load_after": os.getloadavg(), "git": _git()},
        "split": "sha256(text utf-8)[0] % 2 == 0: dev, else held-out",
        "sample": {"seed": args.seed, "limit_per_half": args.limit,
                   **{c: {h: len(samples[c][h]) for h in HALVES} for c in corpora}},
        "skills": skills.names(),
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "backends": results,
    }
    print_tables(results, corpora)
    for name, by_corpus in results.items():
        for corpus in corpora:
            for half in HALVES:
                figures = by_corpus.get(corpus, {}).get(half, {})
                if figures.get("model_latency_p50_s") is not None:
                    print(f"{name} {corpus} {half}: model-planned "
                          f"{figures['planned_by'].get('model', 0)}, p50 "
                          f"{figures['model_latency_p50_s']:.2f} s, p95 "
                          f"{figures['model_latency_p95_s']:.2f} s")
    if args.failures:
        print_failures(results, corpora, HALVES if args.show_held_out else ("dev",))
    print(f"peak RSS {report['peak_rss_mb']:.0f} MB; load {load_before[0]:.1f} -> "
          f"{report['machine']['load_after'][0]:.1f} on {os.cpu_count()} cores; "
          f"git {report['machine']['git']['commit']}"
          f"{' (working tree has changes)' if report['machine']['git']['dirty'] else ''}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2, default=str), encoding="utf-8")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
