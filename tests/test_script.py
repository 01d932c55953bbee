import json

import pytest

from errandbot.errors import InputError
from errandbot.planner.base import NotDone
from errandbot.script import Call, TaskScript, eus_string
from errandbot.skills import SkillLibrary


def _subway() -> TaskScript:
    return TaskScript(
        instruction="Go to the Subway and buy @food@.",
        plan=["Go to the Subway", "Buy @food@"],
        calls=[
            Call("go_to", {"place": "/eng2/2f/subway-front"}, "Go to the Subway"),
            Call("buy", {"item": "@food@"}, "Buy @food@"),
        ],
    )


def test_json_round_trip_is_equal():
    script = _subway()
    data = json.loads(script.to_json())
    assert data["version"] == 1
    assert data["variables"] == ["food"]
    assert TaskScript.from_dict(data) == script


def test_eus_export_in_the_papers_style():
    eus = _subway().to_eus(SkillLibrary.builtin())
    forms = [line for line in eus.splitlines() if not line.startswith(";;")]
    assert forms == ['(send *ri* :go-to "/eng2/2f/subway-front")', '(send *ri* :buy "@food@")']


def test_eus_receiver_is_configurable_and_no_arg_forms():
    script = TaskScript("x", ["Pass"], [Call("pass", {}, "Pass")])
    assert "(send *robot* :pass)" in script.to_eus(SkillLibrary.builtin(), "*robot*")


def test_eus_strings_cannot_break_out():
    hostile = '") (unix:system "rm -rf /'
    literal = eus_string(hostile)
    assert literal == '"\\") (unix:system \\"rm -rf /"'
    assert eus_string("a\\b") == '"a\\\\b"'
    assert "\n" not in eus_string("line\nbreak")


def test_comment_lines_cannot_smuggle_code():
    script = TaskScript("buy\n(unix:system \"rm\")", ["Go"], [])
    eus = script.to_eus(SkillLibrary.builtin())
    assert all(line.startswith(";;") for line in eus.splitlines())


def _washing() -> TaskScript:
    return TaskScript(
        instruction="Go to the kitchen on 7F and wash the dishes",
        plan=["Go to the kitchen on 7F"],
        calls=[Call("go_to", {"place": "/eng2/7f/mini-kitchen-A-inside"},
                    "Go to the kitchen on 7F")],
        not_done=[NotDone("wash the dishes", "no skill washes things")],
    )


def test_not_done_round_trips_through_json():
    script = _washing()
    data = json.loads(script.to_json())
    assert data["not_done"] == [{"text": "wash the dishes", "reason": "no skill washes things"}]
    back = TaskScript.from_dict(data)
    assert back == script
    assert back.not_done == [NotDone("wash the dishes", "no skill washes things")]


def test_not_done_is_taken_as_json_too():
    script = TaskScript("x", ["Pass"], [Call("pass", {}, "Pass")],
                        not_done=[{"text": "wait there", "reason": "no skill waits"}])
    assert script.not_done == [NotDone("wait there", "no skill waits")]


def test_a_script_without_not_done_loads_and_is_written_as_before():
    old = {"version": 1, "instruction": "x", "plan": ["Pass"], "variables": [],
           "calls": [{"skill": "pass", "args": {}, "step": "Pass"}]}
    script = TaskScript.from_dict(old)
    assert script.not_done == []
    assert script.to_dict() == old
    assert "not_done" not in _subway().to_dict()


def test_a_malformed_not_done_is_refused():
    data = _washing().to_dict()
    data["not_done"] = [{"reason": "no text"}]
    with pytest.raises(InputError, match="malformed task script"):
        TaskScript.from_dict(data)
    data["not_done"] = ["wash"]
    with pytest.raises(InputError, match="malformed task script"):
        TaskScript.from_dict(data)


def test_the_eus_export_says_what_is_not_done_in_a_comment():
    script = _washing()
    script.not_done.append(NotDone('") (unix:system "rm', "line\nbreak"))
    eus = script.to_eus(SkillLibrary.builtin())
    assert ";; not done: wash the dishes (no skill washes things)" in eus
    forms = [line for line in eus.splitlines() if not line.startswith(";;")]
    assert forms == ['(send *ri* :go-to "/eng2/7f/mini-kitchen-A-inside")']
