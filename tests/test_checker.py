"""The planner's checks on a written plan, with a function standing in for the model (the real
compiler, world and checks; no model)."""

from __future__ import annotations

import pytest

from errandbot.errors import PlanError
from errandbot.places import PlaceMap
from errandbot.planner.base import PlanRequest
from errandbot.planner.checker import Planner
from errandbot.planner.function import FunctionPlanner
from errandbot.skills import SkillLibrary


def _one_shot(steps: list[str], world: PlaceMap | None = None) -> Planner:
    """A planner whose model answers ``steps`` and gets no second try: the check decides."""
    return Planner(FunctionPlanner(lambda request: steps), SkillLibrary.builtin(),
                   world or PlaceMap.named("eng2"), max_retries=0)


ERRAND = "Take the mug from Inaba's desk to the fridge"
BACKWARDS = ["Go to the fridge", "Pick the mug", "Go to Inaba's desk", "Place it"]
RIGHT = ["Go to Inaba's desk", "Pick the mug", "Go to the fridge", "Place it"]


def test_a_plan_that_gets_nothing_where_the_errand_says_from_is_sent_back() -> None:
    def model(request: PlanRequest) -> list[str]:
        return RIGHT if request.feedback else BACKWARDS

    backend = FunctionPlanner(model)
    plan = Planner(backend, SkillLibrary.builtin(), PlaceMap.named("eng2")).plan(ERRAND)
    assert plan.steps == RIGHT and plan.attempts == 2
    assert backend.calls[1].feedback == [
        "the plan gets nothing from \"Inaba's desk\", which the errand says to get it from"]


def test_a_source_the_plan_picks_from_passes() -> None:
    backend = FunctionPlanner(lambda request: RIGHT)
    plan = Planner(backend, SkillLibrary.builtin(), PlaceMap.named("eng2")).plan(ERRAND)
    assert plan.attempts == 1


def test_a_move_to_where_the_robot_already_is_is_left_out() -> None:
    steps = ["Go to the fridge", "Open the fridge", "Go to the fridge", "Pick @drink@",
             "Close the fridge", "Go to the @user@", "Pass"]
    plan = Planner(FunctionPlanner(lambda request: steps), SkillLibrary.builtin(),
                   PlaceMap.named("eng2")).plan("Get me @drink@ from the fridge")
    assert [c.skill for c in plan.calls] == ["go_to", "open", "pick", "close", "go_to", "pass"]
    assert plan.steps == [s for i, s in enumerate(steps) if i != 2]


def test_a_move_to_the_person_at_their_desk_already_is_left_out() -> None:
    world = PlaceMap.named("eng2")
    desk = world.get(world.user_place).name
    steps = ["Go to the fridge", "Pick @drink@", f"Go to {desk}", "Go to the @user@", "Pass"]
    plan = Planner(FunctionPlanner(lambda request: steps), SkillLibrary.builtin(),
                   world).plan(f"Take @drink@ from the fridge to {desk}")
    assert plan.steps == ["Go to the fridge", "Pick @drink@", f"Go to {desk}", "Pass"]
    back = ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass", f"Go to {desk}"]
    plan = Planner(FunctionPlanner(lambda request: back), SkillLibrary.builtin(),
                   world).plan(f"Bring me @drink@ from the fridge, then go to {desk}")
    assert plan.steps == back  # where the person is may change by the run: both moves kept



def test_a_thing_set_down_where_it_was_picked_up_is_sent_back() -> None:
    stay = ["Go to the fridge", "Pick the mug", "Place it"]
    planner = _one_shot(stay)
    with pytest.raises(PlanError, match=r"sets 'mug' down where it was picked up \(the "
                                        r"fridge\): the errand does not say where it is now"):
        planner.plan("Take the mug to the fridge")


def test_a_thing_that_names_nothing_to_look_for_is_sent_back() -> None:
    vague = ["Go to the fridge", "Pick whatever is cold", "Go to the @user@", "Pass"]
    planner = _one_shot(vague)
    with pytest.raises(PlanError, match="'whatever is cold' is not one thing the robot"):
        planner.plan("Bring me whatever is cold from the fridge")


def test_a_thing_fetched_from_where_the_robot_starts_is_fetched_when_the_errand_says_so() -> None:
    world = PlaceMap.named("eng2")
    start = world.get(world.start).name
    steps = [f"Go to {start}", "Find the laptop", "Pick the laptop", "Go to the @user@", "Pass"]
    planner = _one_shot(steps, world)
    assert planner.plan(f"Fetch my laptop from {start}").steps == steps
    with pytest.raises(PlanError, match="the errand does not say where to get it"):
        planner.plan("Fetch my laptop")


def test_a_plan_that_hands_to_someone_else_what_was_for_the_asker_is_sent_back() -> None:
    steps = ["Go to the fridge", "Pick @drink@", "Go to Inaba's desk", "Find the person Inaba",
             "Pass"]
    planner = _one_shot(steps)
    with pytest.raises(PlanError, match="the plan hands nothing to them"):
        planner.plan("Bring me @drink@ from the fridge")
    assert planner.plan("Bring @drink@ from the fridge to Inaba").steps == steps


def test_the_rest_of_a_sentence_read_as_a_thing_is_sent_back() -> None:
    steps = ["Go to the fridge", "Pick and Inaba a coffee each", "Go to the @user@", "Pass"]
    planner = _one_shot(steps)
    with pytest.raises(PlanError, match="'and Inaba a coffee each' is not one thing"):
        planner.plan("Bring me and Inaba a coffee each from the fridge")


def test_a_question_read_as_a_thing_is_sent_back_and_a_can_is_a_thing() -> None:
    steps = ["Go to the fridge", "Pick Could the cola", "Go to the @user@", "Pass"]
    planner = _one_shot(steps)
    with pytest.raises(PlanError, match="'Could the cola' is not one thing"):
        planner.plan("Could the cola from the fridge come to me?")
    can = ["Go to the fridge", "Pick a can of cola", "Go to the @user@", "Pass"]
    planner = _one_shot(can)
    assert planner.plan("Bring me a can of cola from the fridge").steps == can


def test_a_thing_cut_at_a_conjunction_or_a_list_heading_is_sent_back() -> None:
    for thing in ("the cola or", "two things: a cola", "what he gives you"):
        steps = ["Go to the fridge", f"Pick {thing}", "Go to the @user@", "Pass"]
        planner = _one_shot(steps)
        with pytest.raises(PlanError, match="is not one thing the robot can look for"):
            planner.plan("Bring me a cola from the fridge")


def test_a_thing_chosen_on_site_where_nothing_is_kept_is_sent_back() -> None:
    steps = ["Go to Inaba's desk", "Pick @snack@", "Go to the @user@", "Pass"]
    planner = _one_shot(steps)
    with pytest.raises(PlanError, match="nothing is kept at Inaba's desk to choose from"):
        planner.plan("Go to Inaba and bring me @snack@")
    assert planner.plan("Bring me @snack@ from Inaba's desk").steps == steps


def test_a_look_right_after_a_delivery_or_at_the_dock_is_sent_back() -> None:
    world = PlaceMap.named("eng2")
    after = ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass",
             "Observe my train is late"]
    planner = _one_shot(after, world)
    with pytest.raises(PlanError, match="the errand does not say where to look"):
        planner.plan("Bring me @drink@ from the fridge and check if my train is late")
    dock = ["Observe my train is late"]
    planner = _one_shot(dock, world)
    with pytest.raises(PlanError, match=r"does not say where to look \(the robot is at"):
        planner.plan("Check if my train is late")


def test_a_plan_that_gets_a_second_thing_with_the_first_in_hand_is_sent_back() -> None:
    both = ["Go to the fridge", "Pick @drink@", "Pick @drink2@", "Go to the @user@", "Pass"]
    with pytest.raises(PlanError, match=r"step 'Pick @drink2@'.*one thing at a time"):
        _one_shot(both).plan("Give me @drink@ and @drink2@")
    shop = ["Go to the Subway", "Buy @food@", "Buy @food2@", "Go to the @user@", "Pass"]
    assert _one_shot(shop).plan("Buy me @food@ and @food2@ at the Subway").steps == shop  # bag
    picked = ["Go to the fridge", "Pick @drink@", "Go to the Subway", "Buy @food@",
              "Go to the @user@", "Pass"]
    with pytest.raises(PlanError, match=r"step 'Buy @food@'.*one thing at a time"):
        _one_shot(picked).plan("Bring me @drink@ from the fridge and buy me @food@ at the Subway")
    trips = ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass", "Go to the fridge",
             "Pick @drink2@", "Go to the @user@", "Pass"]
    assert _one_shot(trips).plan("Give me @drink@ and @drink2@").steps == trips


def test_a_model_plan_that_buys_what_the_person_said_not_to_buy_is_refused() -> None:
    """The parser gets no purchase to plan with; a model's plan is checked again."""
    seen: list[PlanRequest] = []

    def model(request: PlanRequest) -> list[str]:
        seen.append(request)
        return ["Go to the Subway", "Buy the lunch set", "Go to the @user@", "Pass"]

    planner = Planner(FunctionPlanner(model), SkillLibrary.builtin(), PlaceMap.named("eng2"),
                      max_retries=0)
    with pytest.raises(PlanError, match="buys"):
        planner.plan("um get the lunch set at the Subway but dont buy it")
    assert seen and not any(a.verb == "Buy" for a in seen[0].actions)
