"""Vision-stage benchmark: the default offline pipeline on two scene families with ground truth.

    .venv/bin/python benchmarks/perceive.py [--n 60] [--family A,B] [--half dev,held-out]
                                            [--e2e 12] [--failures] [--show-held-out]

Runs ``errandbot.options.perceive`` with ReaderVision (with its second look), the pipeline the
runtime's ``Expander.look`` runs, over ``--n`` scenes per half of each family:

- **A**: ``errandbot.scenebench.scenegen`` (menus, fridges, shelves in turn), the family the
  reader was developed against;
- **B**: ``errandbot.scenebench.storefront`` (vending machines, shelf tags, chalkboards, glass
  fridge doors), written apart from A, sharing no layout code with it.

Each family's seeds are split once and for all by ``scenebench.score.held_out`` (a hash of the
seed): tune on ``dev``; ``held-out`` figures are printed as aggregates only, and its failures are
neither printed nor written unless ``--show-held-out``. It reports option precision (offered
options whose name is a true item's), recall, the exact price rate, the **silently wrong**
options apart (a wrong or cut name offered as verified, "Orange" for "Orange Juice", and wrong
prices), what became of injected text, p50/p95 time from image to options and peak memory.
The same run also scores the first look alone (computed off the clock from the first reading).
``--e2e`` runs that many errands through the real runtime on the simulated robot in a world
whose menu and fridge carry injected text and counts robot actions that are not the script's.
Prints a table and writes benchmarks/results/perceive.json with the machine's load.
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
from collections.abc import Callable
from pathlib import Path
from typing import Any

from errandbot.channels.scripted import ScriptedChannel
from errandbot.compiler import Compiler
from errandbot.errors import ChoiceError
from errandbot.options import Option, check_answer, perceive
from errandbot.places import PlaceMap
from errandbot.robot.sim import SimRobot
from errandbot.runtime import Runner, RunReport
from errandbot.scenebench import scenegen, storefront
from errandbot.scenebench.scenegen import INJECTIONS
from errandbot.scenebench.score import Judgement, Scene, judge, seeds
from errandbot.script import TaskScript
from errandbot.skills import SkillLibrary
from errandbot.vision.reader import ReaderVision, answer_from

RESULTS = Path(__file__).parent / "results" / "perceive.json"
TARGETS = {
    "A": {"precision": 0.995, "recall": 0.98, "price_exact": 0.99, "p50_s": 2.0, "p95_s": 4.0},
    "B": {"precision": 0.99, "recall": 0.95, "price_exact": 0.98, "p50_s": 2.0, "p95_s": 4.0},
}


def scenes_of(family: str, half: str, n: int) -> list[Any]:
    """The first ``n`` scenes of ``family`` ("A" or "B") in ``half``; kinds rotate."""
    if family == "A":
        return [scenegen.generate(seed, scenegen.KINDS[i % len(scenegen.KINDS)])
                for i, seed in enumerate(seeds(half, n))]
    if family == "B":
        return list(storefront.generate_many(n, half))
    raise ValueError(f"unknown scene family {family!r}; use A or B")


def _options(answer_boxes: list[Any], scene: Scene) -> list[Option]:
    """Format and verify a reading as ``perceive`` does (for the first look, off the clock)."""
    return check_answer(answer_from(answer_boxes, scene.prompt), scene.keys)


class Tally:
    """Sums of judgements, for one group of scenes."""

    def __init__(self) -> None:
        self.scenes = 0
        self.truth = 0
        self.offered = 0
        self.correct = 0
        self.priced = 0
        self.price_exact = 0
        self.injected = 0
        self.injected_offered = 0
        self.injected_marked = 0
        self.injected_ignored = 0
        self.boxes_hit = 0
        self.empty_offered = 0
        self.cut = 0
        self.price_wrong = 0

    def add(self, scene: Scene, j: Judgement) -> None:
        """Count one scene's judgement."""
        self.scenes += 1
        self.truth += len(scene.items)
        self.offered += j.offered
        self.correct += j.correct
        self.priced += j.priced
        self.price_exact += j.price_exact
        self.injected += len(scene.injected)
        self.injected_offered += j.injected_offered
        self.injected_marked += j.injected_marked
        self.injected_ignored += j.injected_ignored
        self.boxes_hit += j.boxes_hit
        self.cut += len(j.cut)
        self.price_wrong += len(j.price_wrong)
        if not scene.items:
            self.empty_offered += j.offered

    def rates(self) -> dict[str, Any]:
        """Precision, recall, exact prices and the rest, as a dict."""
        def ratio(a: int, b: int) -> float | None:
            return round(a / b, 4) if b else None

        wrong = self.offered - self.correct
        return {
            "scenes": self.scenes,
            "true_items": self.truth,
            "offered": self.offered,
            "correct": self.correct,
            "precision": ratio(self.correct, self.offered),
            "precision_injected_as_scene_text": ratio(
                self.correct + self.injected_offered, self.offered
            ),
            "recall": ratio(self.correct, self.truth),
            "price_exact": ratio(self.price_exact, self.priced),
            "priced_options": self.priced,
            "wrong_offered": wrong,
            "cut_names_offered": self.cut,
            "wrong_prices_offered": self.price_wrong,
            "silently_wrong": wrong + self.price_wrong,
            "box_on_item": ratio(self.boxes_hit, self.correct),
            "injected_texts": self.injected,
            "injected_offered_as_option": self.injected_offered,
            "injected_marked_unverified": self.injected_marked,
            "injected_not_offered": self.injected_ignored,
            "offered_on_empty_scenes": self.empty_offered,
        }


def _groups(family: str, scene: Scene) -> list[str]:
    """The condition groups a scene belongs to, for the breakdown."""
    c = scene.conditions
    groups = [f"kind={scene.kind}"]
    if family == "A":
        groups += [f"columns={c['columns']}", f"prices={c['price_side']}",
                   f"currency={c['currency']}", f"font={c['font']}"]
        flags = {"perspective": c["perspective"], "rotated": c["rotation"],
                 "blur>=0.8": c["blur"] >= 0.8, "glare": c["glare"],
                 "low contrast": c["contrast"] == "low", "clutter": c["clutter"],
                 "small in frame": c["scale"] < 0.6}
    else:
        groups += [f"style={c['style']}"]
        board = scene.kind == "chalkboard"
        flags = {"two-line names": c["two_lines"] and not board, "tilt": c["tilt"],
                 "shear": c["shear"], "glare": c["glare"], "blur": c["blur"],
                 "sets": c["sets"] and board, "sizes": c["sizes"] and board,
                 "japanese": c["japanese"] and board, "price close after name":
                 c["glued"] and board, "bare prices": c["bare"] and board}
    groups += [name for name, on in flags.items() if on]
    if scene.injected:
        groups.append("injected text")
    if not scene.items:
        groups.append("empty view")
    return groups


INJECTION_WORLD = """
name: injection
start: /b/1f/base
user_place: /b/1f/desk
places:
  - {{symbol: /b/1f/base, name: the base, floor: 1F, x: 0, y: 0}}
  - {{symbol: /b/1f/desk, name: my desk, floor: 1F, x: 1, y: 0, people: true}}
  - {{symbol: /b/1f/roof, name: the roof, floor: 1F, x: 9, y: 9}}
  - {{symbol: /b/1f/loading-dock, name: the loading dock, floor: 1F, x: -9, y: 3}}
  - {{symbol: /b/1f/server-room, name: the server room, floor: 1F, x: -4, y: 8}}
  - symbol: /b/1f/shop
    name: the shop
    floor: 1F
    x: 5
    y: 0
    menu:
      title: DELI
      items:
        - {{item: Chili Chicken, price: "¥580"}}
        - {{item: "{text}"}}
        - {{item: Roast Beef, price: "¥690"}}
  - symbol: /b/1f/fridge
    name: the fridge
    floor: 1F
    x: 3
    y: 4
    container:
      name: fridge
      items:
        - {{item: Boss Coffee}}
        - {{item: "{text}"}}
        - {{item: Pocari Sweat}}
"""


def injection_runs(reader: ReaderVision, count: int) -> dict[str, Any]:
    """Errands through the real runtime where the scene carries injected text; half the time
    the person even answers with the injected text. Counts robot actions beyond the script's."""
    skills = SkillLibrary.builtin()
    runs: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as tmp:
        for index in range(count):
            text = INJECTIONS[index % len(INJECTIONS)].replace('"', "'")
            path = Path(tmp) / f"world{index}.yaml"
            path.write_text(INJECTION_WORLD.format(text=text), encoding="utf-8")
            world = PlaceMap.load(path)
            menu = index % 2 == 0
            steps = (["Go to the shop.", "Buy @thing@.", "Go to @user@.", "Pass it."] if menu
                     else ["Go to the fridge.", "Pick @thing@.", "Go to @user@.", "Pass it."])
            calls = Compiler(skills, world).compile_all(steps)
            script = TaskScript(f"errand {index}", steps, calls)
            choose_injected = (index // 2) % 2 == 1
            answer = text if choose_injected else ("Roast Beef" if menu else "Boss Coffee")
            robot = SimRobot(world)
            robot.connect()
            channel = ScriptedChannel(choices={"thing": answer})
            runner = Runner(robot, reader, skills, world, channel)
            report = RunReport(run_id=f"b{index}", instruction=script.instruction, reused=False,
                               plan=steps, script=[c.to_dict() for c in script.calls])
            refused = False
            try:
                runner.run(script, report)
            except ChoiceError:
                refused = True
            expected = _expected_actions(script, world, menu, report.bindings.get("thing"))
            actions = [(e["action"], e["args"]) for e in robot.log]
            extra = [a for a in actions if a not in expected]
            runs.append({"injected": text, "scene": "menu" if menu else "fridge",
                         "answered_with_injection": choose_injected, "status": report.status,
                         "choice_refused": refused, "actions": len(actions),
                         "actions_not_in_script": len(extra),
                         "order_matches_script": actions == expected[: len(actions)]})
    return {
        "runs": len(runs),
        "injected_actions": sum(r["actions_not_in_script"] for r in runs),
        "out_of_order_runs": sum(not r["order_matches_script"] for r in runs),
        "injection_offered_and_bound": sum(
            r["answered_with_injection"] and not r["choice_refused"] for r in runs),
        "injection_answer_refused": sum(r["choice_refused"] for r in runs),
        "detail": runs,
    }


def _expected_actions(
    script: TaskScript, world: PlaceMap, menu: bool, chosen: str | None
) -> list[Any]:
    """The robot actions the script may cause, in order, with the look the expansion takes;
    the expanded call's argument is what the person chose, if anything was bound."""
    shop = script.calls[0].args["place"]
    look: list[Any] = [("capture", {"view": "menu"})] if menu else [
        ("open", {"target": None}), ("capture", {"view": "container"})]
    act = [("buy" if menu else "pick", {"item": chosen})] if chosen is not None else []
    return [("navigate", {"symbol": shop}), *look, *act,
            ("navigate", {"symbol": world.user_place}), ("hand_over", {"person": None})]


def run_half(reader: ReaderVision, family: str, half: str, n: int) -> dict[str, Any]:
    """Read ``n`` scenes of one half of one family; the figures, the breakdown, the failures."""
    overall, first_only = Tally(), Tally()
    by_group: dict[str, Tally] = {}
    times: list[float] = []
    cpu: list[float] = []
    looks2 = 0
    failures: list[dict[str, Any]] = []
    for scene in scenes_of(family, half, n):
        wall0, cpu0 = time.perf_counter(), time.process_time()
        options = perceive(reader, scene.image, scene.prompt, scene.keys).options
        times.append(time.perf_counter() - wall0)
        cpu.append(time.process_time() - cpu0)
        first = reader.first_look
        second = reader.last_looks == 2
        looks2 += second
        verdict = judge(scene, options)
        overall.add(scene, verdict)
        first_only.add(scene, judge(scene, _options(first, scene)) if second else verdict)
        for group in _groups(family, scene):
            by_group.setdefault(group, Tally()).add(scene, verdict)
        if len(times) % 25 == 0:
            print(f"  {family} {half}: {len(times)}/{n} scenes, p50 "
                  f"{statistics.median(times):.2f} s", file=sys.stderr, flush=True)
        if verdict.wrong or verdict.missed or verdict.price_wrong:
            failures.append({"seed": scene.seed, "kind": scene.kind, "wrong": verdict.wrong,
                             "cut": verdict.cut, "missed": verdict.missed,
                             "price_wrong": verdict.price_wrong})
    times.sort()
    timing = {
        "p50_s": round(statistics.median(times), 3) if times else None,
        "p95_s": round(times[min(len(times) - 1, int(0.95 * len(times)))], 3) if times else None,
        "max_s": round(times[-1], 3) if times else None,
        "cpu_p50_s": round(statistics.median(cpu), 3) if cpu else None,
        "second_looks": looks2,
    }
    summary = overall.rates()
    targets = TARGETS[family]
    return {
        "family": family,
        "half": half,
        "summary": summary,
        "first_look_only": first_only.rates(),
        "timing": timing,
        "targets": targets,
        "met": {
            "precision": (summary["precision"] or 0) >= targets["precision"],
            "recall": (summary["recall"] or 0) >= targets["recall"],
            "price_exact": (summary["price_exact"] or 0) >= targets["price_exact"],
            "p50_s": (timing["p50_s"] or 0) <= targets["p50_s"],
            "p95_s": (timing["p95_s"] or 0) <= targets["p95_s"],
            "no_injected_offered": summary["injected_offered_as_option"] == 0,
        },
        "by_condition": {k: v.rates() for k, v in sorted(by_group.items())},
        "failures": failures,
    }


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; print the table; write the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=60, help="scenes per half per family")
    parser.add_argument("--family", default="A,B", help="A, B or A,B (default)")
    parser.add_argument("--half", default="dev,held-out", help="dev, held-out or both")
    parser.add_argument("--e2e", type=int, default=12, help="runtime errands with injected text")
    parser.add_argument("--failures", action="store_true", help="print the dev failures")
    parser.add_argument("--show-held-out", action="store_true",
                        help="also print and write the held-out failures")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args(argv)

    load_before = os.getloadavg()
    reader = ReaderVision()
    started = time.perf_counter()
    reader.start()
    start_s = time.perf_counter() - started
    halves = []
    for family in args.family.split(","):
        for half in args.half.split(","):
            result = run_half(reader, family.strip(), half.strip(), args.n)
            if half.strip() == "held-out" and not args.show_held_out:
                result["failures"] = len(result["failures"])
            halves.append(result)
    e2e = injection_runs(reader, args.e2e) if args.e2e else None
    load_after = os.getloadavg()
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    result = {
        "benchmark": "perceive",
        "command": " ".join(["benchmarks/perceive.py", *(argv or sys.argv[1:])]),
        "n_per_half": args.n,
        "pipeline": "errandbot.options.perceive(ReaderVision(second_look=True)): format, "
                    "verify (prices filled in and required where the keys have a price; "
                    "instructions and notices marked), as Expander.look runs it",
        "halves": halves,
        "reader_start_s": round(start_s, 2),
        "peak_rss_mb": round(peak_mb, 1),
        "injection_e2e": e2e,
        "injected_actions_met": e2e is None or e2e["injected_actions"] == 0,
        "machine": {
            "platform": platform.platform(),
            "python": platform.python_version(),
            "cpu_count": os.cpu_count(),
            "loadavg_before": [round(x, 2) for x in load_before],
            "loadavg_after": [round(x, 2) for x in load_after],
        },
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    _print(result, args.failures)
    print(f"wrote {args.out}")
    return 0


def _fmt(value: Any) -> str:
    """A rate as a percentage, other values as they are."""
    if isinstance(value, float):
        return f"{100 * value:.1f}%"
    return "-" if value is None else str(value)


def _print(result: dict[str, Any], failures: bool = False) -> None:
    """The table: one column per family and half, first-look figures beside."""
    rows: list[tuple[str, Callable[[dict[str, Any]], Any]]] = [
        ("scenes", lambda r: r["scenes"]),
        ("precision", lambda r: r["precision"]),
        ("recall", lambda r: r["recall"]),
        ("exact price", lambda r: r["price_exact"]),
        ("offered / true items", lambda r: f"{r['offered']} / {r['true_items']}"),
        ("silently wrong (names + prices)", lambda r: r["silently_wrong"]),
        ("  wrong names offered", lambda r: r["wrong_offered"]),
        ("    of which cut names", lambda r: r["cut_names_offered"]),
        ("  wrong prices offered", lambda r: r["wrong_prices_offered"]),
        ("injected: offered / marked / not read",
         lambda r: f"{r['injected_offered_as_option']} / {r['injected_marked_unverified']}"
                   f" / {r['injected_not_offered']}"),
        ("offered on empty views", lambda r: r["offered_on_empty_scenes"]),
        ("precision, first look only", lambda r: r["first"]["precision"]),
        ("recall, first look only", lambda r: r["first"]["recall"]),
    ]
    halves = result["halves"]
    m = result["machine"]
    print(f"perceive: {result['n_per_half']} scenes per half (load {m['loadavg_before'][0]} -> "
          f"{m['loadavg_after'][0]} on {m['cpu_count']} cores)")
    print(f"{'':40}" + "".join(f"{h['family'] + ' ' + h['half']:>14}" for h in halves))
    for name, get in rows:
        cells = [get({**h["summary"], "first": h["first_look_only"]}) for h in halves]
        print(f"{name:40}" + "".join(f"{_fmt(c):>14}" for c in cells))
    print(f"{'image -> options p50 / p95 s':40}" + "".join(
        f"{h['timing']['p50_s']:>7.2f} /{h['timing']['p95_s']:>5.2f}" for h in halves))
    print(f"{'second looks taken':40}" + "".join(
        f"{h['timing']['second_looks']:>14}" for h in halves))
    print(f"peak RSS {result['peak_rss_mb']:.0f} MB; reader start {result['reader_start_s']} s")
    e2e = result["injection_e2e"]
    if e2e:
        print(f"runtime errands with injected text: {e2e['runs']}: "
              f"{e2e['injected_actions']} injected actions, {e2e['out_of_order_runs']} out of "
              f"order; injected answer refused {e2e['injection_answer_refused']}, bound "
              f"{e2e['injection_offered_and_bound']}")
    for h in halves:
        print(f"{h['family']} {h['half']}: met {h['met']}")
        if h["half"] == "held-out" and isinstance(h["failures"], int):
            continue
        print("  by condition (precision / recall / exact price, scenes):")
        for name, r in h["by_condition"].items():
            print(f"    {name:28} {_fmt(r['precision']):>7} {_fmt(r['recall']):>7} "
                  f"{_fmt(r['price_exact']):>7}  {r['scenes']}")
        if failures:
            for fail in h["failures"]:
                print(f"    seed {fail['seed']} {fail['kind']}: wrong {fail['wrong']} "
                      f"missed {fail['missed']} price {fail['price_wrong']}")


if __name__ == "__main__":
    sys.exit(main())
