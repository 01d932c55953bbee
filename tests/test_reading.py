"""Reading what people say: negations, corrections, conditions and verbs no skill has, before
any backend plans; then the deterministic parser plans the rest (no model is loaded here)."""

from __future__ import annotations

import pytest

from errandbot.errors import InputError, PlanError
from errandbot.places import PlaceMap
from errandbot.planner.base import PlanRequest
from errandbot.planner.checker import Planner
from errandbot.planner.parse import RulesFirst
from errandbot.planner.parse.reading import read
from errandbot.skills import SkillLibrary


class NoModel:
    """A backend for errands the parser must read alone: reaching it fails the test."""

    name = "none"

    def start(self) -> None:
        """Nothing to start."""

    def plan_steps(self, request: PlanRequest) -> list[str]:
        """Fail: the parser did not read ``request``."""
        raise PlanError(f"the parser did not read {request.instruction!r}")


@pytest.fixture(scope="module")
def planner() -> Planner:
    return Planner(RulesFirst(NoModel()), SkillLibrary.builtin(), PlaceMap.named("eng2"),
                   max_retries=0)


def _skills(planner: Planner, text: str) -> list[str]:
    plan = planner.plan(text)
    return [f"{c.skill}:{','.join(c.args.values())}" for c in plan.calls]


def test_negated_clause_is_dropped_not_planned(planner: Planner) -> None:
    plan = planner.plan("Don't go to the kitchen on 7F, go to the Subway")
    assert [c.skill for c in plan.calls] == ["go_to"]
    assert plan.calls[0].args["place"] == "/eng2/2f/subway-front"
    assert plan.not_done == []


def test_not_but_and_instead_of(planner: Planner) -> None:
    assert _skills(planner, "Go not to the fridge but to the Subway") == [
        "go_to:/eng2/2f/subway-front"]
    assert _skills(planner, "Go to the Subway instead of the fridge") == [
        "go_to:/eng2/2f/subway-front"]


def test_correction_inside_the_sentence_replaces_the_variable(planner: Planner) -> None:
    plan = planner.plan("Bring me @drink@ from the fridge. Actually, make it @snack@ instead.")
    assert plan.steps == ["Go to the fridge", "Pick @snack@", "Go to the @user@", "Pass"]
    assert plan.variables == ["snack"]


def test_a_thing_said_again_after_no_wait_is_the_thing(home: Planner) -> None:
    plan = home.plan("Take the cheddar from the counter, no wait, the crackers, to the sofa.")
    assert plan.steps == ["Go to the counter", "Find the crackers", "Pick the crackers",
                          "Go to the sofa", "Place it"]


def test_never_mind_then_a_thing_replaces_the_thing(home: Planner) -> None:
    plan = home.plan("Bring me the crackers, never mind, the cookies.")
    assert plan.steps == ["Go to the pantry", "Find the cookies", "Pick the cookies",
                          "Go to the @user@", "Pass"]
    plan = home.plan("Bring me the cola and the beer. Never mind the beer.")
    assert plan.steps == ["Go to the fridge", "Find the cola", "Pick the cola",
                          "Go to the @user@", "Pass"]


def test_never_mind_takes_back_the_clause_before(planner: Planner) -> None:
    assert _skills(planner, "Go to the fridge. Never mind, go to the Subway.") == [
        "go_to:/eng2/2f/subway-front"]


@pytest.mark.parametrize("text,part,word", [
    ("Go to the fridge and wait there", "wait there", "wait"),
    ("Take @cup@ from the fridge to my desk, then wash it", "wash it", "wash"),
    ("Go to the Subway unless the door is closed", "unless the door is closed", "conditions"),
    ("If the fridge is empty, buy @drink@ at the Subway", "If the fridge is empty", "conditions"),
])
def test_what_cannot_be_done_is_named(planner: Planner, text: str, part: str, word: str) -> None:
    plan = planner.plan(text)
    assert [n.text for n in plan.not_done] == [part]
    assert word in plan.not_done[0].reason
    assert plan.calls  # the rest is planned


def test_an_errand_nothing_of_which_can_be_done_is_refused(planner: Planner) -> None:
    with pytest.raises(PlanError, match="no skill to wash"):
        planner.plan("Wash the dishes and mop the floor")


def test_check_if_is_a_question_not_a_condition() -> None:
    assert read("Check if the fridge is open").not_done == []


def test_an_unchanged_instruction_reaches_the_backend_as_written() -> None:
    text = "Go to the Subway and buy @food@."
    assert read(text).text == text


@pytest.mark.parametrize("text,expected", [
    ("I'd like @drink@ from the fridge, please",
     ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]),
    ("Could you go to the fridge and give me @drink@?",
     ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]),
    ("I go to the fridge and grab @drink@, then bring it to my desk",
     ["Go to the fridge", "Pick @drink@", "Go to my desk", "Place it"]),
    ("Take @tea@ from the fridge and give it to @user@.",
     ["Go to the fridge", "Pick @tea@", "Go to the @user@", "Pass"]),
    ("Get @lunch@ at the Subway and bring it back",
     ["Go to the Subway", "Buy @lunch@", "Go to the @user@", "Pass"]),
    ("Pick up @food@ at the sandwich shop downstairs for me",
     ["Go to the sandwich shop", "Buy @food@", "Go to the @user@", "Pass"]),
    ("Pick @drink@ up from the fridge and set it down on my desk",
     ["Go to the fridge", "Pick @drink@", "Go to my desk", "Place it"]),
    ("Grab @drink@ from the fridge and bring it over to me",
     ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]),
    ("Pass @drink@ to whoever's at the TV desk",
     ["Go to the fridge", "Pick @drink@", "Go to the TV desk", "Find the person", "Pass"]),
    ("Move @cup@ from the fridge to the Subway",
     ["Go to the fridge", "Pick @cup@", "Go to the Subway", "Place it"]),
])
def test_the_parser_reads_how_people_ask(planner: Planner, text: str,
                                         expected: list[str]) -> None:
    assert planner.plan(text).steps == expected


def test_get_from_the_fridge_is_a_pick_not_a_purchase(planner: Planner) -> None:
    assert "buy" not in [c.skill for c in planner.plan("Get @drink@ from the fridge").calls]


def test_an_ambiguous_place_the_person_named_is_refused_at_once(planner: Planner) -> None:
    with pytest.raises(InputError, match="ambiguous place 'the table'"):
        planner.plan("Put @cup@ down on the table")


def test_a_plan_that_leaves_out_a_named_place_is_sent_back(planner: Planner) -> None:
    calls, reasons = planner.check("Buy @food@ at the Subway and bring it to my desk",
                                   ["food"], ["Go to the Subway", "Buy @food@"])
    assert any("my desk" in r or "desk" in r for r in reasons)


def test_a_plan_that_leaves_out_a_thing_is_sent_back(planner: Planner) -> None:
    _, reasons = planner.check("Bring me the milk and the coffee from the fridge", [],
                               ["Go to the fridge", "Pick the milk", "Go to the @user@", "Pass"])
    assert reasons == ["the plan leaves out 'coffee' of the errand"]


def test_the_paper_errands_pass_every_check(planner: Planner) -> None:
    for text, steps, variables in [
        ("Go to the Subway and buy @food@.", ["Go to the Subway", "Buy @food@"], ["food"]),
        ("Go to the fridge and give me @drink@.",
         ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"], ["drink"]),
    ]:
        assert planner.check(text, variables, steps)[1] == []


def test_a_named_person_is_found_where_the_world_says_they_are(planner: Planner) -> None:
    plan = planner.plan("Tell Kurotobi that the meeting has moved")
    assert [c.skill for c in plan.calls] == ["go_to", "find_person", "say"]
    assert plan.calls[0].args["place"] == "/eng2/7f/room73B1-kurotobi"


def test_where_it_is_said_after_the_errand_is_where_it_is_fetched(planner: Planner) -> None:
    plan = planner.plan("Bring @drink@ to my desk, it's in the fridge")
    assert plan.steps[:2] == ["Go to the fridge", "Pick @drink@"]


def test_give_someone_something(planner: Planner) -> None:
    plan = planner.plan("Give Nakanishi @drink@ from the fridge")
    assert [c.skill for c in plan.calls] == ["go_to", "pick", "go_to", "find_person", "pass"]
    assert plan.calls[2].args["place"] == "/eng2/7f/room73B1-nakanishi"


@pytest.fixture(scope="module")
def home() -> Planner:
    from pathlib import Path

    world = PlaceMap.load(Path(__file__).parent.parent / "benchmarks" / "data" / "home.yaml")
    return Planner(RulesFirst(NoModel()), SkillLibrary.builtin(), world, max_retries=0)


def test_where_the_person_says_they_are_is_where_it_is_brought(home: Planner) -> None:
    plan = home.plan("I'm on the sofa, not at my desk! Bring me a cola.")
    assert plan.calls[-2].args["place"] == "/home/1f/sofa"
    assert plan.calls[0].args["place"] == "/home/1f/fridge"  # the store that has Cola


def test_a_kind_of_thing_is_fetched_from_the_store_that_holds_it(home: Planner) -> None:
    assert home.plan("Bring me @snack@").calls[0].args["place"] == "/home/1f/pantry"


def test_a_thing_on_one_menu_is_bought_at_that_shop(planner: Planner) -> None:
    plan = planner.plan("Order an Egg sandwich")
    assert [c.skill for c in plan.calls] == ["go_to", "buy"]
    assert plan.calls[0].args["place"] == "/eng2/2f/subway-front"


def test_chatter_around_the_request_is_not_planned(planner: Planner) -> None:
    plan = planner.plan("Morning! Sorry to bother you, but would you be a dear and take "
                        "@drink@ out of the fridge for Kurotobi? He's at his desk.")
    assert [c.skill for c in plan.calls] == ["go_to", "pick", "go_to", "find_person", "pass"]


def test_a_person_guided_elsewhere_is_found_there(home: Planner) -> None:
    plan = home.plan("Take Grandma to the garden and bring her a cushion from the sofa.")
    places = [c.args.get("place") for c in plan.calls if c.skill == "go_to"]
    assert places[-1] == "/home/1f/garden"


def test_him_never_stands_for_mum(home: Planner) -> None:
    with pytest.raises(PlanError):
        home.plan("There's a delivery driver at the front door who needs Mum's signature. "
                  "Take him out to her in the garden.")


def test_picking_a_person_is_refused(home: Planner) -> None:
    with pytest.raises(PlanError, match="is a person"):
        home.plan("Go get Mum from the garden.")


def test_wait_no_not_this_but_that_corrects_who_gets_it(home: Planner) -> None:
    plan = home.plan("Get @snack@ for me, wait, no, not for me, for Ken.")
    assert plan.steps[-3:] == ["Go to Ken's room", "Find the person Ken", "Pass"]
    assert plan.not_done == []  # "wait" here is the person stopping, not a step


def test_not_this_that_replaces_the_thing(planner: Planner) -> None:
    plan = planner.plan("Bring me the tea, not the tea, the coffee.")
    assert "Pick the coffee" in plan.steps and not any("tea" in s for s in plan.steps)


def test_wait_alone_is_still_a_step_nobody_can_do(planner: Planner) -> None:
    plan = planner.plan("Go to the fridge and wait.")
    assert [n.text for n in plan.not_done] == ["wait"]


@pytest.mark.parametrize(
    ("steps", "reason"),
    [
        (["Go to the @user@", "Pass", "Go to the fridge", "Pick @drink@"], "holds nothing"),
        (["Go to the fridge", "Pick @drink@", "Go to the @user@", "Place it", "Go to the fridge",
          "Pick @drink@", "Go to the @user@", "Pass"], "a second time"),
        (["Go to the fridge", "Pick @drink@", "Go to the @user@", "Find the person from",
          "Pass"], "not a person"),
        (["Go to the Subway", "Buy a sandwich", "Go to the @user@", "Pass", "Go to the fridge",
          "Pick @drink@"], "still in the robot's hand"),
    ],
)
def test_plans_in_the_wrong_order_or_with_a_made_up_person_are_sent_back(
        planner: Planner, steps: list[str], reason: str) -> None:
    _calls, reasons = planner.check("Bring me @drink@ from the fridge", ["drink"], steps)
    assert any(reason in r for r in reasons), reasons


def test_people_the_errand_names_pass_the_person_check(planner: Planner) -> None:
    for text, steps in [
        ("Give @drink@ to Nakanishi", ["Go to the fridge", "Pick @drink@",
                                        "Go to Nakanishi's desk", "Find the person Nakanishi",
                                        "Pass"]),
        ("Find the man with the red cap at the Subway", ["Go to the Subway",
                                                          "Find the man with the red cap"]),
    ]:
        _calls, reasons = planner.check(text, ["drink"] if "@" in text else [], steps)
        assert not any("not a person" in r for r in reasons), reasons


def test_someone_the_map_does_not_know_is_not_looked_for_where_the_thing_was(
        home: Planner) -> None:
    with pytest.raises(PlanError, match="does not say where Dad is"):
        home.plan("Bring Dad his slippers from the bedroom.")


@pytest.mark.parametrize("text,expected", [
    ("Take the newspaper from the coffee table to the sofa, oops, I meant the armchair.",
     ["Go to the coffee table", "Find the newspaper", "Pick the newspaper", "Go to the armchair",
      "Place it"]),
    ("Bring me tea from the counter, no wait, juice.",
     ["Go to the counter", "Find the juice", "Pick the juice", "Go to the @user@", "Pass"]),
    ("Give the juice from the fridge to Ken, I mean Mum.",
     ["Go to the fridge", "Find the juice", "Pick the juice", "Go to Mum's bench",
      "Find the person Mum", "Pass"]),
    ("Go to the corner shop, buy bread. Hmm, no, go to the corner cafe instead.",
     ["Go to the corner cafe", "Buy bread"]),
    ("Fetch my glasses from the bedroom... no, they're in the bathroom.",
     ["Go to the bathroom", "Find the glasses", "Pick the glasses", "Go to the @user@", "Pass"]),
])
def test_corrections_replace_what_they_name(home: Planner, text: str,
                                            expected: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


def test_a_correction_that_replaces_nothing_said_refuses_the_errand(planner: Planner) -> None:
    """The plan would bring the tea or the water, and the person may have meant either: it is
    refused with the words it could not apply, never planned with them set aside."""
    with pytest.raises(PlanError, match="cannot tell what 'not the coffee, the water' changes"):
        planner.plan("Bring me the tea from the fridge, not the coffee, the water.")


@pytest.mark.parametrize("text,expected", [
    ("Take the tea from the counter to Grandma and the juice from the fridge to Ken.",
     ["Go to the counter", "Find the tea", "Pick the tea", "Go to Grandma's armchair",
      "Find the person Grandma", "Pass", "Go to the fridge", "Find the juice", "Pick the juice",
      "Go to Ken's room", "Find the person Ken", "Pass"]),
    ("Buy a loaf of bread, then put it on the counter.",
     ["Go to the corner shop", "Buy a loaf of bread", "Go to the counter", "Place it"]),
    ("Ask Mum if she wants tea.", ["Go to Mum's bench", "Find the person Mum",
                                   "Say Do you want tea?"]),
])
def test_one_verb_for_two_errands_and_an_if_that_asks(home: Planner, text: str,
                                          expected: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


@pytest.mark.parametrize("text,expected,not_done", [
    ("Find out whether the Subway is open.", ["Go to the Subway", "Observe the Subway is open"],
     []),
    ("Go to the printer and see if the post has come.",
     ["Go to the printer", "Observe the post has come"], []),
    ("Say hi to Professor Inaba for me.",  # whose greeting it is, said
     ["Go to Inaba's desk", "Find the person Professor Inaba",
      "Say hi from the person who sent me"], []),
    ("Come sit with me.", ["Go to the @user@"], ["sit"]),
])
def test_adjectives_greetings_and_company(planner: Planner, text: str, expected: list[str],
                                          not_done: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, [n.text for n in plan.not_done]) == (expected, not_done)


@pytest.mark.parametrize("text,expected", [
    ("Take the elevator to 2F and buy @food@ at the Subway.", ["Go to the Subway", "Buy @food@"]),
    ("Say good morning to everyone in room 73B2.", ["Go to room 73B2", "Say good morning"]),
    ("Greet everyone in room 73B2.", ["Go to room 73B2", "Greet them"]),
])
def test_the_elevator_is_the_way_and_everyone_is_whoever_is_there(
        planner: Planner, text: str, expected: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


def test_a_thing_said_to_need_moving_is_moved(home: Planner) -> None:
    plan = home.plan("First the milk needs to go back in the fridge, it's on the counter, and "
                     "then Grandma wants her cookies.")
    assert plan.steps == ["Go to the counter", "Find the milk", "Pick the milk",
                          "Go to the fridge", "Open the fridge", "Place it in the fridge",
                          "Close the fridge", "Go to the pantry", "Find the cookies",
                          "Pick the cookies", "Go to Grandma's armchair",
                          "Find the person Grandma", "Pass"]
    plan = home.plan("This box has to be taken to the laundry room, it's by the front door.")
    assert plan.steps == ["Go to the front door", "Find the box", "Pick the box",
                          "Go to the laundry room", "Place it"]


@pytest.mark.parametrize("text,expected", [
    ("uh yeah can I get like a a @sandwich@ from Subway um whichever one",
     ["Go to Subway", "Buy @sandwich@", "Go to the @user@", "Pass"]),
    ("grab me @drink@ from the fridge, whatever's cold, I'm not picky",
     ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]),
    ("Would you mind nipping to the fridge for @drink@? That'd be lovely.",
     ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]),
    ("um could I uh have @drink@ from the fridge like like whatever's cold",
     ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]),
    ("Deliveries:\n- @drink@ from the fridge for Inaba",
     ["Go to the fridge", "Pick @drink@", "Go to Inaba's desk", "Find the person Inaba",
      "Pass"]),
    ("Errands:\n- go to the fridge\n- get @drink@\n- bring it to my desk",
     ["Go to the fridge", "Pick @drink@", "Go to my desk", "Place it"]),
])
def test_speech_a_free_choice_going_for_a_thing_and_a_list(planner: Planner, text: str,
                                                            expected: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


@pytest.mark.parametrize("text", [
    "Get my printout from the printer.", "Get the printout from the printer.",
    "Grab the printout from the printer.", "Could you get the printout from the printer?",
])
def test_a_thing_got_said_last_is_brought_to_the_person(planner: Planner, text: str) -> None:
    assert planner.plan(text).steps == [
        "Go to the printer", "Find the printout", "Pick the printout", "Go to the @user@",
        "Pass"]


def test_a_thing_got_and_then_used_or_taken_is_not_brought(planner: Planner) -> None:
    assert planner.plan("Get the printout from the printer and go to Inaba's desk.").steps == [
        "Go to the printer", "Find the printout", "Pick the printout", "Go to Inaba's desk"]
    assert planner.plan("Take the printout from the printer.").steps == [
        "Go to the printer", "Find the printout", "Pick the printout"]


@pytest.mark.parametrize("text", [
    "Go to the fridge, get @drink@ and return.",
    "Grab @drink@ from the fridge and head back.",
    "Get @drink@ from the fridge and come back.",
])
def test_a_thing_fetched_and_brought_back_is_handed_over(planner: Planner, text: str) -> None:
    plan = planner.plan(text)
    assert (plan.steps, plan.not_done) == (
        ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"], [])


@pytest.mark.parametrize("text,expected,not_done", [
    ("Go check the fridge.", ["Go to the fridge", "Observe the fridge"], []),
    ("Go find Professor Inaba.", ["Go to Inaba's desk", "Find the person Professor Inaba"], []),
    ("Bring me @drink@ and then go charge yourself.",
     ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"], ["charge yourself"]),
])
def test_go_and_a_verb_is_what_to_do_not_where_to_go(planner: Planner, text: str,
                                                    expected: list[str],
                                                    not_done: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, [n.text for n in plan.not_done]) == (expected, not_done)


@pytest.mark.parametrize("text,expected,not_done", [
    ("After you have taken the cola to Grandma, bring me the cookies.",
     ["Go to the fridge", "Find the cola", "Pick the cola", "Go to Grandma's armchair",
      "Find the person Grandma", "Pass", "Go to the pantry", "Find the cookies",
      "Pick the cookies", "Go to the @user@", "Pass"], []),
    ("As soon as you've fed the cat, bring me the cookies.",
     ["Go to the pantry", "Find the cookies", "Pick the cookies", "Go to the @user@", "Pass"],
     ["feed the cat"]),
    ("After you have seen Grandma, bring me the cookies.",
     ["Go to the pantry", "Find the cookies", "Pick the cookies", "Go to the @user@", "Pass"],
     ["After you have seen Grandma"]),
    ("When you've finished that, bring me the cookies.",
     ["Go to the pantry", "Find the cookies", "Pick the cookies", "Go to the @user@", "Pass"], []),
    ("Once you're in the garden, find Mum.", ["Go to the garden", "Find the person Mum"], []),
])
def test_what_is_done_once_something_else_is_done_first(home: Planner, text: str,
                                                        expected: list[str],
                                                        not_done: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, [n.text for n in plan.not_done]) == (expected, not_done)


@pytest.mark.parametrize("text,expected", [
    ("Bring Ken the cola that's in the fridge.",
     ["Go to the fridge", "Find the cola", "Pick the cola", "Go to Ken's room",
      "Find the person Ken", "Pass"]),
    ("Go to the living room and tell everyone dinner is ready.",
     ["Go to the living room", "Say dinner is ready"]),
])
def test_relative_clauses_everyone_and_asking_on_the_persons_behalf(
        home: Planner, text: str, expected: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


@pytest.mark.parametrize("text,expected", [
    ("Count the chairs in the kitchen and tell me how many there are.",
     ["Go to the kitchen", "Count the chairs", "Go to the @user@", "Say how many there are"]),
    ("Go to the garden, count the chairs, and report back to me.",
     ["Go to the garden", "Count the chairs", "Go to the @user@", "Say what you found"]),
    ("Check Ken's room and see if he's in bed, then come back and tell me.",
     ["Go to Ken's room", "Observe he is in bed", "Go to the @user@", "Say what you found"]),
    ("Go to the kitchen, have a look at the kettle, then come back and tell me.",
     ["Go to the kitchen", "Observe the kettle", "Go to the @user@", "Say what you found"]),
])
def test_what_a_look_finds_is_brought_back_to_the_person(home: Planner, text: str,
                                                         expected: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


def test_a_look_at_what_is_in_a_place_looks_at_the_place(planner: Planner) -> None:
    plan = planner.plan("Check what's in the fridge and tell me.")
    assert plan.steps == ["Go to the fridge", "Observe the fridge", "Go to the @user@",
                          "Say what you found"]
    with pytest.raises(PlanError):  # never "Say what's on the menu" without looking
        planner.plan("Go to the Subway and tell me what's on the menu.")


def test_how_many_of_nothing_counted_is_not_read(home: Planner) -> None:
    with pytest.raises(PlanError):
        home.plan("Tell me how many there are.")


@pytest.mark.parametrize("text,expected", [
    ("A visitor is waiting down at the 1F elevator hall. Guide them up to Professor Inaba's "
     "desk, please.", ["Go to the 1F elevator hall", "Find the visitor",
                       "Guide them to Professor Inaba's desk"]),
    ("let inoue know the seminar starts at four", ["Go to Inoue's desk",
                                                   "Find the person Inoue",
                                                   "Say the seminar starts at four"]),
    ("can u get @drink@ 4 inaba-sensei", ["Go to the fridge", "Pick @drink@",
                                          "Go to Inaba's desk", "Find the person Inaba",
                                          "Pass"]),
    ("Check the fridge and let me know.", ["Go to the fridge", "Observe the fridge",
                                           "Go to the @user@", "Say what you found"]),
])
def test_how_people_type_and_talk_in_the_lab(planner: Planner, text: str,
                                             expected: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


@pytest.mark.parametrize("text,expected", [
    ("get grandma her painkillers from the bathroom cabinet pls",
     ["Go to the bathroom cabinet", "Find the painkillers", "Pick the painkillers",
      "Go to Grandma's armchair", "Find the person Grandma", "Pass"]),
    ("any chance you could pop down to the corner shop and pick up a loaf of bread for me?",
     ["Go to the corner shop", "Buy the loaf of bread", "Go to the @user@", "Pass"]),
])
def test_how_people_type_and_talk_at_home(home: Planner, text: str,
                                          expected: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


@pytest.mark.parametrize("text,expected", [
    ("There's a strawberry yogurt in the fridge. Could you take it to Ken?",
     ["Go to the fridge", "Find the strawberry yogurt", "Pick the strawberry yogurt",
      "Go to Ken's room", "Find the person Ken", "Pass"]),
    ("The milk's still out on the counter, put it back in the fridge.",
     ["Go to the counter", "Find the milk", "Pick the milk", "Go to the fridge",
      "Open the fridge", "Place it in the fridge", "Close the fridge"]),
    ("bring me a @snack@ and a @drink@",
     ["Go to the pantry", "Pick @snack@", "Go to the @user@", "Pass", "Go to the fridge",
      "Pick @drink@", "Go to the @user@", "Pass"]),
    ("Put a @drink@ on the dinner table for breakfast.",
     ["Go to the fridge", "Pick @drink@", "Go to the dinner table", "Place it"]),
])
def test_where_things_are_and_what_to_do_with_them(home: Planner, text: str,
                                                   expected: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


def test_the_one_named_in_a_correction_is_the_one_fetched(planner: Planner) -> None:
    assert planner.plan("Grab me a canned coffee, not the Georgia, the Wonda one.").steps == [
        "Go to the fridge", "Find the Wonda", "Pick the Wonda", "Go to the @user@", "Pass"]


def test_a_thing_lying_somewhere_is_fetched_from_there(planner: Planner) -> None:
    assert planner.plan("take the printout sitting on the printer over to Nakanishi").steps[:3] \
        == ["Go to the printer", "Find the printout", "Pick the printout"]


def test_putting_a_thing_on_a_place_the_map_lacks_is_refused_by_name(home: Planner) -> None:
    with pytest.raises(InputError, match="the washing line"):
        home.plan("Put the clothes from the laundry on the washing line")


@pytest.mark.parametrize("text,expected", [
    ("Ken's asking for a @drink@ from the cafe, could you get him one?",
     ["Go to the cafe", "Buy @drink@", "Go to Ken's room", "Find the person Ken", "Pass"]),
    ("Mum fancies one of those oat bars, take her one.",
     ["Go to the pantry", "Find the oat bars", "Pick the oat bars", "Go to Mum's bench",
      "Find the person Mum", "Pass"]),
    ("milk, sofa, thanks",
     ["Go to the fridge", "Find the milk", "Pick the milk", "Go to sofa", "Place it"]),
    ("Beer. Sofa.",
     ["Go to the fridge", "Find the Beer", "Pick the Beer", "Go to Sofa", "Place it"]),
    ("An Americano for me, please.",
     ["Go to the corner cafe", "Buy the Americano", "Go to the @user@", "Pass"]),
])
def test_needs_notes_and_menus(home: Planner, text: str, expected: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


def test_a_lone_noun_is_not_an_errand(home: Planner) -> None:
    with pytest.raises(PlanError):
        home.plan("The cold one.")


def test_a_model_plan_must_do_what_each_verb_asks(planner: Planner) -> None:
    steps = ["Go to Nakanishi's desk", "Find the person Nakanishi", "Guide them to the Subway"]
    _calls, reasons = planner.check("Follow Nakanishi to the Subway", [], steps, by_model=True)
    assert reasons == ["no step does 'Follow Nakanishi to the Subway'"]
    _calls, reasons = planner.check("Guide Nakanishi to the Subway", [], steps, by_model=True)
    assert reasons == []


def test_a_place_read_into_a_thing_is_sent_back(planner: Planner) -> None:
    _calls, reasons = planner.check("Fetch my bag from room 73B1", [], [
        "Find the bag from room 73B1", "Pick the bag from room 73B1", "Go to the @user@", "Pass"])
    assert any("has a place in it" in r for r in reasons)


@pytest.mark.parametrize("text,part", [
    ("Bring me a coffee from the fridge, no sugar.", "no sugar"),
    ("Go to Ken's room quietly, he's asleep.", "quietly"),
    ("Take out the rubbish and bring me the newspaper from the front door.",
     "Take out the rubbish"),
])
def test_how_and_when_the_robot_cannot_choose_is_named(home: Planner, text: str,
                                                       part: str) -> None:
    plan = home.plan(text)
    assert [n.text for n in plan.not_done] == [part]
    assert "sugar" not in " ".join(plan.steps)


@pytest.mark.parametrize("text", [
    "Bring Grandma her tea from the counter after lunch.",
    "This evening, bring Mum a glass of water.",
])
def test_an_errand_for_later_is_not_done_now(home: Planner, text: str) -> None:
    """Done now, an errand asked for later would be another errand than the one asked."""
    with pytest.raises(PlanError, match="cannot wait for a time"):
        home.plan(text)


def test_a_timed_part_is_listed_and_the_rest_done_now(home: Planner) -> None:
    plan = home.plan("Bring Mum @drink@ from the fridge, and at six remind her about the dentist.")
    assert plan.steps[-3:] == ["Go to Mum's bench", "Find the person Mum", "Pass"]
    assert [n.text for n in plan.not_done] == ["at six remind her about the dentist"]


def test_a_thing_no_one_says_where_to_find_is_refused_where_the_map_lists_stores(
        home: Planner) -> None:
    with pytest.raises(PlanError, match="does not say where to get it"):
        home.plan("Bring me my phone.")


@pytest.mark.parametrize("text,expected", [
    ("Can you bring Professor Inaba a @drink@? He's at his desk in 31A.",
     ["Go to the fridge", "Pick @drink@", "Go to Professor Inaba's desk in 31A",
      "Find the person Professor Inaba", "Pass"]),
    ("go to the register at subway and pay for the @food@ I ordered",
     ["Go to the register at subway", "Buy @food@"]),
])
def test_titles_registers_and_what_i_ordered(planner: Planner, text: str,
                                             expected: list[str]) -> None:
    assert planner.plan(text).steps == expected


def test_my_brother_ken_is_ken_and_dinner_stays_in_the_message(home: Planner) -> None:
    assert home.plan("can u tell my brother ken to come down for dinner").steps == [
        "Go to Ken's room", "Find the person Ken", "Say please come down for dinner"]


def test_a_reason_before_a_request_is_not_a_second_errand(home: Planner) -> None:
    """Why is said first; the request says what; "her" is the one the reason named."""
    plan = home.plan("My nan wants her puzzle book, could you buy a newspaper at the corner shop "
                     "and give it to her?")
    assert plan.steps == ["Go to the corner shop", "Buy a newspaper", "Go to Grandma's armchair",
                          "Find the person Grandma", "Pass"]


@pytest.mark.parametrize("text,expected", [
    ("Ken's left his dirty plate in his room again. Take it down to the sink.",
     ["Go to Ken's room", "Find the dirty plate", "Pick the dirty plate", "Go to the sink",
      "Place it"]),
    ("Take @drink@ out to Mum, then come back in and open the back door for the dog.",
     ["Go to the fridge", "Pick @drink@", "Go to Mum's bench", "Find the person Mum", "Pass",
      "Go to the back door", "Open the back door for the dog"]),
    ("Look for Ken's football in the garden, he says he left it by the bench.",
     ["Go to the bench in the garden", "Find Ken's football"]),
    ("Ken's hungry, get him @food@ from the cafe and take it up to his room.",
     ["Go to the cafe", "Buy @food@", "Go to Ken's room", "Find the person Ken", "Pass"]),
])
def test_what_was_left_where_and_who_it_is_for(home: Planner, text: str,
                                               expected: list[str]) -> None:
    assert home.plan(text).steps == expected


def test_a_need_its_place_and_the_ask_are_one_errand(planner: Planner) -> None:
    assert planner.plan("Quick, Nakanishi needs his phone charger, it's on my desk, run it "
                        "over to him!").steps == [
        "Go to my desk", "Find the phone charger", "Pick the phone charger",
        "Go to Nakanishi's desk", "Find the person Nakanishi", "Pass"]


@pytest.mark.parametrize("text,expected", [
    ("Put the Boss Coffee on Nakanishi's desk; he likes it cold, so grab it straight from the "
     "fridge.", ["Go to the fridge", "Find the Boss Coffee", "Pick the Boss Coffee",
                 "Go to Nakanishi's desk", "Place it"]),
    ("That parcel on the counter is Inoue's. Can you get it to her?",
     ["Go to the counter", "Find the parcel", "Pick the parcel", "Go to Inoue's desk",
      "Find the person Inoue", "Pass"]),
    ("Put the envelope from the counter on Kurotobi's desk. Don't hand it to him.",
     ["Go to the counter", "Find the envelope", "Pick the envelope", "Go to Kurotobi's desk",
      "Place it"]),
])
def test_where_from_and_whose_said_apart(planner: Planner, text: str,
                                         expected: list[str]) -> None:
    assert planner.plan(text).steps == expected


def test_them_after_picking_is_what_was_picked(home: Planner) -> None:
    assert home.plan("I'd go into the living room, pick up the empty glasses from the coffee "
                     "table and take them to the sink.").steps[-2:] == ["Go to the sink",
                                                                          "Place it"]


@pytest.mark.parametrize("text", [
    "Would it be possible to bring me @drink@ from the fridge?",
    "Be a star and fetch me @drink@ from the fridge.",
    "Hey, do me a favour and bring me @drink@ from the fridge.",
    "If it's not too much trouble, bring me @drink@ from the fridge.",
    "When you get a chance, bring me @drink@ from the fridge.",
    "I'd appreciate it if you could bring me @drink@ from the fridge.",
    "Could I trouble you to bring me @drink@ from the fridge?",
    "@drink@ from the fridge, please.",
])
def test_polite_and_terse_ways_to_ask(home: Planner, text: str) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (
        ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"], [])


@pytest.mark.parametrize("text,expected", [
    ("Tea for Grandma, from the counter.",
     ["Go to the counter", "Find the Tea", "Pick the Tea", "Go to Grandma's armchair",
      "Find the person Grandma", "Pass"]),
    ("Milk to the sofa.",
     ["Go to the fridge", "Find the Milk", "Pick the Milk", "Go to the sofa", "Place it"]),
    ("A beer, please.",
     ["Go to the fridge", "Find the beer", "Pick the beer", "Go to the @user@", "Pass"]),
])
def test_notes(home: Planner, text: str, expected: list[str]) -> None:
    assert home.plan(text).steps == expected


@pytest.mark.parametrize("text,expected", [
    ("Ask the barista for an Americano.",
     ["Go to the corner cafe", "Find the barista", "Say could I have an Americano, please"]),
    ("See if Mum needs anything.",
     ["Go to Mum's bench", "Find the person Mum", "Observe Mum needs anything"]),
    ("Help Grandma to the toilet.",
     ["Go to Grandma's armchair", "Find the person Grandma", "Guide them to the toilet"]),
])
def test_people_where_the_map_puts_them(home: Planner, text: str,
                                        expected: list[str]) -> None:
    assert home.plan(text).steps == expected


def test_someone_nobody_placed_is_not_looked_for_at_the_dock(home: Planner) -> None:
    with pytest.raises(PlanError, match="does not say where Sally is"):
        home.plan("Show Sally to the bathroom.")


def test_told_to_nobody_is_not_said_to_the_air(home: Planner) -> None:
    with pytest.raises(PlanError):
        home.plan("Ask the dog for a paw.")


@pytest.mark.parametrize("text,expected", [
    ("Pick me up a sandwich from the Subway.",
     ["Go to the Subway", "Buy the sandwich", "Go to the @user@", "Pass"]),
    ("Go buy me @food@.", ["Go to Subway", "Buy @food@", "Go to the @user@", "Pass"]),
    ("Order @food@ at the Subway and have it brought to my desk.",
     ["Go to the Subway", "Buy @food@", "Go to my desk", "Place it"]),
    ("Run to the Subway for me and get @food@.",
     ["Go to the Subway", "Buy @food@", "Go to the @user@", "Pass"]),
    ("Get @drink@ from the fridge for Professor Inaba on the 3rd floor.",
     ["Go to the fridge", "Pick @drink@", "Go to Inaba's desk",
      "Find the person Professor Inaba", "Pass"]),
])
def test_shop_errands_as_said(planner: Planner, text: str, expected: list[str]) -> None:
    assert planner.plan(text).steps == expected


def test_uncle_bob_is_one_person_and_nobody_the_map_knows(home: Planner) -> None:
    with pytest.raises(PlanError):
        home.plan("go tell Uncle Bob his taxi is here")


@pytest.mark.parametrize("text,expected", [
    ("Grandma's in the garden. Take her a cardigan from the bedroom.",
     ["Go to the bedroom", "Find the cardigan", "Pick the cardigan", "Go to the garden",
      "Find the person Grandma", "Pass"]),
    ("Mum is on the sofa, bring her @drink@.",
     ["Go to the fridge", "Pick @drink@", "Go to the sofa", "Find the person Mum", "Pass"]),
    ("The remote is on the coffee table. Bring it to Grandma.",
     ["Go to the coffee table", "Find the remote", "Pick the remote", "Go to Grandma's armchair",
      "Find the person Grandma", "Pass"]),
    ("Ken needs his keys, they're in the hallway.",
     ["Go to the hallway", "Find the keys", "Pick the keys", "Go to Ken's room",
      "Find the person Ken", "Pass"]),
    ("Go to Ken's room and tell him to come down.",
     ["Go to Ken's room", "Find the person Ken", "Say please come down"]),
    ("Someone's at the door - please welcome them and show them to the living room.",
     ["Go to the door", "Find the someone", "Greet them", "Guide them to the living room"]),
])
def test_where_people_and_things_are_said_to_be(home: Planner, text: str,
                                                expected: list[str]) -> None:
    assert home.plan(text).steps == expected


def test_close_it_after_is_done_before_leaving(home: Planner) -> None:
    assert home.plan("Bring me a beer and close the fridge after.").steps == [
        "Go to the fridge", "Find the beer", "Pick the beer", "Close the fridge",
        "Go to the @user@", "Pass"]


@pytest.mark.parametrize("correction,expected", [
    ("no, get it from the Subway", ["Go to the Subway", "Buy @drink@", "Go to the @user@", "Pass"]),
    ("no, bring it to Inaba's desk",
     ["Go to the fridge", "Pick @drink@", "Go to Inaba's desk", "Find the person Inaba", "Pass"]),
    ("no, leave it on Inaba's desk",
     ["Go to the fridge", "Pick @drink@", "Go to Inaba's desk", "Place it"]),
    ("no, take it to Kurotobi", ["Go to the fridge", "Pick @drink@", "Go to Kurotobi's desk",
                                 "Find the person Kurotobi", "Pass"]),
])
def test_a_correction_in_words_is_read_by_the_parser(correction: str,
                                                     expected: list[str]) -> None:
    from errandbot.config import PlannerConfig
    from errandbot.planner.factory import make_backend

    planner = Planner(make_backend(PlannerConfig()), SkillLibrary.builtin(),
                      PlaceMap.named("eng2"))
    plan = planner.plan("Go to the fridge and give me @drink@.", correction=correction,
                        previous=["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"])
    assert plan.steps == expected


def test_a_note_with_a_person_before_the_thing_is_not_read_as_mine(home: Planner) -> None:
    with pytest.raises(PlanError):  # "Ken. Beer.": for Ken, or from Ken? not said
        home.plan("Ken. Beer.")


def test_a_second_errand_keeps_its_own_recipient(home: Planner) -> None:
    assert home.plan("Bring me @drink@ from the fridge and Ken @snack@ from the pantry.").steps[
        -3:] == ["Go to Ken's room", "Find the person Ken", "Pass"]


@pytest.mark.parametrize(("text", "expected"), [
    ("I spilled my tea, so bring me the tissues from the counter.",
     ["Go to the counter", "Find the tissues", "Pick the tissues", "Go to the @user@", "Pass"]),
    ("We've finished lunch. Take the tray from my desk to the counter.",
     ["Go to my desk", "Find the tray", "Pick the tray", "Go to the counter", "Place it"]),
])
def test_an_account_of_what_happened_asks_for_nothing(planner: Planner, text: str,
                                                       expected: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


def test_come_back_up_in_an_account_is_the_way_to_the_next_step(planner: Planner) -> None:
    plan = planner.plan("First I'd go down to the Subway, I buy @food@, then I come back up and "
                        "give it to Inaba.")
    assert plan.steps == ["Go to the Subway", "Buy @food@", "Go to Inaba's desk",
                          "Find the person Inaba", "Pass"]
    assert planner.plan("Go to the Subway, buy @food@ and come back up.").steps[-2:] == [
        "Go to the @user@", "Pass"]  # what was bought and brought back is theirs


@pytest.mark.parametrize(("text", "expected"), [
    ("Is there any milk left? Check the fridge.", ["Go to the fridge",
                                                   "Observe the fridge for milk"]),
    ("Is there any milk in the fridge?", ["Go to the fridge", "Observe the fridge for milk"]),
])
def test_a_question_whether_a_thing_is_there_says_what_to_look_for(
        home: Planner, text: str, expected: list[str]) -> None:
    assert home.plan(text).steps == expected


@pytest.mark.parametrize(("text", "expected"), [
    ("Please check how many chairs are in room 73A3.",
     ["Go to room 73A3", "Count the chairs", "Go to the @user@", "Say how many there are"]),
    ("Bring the guest sitting at the door of the lab to Inaba's desk.",
     ["Go to the door of the lab", "Find the guest sitting", "Guide them to Inaba's desk"]),
    ("Say thanks to Inaba for the coffee.",
     ["Go to Inaba's desk", "Find the person Inaba", "Say thanks for the coffee"]),
    ("Go to the combustible trash box and throw away the empty bottle on my desk.",
     ["Go to my desk", "Find the empty bottle", "Pick the empty bottle",
      "Go to the combustible trash box", "Place it"]),
])
def test_everyday_phrasings_at_the_lab(planner: Planner, text: str, expected: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


def test_throwing_away_with_no_bin_named_is_not_done(planner: Planner) -> None:
    with pytest.raises(PlanError, match="no skill to throw"):
        planner.plan("Throw away the bottle on my desk.")


@pytest.mark.parametrize(("text", "expected", "not_done"), [
    ("Take @snack@ from the pantry to Ken and close the door after.",
     ["Go to the pantry", "Pick @snack@", "Close the pantry", "Go to Ken's room",
      "Find the person Ken", "Pass"], []),
    ("Bring me a plaster from the bathroom.",
     ["Go to the bathroom cabinet", "Find the plaster", "Pick the plaster", "Go to the @user@",
      "Pass"], []),
    ("Ask Ken to come down and then set the table.",
     ["Go to Ken's room", "Find the person Ken", "Say please come down"], ["set the table"]),
])
def test_everyday_phrasings_at_home(home: Planner, text: str, expected: list[str],
                                    not_done: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, [n.text for n in plan.not_done]) == (expected, not_done)


@pytest.mark.parametrize(("text", "expected"), [
    ("Tell Inaba, not Inoue, that the meeting moved to Friday.",
     ["Go to Inaba's desk", "Find the person Inaba", "Say the meeting moved to Friday"]),
    ("Boss coffee pls, im parched",
     ["Go to the fridge", "Find the Boss coffee", "Pick the Boss coffee", "Go to the @user@",
      "Pass"]),
    ("Buy me @food@ at the Subway and leave it on my desk, I'll be in a meeting.",
     ["Go to the Subway", "Buy @food@", "Go to my desk", "Place it"]),
])
def test_asides_and_how_the_person_is_ask_for_nothing(planner: Planner, text: str,
                                                       expected: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


def test_greetings_and_where_others_are_going_ask_for_nothing(home: Planner) -> None:
    assert home.plan("Hiya! Bring Ken @snack@ from the larder, he's off out.").steps == [
        "Go to the larder", "Pick @snack@", "Go to Ken's room", "Find the person Ken", "Pass"]
    assert home.plan("Go back to your dock, you're done for today.").steps == ["Go to your dock"]


@pytest.mark.parametrize(("text", "expected"), [
    ("Walk Grandma over to the sofa",
     ["Go to Grandma's armchair", "Find the person Grandma", "Guide them to the sofa"]),
    ("Look in on Ken, is he in the garden?", ["Go to the garden", "Find the person Ken"]),
    ("go to the front door and greet whoever is there",
     ["Go to the front door", "Find the person", "Greet them"]),
    ("Take the book from the bookshelf and bring it to me in bed",
     ["Go to the bookshelf", "Find the book", "Pick the book", "Go to the bedroom", "Pass"]),
    ("Buy @pastry@ at the cafe and put it on the coffee table for Grandma",
     ["Go to the cafe", "Buy @pastry@", "Go to the coffee table", "Place it"]),
    ("Go to the garden and follow Mum about for a while",
     ["Go to the garden", "Find the person Mum", "Follow them"]),
])
def test_people_at_home_said_the_way_people_say_it(home: Planner, text: str,
                                                   expected: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


def test_a_person_described_where_they_sit_is_found_there(planner: Planner) -> None:
    assert planner.plan("Bring a @drink@ to the woman sitting in front of the TV").steps == [
        "Go to the fridge", "Pick @drink@", "Go to the TV", "Find the woman sitting", "Pass"]


def test_one_recipient_for_two_things_from_two_stores(home: Planner) -> None:
    plan = home.plan("Take Ken @drink@ from the fridge and @snack@ from the pantry")
    assert plan.steps == ["Go to the fridge", "Pick @drink@", "Go to Ken's room",
                          "Find the person Ken", "Pass", "Go to the pantry", "Pick @snack@",
                          "Go to Ken's room", "Find the person Ken", "Pass"]


def test_answering_someones_question_goes_to_them(home: Planner) -> None:
    plan = home.plan("Please answer Ken's question, he keeps asking me about trains.")
    assert plan.steps == ["Go to Ken's room", "Find the person Ken", "Answer question"]


@pytest.mark.parametrize(("text", "expected"), [
    ("Leave @drink@ on the TV table for the visitors.",
     ["Go to the fridge", "Pick @drink@", "Go to the TV table", "Place it"]),
    ("Ask Inaba whether he is free this afternoon.",
     ["Go to Inaba's desk", "Find the person Inaba", "Say Are you free this afternoon?"]),
    ("Put the Boss back in the fridge. The one I left on the TV desk, I mean.",
     ["Go to the TV desk", "Find the Boss", "Pick the Boss", "Go to the fridge",
      "Open the fridge", "Place it in the fridge", "Close the fridge"]),
])
def test_which_thing_for_whom_and_what_to_ask(planner: Planner, text: str,
                                             expected: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


def test_a_look_and_then_what_it_is_for(home: Planner) -> None:
    assert home.plan("Take a quick look at the bedside table: is my phone there?").steps == [
        "Go to the bedside table", "Observe the bedside table for my phone"]


@pytest.mark.parametrize(("text", "expected"), [
    ("take a cola to my nan",
     ["Go to the fridge", "Find the cola", "Pick the cola", "Go to Grandma's armchair",
      "Find the person Grandma", "Pass"]),
    ("Buy a newspaper for Ken at the corner shop.",
     ["Go to the corner shop", "Buy a newspaper", "Go to Ken's room", "Find the person Ken",
      "Pass"]),
])
def test_family_words_and_buying_for_someone(home: Planner, text: str,
                                             expected: list[str]) -> None:
    assert home.plan(text).steps == expected


def test_going_to_a_floor_before_a_place_on_it_is_the_way_there(planner: Planner) -> None:
    assert planner.plan("Go down to the second floor and buy @food@ at the Subway.").steps == [
        "Go to the Subway", "Buy @food@"]


def test_a_thing_left_open_is_what_to_close(planner: Planner) -> None:
    assert planner.plan("The fridge is open again. Close it, would you?").steps == [
        "Go to the fridge", "Close the fridge"]


@pytest.mark.parametrize(("text", "expected", "not_done"), [
    ("Get Inaba a coffee from the fridge and also tell Inoue that the seminar moved.",
     ["Go to the fridge", "Find the coffee", "Pick the coffee", "Go to Inaba's desk",
      "Find the person Inaba", "Pass", "Go to Inoue's desk", "Find the person Inoue",
      "Say the seminar moved"], []),
    ("Go to the printer in 73A3 and then go wait by the charging dock.",
     ["Go to the printer in 73A3", "Go to the charging dock"], ["wait"]),
])
def test_two_people_and_a_wait(planner: Planner, text: str, expected: list[str],
                               not_done: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, [n.text for n in plan.not_done]) == (expected, not_done)


@pytest.mark.parametrize(("text", "expected", "not_done"), [
    ("Bring Mum the crisps, no wait, the peanuts.",
     ["Go to the pantry", "Find the peanuts", "Pick the peanuts", "Go to Mum's bench",
      "Find the person Mum", "Pass"], []),
    ("Bring me the toothpaste from the cabinet and run me a bath.",
     ["Go to the bathroom cabinet", "Find the toothpaste", "Pick the toothpaste",
      "Go to the @user@", "Pass"], ["run me a bath"]),
    ("Tell Grandma tea is ready and help her up.",
     ["Go to Grandma's armchair", "Find the person Grandma", "Say tea is ready"],
     ["help her up"]),
])
def test_corrections_chores_and_help_at_home(home: Planner, text: str, expected: list[str],
                                             not_done: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, [n.text for n in plan.not_done]) == (expected, not_done)


@pytest.mark.parametrize(("text", "expected"), [
    ("um could you go to inoue san and tell her er the parcel came",
     ["Go to Inoue's desk", "Find the person Inoue", "Say the parcel came"]),
    ("Take a Boss to the desk of Professor Inaba.",
     ["Go to the fridge", "Find the Boss", "Pick the Boss", "Go to Professor Inaba's desk",
      "Place it"]),
    ("Bring a @drink@ to Inoue's desk and leave it there.",
     ["Go to the fridge", "Pick @drink@", "Go to Inoue's desk", "Place it"]),
    ("Go to Kurotobi and give him a Boss.",
     ["Go to the fridge", "Find the Boss", "Pick the Boss", "Go to Kurotobi's desk",
      "Find the person Kurotobi", "Pass"]),
])
def test_how_people_say_it_aloud(planner: Planner, text: str, expected: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


@pytest.mark.parametrize(("text", "expected"), [
    ("um go to the shop get a newspaper give it to grandma",
     ["Go to the shop", "Buy the newspaper", "Go to Grandma's armchair",
      "Find the person Grandma", "Pass"]),
    ("okay so go to the cafe get me a latte",
     ["Go to the cafe", "Buy the latte", "Go to the @user@", "Pass"]),
    ("Go to the corner shop, get a newspaper and give it to Ken.",
     ["Go to the corner shop", "Buy the newspaper", "Go to Ken's room", "Find the person Ken",
      "Pass"]),
])
def test_spoken_run_ons_and_getting_things_at_a_shop(home: Planner, text: str,
                                                     expected: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


@pytest.mark.parametrize(("text", "expected"), [
    ("First bring me the paracetamol from the cabinet, then a cola from the fridge.",
     ["Go to the bathroom cabinet", "Find the paracetamol", "Pick the paracetamol",
      "Go to the @user@", "Pass", "Go to the fridge", "Find the cola", "Pick the cola",
      "Go to the @user@", "Pass"]),
    ("Pop down to the corner shop for bread.",
     ["Go to the corner shop", "Buy the bread", "Go to the @user@", "Pass"]),
    ("Could you get the newspaper from the shop for Grandma?",
     ["Go to the shop", "Buy the newspaper", "Go to Grandma's armchair",
      "Find the person Grandma", "Pass"]),
])
def test_lists_of_errands_and_what_to_shop_for(home: Planner, text: str,
                                               expected: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


def test_a_second_thing_for_someone_else_after_a_comma(planner: Planner) -> None:
    plan = planner.plan("Get a @food@ for me from the Subway, a @drink@ for Inoue from the "
                        "fridge.")
    assert plan.steps == ["Go to the Subway", "Buy @food@", "Go to the @user@", "Pass",
                          "Go to the fridge", "Pick @drink@", "Go to Inoue's desk",
                          "Find the person Inoue", "Pass"]


def test_one_variable_asked_for_twice_is_fetched_twice(planner: Planner) -> None:
    plan = planner.plan("Bring me a @drink@ and bring Inoue a @drink@ as well.")
    assert plan.steps == ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass",
                          "Go to the fridge", "Pick @drink@", "Go to Inoue's desk",
                          "Find the person Inoue", "Pass"]


def test_a_dish_named_with_and_is_one_thing(home: Planner) -> None:
    assert home.plan("Buy a ham and cheese toastie at the corner cafe.").steps == [
        "Go to the corner cafe", "Buy a ham and cheese toastie"]


@pytest.mark.parametrize(("text", "expected"), [
    ("Could you check whether Professor Inaba is in his office?",
     ["Go to Inaba's desk", "Find the person Professor Inaba"]),
    ("Bring the cup from next to the microwave to Inoue.",
     ["Go to the microwave", "Find the cup", "Pick the cup", "Go to Inoue's desk",
      "Find the person Inoue", "Pass"]),
])
def test_whether_someone_is_in_and_a_thing_next_to_a_place(planner: Planner, text: str,
                                                           expected: list[str]) -> None:
    assert planner.plan(text).steps == expected


def test_asking_whether_with_nothing_to_look_at_is_not_read(planner: Planner) -> None:
    """Said back to the person, the question would be another errand than asked."""
    with pytest.raises(PlanError):
        planner.plan("Go to the charging dock and tell me whether the Fetch is plugged in.")


def test_a_hug_is_not_a_thing_to_hand_over(home: Planner) -> None:
    plan = home.plan("Tell Ken dinner is ready and give him a big hug.")
    assert plan.steps == ["Go to Ken's room", "Find the person Ken", "Say dinner is ready"]
    assert [n.text for n in plan.not_done] == ["give him a big hug"]


@pytest.mark.parametrize(("text", "expected"), [
    ("Long day. Bring me a @drink@ from the fridge, I'm on the sofa.",
     ["Go to the fridge", "Pick @drink@", "Go to the sofa", "Pass"]),
    ("omg can u get me a @coffee@ from the cafe rn",
     ["Go to the cafe", "Buy @coffee@", "Go to the @user@", "Pass"]),
    ("Thank you for having me! Please give Grandma the book from the dining table.",
     ["Go to the dining table", "Find the book", "Pick the book", "Go to Grandma's armchair",
      "Find the person Grandma", "Pass"]),
    ("bring a @snack@ to Ken from the pantry he's starving",
     ["Go to the pantry", "Pick @snack@", "Go to Ken's room", "Find the person Ken", "Pass"]),
    ("Take the butter out of the fridge and put it on the kitchen counter, so it softens.",
     ["Go to the fridge", "Find the butter", "Pick the butter", "Go to the kitchen counter",
      "Place it"]),
])
def test_context_said_around_the_request(home: Planner, text: str, expected: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


@pytest.mark.parametrize(("text", "expected"), [
    ("Please tell to Grandma the taxi is here.",
     ["Go to Grandma's armchair", "Find the person Grandma", "Say the taxi is here"]),
    ("Would you be kind enough to show me where the bathroom is?",
     ["Guide me to the bathroom"]),
    ("Could you ask the cafe for a @coffee@ and bring it up to me?",
     ["Go to the cafe", "Buy @coffee@", "Go to the @user@", "Pass"]),
    ("Robot, dear... could you bring me... a glass of @drink@ from the fridge?",
     ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]),
])
def test_how_visitors_and_the_elderly_ask(home: Planner, text: str,
                                          expected: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


@pytest.mark.parametrize(("text", "expected"), [
    ("Could you say hello to Inoue from me? We met at IROS.",
     ["Go to Inoue's desk", "Find the person Inoue", "Say hello from the person who sent me"]),
    ("I forget my charger on the counter, please bring it my desk.",
     ["Go to the counter", "Find the charger", "Pick the charger", "Go to my desk",
      "Place it"]),
])
def test_how_a_visiting_researcher_asks(planner: Planner, text: str,
                                        expected: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


@pytest.mark.parametrize(("text", "expected"), [
    ("I would not say no to a @drink@ now.",
     ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]),
    ("It'd be great if someone got me a @food@ from the Subway.",
     ["Go to the Subway", "Buy @food@", "Go to the @user@", "Pass"]),
    ("so um i need a @drink@ from the fridge and uh yeah that's all",
     ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]),
])
def test_requests_said_as_wishes(planner: Planner, text: str, expected: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


def test_a_visitor_said_to_be_somewhere_is_found_there_when_the_errand_is_for_them(
        planner: Planner) -> None:
    assert planner.plan("There's a guest at the lab door, please take them to Inoue's desk."
                        ).steps == ["Go to the lab door", "Find the guest",
                                    "Guide them to Inoue's desk"]


def test_a_person_found_somewhere_is_looked_for_there_again(home: Planner) -> None:
    plan = home.plan("Go to the garden and find the man in the red hat, then give him a "
                     "croissant from the cafe.")
    assert plan.steps == ["Go to the cafe", "Buy the croissant", "Go to the garden",
                          "Find the man in the red hat", "Pass"]


def test_go_see_someone(planner: Planner) -> None:
    assert planner.plan("Go see Inoue, say hello from me.").steps == [
        "Go to Inoue's desk", "Find the person Inoue", "Say hello from the person who sent me"]


def test_someone_needed_to_do_something_is_the_robot(planner: Planner) -> None:
    plan = planner.plan("I need someone to answer a guest's questions at the 1F elevator hall. "
                        "Could you do that?")
    assert plan.steps == ["Go to the 1F elevator hall", "Find the guest", "Answer questions"]


def test_an_honorific_is_dropped_after_a_name_only(planner: Planner) -> None:
    from errandbot.planner.parse.reading import read

    assert read("Go to Inoue-san and tell her the parcel came").clauses[0] == "Go to Inoue"
    assert "san francisco" in read("Take this to the san francisco office").clauses[0]


@pytest.mark.parametrize(("text", "expected"), [
    ("is inoue in or nah", ["Go to Inoue's desk", "Find the person Inoue"]),
    ("Follow me please, I show you where my new desk is.", ["Follow me"]),
])
def test_short_questions_and_reasons(planner: Planner, text: str, expected: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


def test_what_a_thing_is_for_changes_nothing(home: Planner) -> None:
    assert home.plan("Get Ken a @snack@ from the pantry for school.").steps == [
        "Go to the pantry", "Pick @snack@", "Go to Ken's room", "Find the person Ken", "Pass"]


@pytest.mark.parametrize("opener", ["May I ask you to", "Would you be so good as to",
                                    "I'd be grateful if you could"])
def test_formal_openers(planner: Planner, opener: str) -> None:
    assert planner.plan(f"{opener} fetch @drink@ from the fridge for me?").steps == [
        "Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]


def test_numbered_steps_and_the_door_of_what_was_opened(planner: Planner) -> None:
    plan = planner.plan("First, go to the fridge. Second, open it and take out @drink@. "
                        "Third, shut the door. Lastly, hand it to me.")
    assert [c.skill for c in plan.calls] == ["go_to", "open", "pick", "close", "go_to", "pass"]
    assert plan.steps[3] == "Close it"


def test_the_door_with_nothing_open_is_a_door(planner: Planner) -> None:
    assert planner.plan("Close the door.").steps == ["Go to the door", "Close the door"]


def test_inform_someone_is_telling_them(planner: Planner) -> None:
    plan = planner.plan("Please inform Kurotobi that the demo moved to this afternoon.")
    assert (plan.steps, plan.not_done) == (
        ["Go to Kurotobi's desk", "Find the person Kurotobi",
         "Say the demo moved to this afternoon"], [])


def test_a_wish_then_bring_me_one_is_one_errand(planner: Planner) -> None:
    plan = planner.plan("I could use a cola, right? Grab me one from the fridge.")
    assert plan.steps == ["Go to the fridge", "Find the cola", "Pick the cola",
                          "Go to the @user@", "Pass"]


def test_a_wish_then_another_thing_is_two(planner: Planner) -> None:
    from errandbot.planner.parse.reading import read

    assert read("I need a pen. Bring me a notebook too.").clauses == [
        "bring me a pen", "Bring me a notebook too"]


def test_wanting_to_do_something_oneself_is_no_thing_to_fetch(home: Planner) -> None:
    plan = home.plan("Take me to the garden please, I want rest on the bench.")
    assert [c.skill for c in plan.calls] == ["guide"]


def test_skill_names_typed_as_identifiers(home: Planner) -> None:
    plan = home.plan("go_to the pantry, pick_up @snack@, then go_to the study desk and do the "
                     "handover")
    assert [c.skill for c in plan.calls] == ["go_to", "pick", "go_to", "pass"]
    assert plan.steps[-2:] == ["Go to the study desk", "Pass"]


def test_an_underscore_in_a_variable_is_kept(planner: Planner) -> None:
    assert planner.plan("Bring me @cold_drink@ from the fridge").steps[1] == "Pick @cold_drink@"


def test_whose_desk_the_robot_went_to_is_who_her_means(planner: Planner) -> None:
    plan = planner.plan("Go to Kurotobi's desk, say hello to him, then guide him to the "
                        "fridge.")
    assert plan.steps == ["Go to Kurotobi's desk", "Find the person Kurotobi", "Greet them",
                          "Guide them to the fridge"]


def test_handing_over_what_was_just_handed_over_is_said_once(planner: Planner) -> None:
    plan = planner.plan("Take @drink@ from the fridge to Inoue and hand it to her.")
    assert [c.skill for c in plan.calls] == ["go_to", "pick", "go_to", "find_person", "pass"]


def test_steps_numbered_in_words(home: Planner) -> None:
    plan = home.plan("Step one, go to the pantry. Step two, pick up @snack@. Step three: bring "
                     "it to Ken.")
    assert [c.skill for c in plan.calls] == ["go_to", "pick", "go_to", "find_person", "pass"]


@pytest.mark.parametrize("text,expected", [
    ("My colleague is waiting at the 1F elevator hall. Please bring her up to me.",
     ["Go to the 1F elevator hall", "Find the colleague", "Guide them to the @user@"]),
    ("meet my colleague Dr. Okafor at the 1F elevator hall and bring her up to 73B2",
     ["Go to the 1F elevator hall", "Find the person Dr Okafor", "Guide them to 73B2"]),
    ("bring Inoue to me", ["Go to Inoue's desk", "Find the person Inoue",
                           "Guide them to the @user@"]),
    # "them" after a thing found is the thing
    ("Find my keys on the big table and bring them to me.",
     ["Go to the big table", "Find my keys", "Pick the keys", "Go to the @user@", "Pass"]),
])
def test_a_person_brought_to_someone_is_guided(planner: Planner, text: str,
                                               expected: list[str]) -> None:
    """A person brought somewhere walks there with the robot: "bring her to me" guides her to
    where the person who asked is; "Dr." is a title, not the end of a sentence."""
    assert planner.plan(text).steps == expected


def test_a_second_purchase_after_a_delivery_is_bought_at_the_same_shop(home: Planner) -> None:
    """"buy a @snack@ for Ken and a @snack@ for me": the robot carries one thing at a time, so
    it goes back to the shop for the second; a purchase after a move somewhere that is no shop
    is still refused there, not taken back to the shop."""
    assert home.plan("Go to the corner shop, buy a @snack@ for Ken and a @snack@ for me.").steps \
        == ["Go to the corner shop", "Buy @snack@", "Go to Ken's room", "Find the person Ken",
            "Pass", "Go to the corner shop", "Buy @snack@", "Go to the @user@", "Pass"]
    with pytest.raises(PlanError):
        home.plan("Go to the corner shop and buy a @snack@ for Ken, then go to the kitchen and "
                  "buy @snack@")


def test_a_place_said_again_by_where_it_is(planner: Planner, home: Planner) -> None:
    """", the one right above the lobby" after a place says which place again; the same
    words after a thing ("the one on the TV desk") say which thing, and are kept."""
    plan = planner.plan("Go to the sandwich shop on the second floor, the one right above the "
                        "lobby, and get me a @food@.")
    assert [c.skill for c in plan.calls] == ["go_to", "buy", "go_to", "pass"]
    plan = home.plan("Get me @drink@ from the fridge in the kitchen, the one next to the pantry.")
    assert plan.steps[0] == "Go to the fridge in the kitchen"
    plan = planner.plan("Put the Pocari back in the fridge. The one I left on the TV desk, I mean.")
    assert plan.steps[0] == "Go to the TV desk"


def test_four_for_for_in_a_text_message(planner: Planner) -> None:
    from errandbot.planner.parse.reading import read

    assert read("get @drink@ 4 me from the fridge").clauses == [
        "get @drink@ for me from the fridge"]
    assert read("get 4 cups from the counter").clauses == ["get 4 cups from the counter"]
    assert planner.plan("bring a tea 4 inoue from the fridge").steps[-3:] == [
        "Go to Inoue's desk", "Find the person Inoue", "Pass"]


def test_several_things_for_one_person_are_brought_one_trip_each(planner: Planner) -> None:
    """The robot carries one thing at a time: the second comes from where the first was."""
    assert planner.plan("Give me @drink@ and @drink2@.").steps == [
        "Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass", "Go to the fridge",
        "Pick @drink2@", "Go to the @user@", "Pass"]


def test_a_second_thing_kept_nowhere_known_is_not_fetched_from_where_the_first_was(
        home: Planner) -> None:
    """The spoon is not looked for in the fridge the yogurt came from: the errand is refused."""
    with pytest.raises(PlanError):
        home.plan("Bring me a yogurt and a spoon.")
    assert home.plan("Bring me a yogurt and a spoon from the kitchen.").steps[-5:] == [
        "Go to the kitchen", "Find the spoon", "Pick the spoon", "Go to the @user@", "Pass"]


def test_a_thing_said_by_its_initials_is_the_one_stored_item_they_spell(home: Planner) -> None:
    assert home.plan("Fetch me the OJ, please.").steps == [
        "Go to the fridge", "Find the orange juice", "Pick the orange juice", "Go to the @user@",
        "Pass"]


@pytest.mark.parametrize("text,expected", [
    ("A loaf of bread is to be bought at the corner shop and left on the kitchen counter.",
     ["Go to the corner shop", "Buy a loaf of bread", "Go to the kitchen counter", "Place it"]),
    ("The chairs in the garden are to be counted and reported back to me.",
     ["Go to the garden", "Count the chairs", "Go to the @user@", "Say what you found"]),
    ("Mum is to be found and told that lunch is ready.",
     ["Go to Mum's bench", "Find the person Mum", "Say lunch is ready"]),
    ("The cookies in the pantry are wanted in the living room.",
     ["Go to the pantry", "Find the cookies", "Pick the cookies", "Go to the living room",
      "Place it"]),
    ("The visitor at the door needs to be shown to the living room.",
     ["Go to the door", "Find the visitor", "Guide them to the living room"]),
])
def test_a_request_in_the_passive_is_the_same_request(home: Planner, text: str,
                                                       expected: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


def test_what_should_be_done_is_not_read_as_a_request(home: Planner) -> None:
    """"should be" says what is expected more often than it asks for it."""
    with pytest.raises(PlanError):
        home.plan("The bread should be bought at the corner shop.")


@pytest.mark.parametrize("text,expected", [
    ("Would you mind swinging by the cafe and getting me a cappuccino?",
     ["Go to the cafe", "Buy the cappuccino", "Go to the @user@", "Pass"]),
    ("Stop off at the corner shop and buy some bread.",
     ["Go to the corner shop", "Buy some bread"]),
    ("Could you grab me a can of cola from the fridge? Appreciate it!",
     ["Go to the fridge", "Find the can of cola", "Pick the can of cola", "Go to the @user@",
      "Pass"]),
    ("On the kitchen counter there are some cookies, bring me one.",
     ["Go to the kitchen counter", "Find the cookies", "Pick the cookies", "Go to the @user@",
      "Pass"]),
    ("Put the cheese back in the fridge, someone left it on the kitchen counter.",
     ["Go to the kitchen counter", "Find the cheese", "Pick the cheese", "Go to the fridge",
      "Open the fridge", "Place it in the fridge", "Close the fridge"]),
    ("I left my glasses behind the TV, can you bring them to me?",
     ["Go to the TV", "Find the glasses", "Pick the glasses", "Go to the @user@", "Pass"]),
])
def test_visits_thanks_and_where_things_were_left(home: Planner, text: str,
                                                  expected: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


def test_stop_doing_something_is_still_a_negation(home: Planner) -> None:
    with pytest.raises(PlanError, match="can be done"):
        home.plan("Stop following me.")


def test_the_desk_of_someone_the_world_does_not_know_is_not_some_other_desk(
        planner: Planner) -> None:
    with pytest.raises(InputError, match="unknown place \"Yamamoto's desk\""):
        planner.plan("Go to Yamamoto's desk and tell him the meeting moved.")


@pytest.mark.parametrize("text,expected", [
    ("Get me a @snack@ from the cupboard next to the fridge.",
     ["Go to the pantry", "Pick @snack@", "Go to the @user@", "Pass"]),
    ("Put @snack@ from the cupboard where we keep the crisps on the coffee table.",
     ["Go to the pantry", "Pick @snack@", "Go to the coffee table", "Place it"]),
    ("Go into the room with the washing machine.", ["Go to the laundry room"]),
])
def test_a_place_said_by_what_is_near_it_or_what_it_keeps(home: Planner, text: str,
                                                         expected: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (expected, [])


def test_a_description_the_map_does_not_settle_is_not_guessed(home: Planner) -> None:
    """No cupboard stands near the front door: the errand is refused, not sent elsewhere."""
    with pytest.raises(PlanError, match="leaves out 'cupboard'"):
        home.plan("Take the cola from the fridge to the cupboard next to the front door.")


def test_a_thing_is_kept_where_an_item_of_its_kind_is_not_where_its_word_appears(
        home: Planner) -> None:
    """A hot chocolate is no Chocolate Cookie: it is not fetched from the pantry, nor picked up
    where the last thing was just handed over: it is the cafe's Hot Chocolate, the one item
    whose name has every word of it (the corner shop's Chocolate Bar has one)."""
    assert _skills(home, "Get me an Americano from the cafe and a hot chocolate for Ken.")[
        4:6] == ["go_to:/home/1f/cafe", "buy:hot chocolate"]
    assert home.plan("Bring me some oat bars.").steps[0] == "Go to the pantry"
    assert home.plan("Give Ken the cola and take his mug to the kitchen.").steps[-4:] == [
        "Find the mug", "Pick the mug", "Go to the kitchen", "Place it"]


@pytest.mark.parametrize(("text", "expected"), [
    # "this mug": the one beside the person who asks
    ("Put this mug in the sink.",
     ["Go to the @user@", "Find the mug", "Pick the mug", "Go to the sink", "Place it"]),
    # a word called out before the errand is no step of it
    ("Roger! Bring me a Georgia from the fridge.",
     ["Go to the fridge", "Find the Georgia", "Pick the Georgia", "Go to the @user@", "Pass"]),
    # a wish said as what would help
    ("A Georgia from the fridge would be perfect right now.",
     ["Go to the fridge", "Find the Georgia", "Pick the Georgia", "Go to the @user@", "Pass"]),
    # a wish for a kind, then the thing of that kind: one delivery, not two
    ("I need something to drink, could you grab me a cola from the fridge?",
     ["Go to the fridge", "Find the cola", "Pick the cola", "Go to the @user@", "Pass"]),
    # an account before the request, then the request
    ("Ugh, what a morning, my build broke twice, so a Georgia would save my life, could you "
     "bring me one?",
     ["Go to the fridge", "Find the Georgia", "Pick the Georgia", "Go to the @user@", "Pass"]),
    # a correction said without a pause replaces the place it names
    ("take the box from the counter to the sink no sorry to the TV desk",
     ["Go to the counter", "Find the box", "Pick the box", "Go to the TV desk", "Place it"]),
    # "... is fine" after "sorry, no": the thing instead
    ("Bring me a Georgia, sorry, no, @drink@ from the fridge is fine.",
     ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]),
])
def test_what_people_say_around_and_inside_a_request(planner: Planner, text: str,
                                                     expected: list[str]) -> None:
    plan = planner.plan(text)
    assert plan.steps == expected and not plan.not_done


@pytest.mark.parametrize(("text", "expected"), [
    # "No wait, tell Grandma": the same message to someone else
    ("Tell Mum the taxi is here. No wait, tell Grandma.",
     ["Go to Grandma's armchair", "Find the person Grandma", "Say the taxi is here"]),
    # the choice is the person's, on site; taken up to Ken's room it is for Ken
    ("Buy Ken @pastry@ at the cafe, whatever looks good, and take it to his room.",
     ["Go to the cafe", "Buy @pastry@", "Go to Ken's room", "Find the person Ken", "Pass"]),
    ("Take a cola from the fridge up to Ken's room.",
     ["Go to the fridge", "Find the cola", "Pick the cola", "Go to Ken's room",
      "Find the person Ken", "Pass"]),
])
def test_corrections_places_and_rooms_at_home(home: Planner, text: str,
                                              expected: list[str]) -> None:
    plan = home.plan(text)
    assert plan.steps == expected and not plan.not_done


@pytest.mark.parametrize("text", [
    # what someone else is to do, after an aside, is not dropped as chatter
    "Get me @sandwich@ from Subway, sorry, and have them toast it.",
    # a possessive "this week's" is no thing beside the person
    "Bring me this week's post.",
])
def test_a_request_hidden_in_an_aside_is_not_planned_without_it(planner: Planner,
                                                                text: str) -> None:
    with pytest.raises((PlanError, InputError)):
        planner.plan(text)


@pytest.mark.parametrize(("text", "expected"), [
    # "next to the microwave" says which fridge, not where the drink goes
    ("Take a Georgia out of the fridge next to the microwave and bring it to me.",
     ["Go to the fridge next to the microwave", "Find the Georgia", "Pick the Georgia",
      "Go to the @user@", "Pass"]),
    # a note: the way, then what goes along it
    ("counter to my desk, @snack@ please",
     ["Go to counter", "Pick @snack@", "Go to my desk", "Place it"]),
])
def test_which_place_and_which_way(planner: Planner, text: str, expected: list[str]) -> None:
    assert planner.plan(text).steps == expected


def test_left_with_him_in_his_room_is_handed_to_him(home: Planner) -> None:
    plan = home.plan("Ken hasn't slept. Take @snack@ from the pantry up to his room and leave "
                     "it with him.")
    assert plan.steps == ["Go to the pantry", "Pick @snack@", "Go to Ken's room",
                          "Find the person Ken", "Pass"]


def test_a_verb_that_takes_an_object_is_a_noun_without_one() -> None:
    from errandbot.planner.parse.clauses import at_verbs

    assert at_verbs("go to the sandwich place on the second floor") == [
        "go to the sandwich place on the second floor"]
    assert at_verbs("go to the lab pick up the cups") == ["go to the lab", "pick up the cups"]


def test_chuck_it_in_the_bin_puts_it_there(planner: Planner) -> None:
    plan = planner.plan("There's a cup on the counter, chuck it in the combustible trash box.")
    assert plan.steps[-2:] == ["Go to the combustible trash box", "Place it"]
    assert plan.steps[0] == "Go to the counter"


def test_forget_that_takes_back_the_whole_sentence_before(planner: Planner) -> None:
    plan = planner.plan("Go to the door of 73B2 and wait for the visitor. No, actually, forget "
                        "that, just bring me @snack@ from the counter.")
    assert plan.steps == ["Go to the counter", "Pick @snack@", "Go to the @user@", "Pass"]
    assert not plan.not_done  # the wait it could not do went with it


@pytest.mark.parametrize(("text", "expected"), [
    ("Look for the TV remote on the TV desk. If you find it, bring it to me.",
     ["Go to the TV desk", "Find the TV remote", "Pick the TV remote", "Go to the @user@",
      "Pass"]),
    ("Check whether Professor Inaba is at his desk and if he is, tell him the seminar moved.",
     ["Go to Inaba's desk", "Find the person Professor Inaba", "Say the seminar moved"]),
])
def test_a_condition_that_is_the_look_succeeding_is_the_plan_itself(
        planner: Planner, text: str, expected: list[str]) -> None:
    plan = planner.plan(text)
    assert plan.steps == expected and not plan.not_done


def test_a_real_condition_after_a_look_is_still_named(planner: Planner) -> None:
    plan = planner.plan("Look for the TV remote on the TV desk. If it is broken, bring it to me.")
    assert [d.text for d in plan.not_done] == ["If it is broken"]


def test_a_need_then_a_request_for_someone_else_is_both(home: Planner) -> None:
    plan = home.plan("Mum fancies a @snack@. Also could you get me a @drink@?")
    assert plan.steps == ["Go to the pantry", "Pick @snack@", "Go to Mum's bench",
                          "Find the person Mum", "Pass", "Go to the fridge", "Pick @drink@",
                          "Go to the @user@", "Pass"]


def test_what_the_speaker_will_do_themselves_is_no_step(home: Planner) -> None:
    plan = home.plan("Put @drink@ from the fridge on the landing, I'll collect it later.")
    assert plan.steps == ["Go to the fridge", "Pick @drink@", "Go to the landing", "Place it"]
    assert not plan.not_done


@pytest.mark.parametrize(("text", "expected"), [
    # the need says why; a sigh between it and the request does not make it a second errand
    ("Kurotobi needs the printout, ugh. Grab the printout from the printer in 73A3 and put it "
     "on Kurotobi's desk.",
     ["Go to the printer in 73A3", "Find the printout", "Pick the printout",
      "Go to Kurotobi's desk", "Place it"]),
])
def test_asides_that_ask_for_nothing(planner: Planner, text: str, expected: list[str]) -> None:
    plan = planner.plan(text)
    assert plan.steps == expected and not plan.not_done


@pytest.mark.parametrize("text", [
    "I left my mug in the 8F mini kitchen, could you have a look for it?",
    "I think I left my mug in the 8F mini kitchen, could you have a look for it?",
])
def test_a_look_for_a_thing_goes_where_the_person_left_it(planner: Planner, text: str) -> None:
    assert planner.plan(text).steps == ["Go to the 8F mini kitchen", "Find the mug"]


def test_a_condition_before_dont_bother_is_still_named(planner: Planner) -> None:
    # "If it's warm, don't bother" may call the whole errand off: named, not dropped
    plan = planner.plan("Bring me a Georgia from the fridge. If it's warm, don't bother.")
    assert [d.text for d in plan.not_done] == ["If it's warm"]


@pytest.mark.parametrize("text", [
    # "the one on the counter" may say which mug as well as which part of the kitchen
    "Bring me my mug from the 8F mini kitchen, the one on the counter.",
    # by the sofa, or to be put there: not said
    "Bring the box next to the TV desk.",
    # what the speaker will do instead takes the errand back in words the parser cannot undo
    "Bring me a Georgia. No wait, I'll get it myself.",
])
def test_what_may_mean_two_things_is_not_guessed(planner: Planner, text: str) -> None:
    with pytest.raises((PlanError, InputError)):
        planner.plan(text)


@pytest.mark.parametrize(("text", "expected"), [
    ("Tell Mum that Ken wants a cola. No wait, tell Grandma.",
     ["Go to Grandma's armchair", "Find the person Grandma", "Say Ken wants a cola"]),
    ("Tell Ken dinner is ready. Tell Grandma too.",
     ["Go to Ken's room", "Find the person Ken", "Say dinner is ready",
      "Go to Grandma's armchair", "Find the person Grandma", "Say dinner is ready"]),
])
def test_the_same_message_to_someone_else(home: Planner, text: str, expected: list[str]) -> None:
    assert home.plan(text).steps == expected


def test_a_request_after_i_will_wait_keeps_the_wait_named(home: Planner) -> None:
    plan = home.plan("Bring me a cola, I'll wait in the garden.")
    assert [d.text for d in plan.not_done] == ["wait in the garden"]


def test_no_sorry_inside_a_message_is_not_guessed(planner: Planner) -> None:
    with pytest.raises(PlanError, match="no sorry"):
        planner.plan("Tell Inoue the answer is no sorry, the room is booked.")


@pytest.mark.parametrize("text", [
    "My glasses are in the bathroom. Fetch them.",
    "The glasses should be in the bathroom. Bring them.",
])
def test_them_after_where_a_thing_is_means_the_thing(home: Planner, text: str) -> None:
    assert home.plan(text).steps == ["Go to the bathroom", "Find the glasses", "Pick the glasses",
                                     "Go to the @user@", "Pass"]


def test_to_him_after_whose_thing_is_the_owner(home: Planner) -> None:
    plan = home.plan("Ken's book is on the coffee table. Take it up to him.")
    assert [c.skill for c in plan.calls][-3:] == ["go_to", "find_person", "pass"]
    assert plan.calls[-2].args["person"] == "Ken"


@pytest.mark.parametrize("text", [
    # two people "him" may mean
    "Ken and Dad are upstairs. Ken's book is on the coffee table, take it to him.",
    "Mum's glasses are on the dining table, bring them to her. Grandma wants to see them.",
])
def test_to_him_is_not_guessed_between_two_people(home: Planner, text: str) -> None:
    with pytest.raises(PlanError):
        home.plan(text)


@pytest.mark.parametrize("text", [
    "When Ken is back, give him a cola.",
    "Once Grandma is awake, bring her a cup of tea from the kitchen counter.",
    "After Ken gets home, bring him a cola.",
    "As soon as Mum is home, bring her a cola.",
])
def test_a_condition_on_a_named_person_is_named(home: Planner, text: str) -> None:
    plan = home.plan(text)
    assert len(plan.not_done) == 1 and plan.not_done[0].text.split()[0] in {
        "When", "Once", "After", "As"}


@pytest.mark.parametrize("text", [
    "Bring me @drink@ from the fridge. Actually, don't.",
    "Buy a sandwich at Subway. No, don't.",
    "Buy a sandwich at Subway. Don't bother.",
    "Buy a sandwich at Subway. Hmm, no, don't bother.",
    "Bring me @drink@ from the fridge. On second thought, don't bother.",
    "Bring me @drink@ from the fridge. No, wait, don't, I have one.",
    "Bring me @drink@ from the fridge. Actually, I don't need it.",
    "Tell Nakanishi hi. Actually, don't, he's busy.",
])
def test_a_bare_dont_takes_the_errand_back(planner: Planner, text: str) -> None:
    with pytest.raises(PlanError, match="nothing in"):
        planner.plan(text)


def test_dont_bother_doing_something_is_still_a_negation(planner: Planner) -> None:
    assert planner.plan("Don't bother going to Subway, bring me @drink@ from the fridge."
                        ).steps == ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]


@pytest.mark.parametrize(("text", "expected"), [
    ("Go to the base, sorry, go to the fridge.", ["Go to the fridge"]),
    ("Go to the base, er, sorry, go to the fridge.", ["Go to the fridge"]),
    ("Go to the base. Sorry, go to the fridge.", ["Go to the fridge"]),
    ("Bring me a tea from the fridge. Sorry, bring me a coffee.",
     ["Go to the fridge", "Find the coffee", "Pick the coffee", "Go to the @user@", "Pass"]),
    # an apology, not a correction
    ("Bring me a tea from the fridge. Sorry to bother you.",
     ["Go to the fridge", "Find the tea", "Pick the tea", "Go to the @user@", "Pass"]),
    ("Sorry, could you bring me a tea from the fridge?",
     ["Go to the fridge", "Find the tea", "Pick the tea", "Go to the @user@", "Pass"]),
])
def test_a_lone_sorry_corrects_what_came_before(planner: Planner, text: str,
                                                expected: list[str]) -> None:
    assert planner.plan(text).steps == expected


def test_sorry_before_another_kind_of_request_is_not_guessed(planner: Planner) -> None:
    # instead, or as well?
    with pytest.raises(PlanError, match="Sorry"):
        planner.plan("Take the printout to Inaba. Sorry, tell her it's from me.")


@pytest.mark.parametrize(("text", "said"), [
    ("Let Inoue know the fridge is broken, so don't put anything in it.",
     "Say the fridge is broken, so don't put anything in it"),
    ("Tell Inaba the package is at the base and she should pick it up.",
     "Say the package is at the base and you should pick it up"),
    ("Tell Inoue that the sandwiches are in the fridge but the drinks are on the table.",
     "Say the sandwiches are in the fridge but the drinks are on the table"),
    ("Tell Kurotobi that if it rains, the picnic is off.", "Say if it rains, the picnic is off"),
    # a promise of the speaker's, inside the message: not the robot's errand
    ("Tell Inaba that I'll bring her a coffee from the fridge later.",
     'Say a message from the person who sent me: "I\'ll bring you a coffee from the fridge '
     'later"'),
])
def test_a_message_is_passed_on_whole(planner: Planner, text: str, said: str) -> None:
    plan = planner.plan(text)
    assert [c.skill for c in plan.calls] == ["go_to", "find_person", "say"]
    assert plan.steps[-1] == said and plan.not_done == []


@pytest.mark.parametrize(("text", "said"), [
    ("tell Inoue I'm running late", 'a message from the person who sent me: "I\'m running late"'),
    ("let Kurotobi know lunch is on me", 'a message from the person who sent me: "lunch is on me"'),
    ("ask Nakanishi if he can review my paper",
     'a message from the person who sent me: "Can you review my paper?"'),
    ("tell Inoue hello from me", "hello from the person who sent me"),
    ("say sorry to Inoue from me", "sorry from the person who sent me"),
    ("say goodnight to Inoue for me", "goodnight from the person who sent me"),
    ("ask Inoue whether she wants me to bring her a coffee",
     'a message from the person who sent me: "Do you want me to bring you a coffee?"'),
    # not the sender's: quoted words of someone else's, and a message with no "I" in it
    ('tell Inoue that Inaba said "I\'m late"', 'Inaba said "I\'m late"'),
    ("tell Nakanishi the laptop is on his desk", "the laptop is on your desk"),
    # no punctuation: "bring" after "I'll" is the message's verb, not a new request
    ("tell Inaba I'll bring her a coffee later",
     'a message from the person who sent me: "I\'ll bring you a coffee later"'),
])
def test_the_senders_words_are_passed_on_as_theirs(planner: Planner, text: str,
                                                   said: str) -> None:
    """The robot saying "I'm running late" in its own voice would tell the hearer something
    else: words with the sender's "I" or "me" are said as the sender's."""
    plan = planner.plan(text)
    assert [c.skill for c in plan.calls] == ["go_to", "find_person", "say"]
    assert plan.calls[-1].args["text"] == said and plan.not_done == []


@pytest.mark.parametrize(("text", "said"), [
    ("ask Nakanishi what time the meeting starts", "What time does the meeting start?"),
    ("ask Kurotobi how the experiment went", "How did the experiment go?"),
    ("ask Kurotobi when the printer will be fixed", "When will the printer be fixed?"),
    ("ask Nakanishi why the server is down", "Why is the server down?"),
    ("ask Inoue who is presenting tomorrow", "Who is presenting tomorrow?"),
    ("ask Inoue what Kurotobi said", "What did Kurotobi say?"),
    ("ask Kurotobi where he put the HDMI cable", "Where have you put the HDMI cable?"),
    # asked in the asker's own words
    ("ask nakanishi is the printer working", "Is the printer working?"),
    ("ask Inoue does she want a coffee", "Do you want a coffee?"),
    ("ask Inoue would she like a coffee", "Would you like a coffee?"),
    # each of several hearers is asked
    ("Ask Kurotobi and Nakanishi if they want coffee", "Do you want coffee?"),
])
def test_a_question_passed_on_is_asked_as_a_question(planner: Planner, text: str,
                                                     said: str) -> None:
    plan = planner.plan(text)
    hearers = text.count(" and ") + 1
    assert [c.skill for c in plan.calls] == ["go_to", "find_person", "say"] * hearers
    assert [c.args["text"] for c in plan.calls if c.skill == "say"] == [said] * hearers
    assert plan.not_done == []


@pytest.mark.parametrize(("text", "expected"), [
    ("go to the bedroom no i mean the bathroom and get the toothpaste", "Go to the bathroom"),
    ("bring me the cola i mean the juice", "Find the juice"),
])
def test_a_spoken_self_repair_is_a_correction(home: Planner, text: str, expected: str) -> None:
    plan = home.plan(text)
    assert expected in plan.steps and not any("bedroom" in s or "cola" in s for s in plan.steps)


def test_him_after_a_message_from_the_sender_is_its_hearer(planner: Planner) -> None:
    plan = planner.plan("Let Nakanishi know that his parcel is at my desk, and ask him to come "
                        "get it")
    assert [c.args.get("text") for c in plan.calls if c.skill == "say"] == [
        'a message from the person who sent me: "your parcel is at my desk"', "please come get it"]


@pytest.mark.parametrize(("text", "steps"), [
    ("tell the people in 73B2 that there's cake in the mini kitchen",
     ["Go to 73B2", "Say there's cake in the mini kitchen"]),
    ("announce in the lab that the pizza is here", ["Go to the lab", "Say the pizza is here"]),
    # whoever is at a desk, not the one whose desk it is
    ("Tell whoever is at Kurotobi's desk that Kurotobi is in the lab",
     ["Go to Kurotobi's desk", "Find the person", "Say Kurotobi is in the lab"]),
])
def test_a_message_for_whoever_is_somewhere_is_said_there(planner: Planner, text: str,
                                                          steps: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, plan.not_done) == (steps, [])


@pytest.mark.parametrize(("text", "steps"), [
    # the hearer's time is part of the message, not a condition for the robot
    ("tell Inoue to come to 73B2 when she gets a chance",
     ["Go to Inoue's desk", "Find the person Inoue",
      "Say please come to 73B2 when you get a chance"]),
    ("Please inform Inoue that the delivery was delayed until tomorrow morning",
     ["Go to Inoue's desk", "Find the person Inoue",
      "Say the delivery was delayed until tomorrow morning"]),
    ("buy professor inaba a chicken teriyaki",
     ["Go to Subway", "Buy a chicken teriyaki", "Go to Inaba's desk",
      "Find the person Professor Inaba", "Pass"]),
    ("I'm in room 31A with Inaba. please bring my laptop from my desk",
     ["Go to my desk", "Find the laptop", "Pick the laptop", "Go to room 31A", "Pass"]),
])
def test_what_a_seventh_review_found(planner: Planner, text: str, steps: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, plan.not_done) == (steps, [])


@pytest.mark.parametrize("text", [
    "Tell everyone dinner's ready!",  # everyone, with nowhere said: not said to the air
    "Can you remind me to call the dentist?",  # a reminder is for later
    "Bring me some water. Sparkling, from the fridge.",  # not a thing called "water. Sparkling"
])
def test_refused_rather_than_done_otherwise(home: Planner, text: str) -> None:
    with pytest.raises(PlanError):
        home.plan(text)


def test_somewhere_in_a_place_is_in_it(home: Planner) -> None:
    plan = home.plan("Find the TV remote somewhere in the lounge and bring it to me.")
    assert plan.steps[:3] == ["Go to the lounge", "Find the TV remote", "Pick the TV remote"]


@pytest.mark.parametrize(("text", "steps"), [
    # what someone asked for says what "one" is; a word about someone says who "her" is
    ("Kurotobi asked for an egg sandwich, could you buy one and take it to him",
     ["Go to Subway", "Buy an egg sandwich", "Go to Kurotobi's desk", "Find the person Kurotobi",
      "Pass"]),
    ("Inoue looks exhausted, can you bring her a Pocari Sweat from the fridge",
     ["Go to the fridge", "Find the Pocari Sweat", "Pick the Pocari Sweat", "Go to Inoue's desk",
      "Find the person Inoue", "Pass"]),
])
def test_what_is_said_before_the_request_says_whom_and_what(planner: Planner, text: str,
                                                            steps: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, plan.not_done) == (steps, [])


def test_a_question_for_someone_says_who_him_is(planner: Planner) -> None:
    plan = planner.plan("Where is Kurotobi? Find him at his desk and tell him lunch is ready.")
    assert plan.steps == ["Go to Kurotobi's desk", "Find the person Kurotobi",
                          "Say lunch is ready"]


def test_a_thing_thrown_away_next_is_taken_from_where_it_is(planner: Planner) -> None:
    plan = planner.plan("Take the empty can on my desk and throw it in the combustible trash box.")
    assert plan.steps[:3] == ["Go to my desk", "Find the empty can", "Pick the empty can"]


@pytest.mark.parametrize(("text", "steps"), [
    ("I need to get to the 1F elevator hall, can you take me there?",
     ["Guide me to the 1F elevator hall"]),
    ("Inoue wants to get lunch at Subway but doesn't know the way, could you show her?",
     ["Go to Inoue's desk", "Find the person Inoue", "Guide them to Subway"]),
])
def test_where_someone_wishes_to_go_is_where_they_are_taken(planner: Planner, text: str,
                                                            steps: list[str]) -> None:
    plan = planner.plan(text)
    assert (plan.steps, plan.not_done) == (steps, [])


def test_staff_asked_to_make_something_sell_it(home: Planner) -> None:
    plan = home.plan("ask the barista to make me a latte")
    assert plan.steps == ["Go to the corner cafe", "Buy a latte", "Go to the @user@", "Pass"]


@pytest.mark.parametrize("text", [
    "Mum's upstairs in the bedroom, bring her the painkillers.",
    "Mum's downstairs in the bedroom now, bring her the painkillers.",
])
def test_where_someone_is_said_with_upstairs_or_now(home: Planner, text: str) -> None:
    plan = home.plan(text)
    assert plan.steps[-3:] == ["Go to the bedroom", "Find the person Mum", "Pass"]


@pytest.mark.parametrize(("text", "thing"), [
    ("Get me another cola from the fridge.", "cola"),
    ("Bring Ken the cola as well.", "cola"),
    ("Mum wants a latte too.", "latte"),
])
def test_words_about_the_errand_are_not_in_the_things_name(home: Planner, text: str,
                                                          thing: str) -> None:
    plan = home.plan(text)
    assert [c.args.get("object") or c.args.get("item") for c in plan.calls
            if c.skill in {"pick", "buy"}] == [thing]


def test_brought_into_a_room_is_brought_there(home: Planner) -> None:
    plan = home.plan("Bring the cookies into the kitchen.")
    assert plan.steps == ["Go to the pantry", "Find the cookies", "Pick the cookies",
                          "Go to the kitchen", "Place it"]


@pytest.mark.parametrize("text", [
    "bring me a cola or an orange juice",  # which one is for the person to say
    "get me the other yogurt from the fridge",
    "buy me a couple of bananas",
])
def test_a_choice_or_several_things_are_not_one_name(home: Planner, text: str) -> None:
    with pytest.raises(PlanError):
        home.plan(text)


@pytest.mark.parametrize("text", [
    "Grandma wants her painkillers, and she'd also like a yogurt.",
    "Grandma wants her painkillers. She would like a yogurt too.",
])
def test_a_further_wish_after_a_request_is_not_dropped(home: Planner, text: str) -> None:
    plan = home.plan(text)
    assert [c.args["object"] for c in plan.calls if c.skill == "pick"] == ["painkillers",
                                                                           "yogurt"]
    assert [c.args["person"] for c in plan.calls if c.skill == "find_person"] == ["Grandma"] * 2


def test_each_message_after_a_colon_goes_to_its_own_hearer(planner: Planner) -> None:
    plan = planner.plan("Tell Inoue: the shipment arrived. Tell Kurotobi: the shipment didn't "
                        "arrive.")
    said = [(c.skill, next(iter(c.args.values()), None)) for c in plan.calls
            if c.skill in {"find_person", "say"}]
    assert said == [("find_person", "Inoue"), ("say", "the shipment arrived"),
                    ("find_person", "Kurotobi"), ("say", "the shipment didn't arrive")]


def test_whom_not_to_tell_is_not_part_of_the_message(planner: Planner) -> None:
    plan = planner.plan("Please let Inoue know the printer in 73A3 is jammed, but don't tell "
                        "Kurotobi.")
    assert plan.steps == ["Go to Inoue's desk", "Find the person Inoue",
                          "Say the printer in 73A3 is jammed"]


def test_a_titled_name_is_who_him_means(planner: Planner) -> None:
    plan = planner.plan("Bring a Pocari to Professor Inaba and ask him if he wants another.")
    assert {c.args["person"] for c in plan.calls if c.skill == "find_person"} == {
        "Professor Inaba"}


@pytest.mark.parametrize(("text", "last"), [
    ("Take the beer to Mum; no wait, take the orange juice instead.",
     ["Pick the orange juice", "Go to Mum's bench", "Find the person Mum", "Pass"]),
    ("Fetch the milk from the fridge, no wait, buy fresh milk at the corner shop instead.",
     ["Buy fresh milk", "Go to the @user@", "Pass"]),
])
def test_a_corrected_thing_keeps_the_delivery(home: Planner, text: str,
                                              last: list[str]) -> None:
    plan = home.plan(text)
    assert plan.steps[-len(last):] == last and plan.not_done == []


@pytest.mark.parametrize(("text", "steps"), [
    ("Please ask the person at the front door to wait in the hallway.",
     ["Go to the front door", "Find the person", "Say please wait in the hallway"]),
    ("Ask the person in the hallway if they'd like a drink.",
     ["Go to the hallway", "Find the person", "Say Would you like a drink?"]),
])
def test_someone_asked_where_they_are(home: Planner, text: str, steps: list[str]) -> None:
    plan = home.plan(text)
    assert (plan.steps, plan.not_done) == (steps, [])


@pytest.mark.parametrize(("text", "people"), [
    ("bring me a cola, and one for Grandma too", ["Grandma"]),
    ("get Ken a yogurt and the same for Grandma", ["Ken", "Grandma"]),
])
def test_one_more_for_someone_is_a_second_trip(home: Planner, text: str,
                                               people: list[str]) -> None:
    plan = home.plan(text)
    assert [c.skill for c in plan.calls].count("pick") == 2
    assert [c.args["person"] for c in plan.calls if c.skill == "find_person"] == people


def test_a_photo_is_not_a_thing_to_pick_up(planner: Planner) -> None:
    plan = planner.plan("go to room 73a3 and take a photo of the printer")
    assert [c.skill for c in plan.calls] == ["go_to"]
    assert [(d.text, d.reason) for d in plan.not_done] == [
        ("take a photo of the printer", "the robot has no skill to take a photo")]


def test_where_the_person_is_is_for_the_robot_not_the_message(planner: Planner) -> None:
    assert planner.plan("Tell Inaba lunch is ready, she's in the 3F kitchen.").steps == [
        "Go to the 3F kitchen", "Find the person Inaba", "Say lunch is ready"]


@pytest.mark.parametrize(("text", "who"), [
    ("Take Grandma crackers.", "Grandma"),
    ("Bring Ken crisps from the pantry.", "Ken"),
    ("Give Mum cookies.", "Mum"),
])
def test_whom_with_a_bare_thing_gets_it(home: Planner, text: str, who: str) -> None:
    plan = home.plan(text)
    assert [c.skill for c in plan.calls][-2:] == ["find_person", "pass"]
    assert plan.calls[-2].args["person"] == who


def test_a_possessive_before_a_bare_thing_is_one_thing(home: Planner) -> None:
    plan = home.plan("Pick up Ken's football boots from the hallway and bring them to me.")
    assert [c.skill for c in plan.calls] == ["go_to", "find", "pick", "go_to", "pass"]


@pytest.mark.parametrize(("text", "said"), [
    ("Ask Mum to bring the cola to Ken.", "please bring the cola to Ken"),
    ("Remind Grandma to give the newspaper to Mum.", "please give the newspaper to Mum"),
])
def test_a_message_ending_to_someone_is_said_to_its_hearer(home: Planner, text: str,
                                                           said: str) -> None:
    plan = home.plan(text)
    assert plan.calls[-1].skill == "say" and plan.calls[-1].args == {"text": said}


@pytest.mark.parametrize(("text", "said"), [
    ('Tell Mum that Ken said "I\'ll be late, don\'t wait up".',
     'Ken said "I\'ll be late, don\'t wait up"'),
    # the sender's "me", passed on as theirs
    ('Say to Grandma: "bring me the crackers".',
     'a message from the person who sent me: "bring me the crackers"'),
    ("Let Ken know Mum wants him.", "Mum wants you"),
])
def test_what_is_quoted_or_passed_on_is_said_not_done(home: Planner, text: str,
                                                      said: str) -> None:
    plan = home.plan(text)
    assert [c.skill for c in plan.calls] == ["go_to", "find_person", "say"]
    assert plan.calls[-1].args["text"] == said


def test_a_colon_after_whom_opens_the_message(planner: Planner) -> None:
    plan = planner.plan("Say to Nakanishi: I'll be back in ten minutes. Then bring me @drink@ "
                        "from the fridge.")
    assert [c.skill for c in plan.calls] == ["go_to", "find_person", "say", "go_to", "pick",
                                             "go_to", "pass"]
    assert plan.calls[2].args["text"] == ('a message from the person who sent me: '
                                          '"I\'ll be back in ten minutes"')


def test_a_time_heading_is_named_as_not_waited_for(planner: Planner) -> None:
    plan = planner.plan("Tonight:\n- get my printout from the 73A3 printer\n- bring it to my desk")
    assert [d.text for d in plan.not_done] == ["Tonight"]
    assert [c.skill for c in plan.calls] == ["go_to", "find", "pick", "go_to", "place"]


def test_buy_someone_a_thing_hands_it_to_them(planner: Planner) -> None:
    assert planner.plan("Buy Inaba a sandwich at Subway.").steps == [
        "Go to Subway", "Buy a sandwich", "Go to Inaba's desk", "Find the person Inaba", "Pass"]


@pytest.mark.parametrize("text", [
    "Buy her a sandwich at Subway.",  # whom "her" means is not said
    "Ask Kurotobi whether he's free, then tell Inaba.",  # tell her what?
    "Tell Inaba the meeting is tomorrow, no, make that Thursday.",  # which word changes?
    "Tell Inaba the meeting is tomorrow \u2014 no, make that Thursday.",
    "Buy a sandwich at Subway, actually make it two.",  # two of what?
    "Get me a coffee, black, from Subway.",  # a second thing, or what the coffee is like?
])
def test_what_the_rules_cannot_tell_is_refused(planner: Planner, text: str) -> None:
    with pytest.raises(PlanError):
        planner.plan(text)


def test_everyone_in_a_room_is_told_there(planner: Planner) -> None:
    assert planner.plan("Tell everyone in 73B2 that lunch is here.").steps == [
        "Go to 73B2", "Say lunch is here"]


def test_who_would_have_told_is_not_the_message(planner: Planner) -> None:
    plan = planner.plan("I'd normally tell Inoue myself that the seminar is cancelled, but I'm "
                        "busy, so you do it.")
    assert plan.steps[-1] == "Say the seminar is cancelled"


def test_a_correction_of_whom_a_message_is_for(planner: Planner) -> None:
    plan = planner.plan("Go tell Kurotobi the meeting's cancelled. Sorry, I mean Nakanishi, not "
                        "Kurotobi.")
    assert plan.steps == ["Go to Nakanishi's desk", "Find the person Nakanishi",
                          "Say the meeting's cancelled"]


def test_a_correction_between_dashes(home: Planner) -> None:
    assert home.plan("Go to the pantry \u2014 no, the fridge \u2014 and get Grandma a yogurt."
                     ).steps[0] == "Go to the fridge"


@pytest.mark.parametrize("text", [
    # what would be picked is no thing's name: "the parcel and do the greeting bit", "it home",
    # "the juice first and her the cola", "a bunch" (of what?)
    "I go to the front door, say hello to the postman, and take the parcel. Can you do the "
    "greeting bit at least?",
    "I normally ask the barista for an Americano, and then bring it home to my desk. Can you do "
    "it?",
    "Ken wants orange juice and Mum wants cola. Give him the juice first, then her the cola.",
    "Only if the shop has bananas, buy a bunch.",
])
def test_no_plan_handles_what_is_no_thing_or_from_nowhere(home: Planner, text: str) -> None:
    with pytest.raises(PlanError):
        home.plan(text)


def test_a_thing_where_the_robot_went_for_someone_when_the_place_is_said(home: Planner) -> None:
    plan = home.plan("Go to Ken's room, tell him dinner is ready and bring me his plate.")
    assert [c.skill for c in plan.calls] == ["go_to", "find_person", "say", "find", "pick",
                                             "go_to", "pass"]


def test_where_a_thing_is_said_on_without_a_pause(planner: Planner) -> None:
    from errandbot.planner.parse.reading import read
    assert read("search for the scissors they should be in the blue drawer").clauses == [
        "search for the scissors in the blue drawer"]


@pytest.mark.parametrize("text", [
    "Get 2 americanos from the cafe, one for me and one for Mum.",  # two people, one trip
    "I'd like both the cheddar and the crackers on the dining table.",  # two things at once
])
def test_two_things_or_two_people_at_once_are_refused(home: Planner, text: str) -> None:
    with pytest.raises(PlanError):
        home.plan(text)


@pytest.mark.parametrize(("text", "who"), [
    ("Once the plumber arrives, show him to the bathroom.", "plumber"),
    ("When Ken gets back, tell him there's pizza in the fridge.", "Ken"),
])
def test_him_after_a_condition_is_whom_it_is_about(home: Planner, text: str, who: str) -> None:
    plan = home.plan(text)
    assert len(plan.not_done) == 1
    found = next(c for c in plan.calls if c.skill in {"find", "find_person"})
    assert who in " ".join(found.args.values())


def test_a_correction_of_the_one_place_or_time_in_a_message(planner: Planner) -> None:
    assert planner.plan("Tell Nakanishi the meeting is at 2, sorry, at 3.").steps[-1] == \
        "Say the meeting is at 3"


def test_sorry_said_without_a_pause_corrects(planner: Planner) -> None:
    assert planner.plan("Go to the base, sorry go to the fridge.").steps == ["Go to the fridge"]


@pytest.mark.parametrize(("text", "listed"), [
    ("Bring me a drink from the fridge but not coffee.", "not coffee"),
    ("Bring me a drink, not a coffee.", "not a coffee"),
])
def test_not_one_of_a_kind_is_named_as_not_checked(planner: Planner, text: str,
                                                   listed: str) -> None:
    assert [d.text for d in planner.plan(text).not_done] == [listed]


def test_not_after_a_named_thing_only_says_which(planner: Planner) -> None:
    assert planner.plan("Bring me the Boss from the fridge, not the Georgia.").not_done == []


@pytest.mark.parametrize(("text", "first", "second"), [
    ("Get me a croissant at the cafe; if they're out, get a muffin.", "Buy the croissant",
     "if they're out, get a muffin"),
    ("Bring me the cola; if there isn't any, bring me the juice.", "Pick the cola",
     "if there isn't any, bring me the juice"),
])
def test_a_second_choice_is_named_not_done_as_well(home: Planner, text: str, first: str,
                                                    second: str) -> None:
    plan = home.plan(text)
    assert first in plan.steps and [d.text for d in plan.not_done] == [second]
    assert sum(c.skill == "pass" for c in plan.calls) == 1


@pytest.mark.parametrize("text", [
    "Tell Nakanishi at 4:30 that the meeting moved to 5.",  # said now, not at 4:30
    "Tell Inoue Inaba is looking for her. Then bring him a coffee.",  # him: Inoue or Inaba?
])
def test_when_to_tell_or_whom_him_means_is_refused(planner: Planner, text: str) -> None:
    with pytest.raises(PlanError):
        planner.plan(text)


def test_him_is_not_the_grandmother_just_told(home: Planner) -> None:
    with pytest.raises(PlanError):
        home.plan("Tell Grandma Ken is coming down. Then bring him a cola.")


@pytest.mark.parametrize(("text", "steps"), [
    ("Check the living room for Ken's phone.", ["Go to the living room", "Find Ken's phone"]),
    ("Check the pantry and tell me what's in there.",
     ["Go to the pantry", "Observe the pantry", "Go to the @user@", "Say what it is"]),
    ("Just bring me the crackers, nothing else.",
     ["Go to the pantry", "Find the crackers", "Pick the crackers", "Go to the @user@", "Pass"]),
    ("To do: 1) buy bread 2) put it on the counter",
     ["Go to the corner shop", "Buy bread", "Go to the counter", "Place it"]),
    ("grab me a latte frm the cafe ty",
     ["Go to the cafe", "Buy the latte", "Go to the @user@", "Pass"]),
])
def test_looks_lists_and_text_speak(home: Planner, text: str, steps: list[str]) -> None:
    assert home.plan(text).steps == steps


@pytest.mark.parametrize("text", [
    "Bring me the crackers, only the crackers.",
    "Bring me some snacks except crisps.",
    "Bring me a cola or an orange juice, whichever is colder.",
    "Get me a latte, or a flat white if they're out of lattes.",
])
def test_no_thing_is_named_with_words_of_choice(home: Planner, text: str) -> None:
    with pytest.raises(PlanError):
        home.plan(text)


@pytest.mark.parametrize(("text", "given"), [
    ("Give Ken the crisps and Grandma the cookies.", ["crisps", "Ken", "cookies", "Grandma"]),
    ("Bring Mum a sparkling water and Ken a cola.", ["sparkling water", "Mum", "cola", "Ken"]),
])
def test_two_people_each_with_a_thing_get_one_trip_each(home: Planner, text: str,
                                                        given: list[str]) -> None:
    """Two people, one thing each: one trip each, not one thing called "the crisps and
    Grandma the cookies"."""
    calls = home.plan(text).calls
    assert [v for c in calls if c.skill in {"pick", "find_person"} for v in c.args.values()] \
        == given


def test_give_someone_another_persons_thing(home: Planner) -> None:
    plan = home.plan("Give Mum Ken's crisps.")
    assert plan.calls[-2].args["person"] == "Mum" and "Ken's crisps" in plan.steps[1]


def test_tell_someone_not_to(home: Planner) -> None:
    assert home.plan("Tell Ken not to come down.").steps[-1] == "Say please don't come down"


@pytest.mark.parametrize(("text", "asked"), [
    ("Ask Mum if she wants tea.", "Do you want tea?"),
    ("Ask Grandma whether she'd like a croissant from the cafe.",
     "Would you like a croissant from the cafe?"),
    ("Ask Ken if he's hungry.", "Are you hungry?"),
    ("Ask Ken if he's seen the remote.", "Have you seen the remote?"),
    ("Ask Ken if he has finished his homework.", "Have you finished your homework?"),
    # about someone else: asked as said, as a question
    ("Ask Ken if Mum is back.", "Do you know if Mum is back?"),
])
def test_a_question_to_pass_on_is_asked_of_its_hearer(home: Planner, text: str,
                                                      asked: str) -> None:
    plan = home.plan(text)
    assert plan.calls[-1].skill == "say" and plan.calls[-1].args["text"] == asked


@pytest.mark.parametrize(("text", "steps"), [
    ("ask Grandma if she's hungry",
     ["Go to Grandma's armchair", "Find the person Grandma", "Say Are you hungry?"]),
    ("go tell mum lunch is ready shes in the garden",
     ["Go to the garden", "Find the person Mum", "Say lunch is ready"]),
    ("bring Grandma the crackers but dont bring her the peanuts",
     ["Go to the pantry", "Find the crackers", "Pick the crackers", "Go to Grandma's armchair",
      "Find the person Grandma", "Pass"]),
    ("hey um Mum wants her hand cream its in the bathroom cabinet",
     ["Go to the bathroom cabinet", "Find the hand cream", "Pick the hand cream",
      "Go to Mum's bench", "Find the person Mum", "Pass"]),
])
def test_spoken_without_punctuation(home: Planner, text: str, steps: list[str]) -> None:
    assert home.plan(text).steps == steps


@pytest.mark.parametrize(("text", "steps"), [
    ("tell the man waiting by the 1F elevator hall that Inaba is on 3F",
     ["Go to the 1F elevator hall", "Find the man", "Say Inaba is on 3F"]),
    ("tell Inoue lunch is here, and Nakanishi too",
     ["Go to Inoue's desk", "Find the person Inoue", "Say lunch is here",
      "Go to Nakanishi's desk", "Find the person Nakanishi", "Say lunch is here"]),
    ("take the green tea to Inoue but don't tell her it's from me",
     ["Go to the fridge", "Find the green tea", "Pick the green tea", "Go to Inoue's desk",
      "Find the person Inoue", "Pass"]),
])
def test_hearers_described_or_added(planner: Planner, text: str, steps: list[str]) -> None:
    assert planner.plan(text).steps == steps


def test_what_a_thing_comes_with_does_not_say_where_it_is(home: Planner) -> None:
    # "cream" is no Hand Cream, "milk" no fridge: a latte is bought at the cafe
    assert home.plan("Get me a latte with extra cream.").steps[:2] == [
        "Go to the corner cafe", "Buy the latte with extra cream"]


@pytest.mark.parametrize("text", [
    "grab six eggs and a loaf of bread from the corner shop",  # two things
    "buy a bunch of bananas, ripe ones if they have them",
    "go to the shop and get milk, whole not skimmed",
    "take Ken's empty cola can back to the kitchen",  # not from the fridge's full ones
])
def test_no_junk_names_nor_full_ones_for_an_empty_one(home: Planner, text: str) -> None:
    with pytest.raises(PlanError):
        home.plan(text)


@pytest.mark.parametrize(("text", "first"), [
    ("take the new nurse to Ken's room, she's at the front door", "Go to the front door"),
    ("lead the electrician to the laundry room, he's waiting at the front door",
     "Go to the front door"),
])
def test_where_the_one_led_waits(home: Planner, text: str, first: str) -> None:
    plan = home.plan(text)
    assert plan.steps[0] == first and plan.calls[-1].skill == "guide"


@pytest.mark.parametrize("text", [
    "bring me a Boss, actually never mind",  # taken back
    "Bring me two Boss coffees from the fridge.",  # several things, one trip
    "bring the professor a coffee from the fridge",  # 'the professor a coffee' is no thing
])
def test_taken_back_several_or_no_thing(planner: Planner, text: str) -> None:
    with pytest.raises(PlanError):
        planner.plan(text)


@pytest.mark.parametrize(("text", "said"), [
    ('say "go to the lab" to Inaba', "go to the lab"),
    ("Ask Nakanishi where the stapler is.", "Where is the stapler?"),
    ("Ask Kurotobi what time he is back and tell me.", "What time are you back?"),
])
def test_quoted_and_wh_questions_to_pass_on(planner: Planner, text: str, said: str) -> None:
    says = [c for c in planner.plan(text).calls if c.skill == "say"]
    assert says[0].args["text"] == said and "person" not in says[0].args


@pytest.mark.parametrize(("text", "said"), [
    ("Tell Ken to do his homework.", "please do your homework"),
    ("Ask Mum when she is back.", "When are you back?"),
    ("Ask Ken what he wants for dinner and tell me.", "What do you want for dinner?"),
])
def test_said_to_its_hearer(home: Planner, text: str, said: str) -> None:
    says = [c for c in home.plan(text).calls if c.skill == "say"]
    assert says[0].args["text"] == said


def test_two_people_where_they_are(home: Planner) -> None:
    assert "Go to the garden" in home.plan("Ken and Mum are in the garden; bring Ken a cola."
                                           ).steps


@pytest.mark.parametrize("text", [
    "Grandma is upstairs; bring her the plasters from the bathroom cabinet.",  # where upstairs?
    "tell Dad the car is ready",  # no Dad in this home
])
def test_someone_not_where_the_map_says_or_not_in_it(home: Planner, text: str) -> None:
    with pytest.raises(PlanError):
        home.plan(text)


@pytest.mark.parametrize("text", [
    "bring a Boss to Inaba's desk, she's not there so just leave it",
    "bring a Boss to Inaba's desk, she's out, just leave it on her desk",
])
def test_left_for_someone_away(planner: Planner, text: str) -> None:
    assert planner.plan(text).steps[-2:] == ["Go to Inaba's desk", "Place it"]


def test_handed_to_someone_said_to_be_away_is_refused(planner: Planner) -> None:
    with pytest.raises(PlanError, match="not there"):
        planner.plan("bring a Boss to Inaba's desk, she's not there")


def test_a_relative_clause_saying_where(home: Planner) -> None:
    assert home.plan("Bring me the cup that's on the coffee table.").steps[:2] == [
        "Go to the coffee table", "Find the cup"]


@pytest.mark.parametrize(("text", "steps"), [
    ("The juice, bring it to Mum.",
     ["Go to the fridge", "Find the juice", "Pick the juice", "Go to Mum's bench",
      "Find the person Mum", "Pass"]),
    ("Any chance of a coffee from the cafe?",
     ["Go to the cafe", "Buy the coffee", "Go to the @user@", "Pass"]),
    ("Show the plumber the way to the bathroom.", ["Find the plumber",
                                                    "Guide them to the bathroom"]),
])
def test_fronted_asked_and_shown(home: Planner, text: str, steps: list[str]) -> None:
    assert home.plan(text).steps == steps


@pytest.mark.parametrize(("text", "said"), [
    ("Tell Grandma that her tea is ready.", "your tea is ready"),
    ("Tell Ken he's late.", "you're late"),
    ("Tell Mum she watches too much TV.", "you watch too much TV"),
    # "her" may be Ken's, whom the lexicon cannot tell: as said
    ("Tell Mum that Ken broke her vase.", "Ken broke her vase"),
])
def test_a_message_speaks_to_its_hearer(home: Planner, text: str, said: str) -> None:
    assert home.plan(text).calls[-1].args["text"] == said


def test_a_question_in_the_past_is_asked(planner: Planner) -> None:
    assert planner.plan("ask Nakanishi whether he finished his homework").calls[-1].args[
        "text"] == "Have you finished your homework?"


def test_a_thing_for_someone_where_they_are(home: Planner) -> None:
    assert home.plan("bring mum a cola in the garden").steps == [
        "Go to the fridge", "Find the cola", "Pick the cola", "Go to the garden",
        "Find the person Mum", "Pass"]


def test_wait_for_someone_then_lead_them(home: Planner) -> None:
    plan = home.plan("wait for the guest at the front door and then take them to the living room")
    assert plan.steps == ["Go to the front door", "Find the guest",
                          "Guide them to the living room"]
    assert [d.text for d in plan.not_done] == ["wait for the guest"]


def test_thanks_as_the_words_of_a_message(planner: Planner) -> None:
    assert planner.plan("tell Nakanishi that I said thanks").calls[-1].args["text"] == \
        'a message from the person who sent me: "I said thanks"'


def test_said_in_a_place(home: Planner) -> None:
    assert home.plan("say hello in the kitchen").steps == ["Go to the kitchen", "Say hello"]
    # where a message says something is, not where to say it
    assert home.plan("Tell Ken the meeting is in the kitchen.").steps[0] == "Go to Ken's room"


@pytest.mark.parametrize("text", [
    "tell Inoue nothing",
    "bring me orange juice first and then a croissant from the cafe",  # two things
])
def test_nothing_to_say_or_two_things_in_one(planner: Planner, home: Planner, text: str) -> None:
    with pytest.raises(PlanError):
        (planner if "Inoue" in text else home).plan(text)


@pytest.mark.parametrize(("text", "said"), [
    ("Tell Mum she's got a parcel.", "you've got a parcel"),
    ("Tell Mum she's tired.", "you're tired"),
])
def test_has_or_is_said_to_the_hearer(home: Planner, text: str, said: str) -> None:
    assert home.plan(text).calls[-1].args["text"] == said


@pytest.mark.parametrize(("text", "said"), [
    ("tell Mum that Grandma needs her", "Grandma needs you"),  # not Grandma herself
    ("tell grandma mum is looking for her", "Mum is looking for you"),
    ("ask grandma when her doctor appointment is", "When is your doctor appointment?"),
    ("Ask Ken why he is late.", "Why are you late?"),
])
def test_the_hearer_in_a_message_about_someone_else(home: Planner, text: str,
                                                     said: str) -> None:
    assert home.plan(text).calls[-1].args["text"] == said


@pytest.mark.parametrize(("text", "said"), [
    # "you" is the robot, not Inoue: it says so of itself
    ("tell Inoue that you will bring her lunch", "I will bring your lunch"),
    ("tell nakanishi that the meeting is now", "the meeting is now"),  # "now" is the message's
])
def test_a_message_kept_as_said(planner: Planner, text: str, said: str) -> None:
    assert planner.plan(text).calls[-1].args["text"] == said


@pytest.mark.parametrize(("text", "calls"), [
    ("say to Nakanishi that the printer is broken",
     ["go_to:/eng2/7f/room73B1-nakanishi", "find_person:Nakanishi", "say:the printer is broken"]),
    ("go to Inaba's desk and say to him that the taxi is here",
     ["go_to:/eng2/3f/room-31A-inaba-front", "find_person:Inaba", "say:the taxi is here"]),
    ("say to me that the laundry is done", ["go_to:@user@", "say:the laundry is done"]),
])
def test_say_to_someone_that_is_telling_them(planner: Planner, text: str,
                                             calls: list[str]) -> None:
    """The hearer of "say to X that ..." is found and told; never part of the words said."""
    assert _skills(planner, text) == calls


@pytest.mark.parametrize(("text", "said"), [
    ("ask Inoue whether Inaba is in", "Do you know whether Inaba is in?"),
    ("ask Kurotobi how many cups are in the kitchen",
     "Do you know how many cups are in the kitchen?"),
])
def test_a_question_about_someone_else_is_asked_as_a_question(planner: Planner, text: str,
                                                              said: str) -> None:
    """Not the bare clause ("whether Inaba is in"), which asks the hearer nothing."""
    assert planner.plan(text).calls[-1].args["text"] == said


@pytest.mark.parametrize("text", [
    "ask Inoue if I left my keys at her desk",  # about the sender: whose keys?
    "ask Inaba whether his students are in 73A3",  # about the hearer, in a form not turned
])
def test_a_question_the_rules_cannot_put_as_asked_is_refused(planner: Planner, text: str) -> None:
    with pytest.raises(PlanError):
        planner.plan(text)


@pytest.mark.parametrize("text", [
    "say good morning to Grandma and ask her if she slept well",  # not "Do you know if you ..."
])
def test_a_question_to_its_hearer_is_never_turned_into_another(home: Planner, text: str) -> None:
    with pytest.raises(PlanError):
        home.plan(text)
    assert _said(_skills(home, "ask Ken what he wants")) == ["What do you want?"]  # not "Do
    # you know what you want?"


def test_where_a_quoted_message_is_said(planner: Planner, home: Planner) -> None:
    assert _skills(planner, 'tell Inoue "lunch is at noon" at her desk') == [
        "go_to:/eng2/3f/room-31A-inoue-front", "find_person:Inoue", "say:lunch is at noon"]
    assert _skills(home, 'Tell Grandma "your programme is starting" in the living room') == [
        "go_to:/home/1f/living-room", "find_person:Grandma", "say:your programme is starting"]
    with pytest.raises(PlanError):  # words after the quotation that say no place
        planner.plan('tell Inoue "lunch is at noon" when you see her')


def test_a_texts_lol_is_not_part_of_the_thing(planner: Planner) -> None:
    assert "pick:lunch" in _skills(planner, "go to the microwave and get my lunch lol")


def test_brought_here_from_the_persons_own_desk_goes_to_them(planner: Planner) -> None:
    """The person is not at their desk when they send the robot there for their phone."""
    assert _skills(planner, "grab my phone from my desk and bring it here")[-2:] == [
        "go_to:@user@", "pass:"]


def test_but_first_comes_first(planner: Planner) -> None:
    said_hi = ["go_to:/eng2/3f/room-31A-inoue-front", "find_person:Inoue", "say:hi",
               "go_to:/eng2/7f/room73B2-fetch-dock-front"]
    assert _skills(planner, "go to the charging dock, but first tell Inoue hi") == said_hi
    assert _skills(planner, "go to the charging dock, but before that tell Inoue hi") == said_hi
    assert _skills(planner, "go to the first floor elevator hall") == [
        "go_to:/eng2/1f/elevator-outside"]


@pytest.mark.parametrize(("text", "said"), [
    ("go to the garbage station but don't take the elevator", "don't take the elevator"),
    ("take the stairs to 3F kitchen", "take the stairs"),
    ("go down to the 1F elevator hall by the stairs", "by the stairs"),
])
def test_a_way_between_floors_is_said_as_not_done(planner: Planner, text: str,
                                                  said: str) -> None:
    """The robot rides the elevator: a wish for another way is listed, never dropped."""
    plan = planner.plan(text)
    assert [c.skill for c in plan.calls] == ["go_to"]
    assert [n.text for n in plan.not_done] == [said]


def test_a_way_between_floors_inside_a_message_is_the_message(planner: Planner) -> None:
    """"tell Inoue to take the stairs" passes the words on; the robot's own way is not asked."""
    plan = planner.plan("tell Inoue to take the stairs to 3F")
    assert plan.not_done == []
    assert [str(c.args.get("text", "")) for c in plan.calls if c.skill == "say"] == [
        "please take the stairs to 3F"]


def test_riding_the_elevator_is_what_the_robot_does(planner: Planner) -> None:
    assert planner.plan("take the lift down to the 1F elevator hall").not_done == []


def test_scratch_that_just_takes_back_the_whole_sentence(planner: Planner) -> None:
    assert _skills(planner, "go to the printer and get my printout, no scratch that, just go "
                            "to the charger") == ["go_to:/eng2/7f/room73B2-fetch-dock-front"]
    with pytest.raises(PlanError, match="cannot tell what 'scratch that' changes"):
        planner.plan("bring me a coke from the fridge. Then go to the printer, scratch that, "
                     "just go to the charger")


def test_a_count_asked_as_a_question_is_reported_once(planner: Planner) -> None:
    assert [c.skill for c in planner.plan("how many people are in 31A? tell me").calls] == [
        "go_to", "count", "go_to", "say"]


def test_closing_it_after_a_delivery_closes_the_fridge_before_leaving(planner: Planner) -> None:
    plan = planner.plan("go to the fridge and get me a soda, and don't forget to close it")
    assert [c.skill for c in plan.calls] == ["go_to", "find", "pick", "close", "go_to", "pass"]


def test_an_answer_to_bring_back_is_not_done(planner: Planner, home: Planner) -> None:
    """The robot asks, but no skill listens for the answer: "tell me" is listed, never said as
    a finding the robot does not have."""
    plan = planner.plan("ask Kurotobi whether he wants lunch and tell me")
    assert [c.skill for c in plan.calls] == ["go_to", "find_person", "say"]
    assert [n.reason for n in plan.not_done] == [
        "the robot asks, but cannot hear the answer to bring it back"]
    plan = home.plan("Ask Ken what he wants for dinner and tell me.")
    assert plan.steps == ["Go to Ken's room", "Find the person Ken",
                          "Say What do you want for dinner?"]
    assert [n.text for n in plan.not_done] == ["tell me"]


@pytest.mark.parametrize("text", [
    "ask inaba what time the meeting is and tell me the answer",
    "Go to Inaba's desk and ask him if he wants coffee, then come back and tell me what he said.",
])
def test_an_answer_asked_for_by_what_it_was_is_not_done(planner: Planner, text: str) -> None:
    plan = planner.plan(text)
    assert plan.calls[-1].skill == "say" and plan.calls[-1].args["text"].endswith("?")
    assert [n.reason for n in plan.not_done] == [
        "the robot asks, but cannot hear the answer to bring it back"]


def test_the_same_thing_is_the_words_said_last(planner: Planner) -> None:
    calls = _skills(planner, "First tell Kurotobi lunch is ready, then tell Nakanishi the same "
                             "thing.")
    assert calls[-3:] == ["go_to:/eng2/7f/room73B1-nakanishi", "find_person:Nakanishi",
                          "say:lunch is ready"]
    for text in ("Tell Inoue the same thing you told Inaba.",  # what was that?
                 "Tell Inaba he has a visitor, then tell Inoue the same."):  # "you have ..."
        with pytest.raises(PlanError):
            planner.plan(text)


def test_said_to_several_is_said_to_each(planner: Planner, home: Planner) -> None:
    assert _skills(planner, "Say good morning to Nakanishi and Kurotobi.") == [
        "go_to:/eng2/7f/room73B1-nakanishi", "find_person:Nakanishi", "say:good morning",
        "go_to:/eng2/7f/room73B1-kurotobi", "find_person:Kurotobi", "say:good morning"]
    assert [c.skill for c in home.plan("Say hi to Mum and Ken.").calls] == [
        "go_to", "find_person", "greet", "go_to", "find_person", "greet"]


def test_a_pronoun_means_someone_said_before_it(planner: Planner) -> None:
    """ "take her to Professor Inaba's desk" after greeting a guest guides the guest, not
    Inaba to her own desk; "guide him" with nobody said before is refused."""
    assert _skills(planner, "Go down to the first floor elevator hall, greet the guest and take "
                            "her to Professor Inaba's desk.") == [
        "go_to:/eng2/1f/elevator-outside", "find_person:guest", "greet:",
        "guide:/eng2/3f/room-31A-inaba-front"]
    with pytest.raises(PlanError):
        planner.plan("go to the lab door and guide him to my desk")


def test_someone_met_where_they_are_and_waited_for_there(planner: Planner, home: Planner) -> None:
    assert _skills(planner, "Meet the guest in front of room 31A and tell him Inaba is at the "
                            "Subway.") == [  # the map's "in front of room 31A", not its middle
        "go_to:/eng2/3f/room-31A-front", "find_person:guest", "say:Inaba is at the Subway"]
    plan = home.plan("wait at the front door for mum and guide her to the kitchen")
    assert [f"{c.skill}:{','.join(c.args.values())}" for c in plan.calls] == [
        "go_to:/home/1f/front-door", "find_person:Mum", "guide:/home/1f/kitchen"]
    assert [n.text for n in plan.not_done] == ["wait for Mum"]


def test_a_name_before_desk_is_whose_desk(planner: Planner) -> None:
    assert _skills(planner, "i want you go to nakanishi desk and give her this pen")[0] == \
        "go_to:/eng2/7f/room73B1-nakanishi"


def test_put_in_the_fridge_is_put_inside_it(planner: Planner) -> None:
    assert _skills(planner, "buy a BLT at the subway and put it in the fridge")[-4:] == [
        "go_to:/eng2/7f/room73B2-fridge-front", "open:the fridge", "place:the fridge",
        "close:the fridge"]


def test_a_way_not_to_go_is_said_as_not_done(planner: Planner) -> None:
    plan = planner.plan("go to the printer and bring me the paper but don't go through the "
                        "kitchen")
    assert [c.skill for c in plan.calls] == ["go_to", "find", "pick", "go_to", "pass"]
    assert [n.text for n in plan.not_done] == ["don't go through the kitchen"]


def test_when_something_happened_is_not_when_to_do_the_errand(home: Planner) -> None:
    assert [c.skill for c in home.plan("Buy some milk at the corner shop, we ran out this "
                                       "morning.").calls] == ["go_to", "buy"]
    with pytest.raises(PlanError, match="cannot wait for a time"):
        home.plan("bring Mum a tea at 3 pm")


def test_a_question_about_a_thing_it_does_not_name_is_refused(planner: Planner) -> None:
    """Nakanishi, asked "Do you want some?" by the robot alone, cannot tell some of what."""
    with pytest.raises(PlanError):
        planner.plan("Tell Kurotobi the pizza is here and ask Nakanishi if she wants some.")
    assert planner.plan("ask Nakanishi if she wants some pizza").calls[-1].args["text"] == \
        "Do you want some pizza?"


@pytest.mark.parametrize("text", ["close the door of the fridge", "close the fridge door"])
def test_a_door_named_by_what_it_closes_is_that_place(planner: Planner, text: str) -> None:
    """Not the lab's door, which the map calls "the door"."""
    assert _skills(planner, text) == ["go_to:/eng2/7f/room73B2-fridge-front", "close:the fridge"]


def test_a_thing_to_close_naming_a_place_it_does_not_read_is_refused(
        planner: Planner) -> None:
    with pytest.raises(PlanError):
        planner.plan("close the fridge door pls someone left it open")
    assert _skills(planner, "close the window") == ["close:the window"]  # where it is


def test_the_door_where_the_robot_went_is_that_room_s_door(planner: Planner,
                                                          home: Planner) -> None:
    assert _skills(planner, "go to 73A4 and close the door") == [
        "go_to:/eng2/7f/room73A4-front", "close:the door"]
    plan = home.plan("Go to Ken's room and check whether the door is shut, then tell me.")
    assert [c.args.get("place") for c in plan.calls if c.skill == "go_to"] == [
        "/home/2f/ken-room", "@user@"]
    assert _skills(planner, "close the door") == [
        "go_to:/eng2/7f/room73B2-door-front", "close:the door"]


def _all_refused(planner: Planner, *texts: str) -> None:
    """Each of ``texts`` is refused, none planned."""
    for text in texts:
        with pytest.raises(PlanError):
            planner.plan(text)


def _said(plan_calls: list[str]) -> list[str]:
    return [c.split(":", 1)[1] for c in plan_calls if c.startswith("say:")]


def test_a_message_taken_back_as_a_joke_is_not_said(planner: Planner) -> None:
    skills = _skills(planner, "tell Nakanishi the printer is jammed, jk, just say lunch is here")
    assert skills == ["go_to:/eng2/7f/room73B1-nakanishi", "find_person:Nakanishi",
                      "say:lunch is here"]
    with pytest.raises(PlanError, match="'jk'"):
        planner.plan("tell Inoue the lab is on fire jk")


def test_thanks_that_is_the_whole_message_is_said_to_each_hearer(planner: Planner) -> None:
    skills = _skills(planner, "tell Inaba and Inoue thank you")
    assert [s for s in skills if s.startswith("find_person")] == [
        "find_person:Inaba", "find_person:Inoue"]
    assert _said(skills) == ["thank you", "thank you"]
    assert _said(_skills(planner, "tell Inoue the meeting is at 3 please")) == [
        "the meeting is at 3"]
    with pytest.raises(PlanError):
        planner.plan("tell Inaba and Inoue")


def test_whoever_is_there_is_told_where_the_robot_went(planner: Planner) -> None:
    skills = _skills(planner, "Go to 31A and tell whoever is there that the room is booked at 3.")
    assert skills == ["go_to:/eng2/3f/room-31A-center", "find_person:person",
                      "say:the room is booked at 3"]
    with pytest.raises(PlanError):
        planner.plan("tell whoever is there that lunch is ready")


def test_quoted_words_said_in_a_place_are_said_there(planner: Planner) -> None:
    assert _skills(planner, 'Say "lunch is ready" in the 3F kitchen.') == [
        "go_to:/eng2/3f/small-kitchen", "say:lunch is ready"]
    assert _skills(planner, "say the key is in the lab") == ["say:the key is in the lab"]


def test_a_look_says_what_it_looks_at(planner: Planner, home: Planner) -> None:
    """Not "observe(what's)", "observe(who is)", "observe(it's on)", "observe(Mum's)"."""
    assert _skills(home, "find out what's on the coffee table") == [
        "go_to:/home/1f/coffee-table", "observe:coffee table"]
    assert _skills(home, "Go see if Mum's in the garden") == [
        "go_to:/home/1f/garden", "find_person:Mum"]
    assert _skills(planner, "Observe who is at the TV")[-1] == "observe:who is at the TV"
    assert _skills(planner, "go to the printer and check if it's on")[-1] == \
        "observe:printer is on"
    with pytest.raises(PlanError):
        planner.plan("check if it's on")


@pytest.mark.parametrize("text", ["Guide Grandma to her armchair", "Take Ken to his room",
                                  "Follow Grandma to her chair."])
def test_a_person_led_to_their_own_place_is_not_looked_for_there(home: Planner,
                                                                 text: str) -> None:
    with pytest.raises(PlanError):
        home.plan(text)
    assert _skills(home, "find Ken in the garden and take him to his room") == [
        "go_to:/home/1f/garden", "find_person:Ken", "guide:/home/2f/ken-room"]


def test_a_kind_left_out_is_named_and_a_source_left_out_is_not_gone_to(
        planner: Planner, home: Planner) -> None:
    plan = planner.plan("bring me the snack from the counter but not the big one")
    assert [n.text for n in plan.not_done] == ["not the big one"]
    plan = home.plan("Bring me the biscuits from the pantry, but not the chocolate ones.")
    assert [n.text for n in plan.not_done] == ["not the chocolate ones"]
    for text in ["bring me chocolate but not from the pantry",
                 "bring me chocolate, not from the pantry"]:
        with pytest.raises(PlanError):  # the pantry is where chocolate is kept
            home.plan(text)
    assert _skills(home, "bring me the juice from the fridge, not from the pantry")[0] == \
        "go_to:/home/1f/fridge"


def test_what_the_person_said_not_to_buy_is_not_bought(planner: Planner) -> None:
    """No purchase is offered to plan with (a model's plan that buys is refused as well)."""
    calls = _skills(planner, "go fetch the lunch set from the lunch set shelf, don't buy it, "
                             "just pick it up")
    assert "pick:lunch set" in calls and not any(c.startswith("buy:") for c in calls)
    assert [c.skill for c in planner.plan(
        "get me a sandwich from the Subway, don't buy anything else").calls][:2] == [
        "go_to", "buy"]


def test_a_thing_not_for_the_desk_s_owner_in_person_is_left_at_their_desk(
        planner: Planner) -> None:
    skills = _skills(planner, "bring the mug from the sink to Kurotobi's desk, not to Kurotobi "
                              "himself")
    assert skills[-2:] == ["go_to:/eng2/7f/room73B1-kurotobi", "place:"]
    with pytest.raises(PlanError, match="not there today"):  # handed to someone away?
        planner.plan("take the box from the TV desk to Kurotobi's desk, he's not there today")
    assert _skills(planner, "take the box from the TV desk to Kurotobi's desk")[-2:] == [
        "find_person:Kurotobi", "pass:"]


def test_someone_met_where_a_condition_says_they_will_be(planner: Planner) -> None:
    """The waiting is listed as not done; the meeting is where the person was said to come."""
    plan = planner.plan("When Inaba arrives at the 7F elevator hall, greet him.")
    assert [n.text for n in plan.not_done] == ["When Inaba arrives at the 7F elevator hall"]
    assert [f"{c.skill}:{','.join(c.args.values())}" for c in plan.calls][:2] == [
        "go_to:/eng2/7f/elevator-outside", "find_person:Inaba"]


def test_a_group_is_told_in_the_second_person(home: Planner) -> None:
    def said(text: str) -> list[str]:
        return [str(c.args["text"]) for c in home.plan(text).calls if c.skill == "say"]
    assert said("tell the kids to wash their hands") == ["please wash your hands"]
    assert said("tell the kids they can play outside") == ["you can play outside"]
    assert said("tell the kids the neighbours want their ball back") == [
        "the neighbours want their ball back"]  # whose ball: the neighbours', maybe


def test_a_question_asked_of_the_person_just_greeted(home: Planner) -> None:
    assert _skills(home, "Greet Grandma and ask how she's feeling") == [
        "go_to:/home/1f/armchair", "find_person:Grandma", "greet:", "say:How are you feeling?"]


@pytest.mark.parametrize(("text", "place", "said"), [
    ("tell Mum in the garden that the guests have arrived", "/home/1f/garden",
     "the guests have arrived"),
    ("ask Ken in his room if he has finished his homework", "/home/2f/ken-room",
     "Have you finished your homework?"),
    ("tell the guests at the front door to come in", "/home/1f/front-door", "please come in"),
])
def test_someone_told_where_they_are_is_told_there(home: Planner, text: str, place: str,
                                                   said: str) -> None:
    """The place is gone to, not said aloud ("in the garden that the guests have arrived")."""
    skills = _skills(home, text)
    assert skills[0] == f"go_to:{place}"
    assert skills[-1] == f"say:{said}"


def test_asked_to_follow_the_robot_is_guided(planner: Planner) -> None:
    assert _skills(planner, "Ask the visitor at the 1F elevator hall to follow you to room 31A.") \
        == ["go_to:/eng2/1f/elevator-outside", "find_person:visitor",
            "guide:/eng2/3f/room-31A-center"]


def test_words_said_the_way_the_person_gave_them(planner: Planner) -> None:
    assert _said(_skills(planner, "go to the door of room 73A2 and say knock knock")) == [
        "knock knock"]
    assert _said(_skills(planner, "tell Inoue the the meeting is at 3")) == ["the meeting is at 3"]
    assert _said(_skills(planner, "go to Kurotobi's desk, say the meeting is at 3, then go to "
                                  "Nakanishi's desk and say the same thing")) == [
        "the meeting is at 3", "the meeting is at 3"]
    with pytest.raises(PlanError):
        planner.plan("say the same thing")
    assert _said(_skills(planner, "- go to 73A1; say good morning - go to 73A2; say good "
                                  "morning")) == ["good morning", "good morning"]


def test_a_thing_for_someone_is_never_a_person_to_guide(planner: Planner, home: Planner) -> None:
    """"a drink for everyone" was found as a person and guided to the living room."""
    for errand, world in [("bring a drink for everyone in the living room", home),
                          ("Go to the fridge and get a juice for the courier at the 1F elevator "
                           "hall.", planner),
                          ("Bring the visitor at the 1F elevator hall a lunch set from the "
                           "Subway lunch set shelf.", planner)]:
        with pytest.raises(PlanError):  # whom it is for is not read: refused, not guessed
            world.plan(errand)
    assert _skills(home, "get a cola for Ken")[-2:] == ["find_person:Ken", "pass:"]


@pytest.mark.parametrize("text", [
    "bring the bread from the pantry to the dining table and the butter from the fridge too",
    "bring the butter from the fridge and the bread from the pantry to the dining table",
])
def test_two_things_sent_to_one_place_said_once_both_go_there(home: Planner, text: str) -> None:
    moves = [c.args["place"] for c in home.plan(text).calls if c.skill == "go_to"]
    assert moves.count("/home/1f/dining-table") == 2 and "@user@" not in moves


def test_a_time_is_the_time_of_what_it_opens(planner: Planner) -> None:
    """A time the robot cannot wait for is not done, with all it governs: "At 2, go to the hall
    and meet the visitor" met the visitor now, wherever the robot stood."""
    with pytest.raises(PlanError, match="cannot wait for a time"):
        planner.plan("At 2, go to the 1F elevator hall and meet the visitor from Sony.")
    plan = planner.plan("go to the lab and at 3 pm bring Inoue a tea")
    assert [c.skill for c in plan.calls] == ["go_to"]
    assert [n.text for n in plan.not_done] == ["at 3 pm bring Inoue a tea"]


def test_a_bare_hour_after_the_errand_is_its_time(planner: Planner) -> None:
    with pytest.raises(PlanError, match="cannot wait for a time"):
        planner.plan("go to room 31A at 2")
    assert _said(_skills(planner, "tell Inoue the meeting is at 2")) == ["the meeting is at 2"]


def test_someone_met_before_the_hearer_is_named_in_the_message(planner: Planner,
                                                               home: Planner) -> None:
    """"tell Kurotobi she has arrived" after greeting the visitor told Kurotobi "you have
    arrived"."""
    assert _said(_skills(planner, "Go to the 1F elevator hall, greet the visitor, then tell "
                                  "Kurotobi she has arrived.")) == ["the visitor has arrived"]
    assert _said(_skills(home, "Take the nurse to the kitchen and then tell Grandma she is "
                               "here.")) == ["the nurse is here"]
    assert _said(_skills(planner, "tell Inaba he has a visitor")) == ["you have a visitor"]


def test_a_place_named_with_in_front_of_is_that_place(planner: Planner) -> None:
    assert _skills(planner, "Greet the visitor in front of room 73A3.")[0] == \
        "go_to:/eng2/7f/room73A3-front"
    assert _said(_skills(planner, "Ask the courier at the 1F elevator hall to wait for five "
                                  "minutes.")) == ["please wait for five minutes"]
    assert _said(_skills(planner, "Let Inoue know the delivery for her is waiting at the 1F "
                                  "elevator hall.")) == [
        "the delivery for you is waiting at the 1F elevator hall"]


def test_an_action_after_opening_is_not_folded_into_what_is_opened(home: Planner,
                                                                   planner: Planner) -> None:
    with pytest.raises(PlanError):  # "let the cat out" is no skill; it was dropped
        home.plan("Could you open the back door and let the cat out?")
    plan = planner.plan("go to room 73B2 center and count the chairs, do it twice")
    assert [c.skill for c in plan.calls] == ["go_to", "count"]
    assert [n.text for n in plan.not_done] == ["twice"]
    assert _said(_skills(planner, "Go to Kurotobi's desk and say to him: your 3 o'clock has "
                                  "been cancelled.")) == ["your 3 o'clock has been cancelled"]


def test_a_title_with_a_full_stop_is_no_second_hearer(planner: Planner) -> None:
    """"ask Dr. Mori to come ..." raised a bare AssertionError; now an honest refusal."""
    with pytest.raises(PlanError):
        planner.plan("Go to room 73A1 and ask Dr. Mori to come to the front desk.")


def test_a_thing_got_where_the_robot_was_sent(planner: Planner, home: Planner) -> None:
    """Sent to a place and asked for a thing, the robot gets it there: not from a store on
    another floor ("the 3F kitchen" for coffee went to the 7F fridge), nor bought at a shop
    away from it (a roll of toilet paper "from the toilet" was bought at the corner shop)."""
    assert _skills(planner, "go to the 3F kitchen and bring me a coffee")[:3] == [
        "go_to:/eng2/3f/small-kitchen", "find:coffee", "pick:coffee"]
    assert _skills(home, "go to the toilet and bring me a roll of toilet paper")[:3] == [
        "go_to:/home/1f/toilet", "find:roll of toilet paper", "pick:roll of toilet paper"]
    # the store near where the robot was sent, or on its floor, is still where it is kept
    assert "go_to:/home/1f/fridge" in _skills(home, "go to the kitchen and bring me milk")
    assert "go_to:/eng2/7f/room73B2-fridge-front" in _skills(
        planner, "go to room 73B2 and bring me a coffee")


def test_how_often_words_are_said_is_not_said_with_them(planner: Planner) -> None:
    plan = planner.plan("go to Inoue's desk and say hello twice")
    assert _said(_skills(planner, "go to Inoue's desk and say hello twice")) == ["hello"]
    assert [n.text for n in plan.not_done] == ["twice"]
    assert _said(_skills(planner, "say I called twice")) == ["I called twice"]


@pytest.mark.parametrize("text", [
    "tell the visitor where Inaba's desk is",
    "tell me what the visitor at the 1F elevator hall is wearing",
    "Go to room 73A4 and then come back and tell me who is there.",
])
def test_an_answer_to_find_out_is_never_the_question_said_aloud(planner: Planner,
                                                                 text: str) -> None:
    """"tell the visitor where Inaba's desk is" said "where Inaba's desk is"."""
    with pytest.raises(PlanError):
        planner.plan(text)


def test_where_a_thing_is_said_in_a_message_stays_in_it(home: Planner) -> None:
    """"Tell Ken it's in the fridge" told Ken "in the fridge"."""
    assert _said(_skills(home, "Tell Ken it's in the fridge.")) == ["it's in the fridge"]
    assert _skills(home, "find the scissors they should be in the bathroom cabinet") == [
        "go_to:/home/2f/bathroom-cabinet", "find:scissors"]


@pytest.mark.parametrize(("text", "first"), [
    ("Bring me the salt from the pantry, but tell Ken dinner is ready first.",
     "go_to:/home/2f/ken-room"),
    ("Tell Ken dinner is ready, but bring me the salt from the pantry first.",
     "go_to:/home/1f/pantry"),
    ("Go to the garden, but bring Mum a hat from the hallway first.", "go_to:/home/1f/hallway"),
    ("First tell Ken to come down, but before that bring me my glasses from the bedside "
     "table.", "go_to:/home/2f/bedside-table"),
])
def test_a_step_said_to_come_first_comes_first(home: Planner, text: str, first: str) -> None:
    """"X, but Y first" did Y last, and said "first" aloud."""
    calls = _skills(home, text)
    assert calls[0] == first
    assert not any("first" in c or "before that" in c for c in _said(calls))
    with pytest.raises(PlanError):  # closed before which step?
        home.plan("Take the milk from the fridge and give it to Grandma, but close the fridge "
                  "first.")


def test_what_the_person_says_not_to_pay_for_is_picked_up(planner: Planner, home: Planner) -> None:
    """"... and dont pay", "but like dont buy it": the plan bought it."""
    for text in ("like um bring the lunch set from the lunch set shelf to my desk and dont pay",
                 "um pick up a lunch set at the subway but like dont buy it"):
        assert not any(c.startswith("buy:") for c in _skills(planner, text))
    assert "pick:milk" in _skills(home, "um get the milk from the shop but dont buy it its "
                                        "already paid")
    # not buying milk says nothing of the paper: it is got (picked up: no shop sells papers)
    assert "pick:paper" in _skills(planner, "don't buy milk, get me the paper from the Subway")


def test_a_thing_left_at_a_shop_is_picked_up_not_bought(planner: Planner, home: Planner) -> None:
    """"Pick up the umbrella I left at the Subway" bought an umbrella; a thing no shop sells,
    said as one that exists, is picked up there. Food there is still bought."""
    assert _skills(planner, "Pick up the umbrella I left at the Subway and bring it to my "
                            "desk.")[:3] == ["go_to:/eng2/2f/subway-front", "find:umbrella",
                                             "pick:umbrella"]
    assert "pick:parcel" in _skills(home, "Pick up the parcel from the corner shop for Mum.")
    assert "buy:lunch set" in _skills(planner, "get the lunch set at the Subway")


def test_a_thing_someone_left_keeps_who_left_it(home: Planner) -> None:
    """"the mug Ken left on the dining table" was looked for as "mug Ken"."""
    assert "find:mug Ken left" in _skills(home, "Bring me the mug Ken left on the dining table.")
    assert "find:Coke" in _skills(home, "bring me the Coke left on the table")


def test_him_or_her_after_an_owned_thing_is_its_owner(home: Planner, planner: Planner) -> None:
    """"Bring Grandma's phone from Ken's room to her" handed it to Ken."""
    calls = _skills(home, "Bring Grandma's phone from Ken's room to her.")
    assert calls[-2:] == ["find_person:Grandma", "pass:"]
    assert _skills(planner, "Bring Nakanishi's mug from Inoue's desk to him.")[-2:] == [
        "find_person:Nakanishi", "pass:"]
    with pytest.raises(PlanError):  # Mum, met just before, may be "her" as well
        home.plan("find Mum in the garden, then bring Grandma's phone from the sofa to her")


def test_a_step_said_for_when_the_robot_is_done_comes_next(planner: Planner) -> None:
    """"..., and when you're done go back to the base" went to the base first."""
    assert _skills(planner, "Tell Kurotobi that lunch is ready, and when you're done go back "
                            "to the base.")[-1] == "go_to:/eng2/7f/room73B2-base"
    plan = planner.plan("Say good morning to Inoue when you're done at the Subway.")
    assert [n.text for n in plan.not_done] == ["when you're done at the Subway"]
    assert _said([f"{c.skill}:{','.join(c.args.values())}" for c in plan.calls]) == [
        "good morning"]


def test_a_condition_after_but_not_is_named(home: Planner) -> None:
    plan = home.plan("Bring me the book from my desk, but not if Ken is reading it.")
    assert [n.text for n in plan.not_done] == ["not if Ken is reading it"]


def test_a_second_place_to_look_is_named_as_not_done(planner: Planner) -> None:
    plan = planner.plan("Find the stapler on the lab table or on my desk and bring it to me.")
    assert [n.text for n in plan.not_done] == ["or on my desk"]


def test_the_staff_of_a_place_are_met_there(planner: Planner, home: Planner) -> None:
    """"say thank you to the subway staff" looked for them wherever the robot was."""
    assert _skills(planner, "um say thank you to the subway staff")[:2] == [
        "go_to:/eng2/2f/subway-front", "find_person:staff"]
    assert _skills(home, "say thanks to the cafe staff")[0] == "go_to:/home/1f/cafe"


def test_to_me_at_someones_desk_is_where_the_person_is(planner: Planner) -> None:
    """"bring the coke to me at inaba's desk" took a coke from Inaba's desk."""
    assert _skills(planner, "bring a coffee to me in room 73A2")[-2:] == [
        "go_to:/eng2/7f/room73A2-front", "pass:"]
    with pytest.raises(PlanError):  # where a coke is kept, the world does not say
        planner.plan("bring the coke to me at inaba's desk")


def test_the_number_counted_is_reported(planner: Planner) -> None:
    """"count the people in 73A3 and tell me the number" said "the number"."""
    for text in ("Count the people in 73A3 and tell me the number.",
                 "Count the people in 73A3 and then come back and tell me how many."):
        assert _skills(planner, text)[-2:] == ["go_to:@user@", "say:what you found"]


def test_a_person_brought_back_inside_is_guided(home: Planner) -> None:
    """"bring Mum back inside to the living room" picked up "Mum back inside"."""
    assert _skills(home, "Go to the garden and bring Mum back inside to the living room.")[1:] \
        == ["find_person:Mum", "guide:/home/1f/living-room"]


@pytest.mark.parametrize(("text", "said"), [
    ("tell Mum that Ken says he's hungry", "Ken says he's hungry"),
    ("tell Grandma you'll be right back", "I'll be right back"),
    ("tell Ken that you will bring him a snack", "I will bring you a snack"),
    ("tell Ken you're welcome", "you're welcome"),
    # said to the hearer, as the "your" shows
    ("tell Grandma you need to take your pills", "you need to take your pills"),
    ("tell Ken that I gave his book to Grandma",
     'a message from the person who sent me: "I gave your book to Grandma"'),
])
def test_relayed_words_mean_what_the_sender_meant(home: Planner, text: str, said: str) -> None:
    """"Ken says he's hungry" was cut to "Ken says"; the sender's "you" (the robot) was told
    to the hearer as theirs; a message from the sender ending "to Grandma" came out garbled."""
    assert _said(_skills(home, text)) == [said]


def test_a_message_with_both_he_and_she_to_one_hearer_is_refused(home: Planner) -> None:
    """"tell Ken that she is waiting for him" told Ken "you are waiting for you"."""
    with pytest.raises(PlanError):
        home.plan("tell Ken that she is waiting for him in the kitchen")


@pytest.mark.parametrize("text", [
    "collect my sandwich from the Subway",
    "pick up the lunch set I ordered at the Subway, it's already paid",
    "pick up the sandwiches I ordered at the Subway register",
    "pick up Inoue's order at the Subway and take it to Inoue",
])
def test_what_is_theirs_or_ordered_is_picked_up_not_bought_again(planner: Planner,
                                                                  text: str) -> None:
    calls = _skills(planner, text)
    assert not any(c.startswith("buy:") for c in calls) and any(c.startswith("pick:")
                                                                for c in calls)
    assert calls[-1] == "pass:"  # and brought to whoever it is for


def test_paying_for_what_was_ordered_is_still_a_purchase(planner: Planner) -> None:
    assert any(c.startswith("buy:") for c in _skills(
        planner, "go to the register at subway and pay for the @food@ I ordered"))


@pytest.mark.parametrize("text", [
    "put the milk from my desk in the fridge",
    "buy a sandwich at the Subway and put it in the refrigerator",
    "buy a coffee at the Subway and put it in the fridge in 73B2",
])
def test_what_is_put_in_a_store_goes_inside(planner: Planner, text: str) -> None:
    """These were left in front of the fridge, closed ("Go to my desk in the fridge")."""
    assert [c.split(":")[0] for c in _skills(planner, text)][-4:] == [
        "go_to", "open", "place", "close"]
    assert _skills(planner, text)[-4] == "go_to:/eng2/7f/room73B2-fridge-front"


def test_one_of_several_things_held_is_refused(planner: Planner) -> None:
    """"buy three sandwiches and give one to Inoue" handed her all three."""
    with pytest.raises(PlanError):
        planner.plan("buy three sandwiches at the Subway and give one to Inoue")


def test_a_price_the_robot_cannot_keep_to_is_named(planner: Planner) -> None:
    plan = planner.plan("get me a sandwich from the Subway, but don't pay more than 600 yen")
    assert [n.text for n in plan.not_done] == ["don't pay more than 600 yen"]


def test_a_thing_got_to_be_thrown_away_is_not_handed_to_the_person(planner: Planner) -> None:
    """"get the empty cans from my desk and throw them away" handed the cans over."""
    plan = planner.plan("get the empty cans from my desk and throw them away")
    assert [c.skill for c in plan.calls] == ["go_to", "find", "pick"]
    assert [n.text for n in plan.not_done] == ["throw them away"]


def test_not_to_be_given_to_the_desk_s_owner_is_left_there(planner: Planner) -> None:
    assert _skills(planner, "bring the cake on the counter to Inaba's desk, but don't give it "
                            "to Inaba")[-2:] == ["go_to:/eng2/3f/room-31A-inaba-front", "place:"]


def test_a_message_of_two_parts_joined_by_and_that_is_said_whole(planner: Planner) -> None:
    """"... starts at 3 and that it's in 31A" lost its second part; "and that" was said."""
    assert _said(_skills(planner, "tell Inaba the seminar starts at 3 and that it's in 31A")) \
        == ["the seminar starts at 3, and it's in 31A"]
    assert _said(_skills(planner, "go to 83B1 and say that the package arrived")) == [
        "the package arrived"]
    with pytest.raises(PlanError):  # it is no longer held: opening it is no open door
        planner.plan("get me a water from the fridge and open it")


def test_which_one_after_a_comma_says_which_thing(planner: Planner) -> None:
    """"the yoghurt from the fridge, the strawberry one" left "strawberry" out (refused)."""
    assert _skills(planner, "bring me the umbrella from the big table, the green one")[:3] == [
        "go_to:/eng2/7f/room73B2-table-front1", "find:green umbrella", "pick:green umbrella"]
    assert "find:Wonda" in _skills(planner, "Grab me a canned coffee from the fridge, not the "
                                            "Georgia, the Wonda one")


@pytest.mark.parametrize("text", [
    "Would you kindly tell everyone in room 73B2 that lunch has arrived? Many thanks.",
    "Go to room 73B2 and tell everyone that lunch has arrived. Thank you kindly, dear.",
    "Tell everyone in room 73B2 lunch has arrived. I'd be ever so grateful.",
])
def test_thanks_said_after_the_errand_is_not_part_of_it(planner: Planner, text: str) -> None:
    """A closing "Many thanks." was said to the room ("lunch has arrived and Many")."""
    assert _said(_skills(planner, text)) == ["lunch has arrived"]


def test_thanks_inside_a_message_is_said(planner: Planner) -> None:
    assert _said(_skills(planner, 'Tell Kurotobi "many thanks". Cheers.')) == ["many thanks"]


@pytest.mark.parametrize("text", [
    "Go to the printer. Actually, no need to go there.",
    "Tell Kurotobi lunch is at noon. Actually, no need to tell him.",
    "Bring me a coke from the fridge. Actually, no need.",
    "Bring me a coke from the fridge. Actually, skip the coke.",
])
def test_a_negation_that_takes_back_what_was_said_leaves_nothing(planner: Planner,
                                                                  text: str) -> None:
    """These went to the printer, told Kurotobi, fetched the coke all the same."""
    with pytest.raises(PlanError, match="nothing in"):
        planner.plan(text)


def test_skipping_one_of_two_things_keeps_the_other(planner: Planner) -> None:
    assert _skills(planner, "Bring me a coke from the fridge and a water from the counter. "
                            "Actually, skip the water.") == [
        "go_to:/eng2/7f/room73B2-fridge-front", "find:coke", "pick:coke", "go_to:@user@",
        "pass:"]
    # one thing of a list said once, taken back: the list without it (voice BB)
    assert _skills(planner, "Bring me a coke and a water from the fridge. Actually, skip the "
                            "water.") == [
        "go_to:/eng2/7f/room73B2-fridge-front", "find:coke", "pick:coke", "go_to:@user@",
        "pass:"]
    with pytest.raises(PlanError, match="cannot tell what"):  # then what?
        planner.plan("Buy me a sandwich at Subway. No need to come back.")


def test_how_not_to_pass_a_message_on_is_not_said(planner: Planner) -> None:
    """"tell him not to forget the meeting, but don't disturb Nakanishi on the way" said
    only "don't disturb Nakanishi on the way" to Kurotobi; now it is refused, never said."""
    for text in ("go to Kurotobi's place and tell him not to forget the meeting, but don't "
                 "disturb Nakanishi on the way", "Tell Kurotobi the meeting is at 3, but don't "
                 "wake him"):
        with pytest.raises(PlanError):
            planner.plan(text)
    assert _said(_skills(planner, "Tell Kurotobi not to forget the meeting")) == [
        "please don't forget the meeting"]


@pytest.mark.parametrize("text", [
    "go to the Subway on 3F", "go to Inaba's desk on 7F", "bring me a coke from the fridge on 8F",
])
def test_a_place_on_another_floor_than_said_is_no_place(planner: Planner, text: str) -> None:
    """"the Subway on 3F" went to the Subway on 2F: the floor said was dropped."""
    with pytest.raises((InputError, PlanError), match="(?i)unknown place .* on [0-9]F|'8f'"):
        planner.plan(text)
    assert _skills(planner, "go to the kitchen on the 3rd floor") == [
        "go_to:/eng2/3f/small-kitchen"]


def test_upstairs_and_downstairs_must_fit_the_place(home: Planner) -> None:
    """"the kitchen upstairs" went to the only kitchen, downstairs."""
    for text in ("go to the kitchen upstairs", "go to Ken's room downstairs"):
        with pytest.raises(InputError, match="unknown place"):
            home.plan(text)
    assert _skills(home, "go to the kitchen downstairs") == ["go_to:/home/1f/kitchen"]


def test_the_other_one_of_a_place_there_is_one_of_is_no_place(planner: Planner) -> None:
    """"the other fridge" went to the fridge; "the other charger" is a name of dock 2."""
    with pytest.raises(InputError, match="unknown place 'the other fridge'"):
        planner.plan("bring me a coke from the other fridge")
    assert _skills(planner, "go to the other charger") == [
        "go_to:/eng2/7f/room73B2-fetch-dock2-front"]


def test_a_place_next_to_another_is_not_that_place(planner: Planner, home: Planner) -> None:
    """"the room next to 73A3" went to 73A3, "the room next to the printer" to the printer's
    room, "the desk next to Kurotobi's desk" to the user's desk, "the room next to the living
    room" to the coffee table in it."""
    for text in ("go to the room next to 73A3", "bring me the stapler from the room next to the "
                 "printer", "go to the desk next to Kurotobi's desk"):
        with pytest.raises((InputError, PlanError)):
            planner.plan(text)
    assert "go_to:/home/1f/coffee-table" not in _skills(home, "go to the room next to the "
                                                              "living room")
    assert _skills(planner, "Get me @drink@ from the fridge beside our microwave")[0] == \
        "go_to:/eng2/7f/room73B2-fridge-front"
    with pytest.raises(InputError):  # the TV desk is nearer the TV than the user's desk
        planner.plan("buy a sandwich at the Subway and bring it up to the desk next to the TV")


def test_one_thing_is_not_handed_to_everyone(planner: Planner) -> None:
    """"bring a coffee to everyone in 73B2" looked for a person called "everyone"."""
    with pytest.raises(PlanError):
        planner.plan("bring a coffee to everyone in 73B2")
    assert _said(_skills(planner, "tell everyone in 73B2 lunch has arrived")) == [
        "lunch has arrived"]


def test_come_back_to_me_with_a_thing_hands_it_over(planner: Planner) -> None:
    """"get a coke, then come back to me" came back and kept the coke."""
    assert _skills(planner, "go to the fridge and get a coke, then come back to me")[-2:] == [
        "go_to:@user@", "pass:"]


def test_after_you_do_a_thing_it_is_done_first(planner: Planner) -> None:
    """"after you buy a sandwich at the Subway, go to Inaba's desk" bought nothing."""
    assert _skills(planner, "after you buy a sandwich at the Subway, go to Inaba's desk") == [
        "go_to:/eng2/2f/subway-front", "buy:sandwich", "go_to:/eng2/3f/room-31A-inaba-front"]


def test_an_answer_to_pass_on_to_someone_else_is_named_not_said(planner: Planner) -> None:
    """"ask Inoue ... and tell Inaba her answer" told Inaba "your answer"."""
    plan = planner.plan("Ask Inoue what time the seminar starts and tell Inaba her answer")
    assert [n.text for n in plan.not_done] == ["tell Inaba her answer"]
    assert _said([f"{c.skill}:{','.join(c.args.values())}" for c in plan.calls]) == [
        "What time does the seminar start?"]


def test_what_they_want_is_asked_of_the_hearer(planner: Planner) -> None:
    """"ask the visitor what they want" asked "Do you know what they want?"."""
    assert _said(_skills(planner, "Ask the visitor at the lab door what they want")) == [
        "What do you want?"]
    assert _said(_skills(planner, "ask Inoue what she needs")) == ["What do you need?"]
    assert _said(_skills(planner, "ask the visitor his name")) == ["What is your name?"]
    with pytest.raises(PlanError):  # "at the lab door their name" was said to anyone
        planner.plan("Ask whoever is at the lab door their name")


def test_tell_someone_only_says_the_same_to_them(planner: Planner) -> None:
    """"Tell Inaba the seminar moved. Actually, tell Inoue only." said "only" to Inoue."""
    assert _skills(planner, "Tell Inaba the seminar moved. Actually, tell Inoue only.") == [
        "go_to:/eng2/3f/room-31A-inoue-front", "find_person:Inoue", "say:the seminar moved"]


def test_come_here_in_a_message_is_where_the_sender_is(planner: Planner) -> None:
    """"tell Kurotobi to come here" told him "please come here", at his own desk; and "when
    he's done", his condition, was dropped from the message."""
    assert _said(_skills(planner, "tell Kurotobi to come here when he's done")) == [
        'a message from the person who sent me: "please come to me when you\'re done"']


def test_both_ways_of_a_condition_are_refused(planner: Planner) -> None:
    """"if he's there, give him this letter; if he's not, bring it back to me" went to his
    desk without the letter and handed it back to the sender."""
    with pytest.raises(PlanError, match="cannot tell what"):
        planner.plan("go to Inaba's desk and, if he's there, give him this letter; if he's "
                     "not, bring it back to me")


def test_things_bought_at_the_shop_said_are_its_own(home: Planner) -> None:
    """"buy bread and milk at the corner shop" was refused: milk is sold at the cafe too, so
    "milk" was read as a word that may describe the bread."""
    assert _skills(home, "buy bread and milk at the corner shop and bring them to me") == [
        "go_to:/home/1f/corner-shop", "buy:bread", "buy:milk", "go_to:@user@", "pass:"]


def test_a_thing_for_someone_said_by_where_they_are_is_handed_to_them(planner: Planner) -> None:
    """"for whoever is at the TV" put the juice down at the TV; "whoever is at Inaba's desk"
    was looked for as Inaba."""
    assert _skills(planner, "Get a juice from the fridge for whoever is at the TV")[-3:] == [
        "go_to:/eng2/7f/room73B2-tv-front", "find_person:person", "pass:"]
    assert _skills(planner, "Bring a coffee to whoever is at Inaba's desk")[-3:] == [
        "go_to:/eng2/3f/room-31A-inaba-front", "find_person:person", "pass:"]


def test_a_thing_taken_back_to_a_store_goes_inside(home: Planner) -> None:
    """"take the juice from the coffee table back to the fridge" put it down in front of it."""
    assert _skills(home, "Take the juice from the coffee table back to the fridge")[-4:] == [
        "go_to:/home/1f/fridge", "open:the fridge", "place:the fridge", "close:the fridge"]


def test_going_to_someone_s_desk_and_handing_it_over_is_to_them(planner: Planner) -> None:
    """"then go to Inoue's desk and hand it over" handed it to the person who asked; "... and
    give it to her" was dropped, the sandwich kept."""
    for text in ("go to the subway and buy a sandwich, then go to Inoue's desk and hand it over",
                 "go to the subway and buy a sandwich, then go to Inoue's desk and give it to "
                 "her"):
        assert _skills(planner, text)[-3:] == [
            "go_to:/eng2/3f/room-31A-inoue-front", "find_person:Inoue", "pass:"]


def test_a_thing_for_someone_at_a_shop_is_bought_there(home: Planner) -> None:
    """"get a juice for Ken at the corner shop" took the fridge's juice and looked for Ken at
    the shop; "a sandwich for Mum and a juice for Ken at the corner shop" bought the sandwich
    at the cafe."""
    assert _skills(home, "get a juice for Ken at the corner shop") == [
        "go_to:/home/1f/corner-shop", "buy:juice", "go_to:/home/2f/ken-room", "find_person:Ken",
        "pass:"]
    assert _skills(home, "get a sandwich for Mum and a juice for Ken at the corner shop")[:2] == [
        "go_to:/home/1f/corner-shop", "buy:sandwich"]
    assert _skills(home, "get Ken a juice at the corner shop")[:2] == [
        "go_to:/home/1f/corner-shop", "buy:juice"]


def test_where_someone_has_been_or_is_now_is_where_they_are_found(home: Planner) -> None:
    """"Ken's been on the sofa all day, tell him ..." went to Ken's room; "Ken was in the
    garden earlier but he's in the living room now" too."""
    assert _skills(home, "Ken's been on the sofa all day, tell him to do his homework")[0] == \
        "go_to:/home/1f/sofa"
    assert _skills(home, "Ken was in the garden earlier but he's in the living room now, tell "
                         "him to come to the kitchen")[0] == "go_to:/home/1f/living-room"
    assert _skills(home, "Ken is doing his homework in the study, bring him a glass of milk "
                         "from the fridge")[-3] == "go_to:/home/2f/study-desk"


def test_a_second_choice_is_not_bought_as_well_or_instead(home: Planner) -> None:
    """"buy bread, if they have no bread, buy crackers" bought both; "if the cafe has no
    latte, get a cappuccino" bought the cappuccino, never asking for a latte."""
    plan = home.plan("buy bread at the corner shop, if they have no bread, buy crackers")
    assert [c.skill for c in plan.calls] == ["go_to", "buy"]
    assert [n.text for n in plan.not_done] == ["if they have no bread, buy crackers"]
    with pytest.raises(PlanError, match="cannot tell what"):
        home.plan("if the cafe has no latte, get a cappuccino")


def test_terse_lab_commands_are_read_whole_or_refused(planner: Planner) -> None:
    """From a second reader of lab commands: "find_person Inoue" looked for an object called
    "person Inoue"; "say 'bye' after going to the charger" said "'bye' after going to the
    charger" where it stood; "say 'good morning Inaba' at Inaba's desk" said the place too;
    "go to Fetch dock 2 then the charger" went to dock 1 alone."""
    assert _skills(planner, "find_person Inoue in 31A and say 'meeting at 3'") == [
        "go_to:/eng2/3f/room-31A-center", "find_person:Inoue", "say:'meeting at 3'"]
    assert _skills(planner, "say 'bye' after going to the charger") == [
        "go_to:/eng2/7f/room73B2-fetch-dock-front", "say:'bye'"]
    assert _skills(planner, "say 'good morning Inaba' at Inaba's desk") == [
        "go_to:/eng2/3f/room-31A-inaba-front", "say:'good morning Inaba'"]
    assert _skills(planner, "go to the printer then the fridge") == [
        "go_to:/eng2/7f/room73A3-printer-front", "go_to:/eng2/7f/room73B2-fridge-front"]
    with pytest.raises(PlanError):
        planner.plan("go to Fetch dock 2 then the charger")


def test_what_a_dont_is_said_after_is_still_done(planner: Planner) -> None:
    """"go to the fridge, do not close it after picking a drink" dropped the drink; "take out
    a drink, and keep the fridge open" looked for "drink and keep the fridge open"."""
    for text in ("go to the fridge, do not close it after picking a drink",
                 "go to the fridge, take out a drink, and keep the fridge open"):
        assert _skills(planner, text) == ["go_to:/eng2/7f/room73B2-fridge-front", "find:drink",
                                          "pick:drink"]


def test_the_one_said_in_a_correction_is_the_one_it_fits(planner: Planner, home: Planner) -> None:
    """"Bring me a coke from the kitchen on 7F. Wait, no, the 8F one." went to the 7F kitchen
    for a "8F one"; "... from the fridge. Actually, the counter one." looked in the fridge."""
    assert _skills(planner, "Bring me a coke from the kitchen on 7F. Wait, no, the 8F one.")[
        :2] == ["go_to:/eng2/8f/mini-kitchen-A-inside", "find:coke"]
    assert _skills(planner, "Bring me a water from the fridge. Actually, the counter one.")[
        :2] == ["go_to:/eng2/7f/room73B2-counter-side", "find:water"]
    assert _skills(planner, "Bring me the red mug from the counter. Actually, the blue one.")[
        1] == "find:blue mug"
    assert _skills(home, "Bring me a yogurt from the fridge. Actually, the pantry one.")[0] == \
        "go_to:/home/1f/pantry"
    with pytest.raises(PlanError, match="cannot tell what"):  # which book, or which place?
        home.plan("Bring me the book from the study desk. Actually, the bedside one.")


def test_a_correction_keeps_whom_it_was_for_unless_it_says(planner: Planner, home: Planner) -> None:
    """"Bring Inaba a coke ... On second thought, bring it to me" still went to Inaba; "Say
    hello to Inaba. Actually, say good morning." said it to no one."""
    assert _skills(planner, "Bring Inaba a coke from the fridge. On second thought, bring it "
                            "to me.")[-2:] == ["go_to:@user@", "pass:"]
    assert _skills(planner, "Say hello to Inaba. Actually, say good morning.") == [
        "go_to:/eng2/3f/room-31A-inaba-front", "find_person:Inaba", "say:good morning"]
    assert _skills(home, "Say good night to Grandma. Actually, say sweet dreams.")[-2:] == [
        "find_person:Grandma", "say:sweet dreams"]


def test_background_is_not_the_thing(home: Planner) -> None:
    """"Grandma's glasses fell behind the sofa, pick them up ..." looked for "Grandma's glasses
    fell"; "The dog chewed the remote last week so ..." for "dog chewed the remote last week
    so"; "I usually get my tea from the cafe, get me one" picked a tea of the person's up."""
    assert _skills(home, "Grandma's glasses fell behind the sofa, pick them up and give them to "
                         "her")[:2] == ["go_to:/home/1f/sofa", "find:Grandma's glasses"]
    with pytest.raises(PlanError):
        home.plan("The dog chewed the remote last week so it's on the bookshelf now, bring it "
                  "to Grandma")
    assert _skills(home, "I usually get my tea from the cafe, get me one")[:2] == [
        "go_to:/home/1f/cafe", "buy:tea"]


def test_going_next_to_a_place_is_going_there(planner: Planner) -> None:
    """"go next to the fridge" (HuRIC's "go next to the door") is a motion to it; only "the
    room next to ..." names another place."""
    assert _skills(planner, "go next to the fridge") == ["go_to:/eng2/7f/room73B2-fridge-front"]


def test_not_to_be_handed_to_the_one_it_is_for_is_refused(home: Planner) -> None:
    """"buy sweets for Ken ... but don't give them to him" handed them to Ken; where they are
    to be kept is not said. Put on his desk and not handed over stays a plan."""
    with pytest.raises(PlanError, match="cannot tell what"):
        home.plan("buy sweets for Ken at the corner shop but don't give them to him until after "
                  "dinner")


def test_a_text_message_s_spelling_is_read(home: Planner) -> None:
    """From a second reader texting like a teenager: "i love her :)" was said as "i love your
    :)", "not 2 come in" as "not 2", "r" and "ppl" were part of what was counted."""
    assert _said(_skills(home, "tell grandma i love her :)")) == [
        'a message from the person who sent me: "i love you"']
    assert _said(_skills(home, "tell ken not 2 come in my room")) == [
        'a message from the person who sent me: "please don\'t come in my room"']
    assert _skills(home, "how many cookies r in the pantry")[:2] == [
        "go_to:/home/1f/pantry", "count:cookies"]
    assert _skills(home, "count how many ppl r in the living room")[-1] == "count:people"
    assert _skills(home, "buy Grandma flowers at the shop") == [
        "go_to:/home/1f/corner-shop", "buy:flowers", "go_to:/home/1f/armchair",
        "find_person:Grandma", "pass:"]
    assert _skills(home, "get Grandma her pills from the bathroom cabinet and a water from the "
                         "fridge")[-3:] == ["go_to:/home/1f/armchair", "find_person:Grandma",
                                            "pass:"]


def test_where_a_thing_is_told_is_part_of_the_message(planner: Planner, home: Planner) -> None:
    """"Tell Kurotobi his package arrived and it's on his desk" fetched a "package arrived";
    "buy a tea for Grandma, then tell her it's on the coffee table" handed it to her and said
    it was on the table (refused now); "ask the visitor there to wait" said "there to wait";
    "until four" in a message was dropped as a condition."""
    assert _said(_skills(planner, "Tell Kurotobi his package arrived and it's on his desk")) == [
        "your package arrived and it's on your desk"]
    with pytest.raises(PlanError):
        home.plan("Go to the cafe and buy a tea for Grandma, then tell her it's on the coffee "
                  "table")
    assert _said(_skills(planner, "Go to the 1F elevator hall and ask the visitor there to wait "
                                  "a few minutes.")) == ["please wait a few minutes"]
    assert _said(_skills(planner, "Tell the visitor at the 1F elevator hall that Inoue is in a "
                                  "meeting until four.")) == ["Inoue is in a meeting until four"]


def test_which_thing_said_by_what_is_beside_it_is_kept(home: Planner, planner: Planner) -> None:
    """"the bottle from the fridge, the one next to the milk" looked for any bottle; "the one
    next to the microwave" after a place says which place, and stays as it was."""
    assert _skills(home, "Bring me the bottle from the fridge, the one next to the milk")[1] == \
        "find:bottle next to the milk"
    assert _skills(planner, "bring me a coke from the fridge in 73B2, the one next to the "
                            "microwave")[1] == "find:coke"


def test_what_not_to_do_said_first_without_a_comma_keeps_the_command(home: Planner) -> None:
    """From a second reader dictating: "instead of going to the cafe go to the corner shop and
    buy me a sandwich" went to the cafe, the one place ruled out."""
    assert _skills(home, "okay so instead of going to the cafe go to the corner shop and buy me "
                         "a sandwich")[:2] == ["go_to:/home/1f/corner-shop", "buy:sandwich"]


def test_not_a_kind_of_the_thing_asked_for_is_named_not_done(planner: Planner) -> None:
    """From a second reader writing as a learner of English: "bring me snack from fridge, but
    not chocolate" and "tea ... but not green tea" could bring the one left out, unnamed."""
    for text, left in (("bring me snack from fridge, but not chocolate", "not chocolate"),
                       ("bring me tea from 3F kitchen but not green tea", "not green tea")):
        plan = planner.plan(text)
        assert [d.text for d in plan.not_done] == [left]
    assert planner.plan("bring me the green tea, not the black tea").not_done == []


def test_a_floor_said_in_words_after_a_kitchen_keeps_the_fetch_there(planner: Planner) -> None:
    """"go to the mini kitchen on the eighth floor and get me a tea" rode back down to the 7F
    fridge for the tea."""
    assert _skills(planner, "go to the mini kitchen on the eighth floor and get me a tea")[:3] == [
        "go_to:/eng2/8f/mini-kitchen-A-inside", "find:tea", "pick:tea"]


def test_how_often_a_greeting_is_told_is_not_said(planner: Planner) -> None:
    """"tell Kurotobi hello three times" said the words "three times"; "twice and then" too.
    What happened twice stays in the message."""
    plan = planner.plan("tell Kurotobi hello twice and then tell Nakanishi goodbye")
    assert [d.text for d in plan.not_done] == ["twice"]
    assert _said(_skills(planner, "tell Kurotobi hello three times")) == ["hello"]
    assert _said(_skills(planner, "tell Inaba the printer jammed twice")) == [
        "the printer jammed twice"]


def test_whom_and_whose_in_a_message_are_turned_to_the_hearer(home: Planner) -> None:
    """"tell her her son is on the phone" said "son is on the phone" (a stutter taken out);
    "his dad will pick him up" kept "him", as if the dad might be meant."""
    assert _said(_skills(home, "go find Grandma and tell her her son is on the phone")) == [
        "your son is on the phone"]
    assert _said(_skills(home, "Tell Ken that his dad will pick him up")) == [
        "your dad will pick you up"]


def test_why_said_after_a_comma_is_not_part_of_what_to_close(home: Planner) -> None:
    """"Close the fridge, Ken left it open" closed "the fridge and Ken left it open"; "close the
    front door please, is cold" the same. A remark that asks for more is not dropped."""
    assert _skills(home, "Close the fridge, Ken left it open") == [
        "go_to:/home/1f/fridge", "close:the fridge"]
    assert _skills(home, "close the front door please, is cold")[-1] == "close:the front door"
    with pytest.raises(PlanError):
        home.plan("get me a coke, Ken wants one too")


def test_a_way_to_go_after_a_message_to_do_is_not_dropped(home: Planner) -> None:
    """From a second reader dictating: "tell him to turn off the TV and come down for dinner"
    said only "please turn off the TV". Coming down for dinner is Ken's (the robot does not
    eat); whose a bare "come down" is, the rules cannot tell."""
    assert _said(_skills(home, "okay so go to Ken's room and tell him to turn off the TV and "
                               "come down for dinner")) == [
        "please turn off the TV and come down for dinner"]
    with pytest.raises(PlanError, match="come down"):
        home.plan("okay so go to Ken's room and tell him to turn off the TV and come down")
    assert _said(_skills(home, "tell Ken to come down")) == ["please come down"]


def test_words_said_are_said_where_the_robot_is(home: Planner) -> None:
    """"say the parcel can go in the hallway" went to the hallway and said "the parcel can go";
    "say him good night" said "him good night"; 'say to everybody in the living room "..."'
    said the place as well."""
    assert _skills(home, "go to the front door and say the parcel can go in the hallway") == [
        "go_to:/home/1f/front-door", "say:the parcel can go in the hallway"]
    assert _skills(home, "bring cookie to Ken and say him good night")[-1] == "say:good night"
    assert _skills(home, 'say "dinner is ready" in the kitchen') == [
        "go_to:/home/1f/kitchen", "say:dinner is ready"]
    with pytest.raises(PlanError):
        home.plan('please say to everybody in living room "film start now"')


def test_a_person_led_from_their_own_place_is_found_there(home: Planner) -> None:
    """"guide Grandma from her chair to the toilet" looked for "Grandma from her chair"
    wherever the robot stood; "from her room", a room the home has not, is refused."""
    assert _skills(home, "guide Grandma from her chair to the toilet") == [
        "go_to:/home/1f/armchair", "find_person:Grandma", "guide:/home/1f/toilet"]
    with pytest.raises(PlanError):
        home.plan("take Grandma from her room to the garden")


def test_whose_a_thing_is_said_after_is_whom_it_goes_to(home: Planner) -> None:
    """From a second reader as a busy parent: "bring me the milk, it's for Ken" brought it to the
    one who asked. Said where it goes, it goes there still."""
    assert _skills(home, "bring me the milk, it's for Ken")[-3:] == [
        "go_to:/home/2f/ken-room", "find_person:Ken", "pass:"]
    assert _skills(home, "get a juice from the fridge, it's for Grandma")[-2:] == [
        "find_person:Grandma", "pass:"]
    assert _skills(home, "bring the cookies to the living room, they're for the guests")[-2:] == [
        "go_to:/home/1f/living-room", "place:"]


def test_a_care_to_take_on_the_way_is_named_not_done(home: Planner) -> None:
    """"..., and don't let Ken see" was dropped as a step taken back."""
    plan = home.plan("Bring the cookies from the pantry to the coffee table, and don't let Ken "
                     "see")
    assert [d.text for d in plan.not_done] == ["don't let Ken see"]


def test_where_someone_to_be_reminded_is_said_is_where_they_are_found(home: Planner) -> None:
    """"Remind Ken to brush his teeth, he's in the bathroom" went to Ken's room ("tell" did
    not)."""
    assert _skills(home, "Remind Ken to brush his teeth, he's in the bathroom")[0] == \
        "go_to:/home/2f/bathroom"


def test_a_step_said_first_after_another_goes_before_it(planner: Planner) -> None:
    """From a second reader dictating: "go to the charger, then go to the sink first" went to
    the charger first. After a spoken "no wait", "first" may mean instead or before: refused."""
    assert _skills(planner, "go to the charger, then go to the sink first") == [
        "go_to:/eng2/7f/room73B2-sink-front0", "go_to:/eng2/7f/room73B2-fetch-dock-front"]
    with pytest.raises(PlanError, match="sink first"):
        planner.plan("go to the charger and then no wait go to the sink first")
    with pytest.raises(PlanError):
        planner.plan("go to the TV, then go to the charger, then go to the sink first")


def test_what_a_look_sees_is_a_condition_and_a_second_choice_is_refused(home: Planner) -> None:
    """From a second reader leaning on references: "Check whether the back door is open. If it
    is, close it." closed it whatever was seen; "Go to the shop. If it is closed, go to the cafe
    instead." went to the cafe only."""
    plan = home.plan("Check whether the back door is open. If it is, close it.")
    assert [d.reason for d in plan.not_done] == [
        "the robot cannot act on conditions; it would do the rest regardless"]
    with pytest.raises(PlanError):
        home.plan("Go to the shop. If it is closed, go to the cafe instead.")


def test_a_sentence_ends_a_message(planner: Planner) -> None:
    """"Tell Nakanishi to go to the lab. Tell Kurotobi to stay at her desk." told Nakanishi
    both sentences and Kurotobi nothing."""
    assert _skills(planner, "Tell Nakanishi to go to the lab. Tell Kurotobi to stay at her "
                            "desk.")[3:] == ["go_to:/eng2/7f/room73B1-kurotobi",
                                             "find_person:Kurotobi",
                                             "say:please stay at your desk"]


def test_there_after_what_is_counted_is_where_the_robot_went(home: Planner,
                                                             planner: Planner) -> None:
    """"go to the pantry and count the cans there" counted "cans there"; "tell me how many are
    left" counted "are left"."""
    assert _skills(home, "Go to the pantry and count the cans there.") == [
        "go_to:/home/1f/pantry", "count:cans"]
    with pytest.raises(PlanError):
        home.plan("count the cans there")
    with pytest.raises(PlanError):
        planner.plan("check the Subway lunch sets, tell me how many are left")


def test_words_said_in_a_room_named_by_its_code_are_said_there(planner: Planner) -> None:
    """From a second reader in a robotics lab: 'say "lunch is here" in 73B2' said the quotes and
    the room; "announce in 31A that the seminar starts now" went nowhere and dropped "now"."""
    assert _skills(planner, 'say "lunch is here" in 73B2') == [
        "go_to:/eng2/7f/room73B2-base", "say:lunch is here"]
    assert _skills(planner, "announce in 31A that the seminar starts now") == [
        "go_to:/eng2/3f/room-31A-center", "say:the seminar starts now"]


def test_it_said_again_to_someone_else_is_the_same_words(home: Planner) -> None:
    """"Say good night to Ken. Then say it to Grandma too." said "it to Grandma too" to Ken."""
    assert _skills(home, "Say good night to Ken. Then say it to Grandma too.")[-3:] == [
        "go_to:/home/1f/armchair", "find_person:Grandma", "say:good night"]


def test_a_hedged_place_is_where_to_look(home: Planner) -> None:
    """"find my glasses, probably on the bedside table" looked for "my glasses and probably";
    "Find Grandma, she might be in the garden" looked only at her armchair; "look for Grandma
    inside" looked for "Grandma inside"."""
    assert _skills(home, "find my glasses, probably on the bedside table, bring them to me")[:2] \
        == ["go_to:/home/2f/bedside-table", "find:my glasses"]
    assert _skills(home, "Find Grandma, she might be in the garden.") == [
        "go_to:/home/1f/garden", "find_person:Grandma"]
    assert _skills(home, "Find Grandma, I think she went to the garden bench.")[0] == \
        "go_to:/home/1f/garden-bench"
    with pytest.raises(PlanError):
        home.plan("Don't go into the garden; look for Grandma inside.")


def test_a_part_of_a_place_said_after_its_name_is_kept(planner: Planner) -> None:
    """"take the router from 73A4 to 73B2 center" went to the base of 73B2."""
    assert _skills(planner, "take the router from 73A4 to 73B2 center")[-2] == \
        "go_to:/eng2/7f/room73B2-center"
    with pytest.raises(InputError):
        planner.plan("go to the 73B2 corner")


def test_arrows_with_a_verb_and_put_it_there_after_going(planner: Planner) -> None:
    """"microwave -> grab my bento -> my desk" looked for "grab my bento"; "go to the 3F kitchen
    and put it there" never put it down; "ask Inaba a question" said "a question"."""
    assert _skills(planner, "microwave -> grab my bento -> my desk")[1:3] == [
        "find:bento", "pick:bento"]
    assert _skills(planner, "Go to the Subway and buy a lunch set. Then go to the 3F kitchen "
                            "and put it there.")[-2:] == ["go_to:/eng2/3f/small-kitchen", "place:"]
    with pytest.raises(PlanError):
        planner.plan("Ask Inaba a question. He is at his desk.")


def test_why_said_after_a_message_is_told_too(home: Planner) -> None:
    """From a second reader as a carer: "Tell Ken to keep the noise down, Grandma is resting"
    dropped the reason."""
    assert _said(_skills(home, "Tell Ken to keep the noise down, Grandma is resting.")) == [
        "please keep the noise down, Grandma is resting"]


def test_a_thing_taken_out_of_a_store_just_opened_comes_from_it(home: Planner) -> None:
    """From a second reader learning English: "go to fridge, open, take out butter" went to the
    cafe and bought butter."""
    assert _skills(home, "go to fridge, open, take out butter, put on dining table, close "
                         "fridge")[:4] == ["go_to:/home/1f/fridge", "open:", "find:butter",
                                           "pick:butter"]


def test_a_deadline_is_met_by_doing_it_now(planner: Planner) -> None:
    """"bring it to my desk before noon" handed the sandwich to the one who asked, with the
    delivery to the desk named as not done."""
    assert _skills(planner, "buy me a sandwich at the Subway and bring it to my desk before "
                            "noon")[-2:] == ["go_to:/eng2/7f/room73B2-desk-front", "place:"]


def test_two_places_and_whichever_is_closer_is_refused(home: Planner) -> None:
    """"Go to the fridge and the pantry, whichever is closer" went to both."""
    with pytest.raises(PlanError, match="whichever is closer"):
        home.plan("Go to the fridge and the pantry, whichever is closer, and bring me a snack.")


def test_how_not_to_go_and_words_said_are_kept_apart(planner: Planner, home: Planner) -> None:
    """"Go to 73A3 but not through the other door" dropped the way; "how many chairs ..., you
    count" counted "count"; "tell me answer" said "answer"; "and don't eat it yourself" was said
    to Kurotobi; "say hi at each" said "hi at each"; "tell Inaba the biggest snack on table"
    said the description."""
    plan = planner.plan("Go to 73A3 but not through the other door.")
    assert [d.text for d in plan.not_done] == ["not through the other door"]
    _all_refused(planner, "how many chairs are in the middle of the lab, you count",
                 "Tell Kurotobi his lunch is in the 73B2 fridge, and don't eat it yourself",
                 "visit Inoue's desk and then Inaba's desk, say hi at each",
                 "tell Inaba the biggest snack on table")
    plan = planner.plan("ask Nakanishi what time the meeting, come back and tell me answer")
    assert [d.text for d in plan.not_done] == ["tell me answer"]
    assert _said(_skills(home, "Tell Ken in his room: no video games until homework is done")) \
        == ["no video games until homework is done"]


def test_him_after_her_for_the_same_person_is_refused(planner: Planner) -> None:
    """From a second reader leaning on references: "Go to Kurotobi. Tell her Nakanishi will be
    late. Then tell him that she is waiting." told Kurotobi "you are waiting"."""
    with pytest.raises(PlanError, match="tell him"):
        planner.plan("Go to Kurotobi. Tell her Nakanishi will be late. Then tell him that she "
                     "is waiting.")


def test_a_source_said_for_them_all_is_each_one_s(planner: Planner) -> None:
    """"Inaba wants a coffee and Inoue wants a tea. Bring them from the 3F kitchen." took the
    tea from the 7F fridge."""
    skills = _skills(planner, "Inaba wants a coffee and Inoue wants a tea. Bring them from the "
                              "3F kitchen.")
    assert [s for s in skills if s.startswith("go_to:/eng2/3f/small")] == [
        "go_to:/eng2/3f/small-kitchen"] * 2


def test_family_words_said_low_are_each_told(home: Planner) -> None:
    """From a second reader as a young child: "tell mummy and daddy that I'm going to bed" told
    Mum "and daddy that I'm going to bed"; "give daddy his coffee" looked for "daddy his
    coffee"."""
    skills = _skills(home, "tell mummy and daddy that I'm going to bed")
    assert [s for s in skills if s.startswith("find_person")] == [
        "find_person:Mum", "find_person:daddy"]
    with pytest.raises(PlanError):
        home.plan("give daddy his coffee from the counter")


def test_several_or_a_part_of_things_is_refused(home: Planner) -> None:
    """From a second reader ordering quantities: "every cup", "half of the cookies", "that many
    juices" and "a coffee for everyone" moved or bought one."""
    _all_refused(home, "bring every cup from the coffee table to the sink",
                 "take half of the cookies to Ken's room",
                 "count the people in the living room and bring that many juices",
                 "buy a coffee at the cafe for everyone")


def test_a_formal_request_and_why_the_hearer_is_away(planner: Planner, home: Planner) -> None:
    """From a second reader as a concierge: "I was wondering whether you might tell Ken ... and
    then go to the dock" only went to the dock; "..., since he is out" and "Since Kurotobi has
    gone home, ..." handed the parcel to someone away; "tell Nakanishi the number" after a count
    said "the number"."""
    assert _skills(home, "I was wondering whether you might tell Ken that dinner is ready and "
                         "then go to the dock.")[:3] == [
        "go_to:/home/2f/ken-room", "find_person:Ken", "say:dinner is ready"]
    assert _skills(planner, "Kindly take the parcel from my desk to Nakanishi's desk, since he "
                            "is out.")[-2:] == ["go_to:/eng2/7f/room73B1-nakanishi", "place:"]
    assert _skills(planner, "Since Kurotobi has gone home, kindly take the parcel from the "
                            "counter to Kurotobi's desk.")[-1] == "place:"
    assert _skills(planner, "Please count the bottles in the fridge and tell Nakanishi the "
                            "number.")[-2:] == ["find_person:Nakanishi", "say:how many there are"]
    with pytest.raises(PlanError):
        home.plan("I was hoping perhaps you might tell Ken that dinner is ready and then go to "
                  "the dock.")


def test_a_thing_of_a_kind_brought_in_a_room_is_brought_there(home: Planner) -> None:
    """From second readers as a child and a concierge: "bring me a cup of milk in the living
    room" and "bring Mum a cup of tea in the garden" looked for them in the room. Where the
    kind is kept, it comes from there; where nowhere, the errand is refused; "the book in the
    living room" is there."""
    assert _skills(home, "bring me a cup of milk in the living room") == [
        "go_to:/home/1f/fridge", "find:cup of milk", "pick:cup of milk",
        "go_to:/home/1f/living-room", "pass:"]
    with pytest.raises(PlanError):
        home.plan("Would you kindly bring Mum a cup of tea in the garden?")
    assert _skills(home, "bring me the book in the living room")[0] == "go_to:/home/1f/living-room"


def test_chat_app_typing_is_read_as_the_errand(planner: Planner, home: Planner) -> None:
    """From a second reader pasting from chat apps: emoji were looked for ("Kurotobi 👋") or
    said; a message in capitals kept "TO"; "1 tell Inaba hi 2 go to the base" said "hi to go to
    the base"; "-Ken" after "Thx!" was part of the coke."""
    assert _skills(planner, "say hello to Kurotobi 👋")[1] == "find_person:Kurotobi"
    assert _said(_skills(home, "tell Grandma I love her ❤️")) == [
        'a message from the person who sent me: "I love you"']
    assert _said(_skills(home, "TELL KEN TO TURN OFF THE TV!!!")) == ["please turn off the tv"]
    assert _skills(planner, "BRING ME @DRINK@ FROM THE FRIDGE")[1] == "pick:@DRINK@"
    assert _skills(planner, "1 tell Inaba hi 2 go to the base")[-2:] == [
        "say:hi", "go_to:/eng2/7f/room73B2-base"]
    assert _said(_skills(planner, "1. tell Inoue the meeting is at 3 2. go to the base")) == [
        "the meeting is at 3"]
    assert _skills(planner, "go to the fridge and grab a coke. Thx! -Ken")[1] == "find:coke"


def test_what_a_check_is_for_is_kept(home: Planner, planner: Planner) -> None:
    """From a second reader on the night shift: "check the light is off" looked at "light is";
    "check 73A1, then 73A2" looked at both from 73A1; "the front door and the back door are
    both locked" looked at the front door; "don't go in if he is asleep" was dropped; "wait at
    the lab door and greet anyone" greeted wherever the robot was; "tell the guard whether it is
    empty" and "tell Inaba the time" said those words."""
    assert _skills(home, "go to the bathroom and check the light is off")[-1] == \
        "observe:light is off"
    assert _skills(home, "check the light in the bathroom is off and tell me")[1] == \
        "observe:light is off"
    for text in ("first check 73A1, then 73A2, then come back and tell me what you saw",
                 "tell Inaba the time"):
        with pytest.raises(PlanError):
            planner.plan(text)
    with pytest.raises(PlanError):
        home.plan("check the front door and the back door are both locked")
    plan = home.plan("take the parcel from the hallway to Ken's room but don't go in if he is "
                     "asleep")
    assert [d.text for d in plan.not_done] == ["don't go in if he is asleep"]
    assert _skills(planner, "wait at the lab door and greet anyone who comes in")[0] == \
        "go_to:/eng2/7f/room73B2-door-front"


@pytest.mark.parametrize("text,expected", [
    ("Who is in the garden? Go and look.",
     ["go_to:/home/1f/garden", "observe:who is in the garden"]),
    ("Who's at the front door? Please go and have a look and tell me.",
     ["go_to:/home/1f/front-door", "observe:who is at the front door", "go_to:@user@",
      "say:what you found"]),
    ("Is the front door locked? Go and check.",
     ["go_to:/home/1f/front-door", "observe:front door is locked"]),
    ("Is Ken in? Go and see.", ["go_to:/home/2f/ken-room", "find_person:Ken"]),
    ("Where is the toilet? Take me there.", ["guide:me,/home/1f/toilet"]),
    ("Go and see who is at the front door.",
     ["go_to:/home/1f/front-door", "observe:who is at the front door"]),
    ("Go see what is in the fridge.", ["go_to:/home/1f/fridge", "observe:fridge"]),
])
def test_a_question_answered_by_a_look(home: Planner, text: str, expected: list[str]) -> None:
    """A question, then a look or a trip with nothing said of what for: the look is for what
    was asked ("Who is at the door? Go and look"); "go and see who ..." is that look, never a
    bare trip to the door."""
    assert _skills(home, text) == expected


def test_a_trip_with_words_before_its_place_is_not_only_a_trip(home: Planner) -> None:
    """"go and look in the kitchen" had been a trip to the kitchen, the look dropped."""
    with pytest.raises(PlanError):
        home.plan("Go and look in the kitchen.")


def test_a_time_set_by_what_the_person_does_next(home: Planner) -> None:
    """"before I hoover" is met by doing the errand now; inside a message it is the message's."""
    assert _skills(home, "Check whether anyone is in the bedroom before I start cooking.") == \
        ["go_to:/home/2f/bedroom", "observe:anyone is"]
    assert _skills(home, "Bring me a cola before I leave.")[-1] == "pass:"
    assert _said(_skills(home, "Tell Ken dinner is ready before I call him.")) == [
        'a message from the person who sent me: "dinner is ready before I call you"']


def test_a_short_is_in_a_statement_asks_for_nothing(home: Planner) -> None:
    """"The sofa's buried under his things" says why; what follows is the errand."""
    assert _skills(home, "The sofa's buried under Ken's things again, so could you take the "
                         "jumper off the sofa and put it in his room?") == [
        "go_to:/home/1f/sofa", "find:jumper", "pick:jumper", "go_to:/home/2f/ken-room", "place:"]


def test_a_thing_of_a_kind_put_somewhere_comes_from_its_store(home: Planner) -> None:
    """"put a cola on the table" takes one of the fridge's; so does "the cola", as "take the
    cola to Ken" does (three readers, voices AU, AX, AY, found "put the X on Y" refused, the
    most common way to say it); "put the cookies in the pantry" does not take them from it."""
    assert _skills(home, "Put a can of cola on the dining table.")[:3] == [
        "go_to:/home/1f/fridge", "find:can of cola", "pick:can of cola"]
    assert _skills(home, "Put some cookies on the coffee table.")[0] == "go_to:/home/1f/pantry"
    assert _skills(home, "Put the cola on the dining table.") == [
        "go_to:/home/1f/fridge", "find:cola", "pick:cola", "go_to:/home/1f/dining-table",
        "place:"]
    assert _skills(home, "Tell Ken dinner's ready, then put the cheddar on the dining table.")[
        3] == "go_to:/home/1f/fridge"
    with pytest.raises(PlanError):
        home.plan("Put the cookies in the pantry.")


def test_a_thing_got_before_a_delivery_to_me_is_mine_too(home: Planner) -> None:
    """"get a newspaper at the shop, then bring me a juice": both are the asker's, one trip
    each (the robot carries one thing at a time)."""
    assert _skills(home, "Get a newspaper at the corner shop, then bring me a juice from the "
                         "fridge.") == [
        "go_to:/home/1f/corner-shop", "buy:newspaper", "go_to:@user@", "pass:",
        "go_to:/home/1f/fridge", "find:juice", "pick:juice", "go_to:@user@", "pass:"]
    assert _skills(home, "Pop down to the corner shop for bread and eggs, then bring me a "
                         "juice from the fridge.")[:5] == [
        "go_to:/home/1f/corner-shop", "buy:bread", "buy:eggs", "go_to:@user@", "pass:"]


@pytest.mark.parametrize("text,bought", [
    ("Get me bread and eggs from the corner shop.", ["buy:bread", "buy:eggs"]),
    ("Get me a ham and cheese toastie from the cafe.", ["buy:ham and cheese toastie"]),
    ("Buy a coffee and a muffin at the cafe.", ["buy:coffee", "buy:muffin"]),
])
def test_what_is_bought_is_each_thing_named(home: Planner, text: str, bought: list[str]) -> None:
    """Getting at a shop is buying, each thing of a list on its own ("bread and eggs" had been
    bought as one thing of that name); one item of the menu stays one."""
    assert [s for s in _skills(home, text) if s.startswith("buy:")] == bought


def test_one_thing_whose_name_has_and_in_it(planner: Planner) -> None:
    """"a ham and egg sandwich" is one sandwich, not a ham and an egg sandwich."""
    assert _skills(planner, "Buy a ham and egg sandwich at the Subway.")[1:] == [
        "buy:ham and egg sandwich"]


def test_where_someone_is_and_what_they_are_doing(home: Planner) -> None:
    assert _skills(home, "Ken's in his room revising, take him some cookies.")[-3:] == [
        "go_to:/home/2f/ken-room", "find_person:Ken", "pass:"]


def test_someone_named_in_what_happened_is_whom_him_means(home: Planner) -> None:
    """"Ken fixed my bike ... tell him thanks": Ken, said by any verb of what he did."""
    assert _skills(home, "So Ken fixed my bike yesterday and I never thanked him, which still "
                         "bugs me, so could you go to his room and tell him thanks?") == [
        "go_to:/home/2f/ken-room", "find_person:Ken", "say:thanks"]


def test_excuse_me_robot_asks_for_nothing(home: Planner) -> None:
    assert _skills(home, "Excuse me robot, where is the bathroom cabinet? Please take me "
                         "there.") == ["guide:me,/home/2f/bathroom-cabinet"]


@pytest.mark.parametrize("text,said", [
    ("The printer is out of paper. Could you tell Ken?", "The printer is out of paper"),
    ("I'd like Mum to know the taxi is here.", "the taxi is here"),
    ("I want Ken to know we're proud of him. Could you pop up and tell him?",
     "we're proud of you"),
])
def test_what_to_tell_said_before_or_as_a_wish(home: Planner, text: str, said: str) -> None:
    """"Could you tell Ken?" right after a statement tells him that; "I'd like Mum to know X"
    tells her X, and a "tell him" after it is the same message, said once."""
    assert _said(_skills(home, text)) == [said]


def test_where_a_wished_message_ends_is_not_guessed(home: Planner) -> None:
    """"I want Ken to know we're proud of him, could you pop up ...": the request to the robot
    may be part of the message; refused rather than said as "... and pop up"."""
    with pytest.raises(PlanError):
        home.plan("I want Ken to know we're proud of him, could you pop up and tell him?")


def test_a_short_trip_said_without_a_place(home: Planner) -> None:
    """"pop up and tell Ken ...": the rest says where."""
    assert _skills(home, "Could you nip upstairs and tell Ken dinner is ready?") == [
        "go_to:/home/2f/ken-room", "find_person:Ken", "say:dinner is ready"]
    assert _skills(home, "Mum keeps saying she can't find the remote. She's in the garden now, "
                         "so could you go and tell her it's on the sofa?")[-1] == \
        "say:it's on the sofa"


def test_a_question_is_never_dropped_as_a_statement(home: Planner) -> None:
    """From a second reader: "Is the oven on? Check the kitchen" looked at the kitchen, the
    question dropped; "Is the front door shut? Have a look at the back door too" looked only
    at the back door. A question whose look the rules cannot join to it is refused."""
    for text in ("Is the oven on? Check the kitchen.",
                 "Is the front door shut? Have a look at the back door too.",
                 "Is it raining? Go and check the garden."):
        with pytest.raises(PlanError):
            home.plan(text)
    assert _skills(home, "Are you free? Bring me a cola.")[-1] == "pass:"


@pytest.mark.parametrize("text,place", [
    ("Ken's in the garden playing football, tell him to come in.", "/home/1f/garden"),
    ("Ken's at the dining table doing homework, tell him to tidy up.", "/home/1f/dining-table"),
    ("Grandma's on the sofa watching TV, bring her the remote from the coffee table.",
     "/home/1f/sofa"),
])
def test_where_someone_is_said_with_what_they_do(home: Planner, text: str, place: str) -> None:
    """What they are doing, with its object ("watching TV"), had hidden where they are: the
    plan went to where the map keeps them."""
    calls = _skills(home, text)
    assert f"go_to:{place}" in calls and "go_to:/home/2f/ken-room" not in calls


def test_review_of_short_messages(home: Planner, planner: Planner) -> None:
    """From a second reader: "Seminar moved to 3pm. Let Inaba know." said "that"; "before I get
    back" handed the printout to someone away; "Ken, could you come ...?" sent the robot; two
    people said before "him" took the first; "go and thank him" was a place called "and thank
    him"; "@snack@ from the pantry, the biggest one" went to "the biggest pantry"; three
    things got at a shop were never brought."""
    assert _said(_skills(planner, "Seminar moved to 3pm. Let Inaba know.")) == [
        "Seminar moved to 3pm"]
    for text in ("Tell Inaba that.",
                 "Grab my printout from the printer before I get back from lunch.",
                 "I talked to Nakanishi and Kurotobi earlier. Tell him the demo is off."):
        with pytest.raises(PlanError):
            planner.plan(text)
    for text in ("Ken, could you come to the kitchen?",
                 "Ken fixed the tap yesterday, so could you go and thank him?",
                 "Bring me @snack@ from the pantry, the biggest one."):
        with pytest.raises(PlanError):
            home.plan(text)
    assert _skills(home, "Michael, follow Grandma.")[-1] == "follow:"
    assert _skills(home, "Nip to the corner shop for milk, bread and eggs.")[-2:] == [
        "go_to:@user@", "pass:"]
    with pytest.raises(PlanError):
        planner.plan("How many people in 73A3? count them")


def test_he_or_she_in_a_message_that_may_be_someone_said_before(planner: Planner) -> None:
    """"Nakanishi asked for the iron. Tell Kurotobi she needs it back" told Kurotobi "you need
    it back"; whom "she" means is not said, so it is refused. With only the hearer, "he" is
    the hearer ("you have a visitor")."""
    with pytest.raises(PlanError):
        planner.plan("Nakanishi asked for the soldering iron. Tell Kurotobi she needs it back.")
    assert _said(_skills(planner, "Tell Kurotobi he has a visitor.")) == ["you have a visitor"]


def test_a_shop_named_by_what_it_sells(home: Planner, planner: Planner) -> None:
    """"the coffee shop" sells coffee, though its menu lists a Latte and an Americano; the
    office's coffee still comes from the fridge that keeps canned coffee."""
    assert _skills(home, "Bring me a coffee.")[:2] == ["go_to:/home/1f/cafe", "buy:coffee"]
    assert _skills(planner, "Bring me a coffee.")[0] == "go_to:/eng2/7f/room73B2-fridge-front"


def test_a_note_of_things_for_people_buys_them(home: Planner) -> None:
    """"Americano for me, hot chocolate for Ken": each bought where it is sold."""
    assert [c for c in _skills(home, "Americano for me, hot chocolate for Ken.")
            if c.startswith("buy:")] == ["buy:Americano", "buy:hot chocolate"]


def test_as_well_as_and_a_note_with_no_comma(planner: Planner, home: Planner) -> None:
    """"a @food@ from the Subway as well as a Pocari from the fridge" is two things (inside a
    message, the words are the message's); "fridge to desk @drink@ pls" is a note."""
    assert _skills(planner, "Get me a @food@ from the Subway as well as a Pocari from the "
                            "fridge.")[4:7] == [
        "go_to:/eng2/7f/room73B2-fridge-front", "find:Pocari", "pick:Pocari"]
    assert _said(_skills(planner, "Tell Inaba the printer as well as the scanner is broken.")) \
        == ["the printer as well as the scanner is broken"]
    assert _skills(home, "fridge to desk @drink@ pls") == [
        "go_to:/home/1f/fridge", "pick:@drink@", "go_to:/home/2f/study-desk", "place:"]


def test_a_look_at_a_place_then_a_fetch_with_no_place(home: Planner) -> None:
    """"Have a look on the bedside table and bring me my glasses": from the bedside table."""
    assert _skills(home, "Have a look on the bedside table and bring me my glasses.")[:3] == [
        "go_to:/home/2f/bedside-table", "find:glasses", "pick:glasses"]


def test_review_of_shopping_notes(home: Planner) -> None:
    """From a second reader sending the robot shopping: "get eggs at the shop, then bring
    Grandma a cola" bought the cola at the shop (which does not sell it) and handed her both;
    "a chocolate bar" was the pantry's Granola Bar; "a milk chocolate" the fridge's milk;
    "bread and eggs for Grandma" one thing called that."""
    for text in ("get eggs at the shop, then bring Grandma a cola",
                 "get a latte at the cafe, then bring Ken a granola bar",
                 "a milk chocolate for Ken"):
        with pytest.raises(PlanError):
            home.plan(text)
    assert _skills(home, "bring Grandma a chocolate bar")[:2] == [
        "go_to:/home/1f/corner-shop", "buy:chocolate bar"]
    assert _skills(home, "bread and eggs for Grandma, a latte for me")[:3] == [
        "go_to:/home/1f/corner-shop", "buy:bread", "buy:eggs"]
    assert _skills(home, "Go to the corner shop and get some milk.")[:2] == [
        "go_to:/home/1f/corner-shop", "buy:milk"]
    # sent to the shop for it: bought there, though the fridge keeps colas too
    assert _skills(home, "Go to the corner shop and get me a cola.")[:2] == [
        "go_to:/home/1f/corner-shop", "buy:cola"]


def test_a_noun_that_is_also_a_verb_of_the_lexicon(planner: Planner) -> None:
    """"this report", "the order": things, though "report" and "order" are verbs the parser
    reads; "pick it up" still names no thing."""
    assert _skills(planner, "Could you take this report to Professor Inaba?")[:3] == [
        "go_to:@user@", "find:report", "pick:report"]
    assert _skills(planner, "Take the order from the counter to Inaba.")[2] == "pick:order"


def test_review_of_office_regulars(planner: Planner, home: Planner) -> None:
    """From a fourth reader (voice AR): "meet Mr. Tanaka ... and take him to Professor Inaba"
    picked Mr. Tanaka up and handed him over (now refused: a person met is led, never
    carried); "pick up the visitor at the 1F elevator hall" led the visitor to the hall;
    "bread, as well as eggs" was one thing called "bread and as well as eggs"."""
    with pytest.raises(PlanError):
        planner.plan("Meet Mr. Tanaka at the 1F elevator hall and take him to Professor Inaba.")
    assert _skills(planner, "Pick up the visitor at the 1F elevator hall and bring her to the "
                            "lab.") == [
        "go_to:/eng2/1f/elevator-outside", "find_person:visitor", "guide:/eng2/7f/room73B2-base"]
    assert _skills(planner, "Pick up the parcel at the 1F elevator hall and bring it to me.")[
        2] == "pick:parcel"
    assert _skills(home, "Go to the shop and buy bread, as well as eggs.") == [
        "go_to:/home/1f/corner-shop", "buy:bread", "buy:eggs"]


def test_review_of_corrections_with_a_reason(planner: Planner, home: Planner) -> None:
    """From a reader (voice AT): "get Ken a cola, oh wait he's not allowed, get him an orange
    juice" brought Ken both drinks ("wait" was read as a step the robot cannot do), and "no not
    Grandma, Ken" handed the cola to Grandma. A correction said with a reason, or after "oh",
    replaces what it corrects; "wait" alone is still a step."""
    juice = ["go_to:/home/1f/fridge", "find:orange juice", "pick:orange juice",
             "go_to:/home/2f/ken-room", "find_person:Ken", "pass:"]
    assert _skills(home, "get Ken a cola from the fridge, oh wait he's not allowed, get him an "
                         "orange juice") == juice
    assert _skills(home, "get Ken a cola from the fridge, oh wait, get him an orange "
                         "juice") == juice
    assert _skills(home, "Get Ken a cola from the fridge. Actually he's not allowed, get him an "
                         "orange juice.") == juice
    assert _skills(home, "take a beer to Mum, oh wait, she's driving, take her a sparkling "
                         "water")[2] == "pick:sparkling water"
    hot = _skills(home, "get Grandma a latte from the cafe, oh no she doesn't drink coffee, get "
                        "her a hot chocolate")
    assert [c for c in hot if c.startswith("buy")] == ["buy:hot chocolate"]
    assert _skills(home, "bring Grandma a cola, no not Grandma, Ken")[-2:] == [
        "find_person:Ken", "pass:"]
    with pytest.raises(PlanError):  # which of the two is "that"? Not said
        home.plan("bring me the milk, oh no not that, the yogurt")
    waited = home.plan("Go to the front door and wait.")
    assert [d.text for d in waited.not_done] == ["wait"]


def test_review_of_places_and_people_said_where(planner: Planner) -> None:
    """From a reader (voice AS): "the TV desk in 73B2" went to the user's desk (a word more
    passed for a typo of "the desk in 73B2"), and "Professor Inaba ... He's at the big table"
    went to his desk on 3F (where he is was kept under "professor inaba", looked up as
    "inaba")."""
    assert _skills(planner, "Go to the TV desk in 73B2.") == ["go_to:/eng2/7f/room73B2-tv-desk"]
    assert _skills(planner, "go to the fridg") == ["go_to:/eng2/7f/room73B2-fridge-front"]
    assert _skills(planner, "Would you bring Professor Inaba a coffee? He's at the big table in "
                            "73B2.")[3] == "go_to:/eng2/7f/room73B2-table-front1"
    assert _skills(planner, "Professor Inaba is in 73A3, tell him the visitor is here.")[0] == \
        "go_to:/eng2/7f/room73A3-base"
    assert _skills(planner, "Bring me a @drink@ from the fridge, I'm on 3F by the kitchen.")[
        -2] == "go_to:/eng2/3f/small-kitchen"


def test_a_spoken_run_on_after_a_place(home: Planner) -> None:
    """"go to the corner cafe get mum a cappuccino", said with no pause: the trip, then the
    purchase for Mum (it had been a place called "the corner cafe get Mum a cappuccino")."""
    assert _skills(home, "go to the corner cafe get mum a cappuccino") == [
        "go_to:/home/1f/cafe", "buy:cappuccino", "go_to:/home/1f/garden-bench",
        "find_person:Mum", "pass:"]


def test_review_of_things_said_again(planner: Planner, home: Planner) -> None:
    """From a reader (voice AS): a thing said again after a comma was a second thing ("a latte,
    a latte from the cafe" bought two; "some crisps, the salted ones, from the shop" bought
    crisps and took "salted ones" off the shelf unpaid). Said again by its noun, or by name
    between commas before where it is after a word for a kind ("a drink, the green tea,
    from the fridge"), it is the one thing; "bread, milk" stays two, and "some bread, the sliced
    loaf, from the shop" is refused (the same loaf, or a second thing?)."""
    assert _skills(home, "Could you get me a latte, a latte from the cafe please.") == [
        "go_to:/home/1f/cafe", "buy:latte", "go_to:@user@", "pass:"]
    assert _skills(home, "Bring me a cola, a cola from the fridge.").count("pick:cola") == 1
    assert _skills(home, "Get me some crisps, the salted ones, from the shop.")[1] == \
        "buy:salted crisps"
    for text in ("Get me some bread, the sliced loaf, from the corner shop.",
                 "buy some milk, the bread, from the shop"):
        with pytest.raises(PlanError):  # the same thing by its name, or two things? Not said
            home.plan(text)
    assert _skills(planner, "Could you get me a drink, the green tea, from the fridge?")[1:3] == [
        "find:green tea", "pick:green tea"]
    assert _skills(home, "Get bread, milk from the shop.")[1:3] == ["buy:bread", "buy:milk"]
    with pytest.raises(PlanError):  # "the cold ones": both, or the beer?
        home.plan("Bring me the cola and the beer, the cold ones.")


def test_review_of_words_passed_on(planner: Planner, home: Planner) -> None:
    """From readers (voices AS, AT): "say goodnight from me" was said as the robot's own, "say
    hi to Professor Inaba for me" dropped whose greeting it was, "bring her anything" became
    "bring your anything" and "if he's done his homework" "Are you done your homework?"."""
    assert _skills(home, "Go to Ken's room and say goodnight from me.")[-1] == \
        "say:goodnight from the person who sent me"
    assert _skills(planner, "say hi to Professor Inaba for me")[-1] == \
        "say:hi from the person who sent me"
    assert _skills(planner, "say hi to Inoue")[-1] == "greet:"
    assert _skills(home, "Ask Grandma if she wants me to bring her anything.")[-1].endswith(
        '"Do you want me to bring you anything?"')
    assert _skills(home, "ask Ken if he's done his homework")[-1] == \
        "say:Have you done your homework?"
    assert _skills(home, "ask Ken if he's done")[-1] == "say:Are you done?"


def test_review_of_parts_no_longer_dropped(planner: Planner, home: Planner) -> None:
    """From readers (voices AS, AT): "don't use the stair lift", "not the big box" and a look at
    the first of two places were dropped without a word, and "the folder on it" was a thing's
    name."""
    lift = home.plan("Bring me a yogurt but don't use the stair lift.")
    assert [d.text for d in lift.not_done] == ["don't use the stair lift"]
    eggs = home.plan("buy eggs at the shop, not the big box")
    assert [d.text for d in eggs.not_done] == ["not the big box"]
    assert not planner.plan("Go to the sink, not the microwave.").not_done
    with pytest.raises(PlanError):
        planner.plan("Please go to 73A1 and 73A2 and see if anyone's there.")
    assert _skills(planner, "Could you go to Inaba's desk and bring back the folder on it?")[
        1:3] == ["find:folder", "pick:folder"]


def test_review_of_questions_and_messages_corrected(planner: Planner) -> None:
    """From readers (voices AS, AT): "Is there anyone in the 3F kitchen?" looked for "one" (the
    "any" of "anyone" was read as a quantity), and "meet me at 5 sorry 6" was passed on with
    the correction in it."""
    assert _skills(planner, "Is there anyone in the 3F kitchen?")[-1] == \
        "observe:3F kitchen for anyone"
    assert _skills(planner, "Is there any milk in the fridge?")[-1] == "observe:fridge for milk"
    with pytest.raises(PlanError, match="sorry"):
        planner.plan("tell kurotobi to meet me in 73B2 at 5 sorry 6")


def test_a_message_said_again_for_another_hearer(home: Planner) -> None:
    """From a reader (voice AT): "tell Ken his dinner is on the table, and tell Grandma too" told
    Grandma "his dinner is on the table", and "..., tell Grandma hers too" told her "yours
    too". Words turned for one hearer are not said again to another; the same plain words
    are."""
    for text in ("tell Ken his dinner is on the table, and tell Grandma too",
                 "tell Ken his dinner is on the table, and oh, tell Grandma hers too"):
        with pytest.raises(PlanError):
            home.plan(text)
    assert _skills(home, "Tell Ken dinner is ready. Tell Grandma too.")[-1] == "say:dinner is ready"


def test_bought_at_a_shop_for_someone_said_after_the_shop(home: Planner) -> None:
    """"Buy a newspaper at the corner shop for Grandma, and a chocolate bar for me": each to
    whom it is for (the newspaper had gone to the asker with the chocolate, leaving Grandma
    out, which the checker refused)."""
    assert _skills(home, "Buy a newspaper at the corner shop for Grandma, and a chocolate bar "
                         "for me.") == [
        "go_to:/home/1f/corner-shop", "buy:newspaper", "go_to:/home/1f/armchair",
        "find_person:Grandma", "pass:", "go_to:/home/1f/corner-shop", "buy:chocolate bar",
        "go_to:@user@", "pass:"]


def test_review_of_messages_that_send_the_hearer(planner: Planner, home: Planner) -> None:
    """From readers (voices AU, AV): "Tell Ken to go to the shop and buy milk" said "please go to
    the shop" and the robot bought the milk itself; "Tell Nakanishi I've put her Pocari in the
    fridge" said "I've" and moved a Pocari; "Tell Ken to go and help his grandma" said "please
    go". A message that only sends its hearer somewhere goes on with what they are to do there;
    "come down for dinner and set the table" leaves the table to the robot (which cannot)."""
    assert _skills(home, "Tell Ken to go to the shop and buy milk.")[-1] == \
        "say:please go to the shop and buy milk"
    assert _skills(home, "Tell Ken to go and help his grandma.")[-1] == \
        "say:please go and help your Grandma"
    assert _skills(planner, "Tell Nakanishi I've put her Pocari in the fridge.")[-1].endswith(
        '"I\'ve put your Pocari in the fridge"')
    table = home.plan("Tell Ken to come down for dinner and set the table for four")
    assert table.steps[-1] == "Say please come down for dinner"
    assert [d.text for d in table.not_done] == ["set the table for four"]


def test_review_of_wishes_manners_and_pronouns(planner: Planner, home: Planner) -> None:
    """From readers (voices AU, AV): "I fancy a beer but I'm driving, so just a cola" brought
    the beer; "Tell her twice, she's a bit deaf" said "twice, you're a bit deaf"; "Tell Ken
    he's grounded" said "you've grounded"; "Tell Nakanishi that she is waiting for him" said
    "you are waiting for you"."""
    assert _skills(home, "I fancy a beer but I'm driving, so just a cola from the fridge "
                         "please.")[1:3] == ["find:cola", "pick:cola"]
    assert [c for c in _skills(home, "I'd love some crisps but I'm on a diet, so get me a "
                                     "yogurt.") if c.startswith("pick")] == ["pick:yogurt"]
    for text in ("Tell Grandma her tea is ready. Tell her twice, she's a bit deaf.",
                 "Tell Ken to come down, say it loud, he has headphones on.",
                 "Tell Grandma dinner's ready, and speak slowly so she understands.",
                 "speak to Ken"):
        with pytest.raises(PlanError):
            home.plan(text)
    assert _skills(home, "Tell Ken he's grounded.")[-1] == "say:you're grounded"
    assert _skills(home, "tell Ken he's left his keys on the table")[-1] == \
        "say:you've left your keys on the table"
    with pytest.raises(PlanError):
        planner.plan("Tell Nakanishi that she is waiting for him at Subway.")


def test_review_of_shopping_said_as_needed_and_things_for_someone(
        planner: Planner, home: Planner) -> None:
    """From readers (voices AU, AV): "..., so you'll have to go to the corner shop for bread and
    eggs, and then tell Ken ..." dropped the shopping as a purpose; "bring me the teriyaki.
    The chicken teriyaki from Subway." bought both; "Go to Inoue's desk and give her a green
    tea" looked for the tea on her desk."""
    shop = _skills(home, "Ken said he'd do the shopping but he's gone off with his friends, so "
                         "you'll have to go to the corner shop for bread and eggs, and then tell "
                         "Ken he owes me.")
    assert shop[:3] == ["go_to:/home/1f/corner-shop", "buy:bread", "buy:eggs"]
    assert [c for c in _skills(planner, "Please bring me the teriyaki. The chicken teriyaki from "
                                        "Subway.") if c.startswith("buy")] == [
        "buy:chicken teriyaki"]
    tea = _skills(planner, "Go to Inoue's desk and give her a green tea.")
    assert tea[1:4] == ["go_to:/eng2/7f/room73B2-fridge-front", "find:green tea",
                        "pick:green tea"]
    assert tea[-2:] == ["find_person:Inoue", "pass:"]


def test_two_things_said_as_one_are_not_one_thing(planner: Planner, home: Planner) -> None:
    """From a reader (voice AV): "Get me cookies and milk" fetched one thing called "cookies and
    milk" from the fridge (the cookies are in the pantry), and "Subway: one Roast Beef for
    Kurotobi" asked the shop for "Subway: one Roast Beef". Each thing from its own store, as
    things bare of "a" or "the" are got too (voice AV's "Get me cookies and a cola")."""
    for text in ("Get me cookies and milk.", "Get me cookies and a cola."):
        calls = _skills(home, text)
        assert calls[:3] == ["go_to:/home/1f/pantry", "find:cookies", "pick:cookies"]
        assert calls[5] == "go_to:/home/1f/fridge" and calls[-2:] == ["go_to:@user@", "pass:"]
    with pytest.raises(PlanError):
        home.plan("Get Grandma some crackers and cheese from the kitchen.")
    assert _skills(home, "get me salt and vinegar crisps")[1] == "find:salt and vinegar crisps"
    with pytest.raises(PlanError):
        planner.plan("Subway: one Roast Beef for Kurotobi.")


def test_second_read_of_this_round(home: Planner) -> None:
    """From a second read of this round's change: "tell Ken to come to the kitchen and give him
    a cola" said "give you a cola" (what follows names the hearer, so it is the robot's); "go to
    Ken's room and get the cola" went to the fridge (only what is for Ken is not kept in his
    room); "oh wait, you should ask Mum first" dropped as a reason; "she's finished her tea"."""
    assert _skills(home, "tell Ken to come to the kitchen and give him a cola") == [
        "go_to:/home/2f/ken-room", "find_person:Ken", "say:please come to the kitchen",
        "go_to:/home/1f/fridge", "find:cola", "pick:cola", "go_to:/home/2f/ken-room",
        "find_person:Ken", "pass:"]
    assert _skills(home, "go to Ken's room and get the cola")[:3] == [
        "go_to:/home/2f/ken-room", "find:cola", "pick:cola"]
    with pytest.raises(PlanError):
        home.plan("get Ken a cola, oh wait, you should ask Mum first, get him a juice")
    assert _skills(home, "tell Grandma she's finished her tea")[-1] == \
        "say:you've finished your tea"


def test_over_refusals_of_plain_looks_and_us(planner: Planner, home: Planner) -> None:
    """From a reader (voice AV): "Count the people in 73B2" (where the robot starts: the place
    was said by an alias, "73B2"), "see if the printer is out of paper" ("out of" read as a
    place in the thing) and "grab us a cola" were refused."""
    assert _skills(planner, "Count the people in 73B2") == [
        "go_to:/eng2/7f/room73B2-base", "count:people"]
    assert _skills(planner, "see if the printer is out of paper") == [
        "go_to:/eng2/7f/room73A3-printer-front", "observe:printer is out of paper"]
    assert _skills(home, "grab us a cola from the fridge")[-2:] == ["go_to:@user@", "pass:"]


def test_whom_for_said_before_the_thing(planner: Planner, home: Planner) -> None:
    """From a reader (voice AU), how learners of English and quick speakers put it: "buy for me
    a sandwich", "give to Inoue the green tea" (refused, or read "Inoue the green tea" as a
    place); "tell Grandma again that ..." said "again that ..."."""
    assert _skills(planner, "Please buy for me a sandwich at the Subway.") == [
        "go_to:/eng2/2f/subway-front", "buy:sandwich", "go_to:@user@", "pass:"]
    assert _skills(planner, "Give to Inoue the green tea from the fridge.")[-3:] == [
        "go_to:/eng2/3f/room-31A-inoue-front", "find_person:Inoue", "pass:"]
    assert _skills(home, "tell Grandma again that dinner is ready")[-1] == "say:dinner is ready"


def test_steps_said_on_the_way_and_the_held_thing_brought(planner: Planner, home: Planner) -> None:
    """From readers (voices AU, AV, AW): "while you're at it", "on your way back" and "while
    you're at the shop" were refused; "..., bring to Inaba" with nothing after "bring" (the
    thing just got) was read as a thing called "to Inaba"; "buy a BLT for Professor Inaba"
    and "one green tea" were refused or kept "one" in the thing's name."""
    assert _skills(home, "Bring me a beer from the fridge and while you're at it grab the "
                         "peanuts from the pantry.") == [
        "go_to:/home/1f/fridge", "find:beer", "pick:beer", "go_to:@user@", "pass:",
        "go_to:/home/1f/pantry", "find:peanuts", "pick:peanuts", "go_to:@user@", "pass:"]
    assert _skills(home, "On your way back, pick up a croissant from the cafe for Grandma.")[
        :2] == ["go_to:/home/1f/cafe", "buy:croissant"]
    assert _skills(home, "While you're at the shop, grab me a newspaper.") == [
        "go_to:/home/1f/corner-shop", "buy:newspaper", "go_to:@user@", "pass:"]
    # the way of someone told is theirs, and "on the way to X" says where, not when
    assert _skills(home, "Tell Ken to buy milk on the way back.")[-1] == \
        "say:please buy milk on the way back"
    # the milk at home is not what "while you're out" asks for
    with pytest.raises(PlanError):
        home.plan("Pick up some milk while you're out.")
    assert _skills(planner, "Take the green tea from the fridge, bring to Inaba.")[-3:] == [
        "go_to:/eng2/3f/room-31A-inaba-front", "find_person:Inaba", "pass:"]
    assert _skills(planner, "Buy roast beef at Subway and bring to Professor Inaba.")[:2] == [
        "go_to:/eng2/2f/subway-front", "buy:roast beef"]
    with pytest.raises(PlanError):
        planner.plan("Bring to Inoue.")  # nothing held, nothing said
    assert _skills(planner, "Buy a BLT for Professor Inaba.") == [
        "go_to:/eng2/2f/subway-front", "buy:BLT", "go_to:/eng2/3f/room-31A-inaba-front",
        "find_person:Professor Inaba", "pass:"]
    assert _skills(planner, "Get one green tea from the fridge.")[1:3] == [
        "find:green tea", "pick:green tea"]


def test_messages_and_looks_said_short(planner: Planner, home: Planner) -> None:
    """From readers (voices AU, AV, AW): "and come to dinner" after "tell Ken to ..." was sent
    to a place called "the dinner"; "I'll come down" after a message lost "I'll" as if it were
    a name; "I cannot come today" was cut at "come"; "Tell Kurotobi Professor Inaba is here"
    looked for "Kurotobi Professor"; "see if Grandma's asleep" looked at "Grandma's asleep";
    "innit" was part of the fridge; "announce ... that the meeting starts in five minutes" was
    taken for when to say it, and "announce in five minutes that ..." was said now."""
    assert _skills(home, "Tell Ken to turn the telly off and come to dinner.")[-1] == \
        "say:please turn the telly off and come to dinner"
    assert _skills(home, "Tell Ken to wash up and come back.")[-1] == "go_to:@user@"
    assert "I'll come down" in _skills(home, "Tell Grandma not to get up, I'll come down.")[-1]
    assert _skills(planner, "Please tell Professor Inaba I cannot come today because I am "
                            "sick.")[-1].endswith('"I cannot come today because I am sick"')
    assert _skills(planner, "Tell Kurotobi Professor Inaba is here.")[1:] == [
        "find_person:Kurotobi", "say:Professor Inaba is here"]
    assert _skills(home, "See if Grandma's asleep.")[1:] == [
        "find_person:Grandma", "observe:Grandma is asleep"]
    assert _skills(home, "Check whether the front door's locked.") == [
        "go_to:/home/1f/front-door", "observe:front door is locked"]
    assert _skills(home, "Bring me a cola from the fridge innit.")[0] == "go_to:/home/1f/fridge"
    assert _skills(planner, "Announce in the lab that the group meeting starts in five "
                            "minutes.")[-1] == "say:the group meeting starts in five minutes"
    for later in ("Announce in five minutes that lunch is here.",
                  "In five minutes, bring me a green tea."):
        with pytest.raises(PlanError, match="cannot wait for a time"):
            planner.plan(later)
    assert _skills(planner, "Say lunch is at noon.") == ["say:lunch is at noon"]


def test_review_of_titles_fillers_and_clauses_of_their_own(
        planner: Planner, home: Planner) -> None:
    """From readers (voices AX, AY, AW), plans that did something else: "bring Professor Inaba
    a canned coffee? Actually, make it a green tea" brought the tea to the sender; "Tell
    Professor Inaba, um, that ..." looked for "Professor"; "I'll visit her after dinner" said
    "your after dinner"; "before the visitors come" was cut at "come"; "a cola for each of us"
    brought one cola."""
    assert _skills(planner, "Could you bring Professor Inaba a canned coffee? Actually, make "
                            "it a green tea.")[1:] == [
        "find:green tea", "pick:green tea", "go_to:/eng2/3f/room-31A-inaba-front",
        "find_person:Professor Inaba", "pass:"]
    assert _skills(planner, "Tell Professor Inaba, um, that the visitor is here.") == [
        "go_to:/eng2/3f/room-31A-inaba-front", "find_person:Professor Inaba",
        "say:the visitor is here"]
    assert _skills(home, "Tell Grandma I'll visit her after dinner.")[-1].endswith(
        '"I\'ll visit you after dinner"')
    assert _skills(planner, "Tell Inoue to tidy her desk before the visitors come.")[-1] == \
        "say:please tidy your desk before the visitors come"
    for several in ("Bring a cola for each of us.", "Bring Mum a cola for her and Ken."):
        with pytest.raises(PlanError):
            home.plan(several)


def test_a_thing_for_each_of_two_people_said_once(planner: Planner, home: Planner) -> None:
    """From readers (voices AU, AX, AW): "Get Inoue a green tea and Kurotobi a Pocari" and
    "bring me a Pocari and Inoue a green tea" (the verb said once, for both) were refused, as
    was "one green tea, and one for Professor Inaba also"."""
    calls = _skills(planner, "Get Inoue a green tea and Kurotobi a Pocari.")
    assert [c for c in calls if c.startswith(("pick:", "find_person:"))] == [
        "pick:green tea", "find_person:Inoue", "pick:Pocari", "find_person:Kurotobi"]
    calls = _skills(planner, "Bring me a Pocari and Inoue a green tea.")
    assert calls[2:5] == ["pick:Pocari", "go_to:@user@", "pass:"]
    assert calls[-3:] == ["go_to:/eng2/3f/room-31A-inoue-front", "find_person:Inoue", "pass:"]
    calls = _skills(planner, "Please bring me one green tea, and one for Professor Inaba also.")
    assert calls.count("pick:green tea") == 2 and calls[-2] == "find_person:Professor Inaba"
    calls = _skills(home, "Get Grandma a flat white and Mum a latte.")
    assert [c for c in calls if c.startswith(("buy:", "find_person:"))] == [
        "buy:flat white", "find_person:Grandma", "buy:latte", "find_person:Mum"]


def test_spoken_hedges_restarts_and_what_someone_would_rather(
        planner: Planner, home: Planner) -> None:
    """From a reader speaking loosely (voice AX): "I was gonna ask you to ..." and a reason
    said first ("Grandma's a bit peckish, so ...", "My head's killing me, ...") were refused;
    "we're out of milk, could you get some" lost what "some" is; "come here for a sec", "come
    over here", "go upstairs to 8F", "tell, um, Professor Inaba", "get me a, uh, a green tea"
    were refused; "..., but actually she'd rather have a latte" bought the cappuccino."""
    assert _skills(home, "So, uh, I was gonna ask you to grab me an orange juice from the "
                         "fridge.")[2] == "pick:orange juice"
    assert _skills(home, "Grandma's a bit peckish, so could you take her some crackers from "
                         "the pantry?")[2:4] == ["pick:crackers", "go_to:/home/1f/armchair"]
    assert _skills(home, "My head's killing me, could you bring me a painkiller?")[-2:] == [
        "go_to:@user@", "pass:"]
    assert _skills(home, "We're out of milk, could you get some from the shop?")[:2] == [
        "go_to:/home/1f/corner-shop", "buy:milk"]
    assert _skills(planner, "Could you come here for a sec?") == ["go_to:@user@"]
    assert _skills(planner, "Come over here, please.") == ["go_to:@user@"]
    assert _skills(planner, "Um, could you go upstairs to 8F and check room 83B1 for me?")[
        -1] == "observe:room 83B1"
    assert _skills(planner, "Could you tell, um, Professor Inaba that the visitor is here?")[
        -1] == "say:the visitor is here"
    assert _skills(planner, "Can you, um, can you get me a, uh, a green tea? Thanks.")[2] == \
        "pick:green tea"
    for corrected in ("Get Grandma a cappuccino, but actually she'd rather have a latte.",
                      "Get Grandma a cappuccino. Actually she wants a latte."):
        assert _skills(home, corrected)[:2] == ["go_to:/home/1f/cafe", "buy:latte"]
    with pytest.raises(PlanError):  # instead, or as well? Not said
        home.plan("Get Grandma a cappuccino. She'd rather have a latte.")


def test_review_of_messages_said_whole(home: Planner, planner: Planner) -> None:
    """From a reader mixing messages and deliveries (voice AY): "dinner is at 7, not 6" lost
    "not 6"; "tell Grandma to wait until I come" dropped "until I come" as a condition on the
    robot; "tell Ken that he needs to come down and help his mum" dropped "and help his mum",
    and said whole it was read as said to "come down and help your Mum"; "Tell Ken that
    Grandma is looking for him and she's in the living room" dropped where Grandma is (now
    refused: she and he both stand in it)."""
    assert _skills(home, "Tell Ken that dinner is at 7, not 6.")[-1] == "say:dinner is at 7, not 6"
    assert _skills(home, "Tell Grandma to wait until I come.")[-1].endswith(
        '"please wait until I come"')
    assert _skills(home, "Tell Ken that he needs to come down and help his mum.")[-1] == \
        "say:you need to come down and help your Mum"
    with pytest.raises(PlanError):
        home.plan("Tell Ken that Grandma is looking for him and she's in the living room.")
    # where the hearer is, said after, is where to find them; "and also" is the robot's
    assert _skills(home, "Tell Mum lunch is ready, she's in the garden.")[0] == \
        "go_to:/home/1f/garden"
    plan = planner.plan("tell nakanishi to come to the lab and also book room 31A for friday")
    assert [d.text for d in plan.not_done] == ["book room 31A for friday"]


def test_a_later_take_back_of_one_part(planner: Planner, home: Planner) -> None:
    """From a reader giving several errands at once (voice BB): "Actually, forget the beer",
    "Skip the pills, she already had them", "Actually don't tell Nakanishi" and "Don't bring
    the beer" were ignored and the part still ran; "Actually no beer" fetched "no beer"; "Oh
    wait, he wants an Egg" bought what was taken back."""
    for text in ("Bring me a cola and a beer. Actually, forget the beer.",
                 "Bring me a cola and a beer. Don't bring the beer.",
                 "Bring me a cola and a beer. Actually no beer."):
        assert _skills(home, text) == [
            "go_to:/home/1f/fridge", "find:cola", "pick:cola", "go_to:@user@", "pass:"]
    assert _skills(home, "Tell Mum dinner is ready and bring Grandma her pills. Skip the "
                         "pills, she already had them.") == [
        "go_to:/home/1f/garden-bench", "find_person:Mum", "say:dinner is ready"]
    calls = _skills(planner, "Bring Kurotobi a Boss Coffee and tell Nakanishi lunch is ready. "
                             "Actually don't tell Nakanishi.")
    assert calls[-1] == "pass:" and not any(c.startswith("say:") for c in calls)
    assert _skills(planner, "Bring Kurotobi a Chili Chicken from Subway. Actually, he wants an "
                            "Egg.")[1] == "buy:Egg"


def test_oh_wait_then_what_someone_wants(home: Planner) -> None:
    """"Bring Mum her latte from the cafe. Oh wait, she wants an americano" listed "wait" as
    not done and fetched the latte; the americano is bought, for Mum (voice BB). "Oh wait"
    with nothing after is refused; "go to the kitchen and wait" still lists the wait."""
    assert _skills(home, "Bring Mum her latte from the cafe. Oh wait, she wants an "
                         "americano.") == [
        "go_to:/home/1f/cafe", "buy:americano", "go_to:/home/1f/garden-bench",
        "find_person:Mum", "pass:"]
    with pytest.raises(PlanError):
        home.plan("Bring me a cola. Oh wait")
    assert [d.text for d in home.plan("Go to the kitchen and wait.").not_done] == ["wait"]


def test_texted_and_formal_requests_passed_on(planner: Planner, home: Planner) -> None:
    """From readers typing on a phone (voice AZ) and writing formally (voice BA): "tell inoue
    pls bring his laptop" said "pls" and the robot took the laptop itself; "thx for the
    coffee" said "for the coffee"; "n" for "and" was part of a place or a thing; "I shall
    bring her a tea" was cut at "bring" and the robot brought it; "my grandson Ken" was part
    of the juice, which went to the sender."""
    assert _skills(planner, "tell inoue pls bring his laptop") == [
        "go_to:/eng2/3f/room-31A-inoue-front", "find_person:Inoue",
        "say:please bring your laptop"]
    assert _skills(planner, "tell inoue thx for the coffee")[-1] == "say:thanks for the coffee"
    assert _skills(planner, "go 2 the fridge n get me a green tea")[:3] == [
        "go_to:/eng2/7f/room73B2-fridge-front", "find:green tea", "pick:green tea"]
    assert [c for c in _skills(home, "bring ken a cola n mum a beer")
            if c.startswith(("pick:", "find_person:"))] == [
        "pick:cola", "find_person:Ken", "pick:beer", "find_person:Mum"]
    assert _skills(planner, "Tell Inoue I shall bring her a tea.")[-1].endswith(
        '"I shall bring you a tea"')
    assert _skills(home, "Would you kindly bring my grandson Ken a glass of orange juice from "
                         "the fridge?")[-2:] == ["find_person:Ken", "pass:"]


def test_a_reason_said_after_or_before_the_request(planner: Planner, home: Planner) -> None:
    """From a reader writing formally (voice BA): a reason at the end (", as I am thirsty",
    "because I want to bake a cake", "since she likes one with her porridge", "so that I can
    stay awake") or at the start ("Since I am tired, ...") refused the errand; one that asks
    for more ("because Ken wants one too") is refused, not read as part of the thing."""
    for text in ("Please bring me a cola, as I am thirsty.", "Bring me a cola because I am "
                 "thirsty.", "Since I am tired, would you bring me a cola?"):
        assert _skills(home, text) == [
            "go_to:/home/1f/fridge", "find:cola", "pick:cola", "go_to:@user@", "pass:"]
    assert _skills(home, "Please buy some eggs at the corner shop, because I want to bake a "
                         "cake.") == ["go_to:/home/1f/corner-shop", "buy:eggs"]
    assert _skills(home, "Would you kindly go to the corner shop and buy some bananas for "
                         "Grandma, since she likes one with her porridge?")[-2:] == [
        "find_person:Grandma", "pass:"]
    assert _skills(planner, "Bring me a Boss Coffee from the fridge so that I can stay "
                            "awake.")[2] == "pick:Boss Coffee"
    with pytest.raises(PlanError):
        home.plan("Get me a cola, because Ken wants one too.")
    # in a message, the reason is the message's
    assert _skills(home, "Tell Ken he can't come because he's sick.")[-1] == \
        "say:you can't come because you're sick"


def test_a_step_said_first_with_what_follows_it(planner: Planner) -> None:
    """From a reader giving several errands at once (voice BB): "Go to the Subway, but go to
    the fridge first and get a Boss Coffee" went to the fridge, then tried to buy the coffee
    at the Subway; what follows "first and" comes first too."""
    assert _skills(planner, "Go to the Subway, but go to the fridge first and get a Boss "
                            "Coffee.") == [
        "go_to:/eng2/7f/room73B2-fridge-front", "find:Boss Coffee", "pick:Boss Coffee",
        "go_to:/eng2/2f/subway-front"]


def test_you_are_in_a_message_said_of_whom(planner: Planner, home: Planner) -> None:
    """"tell inoue u r the best" said "I am the best" (voice AZ): "you are" is the robot only
    where it says what the robot is doing; otherwise whom it means is not said."""
    for text in ("tell inoue u r the best",):
        with pytest.raises(PlanError):
            planner.plan(text)
    with pytest.raises(PlanError):
        home.plan("tell ken u r grounded")
    assert _skills(planner, "Tell Inoue you are bringing her lunch.")[-1] == \
        "say:I am bringing your lunch"


def test_got_for_someone_then_taken_to_them(home: Planner) -> None:
    """"Get Grandma a yogurt and take it to her" was refused, "her" meaning nobody yet found
    (voice AY): one delivery to Grandma. Where the pronoun may not be the one named ("get Ken
    a cola and take it to her", Ken's gender unknown), it is still refused."""
    assert _skills(home, "Get Grandma a yogurt and take it to her.") == [
        "go_to:/home/1f/fridge", "find:yogurt", "pick:yogurt", "go_to:/home/1f/armchair",
        "find_person:Grandma", "pass:"]
    assert _skills(home, "Get Mum a flat white and take it to her in the garden.")[-3:] == [
        "go_to:/home/1f/garden", "find_person:Mum", "pass:"]
    with pytest.raises(PlanError):
        home.plan("Get Ken a cola and take it to her.")


def test_take_backs_of_a_person_or_with_a_reason(home: Planner, planner: Planner) -> None:
    """From an adversarial reader (voice BD): "Never mind Grandma" after "Bring Ken a cola and
    Grandma a yogurt" gave the yogurt to the sender; "Never mind the beer" and "Actually not a
    beer" still brought it; "Tell Ken and Mum ..., but don't tell Mum" told Mum; "No, he
    can't have nuts" and "Ken wants a beer but don't give him one" were dropped, and the
    peanuts and the beer were handed over (now refused: what instead is not said)."""
    assert _skills(home, "Bring Ken a cola and Grandma a yogurt. Never mind Grandma.") == [
        "go_to:/home/1f/fridge", "find:cola", "pick:cola", "go_to:/home/2f/ken-room",
        "find_person:Ken", "pass:"]
    assert _skills(home, "Bring me a cola and a beer. Never mind the beer.")[2] == "pick:cola"
    assert len(_skills(home, "Bring me a cola and a beer. Never mind the beer.")) == 5
    assert _skills(home, "Tell Ken and Mum that dinner is ready, but don't tell Mum.") == [
        "go_to:/home/2f/ken-room", "find_person:Ken", "say:dinner is ready"]
    for text in ("Bring me a beer. Actually not a beer.",
                 "Bring Ken the peanuts. No, he can't have nuts.",
                 "I'd like a cola, and Ken wants a beer but don't give him one."):
        with pytest.raises(PlanError):
            home.plan(text)
    # a thing never asked for, said not to be brought, is no take-back
    assert planner.plan("bring me the green tea, not the black tea").not_done == []


def test_what_someone_would_rather_said_bare(home: Planner) -> None:
    """"Actually he'd rather have orange juice" (no "an") was ignored and the cola brought
    (voice BC)."""
    assert _skills(home, "Get Ken a cola. Actually he'd rather have orange juice.")[1:3] == [
        "find:orange juice", "pick:orange juice"]


def test_second_read_of_the_round(planner: Planner, home: Planner) -> None:
    """From a code review of this round's rules: two steps said for the way were cut at stale
    places; what someone else would rather have went to the one it was for; a reason that asks
    the robot for more was dropped; "you're doing a great job" was the robot's; a hearer of two
    said not to be told was still told; "out of milk and bread" got milk only; "row N" lost
    its N; "Ty called" said "thanks called"; "leave out the onions" was dropped."""
    assert _skills(home, "While you're at the corner shop, grab me a newspaper, and on your "
                         "way back get a latte from the cafe.") == [
        "go_to:/home/1f/corner-shop", "buy:newspaper", "go_to:@user@", "pass:",
        "go_to:/home/1f/cafe", "buy:latte", "go_to:@user@", "pass:"]
    for text in ("Bring Ken a beer, but actually Grandma would rather have a juice.",
                 "Come to the kitchen, because I need you to carry the shopping to the pantry.",
                 "Get me a sandwich, but leave out the onions."):
        with pytest.raises(PlanError):
            home.plan(text)
    with pytest.raises(PlanError):
        planner.plan("tell Inoue you're doing a great job")
    assert _skills(planner, "Tell Professor Inaba and Kurotobi that lunch is here. Actually "
                            "don't tell Inaba.") == [
        "go_to:/eng2/7f/room73B1-kurotobi", "find_person:Kurotobi", "say:lunch is here"]
    assert _skills(home, "We're out of milk and bread, could you get some from the shop?")[
        1:3] == ["buy:milk", "buy:bread"]
    assert _skills(planner, "Tell Inoue her seat is in row N")[-1] == "say:your seat is in row N"
    assert _skills(home, "Tell Ken Ty called.")[-1] == "say:Ty called"
    assert _skills(home, "Tell Mum to come home early, given that Grandma is ill.")[-1] == \
        "say:please come home early, given that Grandma is ill"


def test_wait_with_a_reason_and_no_after_a_list(home: Planner) -> None:
    """From readers (voices BD, BC): "Bring Ken the peanuts. Wait, he's allergic, bring him
    crisps" brought both; "Get me a cola and crisps, no crisps" fetched "no crisps" and
    dropped the cola."""
    assert _skills(home, "Bring Ken the peanuts. Wait, he's allergic, bring him crisps.") == [
        "go_to:/home/1f/pantry", "find:crisps", "pick:crisps", "go_to:/home/2f/ken-room",
        "find_person:Ken", "pass:"]
    assert _skills(home, "Get me a cola and crisps, no crisps.") == [
        "go_to:/home/1f/fridge", "find:cola", "pick:cola", "go_to:@user@", "pass:"]
    assert [d.text for d in home.plan("Go to the kitchen and wait.").not_done] == ["wait"]
