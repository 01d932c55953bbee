"""Exported scripts run in the real EusLisp interpreter and record exactly the script's calls."""

import json

from errandbot.compiler import Compiler
from errandbot.places import PlaceMap
from errandbot.script import TaskScript, check_balanced
from errandbot.skills import SkillLibrary
from eus_harness import run_eus

SKILLS = SkillLibrary.builtin()


def _expected(script: TaskScript) -> list[str]:
    lines = []
    for call in script.calls:
        skill = SKILLS.get(call.skill)
        args = [call.args[p.name] for p in skill.params if p.name in call.args]
        lines.append(" ".join(["CALL", skill.eus, *[json.dumps(a) for a in args]]))
    return lines


def _script(instruction: str, steps: list[str]) -> TaskScript:
    calls = Compiler(SKILLS, PlaceMap.default()).compile_all(steps)
    return TaskScript(instruction, steps, calls)


def test_paper_errands_run_in_eus(tmp_path):
    for instruction, steps in [
        ("Go to the Subway and buy @food@.", ["Go to the Subway", "Buy @food@"]),
        ("Go to the fridge and give me @drink@.",
         ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]),
    ]:
        script = _script(instruction, steps)
        eus = script.to_eus(SKILLS)
        assert check_balanced(eus)
        assert run_eus(eus, SKILLS, tmp_path) == _expected(script)


def test_hostile_strings_stay_strings(tmp_path):
    script = _script("x", ['Say ") (unix:system "touch /tmp/errandbot-pwned") ("', "Pick @drink@"])
    eus = script.to_eus(SKILLS)
    assert check_balanced(eus)
    recorded = run_eus(eus, SKILLS, tmp_path)
    assert recorded == _expected(script)
    assert len(recorded) == 2


def test_check_balanced_ignores_strings_and_comments():
    assert check_balanced('(send *ri* :say "(((")\n;; )))\n')
    assert not check_balanced('(send *ri* :say "x"')
    assert not check_balanced("(a))")


def test_fifty_gpsr_scripts_run_in_eus(tmp_path):
    import sys
    from pathlib import Path

    bench = Path(__file__).resolve().parents[1] / "benchmarks"
    sys.path.insert(0, str(bench))
    from compile import PHRASINGS, SAY_TEXT, _person
    from worlds import gpsr_world, read_jsonl

    # the first 60 commands of the GPSR corpus, kept with the tests so a clone stands alone
    rows = read_jsonl(Path(__file__).parent / "data" / "gpsr-sample.jsonl")
    world = gpsr_world(rows, tmp_path)
    compiler = Compiler(SKILLS, world)
    scripts = []
    for row in rows:
        steps = []
        for step in row["expected_steps"]:
            action, arg = step["action"], step.get("arg")
            key = {"go": "go_operator" if arg == "operator" else "go",
                   "follow": "follow" if arg else "follow_none"}.get(action, action)
            arg = SAY_TEXT.get(arg, arg) if action == "say" else arg
            steps.append(PHRASINGS[key][row["id"] % 3].format(a=arg, p=_person(arg or "person")))
        scripts.append(TaskScript(row["text"], steps, compiler.compile_all(steps)))
    assert len(scripts) >= 50
    for script in scripts:
        eus = script.to_eus(SKILLS)
        assert check_balanced(eus)
        assert run_eus(eus, SKILLS, tmp_path) == _expected(script), script.plan
