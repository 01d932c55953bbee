"""Taps benchmark: what a person has to do per errand, over a scripted week of errands.

    .venv/bin/python benchmarks/taps.py [--out benchmarks/results/taps.json]

Three people (ken, ann, inoue) send a week of errands through the one errand flow
(``errandbot.errands``) on the real default offline parts: the parser plans, the real embedder
recalls, the simulated robot moves and photographs, the offline OCR reader reads the menu and
the fridge, SQLite stores. The week has the paper's two errands ("Go to the Subway and buy
@food@.", "Go to the fridge and give me @drink@.") and fourteen others, new ones and the same
ones again in the same or other words (recalled), from several people. The person's answers are
scripted (``ScriptedChannel``: they approve the plan and pick their choice the moment they are
asked, so waiting is the robot's time, not the person's thinking); between days a person gives
standing approvals and turns skip-choice on for a task, counted apart as setup actions.

Reported per errand: the person's actions (the run's interventions) and the seconds the person
waited for the robot to ask (the interventions' ``waited``: from sending, or the previous action,
to the next question), plus wall time; per kind of errand the mean, min and max; and the
issue's targets (new with one variable: 2; recalled within a standing approval: 1; recalled with
the usual on the menu and skip-choice on: 0), each with whether every errand of that kind met it.
Printed, and saved as JSON.

Design decision: the kinds are read from what happened to each run (recalled or not, under which
standing approval, whether the choice was made for the person), not from labels written next to
the errands, so a recall that misses or an approval that does not apply shows in the figures.
Rejected alternative: counting channel calls in the benchmark, which would measure the script
rather than what the runs stored.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

SUBWAY = "Go to the Subway and buy @food@."
FRIDGE = "Go to the fridge and give me @drink@."


@dataclass(frozen=True)
class Errand:
    """One errand a person sends, with what they answer when asked."""

    person: str
    instruction: str
    choices: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Setup:
    """Something a person does between errands: ``approve`` the task of an instruction they
    sent (``max_price`` for a purchase), or turn ``skip`` on for it."""

    person: str
    action: str
    instruction: str
    max_price: float | None = None


Step = Errand | Setup

WEEK: list[tuple[str, list[Step]]] = [
    ("Monday", [
        Errand("ken", SUBWAY, {"food": "Chili Chicken"}),
        Errand("ken", FRIDGE, {"drink": "Georgia"}),
        Errand("ann", "Go to room 31A."),
        Errand("ann", "Bring me @drink@ from the fridge.", {"drink": "Oi Ocha"}),
        Errand("inoue", "Tell Inoue that lunch is ready."),
        Errand("inoue", "Go to the fridge and count the bottles."),
        Setup("ken", "approve", SUBWAY, 800),
        Setup("ken", "approve", FRIDGE),
    ]),
    ("Tuesday", [
        Errand("ken", SUBWAY, {"food": "Roast Beef"}),
        Errand("ken", FRIDGE, {"drink": "Georgia"}),
        Errand("ann", "Go to room 31A."),
        Errand("ann", "Buy @sandwich@ at the Subway and bring it to me.", {"sandwich": "Egg"}),
        Errand("inoue", "Go to the fridge and bring @drink@ to Inoue.", {"drink": "Boss"}),
        Setup("ann", "approve", "Buy @sandwich@ at the Subway and bring it to me.", 500),
    ]),
    ("Wednesday", [
        Errand("ken", FRIDGE, {"drink": "Georgia"}),
        Errand("ken", "Open the fridge."),
        Errand("ann", "Buy @sandwich@ at the Subway and bring it to me.", {"sandwich": "Egg"}),
        Errand("inoue", "Greet Professor Inaba."),
        Setup("ken", "skip", FRIDGE),
    ]),
    ("Thursday", [
        Errand("ken", FRIDGE, {"drink": "Georgia"}),
        Errand("ken", SUBWAY, {"food": "Chili Chicken"}),
        Errand("ann", "Buy @sandwich@ at the Subway and bring it to me.",
               {"sandwich": "Chili Chicken"}),  # ¥580, above ann's ¥500
        Errand("inoue", "Go to the 3F kitchen."),
        Errand("inoue", "Bring @drink@ to Professor Inaba.", {"drink": "Pocari"}),
    ]),
    ("Friday", [
        Errand("ken", FRIDGE, {"drink": "Georgia"}),
        Errand("ann", "Go to room 31A."),
        Errand("ann", "Get me @food@ from the Subway.", {"food": "BLT"}),
        Errand("inoue", "Go to Inoue's desk and say hello."),
        Errand("inoue", "Go to the combustible trash box."),
    ]),
]
"""The scripted week: the paper's two errands and fourteen others, three people."""

TARGETS = {
    "new, 1 variable": 2,
    "recalled, standing approval": 1,
    "recalled, standing approval, the usual chosen unasked": 0,
}
"""The issue's targets: the person's actions per errand of each kind."""


def kind_of(report: Any, record: Any, done: list[Any], variables: list[str]) -> str:
    """The kind of an errand from what happened to its run."""
    recall = record.recall or {}
    usual = any(v in report.bindings for v in variables) and not any(
        d.kind in ("choose", "type") for d in done)
    if not record.reused:
        base = "new"
    elif recall.get("standing_approval") is not None:
        base = "recalled, standing approval"
        if any(d.kind == "approve" for d in done):
            base += ", asked at a price above its limit"
    else:
        base = "recalled"
    if usual and variables:
        return f"{base}, the usual chosen unasked"
    if base in ("new", "recalled"):
        vars_ = len(variables)
        return f"{base}, {'no' if vars_ == 0 else vars_} variable{'s' if vars_ != 1 else ''}"
    return base


def run_week(workdir: Path) -> dict[str, Any]:
    """Send the week's errands and return the figures."""
    os.environ["ERRANDBOT_DATA_DIR"] = str(workdir / "data")
    from errandbot import errands
    from errandbot.app import App
    from errandbot.channels.scripted import ScriptedChannel
    from errandbot.config import Config
    from errandbot.interventions import summary
    from errandbot.template import USER
    from errandbot.usual import Usuals

    app = App(Config(), db=str(workdir / "errandbot.sqlite3"))
    tasks: dict[tuple[str, str], int] = {}
    rows: list[dict[str, Any]] = []
    setup: list[dict[str, Any]] = []
    for day, steps in WEEK:
        for step in steps:
            if isinstance(step, Setup):
                task_id = tasks[(step.person, step.instruction)]
                if step.action == "approve":
                    errands.approve_task(app, step.person, task_id, step.max_price)
                else:
                    Usuals(app.database).set_skip(step.person, task_id, True)
                setup.append({"day": day, "person": step.person, "action": step.action,
                              "task_id": task_id, "instruction": step.instruction,
                              "max_price": step.max_price, "actions": 1})
                continue
            channel = ScriptedChannel(approve=True, choices=step.choices)
            started = time.perf_counter()
            report = errands.errand(app, step.instruction, channel, None, {},
                                    person=step.person)
            wall = time.perf_counter() - started
            record = app.runs.get(report.run_id)
            if record.task_id is not None:
                tasks[(step.person, step.instruction)] = record.task_id
            done = app.runs.interventions(report.run_id)
            variables = [v for v in record.task_script().variables if v != USER]
            effort = summary(done)
            rows.append({
                "day": day, "person": step.person, "instruction": step.instruction,
                "run_id": report.run_id, "status": str(report.status), "error": report.error,
                "kind": kind_of(report, record, done, variables), "variables": variables,
                "bindings": report.bindings, "actions": effort["count"],
                "action_kinds": [d.kind for d in done], "waiting_s": effort["waiting_s"],
                "wall_s": round(wall, 3),
            })
    app.database.close()
    return {"errands": rows, "setup": setup}


def figures(result: dict[str, Any]) -> dict[str, Any]:
    """Per kind: count, mean/min/max actions and mean waiting; the targets met or not."""
    kinds: dict[str, list[dict[str, Any]]] = {}
    for row in result["errands"]:
        kinds.setdefault(row["kind"], []).append(row)
    per_kind = {}
    for kind, rows in sorted(kinds.items()):
        actions = [r["actions"] for r in rows]
        per_kind[kind] = {
            "errands": len(rows), "actions_mean": round(statistics.mean(actions), 2),
            "actions_min": min(actions), "actions_max": max(actions),
            "waiting_s_mean": round(statistics.mean(r["waiting_s"] for r in rows), 3),
            "wall_s_mean": round(statistics.mean(r["wall_s"] for r in rows), 3),
        }
    targets = {}
    for kind, target in TARGETS.items():
        got = [r["actions"] for r in kinds.get(kind, [])]
        targets[kind] = {"target": target, "errands": len(got), "actions": got,
                         "met": bool(got) and all(a == target for a in got)}
    errands = result["errands"]
    return {
        "per_kind": per_kind, "targets": targets,
        "total": {"errands": len(errands),
                  "actions": sum(r["actions"] for r in errands),
                  "setup_actions": sum(s["actions"] for s in result["setup"]),
                  "actions_per_errand": round(statistics.mean(r["actions"] for r in errands), 3),
                  "waiting_s_per_errand": round(statistics.mean(r["waiting_s"]
                                                                for r in errands), 3),
                  "failed": [r["run_id"] for r in errands if r["status"] != "succeeded"]},
    }


def main(argv: list[str] | None = None) -> int:
    """Run the week, print the figures and save them."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "taps.json"))
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="errandbot-taps-") as tmp:
        load = os.getloadavg()
        result = run_week(Path(tmp))
    result["figures"] = figures(result)
    result["machine"] = {"cpus": os.cpu_count(), "load_before": [round(x, 2) for x in load],
                         "load_after": [round(x, 2) for x in os.getloadavg()]}
    for row in result["errands"]:
        print(f"{row['day']:9} {row['person']:6} {row['actions']} "
              f"{'+'.join(row['action_kinds']) or '-':22} wait {row['waiting_s']:6.2f}s  "
              f"{row['kind']:55} {row['instruction']}")
    print()
    for kind, fig in result["figures"]["per_kind"].items():
        print(f"{kind:58} n={fig['errands']:2}  actions {fig['actions_mean']:.2f} "
              f"[{fig['actions_min']}-{fig['actions_max']}]  wait {fig['waiting_s_mean']:.2f}s")
    print()
    for kind, t in result["figures"]["targets"].items():
        print(f"target {kind}: {t['target']}  got {t['actions']}  "
              f"{'met' if t['met'] else 'NOT MET'}")
    total = result["figures"]["total"]
    print(f"\n{total['errands']} errands, {total['actions']} actions "
          f"({total['actions_per_errand']} per errand) + {total['setup_actions']} setup; "
          f"waiting {total['waiting_s_per_errand']} s per errand; failed: {total['failed']}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, ensure_ascii=False, indent=2))
    print(f"saved {out}", file=sys.stderr)
    return 0 if all(t["met"] for t in result["figures"]["targets"].values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
