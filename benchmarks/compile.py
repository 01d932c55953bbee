"""Step compiler benchmark: GPSR-derived steps in three phrasings each, and HuRIC frames.

    .venv/bin/python benchmarks/compile.py [--limit N] [--failures]

Prints a table, HuRIC by frame (frames no skill covers are named so, and counted only as
refusals), a confusion list of the failures, and writes benchmarks/results/compile.json. The
step phrasings below were written for this benchmark; the corpora supply only the actions and
their arguments (GPSR) and the commands' frames and semantic maps (HuRIC).
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import platform
import re
import resource
import statistics
import sys
import tempfile
import time
from collections import Counter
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


# Words that stand for the speaker, the robot or the listener: they mark no argument of a step.
PARTICIPANTS = {"you", "me", "i", "us", "'s", "yourself", "robot"}
# Elements that carry the object a skill acts on, and the frames whose skills resolve a pronoun
# object from an earlier step (place, open, close and pass act on what is held or here, and
# take "it" literally).
OBJECT_ELEMENTS = {"Theme", "Sought_entity", "Ground", "Entity", "Phenomenon"}
RESOLVING_FRAMES = {"Bringing", "Taking", "Locating", "Inspecting", "Perception_active",
                    "Manipulation"}
PRONOUNS = {"it", "them", "one", "some", "this", "that", "these", "those", "for it"}
# HuRIC marks a few Goal heads with a function word ("to the counter at your left": head
# "the"); such a head says nothing about whether the goal is on the map.
FUNCTION_HEADS = {"the", "a", "an", "this", "that", "of", "to"}


def _span(sentence: str, texts: list[str]) -> tuple[int, int] | None:
    """The shortest stretch of the sentence holding every text as whole words.

    ``str.find`` is not enough: "it" is inside "kitchen", "here" inside "there", and a command
    can use its verb twice ("go to the bathroom take the rag go to the hall").
    """
    options = []
    for text in texts:
        found = [(m.start(), m.end()) for m in
                 re.finditer(rf"(?<![\w']){re.escape(text)}(?!\w)", sentence)]
        if not found:
            return None
        options.append(found)
    best: tuple[int, int] | None = None
    for combo in itertools.product(*options):
        start, end = min(a for a, _ in combo), max(b for _, b in combo)
        if best is None or end - start < best[1] - best[0]:
            best = (start, end)
    return best


def huric_cases(rows: list[dict[str, Any]], directory: Path) -> list[dict[str, Any]]:
    """One step per frame: the frame's words of the sentence, from its verb to its last element.

    Gold labels come from HURIC_SKILL, with these readings (each explained where it is set):
    a frame with no skill, a relative motion, a goal that is not on the map, a pronoun whose
    object no earlier step names, and a frame with two destinations are all to be refused.
    """
    cases = []
    for row in rows:
        sentence = row["sentence"]
        world = None
        antecedent = {"object": False, "place": False}
        verbs: set[int] = set()
        for frame in row["frames"]:
            if frame["frame"] in HURIC_SKIP:
                continue
            texts = [frame["lu"]] + [el["text"] for el in frame["elements"]
                                     if el["type"] != "Agent"
                                     and el["text"].lower() not in PARTICIPANTS]
            span = _span(sentence, texts)
            if span is None:
                continue
            start, end = span
            step = sentence[start:end]
            order = start
            if start in verbs and len(texts) > 1:
                # The verb is shared with an earlier frame ("go to the kitchen and then in the
                # bathroom": two Motion frames, one "go"); this frame's step is the verb with its
                # own elements.
                own = _span(sentence[start + len(frame["lu"]):], texts[1:])
                if own is not None:
                    offset = start + len(frame["lu"])
                    step = f"{frame['lu']} {sentence[offset + own[0]:offset + own[1]]}"
                    order = offset + own[0]
            verbs.add(start)
            if world is None:
                world = huric_world(row, directory)
            skill = HURIC_SKILL.get(frame["frame"])
            types = {el["type"] for el in frame["elements"]}
            accept = {skill} if skill else set()
            refusal = None
            if skill is None:
                refusal = "no skill"
            if frame["frame"] == "Motion" and "Goal" not in types:
                skill, accept = None, set()        # relative motion ("go forward"): not covered
                refusal = "relative motion"
            if frame["frame"] == "Bringing" and "Goal" not in types:
                accept = {"bring", "pick"}
            if frame["frame"] == "Giving":
                accept = {"pass", "bring"}
            if frame["frame"] == "Closure":
                # Lowering or putting blinds down closes them ("put the blinds all the way
                # down" was labelled open only because its verb is not "close").
                down = any(el["type"] == "Degree" and "down" in el["text"].split()
                           for el in frame["elements"])
                skill = "close" if frame["lu"] in {"close", "lower", "shut"} or down else "open"
                accept = {skill}
            names = {n.lower() for e in row["semantic_map"] for n in e["names"]}
            goals = [el for el in frame["elements"] if el["type"] == "Goal"]
            missing = [el["head"] for el in goals
                       if el.get("head")
                       and el["head"].lower() not in {"here", "there", "me", *FUNCTION_HEADS}
                       and not any(el["head"].lower() in n.split() for n in names)]
            # Placing and releasing put the held object down where the robot is: their Goal is
            # a text argument (the surface), not a map place, so an unmapped one is no reason
            # to refuse ("put the can in the trash" where the map has no trash).
            if frame["frame"] in {"Placing", "Releasing"}:
                missing = []
            if missing and refusal is None:
                refusal = "goal not on the map"
            # One step goes to one place: "go to the kitchen and then in the bathroom" is two
            # steps, which the planner writes; the compiler must refuse rather than pick one.
            if len(goals) > 1 and refusal is None:
                skill, accept, refusal = None, set(), "two destinations"
            # A step that says "it" / "them" / "there" with nothing before it to refer to
            # ("i need my watch find it", "take it to the restroom") cannot be compiled alone:
            # the object is in words no step carries. The right answer is the pronoun refusal.
            objects = [el for el in frame["elements"] if el["type"] in OBJECT_ELEMENTS]
            if frame["frame"] in RESOLVING_FRAMES and refusal is None and objects and all(
                    el["text"].lower() in PRONOUNS for el in objects) \
                    and not antecedent["object"]:
                skill, accept, refusal = None, set(), "pronoun with no antecedent"
            if frame["frame"] in {"Motion", "Arriving"} and refusal is None and goals and all(
                    el["text"].lower() == "there" for el in goals) and not antecedent["place"]:
                skill, accept, refusal = None, set(), "pronoun with no antecedent"
            if refusal is None:
                antecedent["object"] |= bool(objects)
                antecedent["place"] |= bool(goals)
            cases.append({"step": step, "frame": frame["frame"], "world": world,
                          "skill": skill, "accept": accept, "unknown_goal": bool(missing),
                          "refusal": refusal, "elements": frame["elements"], "id": row["id"],
                          "row": row["id"], "order": order})
    return cases


def huric_args_ok(call: Call, case: dict[str, Any]) -> bool:
    """Theme head in the object argument; a Goal's head among the chosen place's names."""
    world: PlaceMap = case["world"]
    for el in case["elements"]:
        head = (el.get("head") or "").lower()
        if not head or el["type"] == "Agent" or head in FUNCTION_HEADS:
            continue        # no head, or an annotation slip ("it" with head "to")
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
    frames: dict[str, Counter[str]] = {}
    refusals: dict[str, Counter[str]] = {}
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
        label = case.get("frame") or case.get("action", "-")
        frame = frames.setdefault(label, Counter())
        frame["steps"] += 1
        why = case.get("refusal")
        if why is not None:
            stats["uncovered"] += 1
            ok = call is None
            if why == "pronoun with no antecedent":
                ok = ok and "refers to no earlier" in (reason or "")
            stats["refused_ok"] += ok
            refusals.setdefault(why, Counter())["steps"] += 1
            refusals[why]["refused"] += ok
            frame["to refuse"] += 1
            frame["refused"] += ok
            if not ok:
                failures.append({"frame": label, "step": case["step"], "want": f"refusal ({why})",
                                 "got": call.skill if call else "refusal",
                                 "detail": call.args if call else reason})
            continue
        stats["covered"] += 1
        frame["covered"] += 1
        if call is not None and call.skill in case.get("accept", {case["skill"]}):
            stats["skill_ok"] += 1
            frame["skill ok"] += 1
            if check(call, case):
                stats["args_ok"] += 1
            else:
                failures.append({"frame": label, "step": case["step"], "want": case["skill"],
                                 "got": f"{call.skill} (wrong arguments)", "detail": call.args})
        else:
            stats["refused_wrongly"] += call is None
            failures.append({"frame": label, "step": case["step"], "want": case["skill"],
                             "got": call.skill if call else "refusal",
                             "detail": call.args if call else reason})
    latencies.sort()
    covered = max(stats["covered"], 1)
    return {
        **stats,
        "skill_accuracy": stats["skill_ok"] / covered,
        "argument_accuracy": stats["args_ok"] / max(stats["skill_ok"], 1),
        "correct_refusals": stats["refused_ok"] / max(stats["uncovered"], 1),
        "p50_ms": statistics.median(latencies) if latencies else None,
        "p95_ms": latencies[int(0.95 * (len(latencies) - 1))] if latencies else None,
        "frames": {k: dict(v) for k, v in sorted(frames.items())},
        "refusals": {k: dict(v) for k, v in sorted(refusals.items())},
        "confusion": [{"frame": f, "want": w, "got": g, "steps": n} for (f, w, g), n in
                      Counter((x["frame"], x["want"], x["got"]) for x in failures).most_common()],
        "failures": failures,
    }


def main() -> int:
    """Run both corpora and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--limit", type=int, default=None, help="commands per corpus")
    parser.add_argument("--failures", action="store_true", help="print every failed step")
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
    accepted: dict[str, set[str]] = {}
    for case in cases:
        accepted.setdefault(case["frame"], set()).update(case["accept"])
    pronouns = huric["refusals"].get("pronoun with no antecedent", {}).get("steps", 0)
    huric["skill_accuracy_if_pronoun_steps_were_misses"] = (
        huric["skill_ok"] / max(huric["covered"] + pronouns, 1))
    result = {
        "machine": {"cores": os.cpu_count(), "python": platform.python_version(),
                    "load": os.getloadavg()},
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "gpsr": gpsr, "huric": huric,
    }
    print(f"{'corpus':8} {'steps':>6} {'skill':>7} {'args':>7} {'refusals':>9} "
          f"{'invented':>8} {'p50 ms':>7} {'p95 ms':>7}")
    for name, r in (("GPSR", gpsr), ("HuRIC", huric)):
        refused = f"{r['correct_refusals']:.1%}" if r["uncovered"] else "—"
        print(f"{name:8} {r['steps']:>6} {r['skill_accuracy']:>7.1%} {r['argument_accuracy']:>7.1%}"
              f" {refused:>9} {r['invented']:>8} {r['p50_ms']:>7.3f} {r['p95_ms']:>7.3f}")
    print("\nHuRIC by frame (skill accuracy counts only frames a skill covers; the rest must be"
          " refused)")
    print(f"{'frame':26} {'skills accepted':24} {'covered':>7} {'ok':>5} {'refuse':>6}"
          f" {'refused':>7}")
    for frame, c in huric["frames"].items():
        skill = ("no skill in the library" if frame in HURIC_UNCOVERED
                 else "/".join(sorted(accepted.get(frame, ()))) or "-")
        print(f"{frame:26} {skill:24} {c.get('covered', 0):>7} {c.get('skill ok', 0):>5}"
              f" {c.get('to refuse', 0):>6} {c.get('refused', 0):>7}")
    print("HuRIC steps to refuse, by reason: " + ", ".join(
        f"{why} {c['refused']}/{c['steps']}" for why, c in huric["refusals"].items()))
    print(f"(HuRIC skill accuracy {huric['skill_accuracy_if_pronoun_steps_were_misses']:.1%} if"
          f" the {pronouns} steps whose pronoun has no antecedent counted as covered misses)")
    print("\nHuRIC confusion (frame: wanted -> got, steps)")
    for row in huric["confusion"]:
        print(f"  {row['frame']}: {row['want']} -> {row['got']}  {row['steps']}")
    if args.failures:
        for name, r in (("GPSR", gpsr), ("HuRIC", huric)):
            for f in r["failures"]:
                print(f"{name} {f['frame']}: {f['step']!r} want {f['want']}, got {f['got']}:"
                      f" {f['detail']}")
    gpsr["failures"] = gpsr["failures"][:100]
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2, default=str), encoding="utf-8")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
