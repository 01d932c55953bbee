"""A planned report ("Say how many there are", "Say what you found") is said as what the last
look in the run found, on the simulated robot through the real planner, compiler and runtime;
never the placeholder words, and never a finding the look did not give."""

from __future__ import annotations

import pytest

from errandbot.channels.scripted import ScriptedChannel
from errandbot.places import PlaceMap
from errandbot.planner.checker import Planner
from errandbot.planner.parse import RulesFirst
from errandbot.reports import is_report, report_of
from errandbot.robot.sim import SimRobot
from errandbot.runtime import Runner, TraceEntry
from errandbot.script import TaskScript
from errandbot.skills import SkillLibrary
from errandbot.vision.scripted import ScriptedVision
from test_reading import NoModel

SKILLS = SkillLibrary.builtin()
WORLD = PlaceMap.named("eng2")


def _said(text: str) -> list[str]:
    """Plan ``text`` with the parser, run it on the simulated robot, return what it said."""
    plan = Planner(RulesFirst(NoModel()), SKILLS, WORLD, max_retries=0).plan(text)
    robot = SimRobot(WORLD)
    robot.connect()
    runner = Runner(robot, ScriptedVision(["nothing"]), SKILLS, WORLD, ScriptedChannel())
    report = runner.run(TaskScript(text, plan.steps, plan.calls))
    assert report.status == "succeeded", report.error
    return [e["args"]["text"] for e in robot.log if e["action"] == "say"]


def test_what_was_seen_is_said_not_the_placeholder() -> None:
    said = _said("open the fridge and tell me what's in there")
    assert said == ["I looked at the fridge and saw Georgia Emerald Mountain Blend, Wonda "
                    "Wonderful Coffee Morning Shot, Boss Coffee, Oi Ocha Green Tea and Pocari "
                    "Sweat."]


def test_a_count_and_a_search_are_said_as_found() -> None:
    assert _said("how many people are in 31A? tell me") == ["I found no people at room 31A."]
    assert _said("check if Inaba is at his desk and tell me") == [
        "I found Inaba at Inaba's desk."]


def _entry(skill: str, detail: dict[str, object], **args: str) -> TraceEntry:
    return TraceEntry(skill, dict(args), "done", dict(detail))


@pytest.mark.parametrize(("entries", "said"), [
    ([_entry("count", {"count": 3, "at": "/eng2/3f/room-31A-center"}, object="the chairs")],
     "I counted 3 chairs at room 31A."),
    ([_entry("count", {}, object="chairs")], "I looked for chairs, but could not count them."),
    ([_entry("observe", {"description": "the tray is empty"}, object="the printer tray")],
     "I looked at the printer tray: the tray is empty"),
    ([_entry("observe", {}, object="the tray")],
     "I looked at the tray, but cannot say what I saw."),
    ([_entry("find", {"found": False}, object="the stapler")], "I did not find the stapler."),
    ([_entry("find_person", {"found": True}, person="Ken"), _entry("say", {}, text="hi")],
     "I found Ken."),
    ([_entry("say", {}, text="hi")], "I have nothing to report: I did not look at anything."),
])
def test_a_report_tells_only_what_the_look_gave(entries: list[TraceEntry], said: str) -> None:
    assert report_of(entries, lambda s: SKILLS.get(s).robot, lambda p: WORLD.get(p).name) == said


def test_report_words_are_told_from_words_to_say() -> None:
    assert is_report("how many there are") and is_report("What you found.")
    assert not is_report("the laundry is done")
