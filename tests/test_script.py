import json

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
