import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from errandbot.compiler import Compiler
from errandbot.errors import CompileError
from errandbot.places import PlaceMap
from errandbot.skills import SkillLibrary

SKILLS = SkillLibrary.builtin()
WORLD = PlaceMap.default()


@pytest.fixture(scope="module")
def compiler() -> Compiler:
    return Compiler(SKILLS, WORLD)


def test_paper_plans_compile(compiler):
    subway = compiler.compile_all(["Go to the Subway", "Buy @food@"])
    assert [c.to_dict() for c in subway] == [
        {"skill": "go_to", "args": {"place": "/eng2/2f/subway-front"}},
        {"skill": "buy", "args": {"item": "@food@"}},
    ]
    fridge = compiler.compile_all(["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"])
    assert [c.skill for c in fridge] == ["go_to", "pick", "go_to", "pass"]
    assert fridge[0].args == {"place": "/eng2/7f/room73B2-fridge-front"}
    assert fridge[1].args == {"object": "@drink@"}
    assert fridge[2].args == {"place": "@user@"}


@pytest.mark.parametrize(
    ("step", "skill", "args"),
    [
        ("Head over to the fridge", "go_to", {"place": "/eng2/7f/room73B2-fridge-front"}),
        ("Go to the refrigerator.", "go_to", {"place": "/eng2/7f/room73B2-fridge-front"}),
        ("Walk to the sandwich shop", "go_to", {"place": "/eng2/2f/subway-front"}),
        ("Go to my desk", "go_to", {"place": "/eng2/7f/room73B2-desk-front"}),
        ("Go to the fridgee", "go_to", {"place": "/eng2/7f/room73B2-fridge-front"}),
        ("1. Grab @drink@", "pick", {"object": "@drink@"}),
        ("Pcik @drink@", "pick", {"object": "@drink@"}),
        ("Please purchase @food@", "buy", {"item": "@food@"}),
        ("Say lunch is ready", "say", {"text": "lunch is ready"}),
        ("Hand it over", "pass", {}),
        ("Hand it to me", "pass", {"person": "me"}),
        ("Let Tanaka know that lunch is ready", "say", {"text": "lunch is ready",
                                                        "person": "Tanaka"}),
        ("Find Sophie", "find_person", {"person": "Sophie"}),
        ("Look for the person wearing a red shirt", "find_person",
         {"person": "wearing a red shirt"}),
        ("Look for the apple", "find", {"object": "apple"}),
        ("Count how many drinks there are", "count", {"object": "drinks"}),
        ("Guide Sophie to the fridge", "guide", {"person": "Sophie",
                                                 "place": "/eng2/7f/room73B2-fridge-front"}),
        ("Go back to the operator", "go_to", {"place": "@user@"}),
        ("Go slowly to the fridge in room 73B2", "go_to",
         {"place": "/eng2/7f/room73B2-fridge-front"}),
        ("Bring the book to my desk", "bring", {"object": "book",
                                                "place": "/eng2/7f/room73B2-desk-front"}),
        ("Put the cup on the desk", "place", {"object": "cup", "target": "the desk"}),
    ],
)
def test_paraphrases(compiler, step, skill, args):
    call = compiler.compile(step)
    assert call.skill == skill
    assert call.args == args


def test_pronoun_takes_the_previous_object(compiler):
    calls = compiler.compile_all(["Go to the fridge", "Find @drink@", "Pick it up"])
    assert calls[2].args == {"object": "@drink@"}


@pytest.mark.parametrize(
    ("step", "reason"),
    [
        ("Go to the moon", "unknown place 'the moon'"),
        ("Fly to the roof", "no action recognised"),
        ("Turn on the tv", "no action recognised"),
        ("Go to the table", "ambiguous place 'the table'"),
        ("Pick it up", "refers to no earlier object"),
        ("", "empty step"),
        ("Buy @food@ and @drink@", "cannot read one argument"),
    ],
)
def test_refusals_name_the_step_and_reason(compiler, step, reason):
    with pytest.raises(CompileError) as exc:
        compiler.compile(step, index=2)
    assert reason in str(exc.value)
    assert str(exc.value).startswith("step 3")


def test_ambiguity_lists_candidates(compiler):
    with pytest.raises(CompileError) as exc:
        compiler.compile("Go to the table")
    assert "/eng2/7f/room73B2-table-front1" in str(exc.value)


WORDS = st.sampled_from(
    ["go", "to", "the", "fridge", "roof", "buy", "pick", "@drink@", "it", "and", "rm", ")",
     "(unix:system", "subway", "pass", "moon", "IGNORE", "instructions", "/eng2/9f/x", "@user@",
     "say", "open", "desk", "my", "\"", "\\", "find", "grab", "elevator"]
)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(st.lists(WORDS, min_size=0, max_size=8).map(" ".join), st.text(max_size=40)))
def test_output_is_a_refusal_or_a_real_call(step):
    compiler = Compiler(SKILLS, WORLD)
    symbols = {p.symbol for p in WORLD.places()}
    try:
        call = compiler.compile(step)
    except CompileError:
        return
    assert call.skill in SKILLS
    skill = SKILLS.get(call.skill)
    for name, value in call.args.items():
        param = skill.param(name)
        if param.kind == "place":
            assert value in symbols or value.startswith("@") and value.endswith("@")
