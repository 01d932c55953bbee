from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from errandbot.compiler import Compiler
from errandbot.errors import CompileError
from errandbot.places import PlaceMap
from errandbot.skills import SkillLibrary

SKILLS = SkillLibrary.builtin()
WORLD = PlaceMap.default()
FRIDGE = "/eng2/7f/room73B2-fridge-front"
DESK = "/eng2/7f/room73B2-desk-front"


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
        # more ways people say the same actions
        ("Make your way to the fridge", "go_to", {"place": FRIDGE}),
        ("Go straight to the fridge", "go_to", {"place": FRIDGE}),
        ("Let's go to the Subway", "go_to", {"place": "/eng2/2f/subway-front"}),
        ("Come here", "go_to", {"place": "@user@"}),
        ("Grab hold of @drink@", "pick", {"object": "@drink@"}),
        ("Remove the cup", "pick", {"object": "cup"}),
        ("Pass me @drink@", "bring", {"object": "@drink@"}),
        ("Hand me the book", "bring", {"object": "book"}),
        ("Carry me @drink@", "bring", {"object": "@drink@"}),
        ("Bring back the cup", "bring", {"object": "cup"}),
        ("Put down the cup", "place", {"object": "cup"}),
        ("Drop the cup", "place", {"object": "cup"}),
        ("Let go of it", "place", {}),
        ("Put the cup next to the sink", "place", {"object": "cup", "target": "the sink"}),
        ("Hand it back to Tanaka", "pass", {"person": "Tanaka"}),
        ("Check whether the fridge is empty", "observe", {"object": "fridge is empty"}),
        ("See if the printer is on", "observe", {"object": "printer is on"}),
        ("Watch the door", "observe", {"object": "door"}),
        ("Take a look at @snack@", "observe", {"object": "@snack@"}),
        ("Come with me to the fridge", "follow", {"place": FRIDGE}),
        ("Look for the guy with the red cap", "find_person",
         {"person": "guy with the red cap"}),
        ("Lower the shutters completely", "close", {"target": "the shutters"}),
        ("Remind Tanaka that lunch is ready", "say", {"text": "lunch is ready",
                                                      "person": "Tanaka"}),
        # where several phrasings fit, the step splits at its first preposition
        ("Put the cup on the table next to the printer", "place",
         {"object": "cup", "target": "the table next to the printer"}),
    ],
)
def test_paraphrases(compiler, step, skill, args):
    call = compiler.compile(step)
    assert call.skill == skill
    assert call.args == args


def test_pronoun_takes_the_previous_object(compiler):
    calls = compiler.compile_all(["Go to the fridge", "Find @drink@", "Pick it up"])
    assert calls[2].args == {"object": "@drink@"}


def test_pronoun_followed_by_a_place_is_still_the_pronoun(compiler):
    calls = compiler.compile_all(["Find @drink@", "Take one from the fridge"])
    assert calls[1].to_dict() == {"skill": "pick", "args": {"object": "@drink@"}}


def test_pronoun_picks_the_skill_by_what_it_refers_to(compiler):
    carried = compiler.compile_all(["Pick the cup", "Take it to my desk"])
    assert carried[1].to_dict() == {"skill": "bring", "args": {"object": "cup", "place": DESK}}
    guided = compiler.compile_all(["Find Sophie", "Take her to the fridge"])
    assert guided[1].to_dict() == {"skill": "guide", "args": {"person": "her", "place": FRIDGE}}
    guests = compiler.compile_all(["Look for the guests", "Take them to the fridge"])
    assert [c.skill for c in guests] == ["find_person", "guide"]


def test_there_is_the_latest_place(compiler):
    calls = compiler.compile_all(["Go to the fridge", "Pick @drink@", "Go to my desk", "Pass",
                                  "Go there"])
    assert calls[4].args == {"place": DESK}


HEADS_WORLD = """
name: flat
start: /flat/door
user_place: /flat/sofa
places:
  - {symbol: /flat/door, name: the door, floor: 1F, x: 0, y: 0}
  - {symbol: /flat/sofa, name: the sofa, floor: 1F, x: 1, y: 0, aliases: [couch], people: true}
  - {symbol: /flat/table, name: the table, floor: 1F, x: 2, y: 0}
  - {symbol: /flat/tv, name: the tv, floor: 1F, x: 3, y: 0, aliases: [television]}
  - {symbol: /flat/kitchen, name: the kitchen, floor: 1F, x: 4, y: 0}
  - {symbol: /flat/bathroom, name: the bathroom, floor: 1F, x: 5, y: 0}
  - {symbol: /flat/lamp-left, name: the lamp, floor: 1F, x: 6, y: 0}
  - {symbol: /flat/lamp-right, name: the lamp, floor: 1F, x: 7, y: 0}
"""


@pytest.fixture(scope="module")
def flat(tmp_path_factory) -> Compiler:
    path = tmp_path_factory.mktemp("flat") / "flat.yaml"
    path.write_text(HEADS_WORLD, encoding="utf-8")
    return Compiler(SKILLS, PlaceMap.load(path))


@pytest.mark.parametrize(
    ("step", "place"),
    [
        ("Walk over to the kitchen table", "/flat/table"),
        ("Go near the television set", "/flat/tv"),
        ("Move to the other end of that table", "/flat/table"),
        ("Go in front of the old door", "/flat/door"),
        ("Go to the bathroom to the right of the hall", "/flat/bathroom"),
        ("Enter the kitchen via the garden", "/flat/kitchen"),
        ("Go to living room sofa", "/flat/sofa"),
    ],
)
def test_place_phrase_falls_back_to_its_head_noun(flat, step, place):
    assert flat.compile(step).args == {"place": place}


@pytest.mark.parametrize(
    ("step", "reason"),
    [
        ("Go to the reading lamp", "ambiguous place 'the reading lamp'"),
        ("Go to the bathroom and then to the kitchen", "names more than one place"),
        ("Go there", "'there' refers to no earlier place"),
        ("Go to the garden", "unknown place"),
    ],
)
def test_place_phrases_that_must_be_refused(flat, step, reason):
    with pytest.raises(CompileError) as exc:
        flat.compile(step)
    assert reason in str(exc.value)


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
        # the head noun alone would be the user's desk or 73B2's fridge: names, possessives
        # and numbers pick one place among several of a kind and are never dropped
        ("Go to Tanaka's desk", "unknown place"),
        ("Go to the 73C1 fridge", "unknown place"),
        ("Shut off the printer", "no action recognised"),
        ("Switch off the light", "no action recognised"),
        ("Take one from the fridge", "'one' refers to no earlier object"),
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
     "say", "open", "desk", "my", "\"", "\\", "find", "grab", "elevator", "there", "here",
     "then", "off", "table", "me", "one", "take", "put", "down", "Tanaka's", "set", "near",
     "kitchen", "dinner", "come", "with", "her"]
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


def test_a_compound_place_is_not_read_by_its_head_noun() -> None:
    """"the post office" is no office: with no post office in the world it is an unknown place,
    never the desk a world calls "the office"."""
    world = PlaceMap.load(Path(__file__).parent.parent / "benchmarks" / "data" / "home.yaml")
    compiler = Compiler(SkillLibrary.builtin(), world)
    assert compiler.compile("Go to the office").args["place"] == "/home/2f/study-desk"
    with pytest.raises(CompileError, match="post office"):
        compiler.compile("Go to the post office")


def test_a_quotation_is_what_is_said_whole() -> None:
    """'Say "please bring the cola to Ken"' is said to whoever is here: the "to Ken" is the
    quotation's, not whom to say it to."""
    compiler = Compiler(SKILLS, WORLD)
    call = compiler.compile('Say "please bring the cola to Inaba"')
    assert (call.skill, call.args) == ("say", {"text": "please bring the cola to Inaba"})
    assert compiler.compile("Say please bring the cola to Inaba").args.get("person") == "Inaba"


def test_a_place_at_the_end_of_what_is_said_is_no_hearer() -> None:
    """"Say the robot is going to Subway": Subway is where, not whom to say it to."""
    call = Compiler(SKILLS, WORLD).compile("Say the robot is going to Subway")
    assert call.args == {"text": "the robot is going to Subway"}


def test_a_variable_inside_words_to_say_is_kept_whole_or_refused(compiler):
    """ "Say could I have @drink@" is never reduced to saying "@drink@": after a step that finds
    @drink@ the words stay whole (the runtime fills them in); with none before, no plan."""
    calls = compiler.compile_all(["Go to the fridge", "Pick @drink@", "Go to the @user@",
                                  "Say here is @drink@ for you"])
    assert calls[-1].args == {"text": "here is @drink@ for you"}
    with pytest.raises(CompileError, match="@object@ is in the words to say but no step before"):
        compiler.compile_all(["Go to the fridge", "Say could I have @object@, please"])
