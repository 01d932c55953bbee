"""Planner benchmark: GPSR and HuRIC commands through the checked planner.

    .venv/bin/python benchmarks/plan.py [--limit N] [--seed S] [--backend local|rules|model|all]

Prints a table and writes benchmarks/results/plan.json. Each corpus gets a world built from its
own place names (benchmarks/worlds.py), so place resolution is measured; every plan goes through
``errandbot.planner.checker.Planner`` with the built-in skills (variables kept, steps compile,
two repairs at most). Backends: ``local`` is the default configuration (the deterministic parser,
then Gemma 3 270M for what it does not read), ``rules`` the parser alone, ``model`` the model
alone (the baseline). Nothing from the corpora is used as an example: the planner sees only the
command text and the world.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import random
import re
import resource
import statistics
import sys
import tempfile
import time
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).parent))

from worlds import GPSR, HURIC, gpsr_world, huric_world, read_jsonl  # noqa: E402

from errandbot.errors import ErrandError, InputError, PlanError  # noqa: E402
from errandbot.places import PlaceMap  # noqa: E402
from errandbot.planner.base import PlanBackend, PlanRequest  # noqa: E402
from errandbot.planner.checker import Plan, Planner  # noqa: E402
from errandbot.planner.local import LocalModel, LocalPlanner  # noqa: E402
from errandbot.planner.rules import RulesFirst, parse_plan  # noqa: E402
from errandbot.script import Call  # noqa: E402
from errandbot.skills import SkillLibrary  # noqa: E402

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

    def start(self) -> None:
        """Nothing to start."""

    def plan_steps(self, request: PlanRequest) -> list[str]:
        """The parser's plan, or ``PlanError``."""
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
    """Action-sequence match and slot recall of one GPSR command."""
    expected = [s["action"] for s in row["expected_steps"]]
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


def _quantile(values: list[float], q: float) -> float | None:
    if not values:
        return None
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]


def run_corpus(kind: str, rows: list[dict[str, Any]], backend: PlanBackend,
               skills: SkillLibrary, world_for: Any) -> dict[str, Any]:
    """Plan every command of ``rows``; the figures and a few failures."""
    covered = {GPSR_ACTION[s.name] for s in skills if s.name in GPSR_ACTION}
    latencies: list[float] = []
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
        try:
            plan = planner.plan(text)
        except InputError as exc:
            refused += 1
            error = f"refused: {exc}"
        except ErrandError as exc:
            error = str(exc)
        latencies.append(time.perf_counter() - began)
        valid.append(plan is not None)
        if len(valid) % 10 == 0:
            print(f"  {backend.name} {kind}: {len(valid)}/{len(rows)}", file=sys.stderr,
                  flush=True)
        if plan is not None:
            attempts[plan.attempts] += 1
        sources[getattr(backend, "last_source", backend.name) or backend.name] += 1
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
        if bad and len(failures) < 40:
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
        "latency_p50_s": _quantile(latencies, 0.5),
        "latency_p95_s": _quantile(latencies, 0.95),
        "latency_mean_s": statistics.mean(latencies) if latencies else None,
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
    result["failures"] = failures
    return result


def make_backend(name: str) -> PlanBackend:
    """The backend called ``name`` (see the module docstring)."""
    if name == "rules":
        return RulesOnly()
    model = LocalPlanner(LocalModel(n_ctx=2048))
    return RulesFirst(model) if name == "local" else model


def main() -> int:
    """Run the benchmark and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--limit", type=int, default=100,
                        help="commands per corpus, sampled with --seed (0: every command)")
    parser.add_argument("--seed", type=int, default=0, help="sample seed")
    parser.add_argument("--backend", default="local", choices=["local", "rules", "model", "all"])
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "plan.json"))
    args = parser.parse_args()
    skills = SkillLibrary.builtin()
    gpsr_all, huric_all = read_jsonl(GPSR), read_jsonl(HURIC)
    rng = random.Random(args.seed)
    limit = args.limit if args.limit > 0 else max(len(gpsr_all), len(huric_all))
    gpsr_rows = rng.sample(gpsr_all, min(limit, len(gpsr_all)))
    huric_rows = rng.sample(huric_all, min(limit, len(huric_all)))
    tmp = Path(tempfile.mkdtemp(prefix="plan-bench-"))
    arena = gpsr_world(gpsr_all, tmp)
    worlds: dict[str, PlaceMap] = {}

    def huric_for(row: dict[str, Any]) -> PlaceMap:
        key = str(row["id"])
        if key not in worlds:
            worlds[key] = huric_world(row, tmp)
        return worlds[key]

    names = ["rules", "local", "model"] if args.backend == "all" else [args.backend]
    load_before = os.getloadavg()
    results: dict[str, Any] = {}
    for name in names:
        backend = make_backend(name)
        began = time.perf_counter()
        backend.start()
        start_s = time.perf_counter() - began
        results[name] = {
            "start_s": start_s,
            "gpsr": run_corpus("gpsr", gpsr_rows, backend, skills, lambda row: arena),
            "huric": run_corpus("huric", huric_rows, backend, skills, huric_for),
        }
    report = {
        "machine": {"cores": os.cpu_count(), "python": platform.python_version(),
                    "load_before": load_before, "load_after": os.getloadavg()},
        "sample": {"seed": args.seed, "gpsr": len(gpsr_rows), "huric": len(huric_rows)},
        "skills": skills.names(),
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "backends": results,
    }
    header = (f"{'backend':8} {'corpus':6} {'n':>4} {'valid':>7} {'actions':>8} {'slots':>7} "
              f"{'frames':>7} {'p50 s':>6} {'p95 s':>6} {'rules':>6}")
    print(header)

    def fmt(value: float | None) -> str:
        return "-" if value is None else f"{value:.1%}"

    for name, r in results.items():
        for corpus in ("gpsr", "huric"):
            c = r[corpus]
            print(f"{name:8} {corpus:6} {c['commands']:>4} {fmt(c['validity']):>7} "
                  f"{fmt(c.get('action_match_covered')):>8} {fmt(c.get('slot_recall_covered')):>7} "
                  f"{fmt(c.get('frame_coverage')):>7} {c['latency_p50_s']:>6.2f} "
                  f"{c['latency_p95_s']:>6.2f} {c['planned_by'].get('rules', 0):>6}")
    print(f"peak RSS {report['peak_rss_mb']:.0f} MB; load {load_before[0]:.1f} -> "
          f"{report['machine']['load_after'][0]:.1f} on {os.cpu_count()} cores")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(report, indent=2, default=str), encoding="utf-8")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
