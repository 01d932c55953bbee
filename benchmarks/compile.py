"""Step compiler benchmark: GPSR-derived steps in three phrasings each, and HuRIC frames.

    .venv/bin/python benchmarks/compile.py [--limit N]

Prints a table and writes benchmarks/results/compile.json. The step phrasings below were written
for this benchmark; the corpora supply only the actions and their arguments (GPSR) and the
commands' frames and semantic maps (HuRIC).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).parent))

from worlds import GPSR, HURIC, gpsr_world, huric_world, read_jsonl  # noqa: E402

from errandbot.compiler import Compiler  # noqa: E402
from errandbot.errors import CompileError  # noqa: E402
from errandbot.places import PlaceMap  # noqa: E402
from errandbot.script import Call  # noqa: E402
from errandbot.skills import SkillLibrary  # noqa: E402

SAY_TEXT = {"<count>": "the number", "<object>": "the name of the object",
            "<info>": "what you found out", "<greeting>": "hello"}

PHRASINGS: dict[str, list[str]] = {
    "go": ["Go to the {a}", "Head over to the {a}", "Navigate to the {a}"],
    "go_operator": ["Go back to the operator", "Return to me", "Come back to the operator"],
    "find": ["Find the {a}", "Look for the {a}", "Search for the {a}"],
    "find_person": ["Find {p}", "Look for {p}", "Locate {p}"],
    "pick": ["Pick up the {a}", "Grab the {a}", "Take the {a}"],
    "place": ["Put it on the {a}", "Place it on the {a}", "Set it down on the {a}"],
    "pass": ["Give it to {p}", "Hand it to {p}", "Deliver it to {p}"],
    "say": ["Say {a}", "Tell them {a}", "Announce {a}"],
    "observe": ["Observe the {a}", "Identify the {a}", "Look at the {a}"],
    "count": ["Count the {a}", "Count how many {a} there are", "Tell me how many {a} there are"],
    "follow": ["Follow them to the {a}", "Follow the person to the {a}",
               "Follow the person into the {a}"],
    "follow_none": ["Follow them", "Follow the person", "Follow {p}"],
    "guide": ["Guide them to the {a}", "Lead the person to the {a}", "Escort them to the {a}"],
    "answer": ["Answer the {a}", "Respond to the {a}", "Answer a question"],
}
GPSR_SKILL = {"go": "go_to", "find": "find", "find_person": "find_person", "pick": "pick",
              "place": "place", "pass": "pass", "say": "say", "observe": "observe",
              "count": "count", "follow": "follow", "guide": "guide", "answer": "answer"}
HURIC_SKILL = {"Motion": "go_to", "Arriving": "go_to", "Locating": "find", "Taking": "pick",
               "Closure": "open",
               "Manipulation": "pick", "Placing": "place", "Releasing": "place",
               "Bringing": "bring", "Cotheme": "follow", "Inspecting": "observe",
               "Perception_active": "observe", "Giving": "pass"}
HURIC_UNCOVERED = {"Change_operational_state", "Attaching", "Change_direction"}
HURIC_SKIP = {"Being_located", "Being_in_category"}


def _person(arg: str) -> str:
    if arg[:1].isupper():
        return arg
    if arg.startswith("wearing") or arg.startswith("person "):
        return f"the person {arg}" if arg.startswith("wearing") else f"the {arg}"
    return f"the {arg}"


def gpsr_cases(rows: list[dict[str, Any]], world: PlaceMap) -> list[dict[str, Any]]:
    """(step, expected skill, expected argument check) for every expected step, 3 phrasings."""
    cases = []
    for row in rows:
        for step in row["expected_steps"]:
            action, arg = step["action"], step.get("arg")
            key = action
            if action == "go" and arg == "operator":
                key = "go_operator"
            if action == "follow" and not arg:
                key = "follow_none"
            if action == "say":
                arg = SAY_TEXT.get(arg, arg)
            for template in PHRASINGS[key]:
                text = template.format(a=arg, p=_person(arg or "person"))
                cases.append({"step": text, "skill": GPSR_SKILL[action], "action": action,
                              "arg": arg, "id": row["id"]})
    return cases


def _norm(text: str | None) -> str:
    words = (text or "").lower().split()
    return " ".join(w for w in words if w not in {"the", "a", "an", "person", "persons"})


def gpsr_args_ok(call: Call, case: dict[str, Any], world: PlaceMap) -> bool:
    """Whether the call's arguments carry the step's argument."""
    action, arg = case["action"], case["arg"]
    if action in {"go", "guide", "follow"}:
        if not arg:
            return "place" not in call.args
        want = "@user@" if arg == "operator" else world.resolve(arg).symbol
        return call.args.get("place") == want
    if action == "answer":
        return True
    value = next(iter(call.args.values()), "") if call.args else ""
    if action in {"find_person", "pass"}:
        value = call.args.get("person", "")
    return _norm(arg) in _norm(value)


def huric_cases(rows: list[dict[str, Any]], directory: Path) -> list[dict[str, Any]]:
    """One step per frame: the frame's words of the sentence, from its verb to its last element."""
    cases = []
    for row in rows:
        sentence = row["sentence"]
        world = None
        for frame in row["frames"]:
            if frame["frame"] in HURIC_SKIP:
                continue
            spans = [(sentence.find(frame["lu"]), frame["lu"])]
            for el in frame["elements"]:
                if el["type"] == "Agent" or el["text"].lower() in {"you", "me", "i"}:
                    continue
                spans.append((sentence.find(el["text"]), el["text"]))
            if any(pos < 0 for pos, _ in spans):
                continue
            start = min(pos for pos, _ in spans)
            end = max(pos + len(text) for pos, text in spans)
            step = sentence[start:end]
            order = start
            if world is None:
                world = huric_world(row, directory)
            skill = HURIC_SKILL.get(frame["frame"])
            types = {el["type"] for el in frame["elements"]}
            accept = {skill} if skill else set()
            if frame["frame"] == "Motion" and "Goal" not in types:
                skill, accept = None, set()        # relative motion ("go forward"): not covered
            if frame["frame"] == "Bringing" and "Goal" not in types:
                accept = {"bring", "pick"}
            if frame["frame"] == "Giving":
                accept = {"pass", "bring"}
            if frame["frame"] == "Closure":
                skill = "close" if frame["lu"] in {"close", "lower"} else "open"
                accept = {skill}
            names = {n.lower() for e in row["semantic_map"] for n in e["names"]}
            missing = [el["head"] for el in frame["elements"]
                       if el["type"] == "Goal" and el.get("head")
                       and el["head"].lower() not in {"here", "there", "me"}
                       and not any(el["head"].lower() in n.split() for n in names)]
            cases.append({"step": step, "frame": frame["frame"], "world": world,
                          "skill": skill, "accept": accept, "unknown_goal": bool(missing),
                          "elements": frame["elements"], "id": row["id"], "row": row["id"],
                          "order": order})
    return cases


def huric_args_ok(call: Call, case: dict[str, Any]) -> bool:
    """Theme head in the object argument; a Goal's head among the chosen place's names."""
    world: PlaceMap = case["world"]
    for el in case["elements"]:
        head = (el.get("head") or "").lower()
        if not head or el["type"] == "Agent":
            continue
        if el["type"] == "Theme" and case["skill"] in {"pick", "bring", "place"}:
            if head not in " ".join(call.args.values()).lower() and head not in {"it", "them"}:
                return False
        if el["type"] == "Goal" and "place" in call.args and call.args["place"].startswith("/"):
            place = world.get(call.args["place"])
            names = " ".join([place.name, *place.aliases]).lower()
            if head not in names:
                return False
    return True


def run(cases: list[dict[str, Any]], compiler_for: Any, check: Any) -> dict[str, Any]:
    """Compile every case; count skill and argument accuracy, refusals, invented symbols."""
    skills = SkillLibrary.builtin()
    latencies: list[float] = []
    stats = {"steps": 0, "skill_ok": 0, "args_ok": 0, "covered": 0, "refused_ok": 0,
             "uncovered": 0, "refused_wrongly": 0, "invented": 0}
    failures: list[dict[str, Any]] = []
    previous: list[Call] = []
    last_row = None
    for case in cases:
        compiler: Compiler = compiler_for(case)
        symbols = {p.symbol for p in compiler.world.places()}
        if case.get("row") != last_row:
            previous, last_row = [], case.get("row")
        t0 = time.perf_counter()
        try:
            call: Call | None = compiler.compile(case["step"], previous if "row" in case else ())
            reason = None
        except CompileError as exc:
            call, reason = None, exc.reason
        latencies.append((time.perf_counter() - t0) * 1000)
        if call is not None:
            previous.append(call)
        stats["steps"] += 1
        if call is not None:
            if call.skill not in skills:
                stats["invented"] += 1
            for name, value in call.args.items():
                if skills.get(call.skill).param(name).kind == "place" and value not in symbols \
                        and not value.startswith("@"):
                    stats["invented"] += 1
        if case["skill"] is None or case.get("unknown_goal"):
            stats["uncovered"] += 1
            ok = call is None
            stats["refused_ok"] += ok
            if not ok and len(failures) < 40:
                failures.append({"step": case["step"], "want": "refusal", "got": call.to_dict()
                                 if call else reason})
            continue
        stats["covered"] += 1
        if call is not None and call.skill in case.get("accept", {case["skill"]}):
            stats["skill_ok"] += 1
            if check(call, case):
                stats["args_ok"] += 1
            elif len(failures) < 25:
                failures.append({"step": case["step"], "got": call.to_dict(), "why": "args"})
        else:
            stats["refused_wrongly"] += call is None
            if len(failures) < 25:
                failures.append({"step": case["step"], "want": case["skill"],
                                 "got": call.to_dict() if call else reason})
    latencies.sort()
    covered = max(stats["covered"], 1)
    return {
        **stats,
        "skill_accuracy": stats["skill_ok"] / covered,
        "argument_accuracy": stats["args_ok"] / max(stats["skill_ok"], 1),
        "correct_refusals": stats["refused_ok"] / max(stats["uncovered"], 1),
        "p50_ms": statistics.median(latencies) if latencies else None,
        "p95_ms": latencies[int(0.95 * (len(latencies) - 1))] if latencies else None,
        "failures": failures,
    }


def main() -> int:
    """Run both corpora and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--limit", type=int, default=None, help="commands per corpus")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "compile.json"))
    args = parser.parse_args()
    skills = SkillLibrary.builtin()
    gpsr_rows = read_jsonl(GPSR)[: args.limit]
    huric_rows = read_jsonl(HURIC)[: args.limit]
    tmp = Path(tempfile.mkdtemp(prefix="compile-bench-"))
    world = gpsr_world(gpsr_rows, tmp)
    gpsr_compiler = Compiler(skills, world)
    gpsr = run(gpsr_cases(gpsr_rows, world), lambda case: gpsr_compiler,
               lambda call, case: gpsr_args_ok(call, case, world))
    compilers: dict[int, Compiler] = {}

    def huric_compiler(case: dict[str, Any]) -> Compiler:
        key = id(case["world"])
        if key not in compilers:
            compilers[key] = Compiler(skills, case["world"])
        return compilers[key]

    cases = sorted(huric_cases(huric_rows, tmp), key=lambda c: (c["row"], c["order"]))
    huric = run(cases, huric_compiler, huric_args_ok)
    result = {
        "machine": {"cores": os.cpu_count(), "python": platform.python_version(),
                    "load": os.getloadavg()},
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "gpsr": gpsr, "huric": huric,
    }
    print(f"{'corpus':8} {'steps':>6} {'skill':>7} {'args':>7} {'refusals':>9} "
          f"{'invented':>8} {'p50 ms':>7} {'p95 ms':>7}")
    for name, r in (("GPSR", gpsr), ("HuRIC", huric)):
        print(f"{name:8} {r['steps']:>6} {r['skill_accuracy']:>7.1%} {r['argument_accuracy']:>7.1%}"
              f" {r['correct_refusals']:>9.1%} {r['invented']:>8} {r['p50_ms']:>7.3f}"
              f" {r['p95_ms']:>7.3f}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2, default=str), encoding="utf-8")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
