"""One lexicon: the planner, the compiler and the simulated robot agree on who is a person."""

from __future__ import annotations

import pytest

from errandbot import lexicon
from errandbot.compiler import Compiler
from errandbot.places import PlaceMap
from errandbot.planner.parse.writer import is_person
from errandbot.robot.sim import SimRobot
from errandbot.skills import SkillLibrary

PEOPLE = ["my mother", "the waiter", "a guest", "the man wearing a red shirt", "my colleague",
          "the nurse"]
THINGS = ["the cup", "a bottle of water", "the remote", "my keys", "the red box"]


@pytest.fixture(scope="module")
def world() -> PlaceMap:
    return PlaceMap.named("eng2")


@pytest.mark.parametrize("phrase", PEOPLE + THINGS)
def test_planner_compiler_and_simulator_agree(world: PlaceMap, phrase: str) -> None:
    person = phrase in PEOPLE
    places = [p.name for p in world.places()]
    assert is_person(phrase, places) is person
    assert lexicon.names_person(phrase) is person
    call = Compiler(SkillLibrary.builtin(), world).compile(f"Find {phrase}")
    assert (call.skill == "find_person") is person
    robot = SimRobot(world)
    robot.connect()
    robot.navigate(world.user_place)
    result = robot.find(phrase)
    assert (result.detail.get("kind") == "person") is person


def test_third_person() -> None:
    assert [lexicon.third_person(v) for v in ("wash", "wait", "carry", "fix", "go")] == [
        "washes", "waits", "carries", "fixes", "goes"]
