"""Local model speed: where the seconds of one model-planned command go.

    .venv/bin/python benchmarks/model_speed.py [--configs old:1,old:2,new:1,new:2,new:auto]
                                               [--limit N] [--label NAME]

Plans 32 commands of the sort the deterministic parser may not read (polite, rambling, several
clauses; written for this benchmark) with ``LocalPlanner(LocalModel(...)).plan_steps`` alone, the
request built as ``errandbot.planner.checker.Planner`` builds it (built-in skills, the eng2 places
the command mentions, its variables). Configurations: ``old:T`` is the planner as it was (grammar
over the whole vocabulary, every token decoded alone, T threads), ``new:T`` the current one with T
threads, ``new:auto`` the default (threads adapt to the load). Each gets its own model and one
warm-up plan (it evaluates the whole few-shot prefix; shown apart); then the configurations take
turns command by command, so that they share the load of a machine other jobs use. Per command:
total seconds, prompt tokens (and how many were evaluated, the rest coming from the cache),
generated tokens (and how many were dictated "Part:" lines), seconds in prompt evaluation, in
choosing tokens (``_pick`` and the grammar) and in decoding, the threads used, the plan. Prints a
table per configuration, a summary (medians, 95th percentiles) and the plans that differ from the
first configuration's; writes ``benchmarks/results/model_speed.json`` (under ``runs[LABEL]``,
other labels kept) with the load average before and after and the core count. The paper's two
errands are checked to plan exactly.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from errandbot.places import PlaceMap
from errandbot.planner.base import PlanRequest
from errandbot.planner.checker import action_specs, place_names
from errandbot.planner.local import LocalModel, LocalPlanner
from errandbot.skills import SkillLibrary
from errandbot.template import Template

RESULTS = Path(__file__).parent / "results" / "model_speed.json"

PAPER = {
    "Go to the Subway and buy @food@.": ["Go to the Subway", "Buy @food@"],
    "Go to the fridge and give me @drink@.": [
        "Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass",
    ],
}

COMMANDS = [
    *PAPER,
    "I'd like you to head over to the Subway and get me @food@, please",
    "Could you check whether the fridge has milk and bring some to my desk",
    "Would you mind going to the printer and picking up my printouts?",
    "Please swing by the 3F kitchen, grab @drink@ and take it to Inaba's desk",
    "Hey robot, when you get a chance, pop over to the Subway and order @food@ for me",
    "If it's not too much trouble, fetch @snack@ from the fridge and leave it on the table",
    "Can you go to the microwave, see if anything is inside, and tell me what you find",
    "Head to room 31A, say good morning to everyone, then come back to the lab",
    "I need @document@ from the printer; please deliver it to Nakanishi's desk",
    "Go over to the sink and check whether there are any clean cups",
    "Could you kindly open the fridge, take out @drink@ and close it again",
    "Please find my @item@ somewhere in the lab and bring it back to me",
    "Run down to the Subway, buy @food@ and @drink@, and bring both to my desk",
    "Tell Inoue at Inoue's desk that the meeting starts at three",
    "Pick up the empty bottles from the table and throw them in the trash box in 73B2",
    "Would you be so kind as to go to the TV desk and look for the remote",
    "When you are free, go to the 7F mini kitchen and get me a cup of coffee",
    "Grab @snack@ from the counter, then go to Kurotobi's desk and hand it over",
    "Visit the microwave and tell me whether it is empty",
    "Please take @parcel@ from my desk to the entrance of room 31A",
    "I'm thirsty, could you bring me @drink@ from the refrigerator?",
    "Go to the fridge, see what drinks there are, and report back to me",
    "Hello! Please go to the Subway register and pay for @food@",
    "Could you wait at the 2F elevator hall and greet the visitors",
    "Take this cup to the sink and put it down there",
    "Please go to the table, find @object@, pick it up and put it on the counter",
    "My hands are full, so please go to the door of room 73B2 and open it",
    "Quickly go to the printer in 73A3, collect @document@ and bring it here",
    "Ask Inaba at Inaba's desk whether he wants @drink@, then come back and tell me",
    "Bring @food@ from the Subway to Inaba's desk and say enjoy your meal",
]
"""Written for this benchmark (none comes from the corpora)."""

WARM_UP = "Please go to the kitchen and say hello to whoever is there"

FIELDS = ("total_s", "prompt_s", "grammar_s", "decode_s")


def request(instruction: str, skills: SkillLibrary, world: PlaceMap) -> PlanRequest:
    """The request ``Planner.plan`` would send the backend for ``instruction``."""
    return PlanRequest(
        instruction=instruction.strip(),
        variables=list(Template.parse(instruction).variables),
        actions=action_specs(skills),
        places=place_names(world, instruction),
    )


def p95(values: list[float]) -> float:
    """The 95th percentile (nearest rank)."""
    ordered = sorted(values)
    return ordered[max(0, math.ceil(0.95 * len(ordered)) - 1)]


def plan_one(planner: LocalPlanner, instruction: str, skills: SkillLibrary,
             world: PlaceMap) -> dict[str, Any]:
    """Plan one command and return its figures and steps."""
    began = time.perf_counter()
    try:
        steps: list[str] | None = planner.plan_steps(request(instruction, skills, world))
        error = None
    except Exception as exc:  # noqa: BLE001 - a failed plan is a figure, not a crash
        steps, error = None, f"{type(exc).__name__}: {exc}"
    wall = time.perf_counter() - began
    row: dict[str, Any] = {"instruction": instruction, "wall_s": wall, "steps": steps}
    row.update(asdict(planner.model.last_stats))
    if error:
        row["error"] = error
    return row


@dataclass(frozen=True)
class Config:
    """One way of running the model: ``old`` is the planner as it was before candidate tokens,
    dictated "Part:" lines and adaptive threads (the grammar over the whole vocabulary, every
    token decoded alone, a fixed thread count); ``new`` is the default."""

    spec: str

    @property
    def new(self) -> bool:
        return self.spec.split(":")[0] == "new"

    @property
    def threads(self) -> int | None:
        count = self.spec.split(":")[1]
        return None if count == "auto" else int(count)

    def planner(self) -> LocalPlanner:
        model = LocalModel(n_threads=self.threads, restrict=self.new)
        model.start()
        return LocalPlanner(model, follow=self.new)


def summarize(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Medians and 95th percentiles of the timing fields."""
    return {
        f: {"p50": statistics.median(r[f] for r in rows), "p95": p95([r[f] for r in rows])}
        for f in (*FIELDS, "wall_s")
    }


def run(configs: list[Config], commands: list[str]) -> list[dict[str, Any]]:
    """Every command planned once in every configuration, the configurations taking turns
    command by command (in a rotating order), so that they share whatever load the machine
    has; one warm-up plan each first."""
    skills, world = SkillLibrary.builtin(), PlaceMap.named("eng2")
    planners: list[LocalPlanner] = []
    results: list[dict[str, Any]] = []
    for config in configs:
        began = time.perf_counter()
        planner = config.planner()
        load_s = time.perf_counter() - began
        planners.append(planner)
        results.append({"config": config.spec, "model_load_s": load_s, "commands": []})
    load_before = os.getloadavg()
    for planner, result in zip(planners, results, strict=True):
        result["warm_up"] = plan_one(planner, WARM_UP, skills, world)
    for k, instruction in enumerate(commands):
        for j in range(len(configs)):
            at = (j + k) % len(configs)
            row = plan_one(planners[at], instruction, skills, world)
            results[at]["commands"].append(row)
            print(
                f"  [{configs[at].spec:8s}] {row['wall_s']:6.2f} s  {row['prompt_tokens']:5d}/"
                f"{row['evaluated_tokens']:4d} tok  gen {row['generated_tokens']:3d}  "
                f"prompt {row['prompt_s']:5.2f}  pick {row['grammar_s']:5.2f}  decode "
                f"{row['decode_s']:5.2f}  threads {row['n_threads']}  {instruction[:44]}",
                flush=True,
            )
    load_after = os.getloadavg()
    for result in results:
        rows = result["commands"]
        result["summary"] = summarize(rows)
        result["load_before"], result["load_after"] = load_before, load_after
        result["paper_exact"] = {
            i: next(r["steps"] for r in rows if r["instruction"] == i) == s
            for i, s in PAPER.items() if i in commands
        }
    return results


def table(result: dict[str, Any]) -> str:
    """The per-command table and the summary lines of one configuration."""
    head = (f"{result['config']}  load {result['load_before'][0]:.2f} -> "
            f"{result['load_after'][0]:.2f}  (warm-up {result['warm_up']['total_s']:.1f} s, "
            f"{result['warm_up']['evaluated_tokens']} prompt tokens evaluated)")
    lines = [head, "| total s | prompt tok (evaluated) | gen tok (forced) | prompt s | pick s | "
             "decode s | threads | command | plan |", "|---|---|---|---|---|---|---|---|---|"]
    for r in result["commands"]:
        plan = " / ".join(r["steps"]) if r["steps"] else r.get("error", "")
        lines.append(
            f"| {r['total_s']:.2f} | {r['prompt_tokens']} ({r['evaluated_tokens']}) | "
            f"{r['generated_tokens']} ({r['forced_tokens']}) | {r['prompt_s']:.2f} | "
            f"{r['grammar_s']:.2f} | {r['decode_s']:.2f} | {r['n_threads']} | "
            f"{r['instruction']} | {plan} |"
        )
    s = result["summary"]
    lines.append("p50 / p95: " + ", ".join(
        f"{f} {s[f]['p50']:.2f} / {s[f]['p95']:.2f}" for f in FIELDS))
    lines.append(f"paper errands exact: {result['paper_exact']}")
    return "\n".join(lines)


def compare(results: list[dict[str, Any]]) -> str:
    """Which plans differ between the configurations, and the summary of each."""
    lines = ["| config | p50 total | p95 total | p50 prompt | p50 pick | p50 decode |",
             "|---|---|---|---|---|---|"]
    for r in results:
        s = r["summary"]
        lines.append(f"| {r['config']} | {s['total_s']['p50']:.2f} | {s['total_s']['p95']:.2f} |"
                     f" {s['prompt_s']['p50']:.2f} | {s['grammar_s']['p50']:.2f} |"
                     f" {s['decode_s']['p50']:.2f} |")
    first = results[0]
    for other in results[1:]:
        changed = [(a["instruction"], a["steps"], b["steps"])
                   for a, b in zip(first["commands"], other["commands"], strict=True)
                   if a["steps"] != b["steps"]]
        lines.append(f"plans of {other['config']} that differ from {first['config']}: "
                     f"{len(changed)} of {len(first['commands'])}")
        lines += [f"  {i}\n    {a}\n    {b}" for i, a, b in changed]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configs", default="old:1,old:2,new:1,new:2,new:auto",
                        help="comma-separated old|new:1|2|auto (auto: threads adapt to load)")
    parser.add_argument("--limit", type=int, default=0, help="plan only the first N commands")
    parser.add_argument("--label", default="current", help="the key of this run in the JSON")
    args = parser.parse_args()
    commands = COMMANDS[: args.limit] if args.limit else COMMANDS
    results = run([Config(c) for c in args.configs.split(",")], commands)
    for result in results:
        print(table(result), flush=True)
    print(compare(results))
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    data = json.loads(RESULTS.read_text()) if RESULTS.is_file() else {"runs": {}}
    data["runs"][args.label] = {
        "machine": {
            "cpu_count": os.cpu_count(),
            "platform": platform.platform(),
            "processor": platform.processor(),
            "python": platform.python_version(),
            "loadavg_at_end": os.getloadavg(),
        },
        "results": results,
    }
    RESULTS.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
