"""The local planner on the real Gemma 3 270M model: prompt, grammar, parsing and plans.

The model is loaded once for the module. The action list mirrors the built-in skills (Open,
Close, Place and Pass take no argument there), and the places are names people use, aliases
included, so the grammar has real alternatives to choose from.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from errandbot.config import PlannerConfig
from errandbot.errors import InputError, PlanError
from errandbot.places import PlaceMap
from errandbot.planner.base import ActionSpec, PlanRequest
from errandbot.planner.checker import Planner, action_specs, place_names
from errandbot.planner.factory import make_backend
from errandbot.planner.grammar import (
    build_grammar,
    clauses,
    correction_goals,
    grammar_literals,
)
from errandbot.planner.local import (
    _TOKEN_DATA,
    LocalModel,
    LocalPlanner,
    follow_parts,
    redirect,
    without_repeats,
)
from errandbot.planner.parse import RulesFirst, parse_plan
from errandbot.planner.prompt import align, build_prompt, load_builtin_examples, parse_steps
from errandbot.skills import SkillLibrary
from errandbot.template import variables_in

ACTIONS = [
    ActionSpec("Go to", "place", "Move to a place in the building."),
    ActionSpec("Buy", "item", "Buy an item at the shop where the robot is."),
    ActionSpec("Pick", "object", "Pick up an object where the robot is."),
    ActionSpec("Place", None, "Put the held object down on a surface here."),
    ActionSpec("Pass", None, "Hand the held object to the person in front of the robot."),
    ActionSpec("Open", None, "Open a container or door here."),
    ActionSpec("Close", None, "Close a container or door here."),
    ActionSpec("Say", "text", "Say something aloud to the people here."),
    ActionSpec("Find", "object", "Look for an object where the robot is."),
]
PLACES = [
    "Subway", "the Subway", "the sandwich shop", "the fridge", "fridge", "the refrigerator",
    "my desk", "the desk", "your desk", "the meeting room", "the kitchen", "the 7F mini kitchen",
    "the elevator", "the FamilyMart", "the printer", "room 31A", "Inaba's desk", "the lab",
]
PAPER = [
    ("Go to the Subway and buy @food@.", ["Go to the Subway", "Buy @food@"]),
    (
        "Go to the fridge and give me @drink@.",
        ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"],
    ),
]


def request(instruction: str, **kw: object) -> PlanRequest:
    """A request for ``instruction`` with the test actions and places."""
    return PlanRequest(
        instruction=instruction,
        variables=variables_in(instruction),
        actions=ACTIONS,
        places=PLACES,
        **kw,  # type: ignore[arg-type]
    )


@pytest.fixture(scope="module")
def model() -> LocalModel:
    """The real model, loaded once (about a second on two cores), with the default threads: as
    many as the other work on the machine leaves cores free."""
    m = LocalModel(n_ctx=2048, seed=0)
    began = time.perf_counter()
    m.start()
    print(f"\nLocalModel.start(): {time.perf_counter() - began:.2f} s")
    return m


@pytest.fixture(scope="module")
def planner(model: LocalModel) -> LocalPlanner:
    """The local planner on the shared model."""
    p = LocalPlanner(model)
    p.start()
    return p


@pytest.mark.parametrize(("instruction", "expected"), PAPER)
def test_paper_errands_plan_exactly(
    planner: LocalPlanner, instruction: str, expected: list[str]
) -> None:
    assert planner.plan_steps(request(instruction)) == expected


@pytest.mark.parametrize(
    ("instruction", "expected"),
    [
        ("Go to the Subway and buy @snack@.", ["Go to the Subway", "Buy @snack@"]),
        (
            "Go to the fridge and give me @beverage@.",
            ["Go to the fridge", "Pick @beverage@", "Go to the @user@", "Pass"],
        ),
    ],
)
def test_other_variable_names_are_kept(
    planner: LocalPlanner, instruction: str, expected: list[str]
) -> None:
    assert planner.plan_steps(request(instruction)) == expected


@pytest.mark.parametrize(
    ("instruction", "expected"),
    [
        (
            "Bring me @drink@ from the fridge.",
            ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"],
        ),
        ("Go to my desk and say hello.", ["Go to my desk", "Say hello"]),
        (
            "Go to the fridge, open it and pick @drink@.",
            ["Go to the fridge", "Open", "Pick @drink@"],
        ),
    ],
)
def test_other_errands(planner: LocalPlanner, instruction: str, expected: list[str]) -> None:
    assert planner.plan_steps(request(instruction)) == expected


def test_a_plan_does_not_depend_on_what_was_planned_before(planner: LocalPlanner) -> None:
    first = planner.plan_steps(request("Go to the elevator and say going up."))
    planner.plan_steps(request("Go to the kitchen and bring me @snack@."))
    planner.plan_steps(request("Go to the lab."))
    assert planner.plan_steps(request("Go to the elevator and say going up.")) == first


def test_every_variable_of_the_instruction_gets_a_step(planner: LocalPlanner) -> None:
    steps = planner.plan_steps(request("Go to the fridge and give me @drink@ and @snack@."))
    used = {v for s in steps for v in variables_in(s)}
    assert {"drink", "snack"} <= used
    assert used <= {"drink", "snack", "user"}


def test_a_correction_changes_the_plan(planner: LocalPlanner) -> None:
    previous = PAPER[1][1]
    steps = planner.plan_steps(
        request(
            "Go to the fridge and give me @drink@.",
            correction="no, bring it to the meeting room",
            previous=previous,
        )
    )
    assert steps != previous
    assert [s for s in steps if s.startswith("Go to ")][-1] == "Go to the meeting room"
    assert "Pick @drink@" in steps


def test_redirect_follows_from_and_to() -> None:
    fridge = PAPER[1][1]
    source = redirect(request(PAPER[1][0], correction="no, get it from the kitchen",
                              previous=fridge))
    assert source == ["Go to the kitchen", "Pick @drink@", "Go to the @user@", "Pass"]
    shop = redirect(request(PAPER[0][0], correction="go to the FamilyMart instead",
                            previous=PAPER[0][1]))
    assert shop == ["Go to the FamilyMart", "Buy @food@"]
    deliver = redirect(request(PAPER[0][0], correction="and bring it to me", previous=PAPER[0][1]))
    assert deliver == ["Go to the Subway", "Buy @food@", "Go to the @user@", "Pass"]
    assert redirect(request(PAPER[0][0], correction="buy two", previous=PAPER[0][1])) is None


def test_a_correction_naming_no_place_is_planned_by_the_model(planner: LocalPlanner) -> None:
    steps = planner.plan_steps(
        request("Go to my desk and say hello.", correction="say good morning",
                previous=["Go to my desk", "Say hello"])
    )
    assert steps and {v for s in steps for v in variables_in(s)} <= {"user"}


def test_correction_and_feedback_reach_the_prompt() -> None:
    corrected = build_prompt(
        request(PAPER[1][0], correction="no, bring it to the meeting room", previous=PAPER[1][1])
    )
    tail = corrected[corrected.rindex("Errand:"):]
    assert tail == (
        "Errand: Go to the fridge and give me @drink@.\nSteps:\n1. Go to the fridge\n"
        "2. Pick @drink@\n3. Go to the @user@\n4. Pass\n"
        "Correction: no, bring it to the meeting room\nNew steps:\n"
    )
    repaired = build_prompt(request(PAPER[0][0], feedback=["step 2 'Buy the Subway': no item"]))
    assert repaired.endswith(
        "Errand: Go to the Subway and buy @food@.\n"
        "Problem: step 2 'Buy the Subway': no item\nNew steps:\n"
    )
    assert "Problem:" not in build_prompt(request(PAPER[0][0]))


def test_retrieved_examples_sit_next_to_the_errand() -> None:
    prompt = build_prompt(
        request(PAPER[0][0], examples=[("Go to the FamilyMart and buy @snack@.",
                                        ["Go to the FamilyMart", "Buy @snack@"])])
    )
    blocks = prompt.split("\n\n")
    assert "Errand: Go to the FamilyMart and buy @snack@." in blocks[-2]


def test_parse_steps() -> None:
    assert parse_steps("1. Go to the Subway\n2. Buy @food@") == ["Go to the Subway", "Buy @food@"]
    text = "Steps:\nPart: Go to the fridge\n1. Go to the fridge.\nPart: give me @drink@\n2) Pass\n"
    assert parse_steps(text) == ["Go to the fridge", "Pass"]
    assert parse_steps("- Go to the lab\n- Say hi!\n\nErrand: more") == ["Go to the lab", "Say hi"]
    assert parse_steps("1. Go to the lab\nErrand: Go to the kitchen\n2. Pick @x@") == [
        "Go to the lab"
    ]
    assert parse_steps("no steps here") == []


def test_builtin_examples() -> None:
    examples = load_builtin_examples()
    assert 8 <= len(examples) <= 12
    instructions = {i for i, _ in examples}
    assert not instructions & {p[0] for p in PAPER}
    verbs = ("Go to ", "Buy ", "Pick ", "Place", "Pass", "Open", "Close", "Say ", "Find ")
    for instruction, steps in examples:
        assert all(s.startswith(verbs) for s in steps), instruction
        assert set(variables_in(instruction)) <= {v for s in steps for v in variables_in(s)}
        parts = clauses(instruction)
        groups = align(steps, parts)
        assert groups is not None and all(groups) and sum(groups, []) == steps


def test_align_puts_steps_under_their_clauses() -> None:
    steps = ["Go to the cafe", "Buy @coffee@", "Go to the @user@", "Pass"]
    assert align(steps, ["Buy @coffee@ at the cafe", "bring it to me"]) == [steps[:2], steps[2:]]
    assert align(["Go to the lab"], ["Go to the lab", "say hi"]) is None


def test_without_repeats() -> None:
    assert without_repeats(["A", "B", "B"]) == ["A", "B"]
    assert without_repeats(["G", "P", "U", "Q", "U", "Q"]) == ["G", "P", "U", "Q"]
    assert without_repeats(["A", "B", "A"]) == ["A", "B", "A"]


def test_grammar_offers_only_what_the_errand_gives_reason_for() -> None:
    grammar = build_grammar(request(PAPER[0][0]))
    assert '"Pass"' not in grammar and "@user@" not in grammar
    assert '"Buy "' in grammar and '"Part: buy @food@\\n"' in grammar
    delivery = build_grammar(request(PAPER[1][0]))
    assert '"Pass"' in delivery and '"the @user@"' in delivery
    assert correction_goals(
        request(PAPER[1][0], correction="no, bring it to the meeting room")
    ) == ["the meeting room"]


def test_grammar_compiles_in_llama_cpp(model: LocalModel) -> None:
    import llama_cpp

    for instruction, _ in PAPER:
        text = build_grammar(request(instruction))
        llama_cpp.LlamaGrammar.from_string(text)
        model.complete("Errand: x\nSteps:\n", grammar=text, max_tokens=1)
    with pytest.raises(ValueError, match="does not compile"):
        model.complete("x", grammar="root ::= step\n", max_tokens=1)


def test_grammar_literals() -> None:
    assert grammar_literals('root ::= "Part: a\\n" x\nx ::= ("b" | "\\"c\\"")+ # note\n') == [
        "Part: a\n", "b", '"c"'
    ]
    assert grammar_literals('root ::= [a-z]+\n') is None
    assert grammar_literals('root ::= "a" .\n') is None
    assert grammar_literals(build_grammar(request(PAPER[0][0])))


@pytest.mark.parametrize(
    "instruction", [PAPER[1][0], "Go to the fridge, open it and pick @drink@."]
)
def test_the_candidate_tokens_hold_every_token_the_grammar_allows(
    model: LocalModel, instruction: str
) -> None:
    """Along a real plan, the grammar run over the whole vocabulary allows no token outside the
    candidates that ``LocalModel`` runs it over, so the restriction never changes a pick."""
    req = request(instruction)
    grammar = build_grammar(req)
    candidates = set(model._candidates(grammar).tolist())
    assert 0 < len(candidates) < 20000
    text = model.complete(build_prompt(req), grammar=grammar, max_tokens=192, stop=["\n\n"])
    lib, llm = model._llama_cpp, model._llm
    sampler = model._grammar(grammar)
    vocab = np.zeros(llm.n_vocab(), dtype=_TOKEN_DATA)
    try:
        for token in [*llm.tokenize(text.encode(), add_bos=False, special=False), None]:
            vocab["id"] = np.arange(len(vocab))
            vocab["logit"] = 0.0
            allowed = set(np.nonzero(np.isfinite(model._apply(sampler, vocab)))[0].tolist())
            assert allowed and allowed <= candidates
            if token is not None:
                assert token in allowed
                lib.llama_sampler_accept(sampler, token)
    finally:
        lib.llama_sampler_free(sampler)


def test_follow_parts_dictates_only_what_the_grammar_leaves_no_choice_about() -> None:
    follow = follow_parts(request(PAPER[1][0]))
    assert follow("") == "Part: Go to the fridge\n1."
    begun = "Part: Go to the fridge\n1. Go to the fridge\nPa"
    assert follow(begun) == "rt: give me @drink@\n2."
    assert follow("Part: Go to the fridge\n1. Go") == ""
    assert follow("Part: Go to the fridge\n1. Go to the fridge\n") == ""
    assert follow(begun + "rt: give me @drink@\n2. Pick @drink@\nP") == ""  # no part left
    corrected = request(PAPER[1][0], correction="no, to the kitchen", previous=PAPER[1][1])
    assert follow_parts(corrected)("") == "1."


def test_part_lines_are_evaluated_in_batches(planner: LocalPlanner) -> None:
    assert planner.plan_steps(request(PAPER[1][0])) == PAPER[1][1]
    stats = planner.model.last_stats
    assert 10 <= stats.forced_tokens < stats.generated_tokens
    assert stats.total_s >= stats.prompt_s + stats.decode_s


def test_the_output_does_not_depend_on_the_thread_count() -> None:
    """The logits are the same with one thread or two, so ``LocalModel`` may change the count
    with the load (the same greedy text, here without a grammar, from two fresh models)."""
    prompt = "".join(f"Errand: {i}\nSteps:\n" + "".join(
        f"{n}. {s}\n" for n, s in enumerate(steps, 1)) + "\n" for i, steps in PAPER)
    texts = []
    for threads in (1, 2):
        m = LocalModel(n_threads=threads)
        m.start()
        texts.append(m.complete(prompt + "Errand: Go to the lab and say hello.\nSteps:\n",
                                max_tokens=16))
        assert m.last_stats.n_threads == threads
    assert texts[0] == texts[1] and "1. " in texts[0]


def test_constrained_output_has_only_the_instruction_variables(model: LocalModel) -> None:
    shots = "".join(
        f"Errand: Go to the {shop} and buy @{thing}@ and something to drink.\nSteps:\n"
        f"1. Go to the {shop}\n2. Buy @{thing}@\n3. Buy @drink@\n\n"
        for shop, thing in [("cafe", "cake"), ("bakery", "bread"), ("kiosk", "paper")]
    )
    instruction = "Go to the Subway and buy @food@ and something to drink."
    prompt = f"{shots}Errand: {instruction}\nSteps:\n"
    free = model.complete(prompt, max_tokens=40, stop=["\n\n"])
    assert set(variables_in(free)) - {"food"}, free
    grammar = build_grammar(request(instruction))
    constrained = model.complete(prompt, grammar=grammar, max_tokens=64, stop=["\n\n"])
    assert set(variables_in(constrained)) == {"food"}, constrained


# ---------------------------------------------------------------- the default: rules, then model

SKILLS = SkillLibrary.builtin()


def _rules(instruction: str, places: list[str] | None = None) -> list[str] | None:
    """The deterministic parser's plan with the built-in skills."""
    world = PlaceMap.default()
    return parse_plan(PlanRequest(instruction, variables_in(instruction), action_specs(SKILLS),
                                  places if places is not None
                                  else place_names(world, instruction)))


@pytest.mark.parametrize(("instruction", "expected"), PAPER)
def test_rules_write_the_paper_plans(instruction: str, expected: list[str]) -> None:
    assert _rules(instruction) == expected


def test_rules_read_several_clauses_and_people() -> None:
    places = ["the kitchen", "kitchen", "the shelf", "shelf", "the office", "office"]
    assert _rules("Take a cup from the shelf and deliver it to Emma in the office", places) == [
        "Go to the shelf", "Find the cup", "Pick the cup", "Go to the office",
        "Find the person Emma", "Pass",
    ]
    assert _rules("Tell me how many bottles there are on the shelf", places) == [
        "Go to the shelf", "Count the bottles", "Go to the @user@", "Say how many there are",
    ]
    assert _rules("Meet Emma in the kitchen and lead them to the office", places) == [
        "Go to the kitchen", "Find the person Emma", "Guide them to the office",
    ]
    assert _rules("could you please bring me the mug from the kitchen", places) == [
        "Go to the kitchen", "Find the mug", "Pick the mug", "Go to the @user@", "Pass",
    ]
    assert _rules("Go to the fridge and give me @drink@ and @snack@.") == [
        "Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass", "Go to the fridge",
        "Pick @snack@", "Go to the @user@", "Pass",
    ]


def test_rules_leave_what_they_do_not_read_to_the_model() -> None:
    assert _rules("Turn on the TV in the kitchen.") is None
    assert _rules("Go to the fridge and give me @drink@.") is not None
    request = PlanRequest(PAPER[1][0], ["drink"], action_specs(SKILLS), ["the fridge"],
                          correction="no, bring it to the kitchen", previous=PAPER[1][1])
    assert parse_plan(request) is None


@pytest.fixture(scope="module")
def default_planner(model: LocalModel) -> Planner:
    """The default configuration's checked planner (the parser; the shared model behind it)."""
    backend = make_backend(PlannerConfig())
    assert isinstance(backend, RulesFirst) and isinstance(backend.backend, LocalPlanner)
    backend.backend.model = model
    return Planner(backend, SKILLS, PlaceMap.default())


@pytest.mark.parametrize(("instruction", "expected"), PAPER)
def test_default_planner_on_the_paper_errands(
    default_planner: Planner, instruction: str, expected: list[str]
) -> None:
    plan = default_planner.plan(instruction)
    assert plan.steps == expected and plan.attempts == 1
    assert [c.skill for c in plan.calls][:1] == ["go_to"]


def test_default_planner_reads_corrections_and_refuses_what_it_cannot_read(
        default_planner: Planner) -> None:
    """The default (``planner.fallback`` unset for ``local``): a correction is read by the
    parser with the instruction, and an errand it does not read is refused in one line, the
    model never asked."""
    backend = default_planner.backend
    assert isinstance(backend, RulesFirst) and not backend.fallback
    plan = default_planner.plan(
        PAPER[1][0], correction="no, get it from the Subway", previous=PAPER[1][1]
    )
    assert backend.last_source == "rules"
    assert plan.steps == ["Go to the Subway", "Buy @drink@", "Go to the @user@", "Pass"]
    with pytest.raises(PlanError) as info:
        default_planner.plan("Swap the fridge's Boss Coffee for whatever is coldest")
    assert "planner.fallback" in str(info.value) and "\n" not in str(info.value)
    assert backend.last_source == "rules"


def test_with_fallback_the_model_plans_the_rest(model: LocalModel) -> None:
    backend = make_backend(PlannerConfig(fallback=True))
    assert isinstance(backend, RulesFirst) and isinstance(backend.backend, LocalPlanner)
    backend.backend.model = model
    planner = Planner(backend, SKILLS, PlaceMap.default())
    plan = planner.plan(PAPER[1][0], correction="no, get it from the Subway",
                        previous=PAPER[1][1])
    assert backend.last_source == "model"
    assert plan.steps == ["Go to the Subway", "Pick @drink@", "Go to the @user@", "Pass"]
    once = Planner(backend, SKILLS, PlaceMap.default(), max_retries=0)
    try:
        other = once.plan("Wait at the Subway.")
    except PlanError as exc:
        assert "\n" not in str(exc)
    else:
        assert backend.last_source == "model" and other.steps


def test_default_planner_refuses_an_unknown_place_at_once(default_planner: Planner) -> None:
    with pytest.raises(InputError) as info:
        default_planner.plan("Go to the moon and buy @food@.")
    assert "moon" in str(info.value)


def test_the_checker_names_a_dropped_variable_and_the_model_repairs_it(
        planner: LocalPlanner) -> None:
    """A plan that drops ``@food@`` is refused with the reason; sent back with that reason (as
    the repair loop does), the real model's next plan keeps the variable and passes the checks."""
    checker = Planner(planner, SkillLibrary.builtin(), PlaceMap.default())
    dropped = ["Go to the Subway", "Buy a sandwich"]
    _, reasons = checker.check(PAPER[0][0], ["food"], dropped)
    assert reasons == ["variable @food@ of the instruction is not used by any step"]
    repaired = planner.plan_steps(request(PAPER[0][0], feedback=reasons, previous=dropped))
    calls, again = checker.check(PAPER[0][0], ["food"], repaired)
    assert again == [] and "@food@" in " ".join(repaired)
    assert [c.skill for c in calls] == ["go_to", "buy"]
