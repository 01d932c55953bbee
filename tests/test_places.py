"""The world model: the packaged eng2 world, name resolution, mentions, routes, file errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from errandbot.errors import InputError
from errandbot.places import (
    AmbiguousPlaceError,
    Leg,
    PlaceMap,
    UnknownPlaceError,
    WorldFileError,
    normalize,
)

FRIDGE = "/eng2/7f/room73B2-fridge-front"
SUBWAY = "/eng2/2f/subway-front"
DESK = "/eng2/7f/room73B2-desk-front"
TABLES = {"/eng2/7f/room73B2-table-front1", "/eng2/7f/room73B2-table-side1"}


@pytest.fixture(scope="module")
def world() -> PlaceMap:
    return PlaceMap.default()


# ------------------------------------------------------------------ the packaged world


def test_default_world_has_the_jsk_spots_and_its_anchors(world: PlaceMap) -> None:
    symbols = [p.symbol for p in world.places()]
    assert len(symbols) == 71 == len(set(symbols))
    assert world.name == "eng2"
    assert world.start == "/eng2/7f/room73B2-base"
    assert world.get(world.start).floor == "7F"
    assert world.user_place == DESK
    assert world.floors() == ["1F", "2F", "3F", "7F", "8F"]
    for place in world.places():
        assert place.frame == f"/eng2/{place.floor.lower()}"
        assert place.symbol.startswith(place.frame)


def test_subway_menu_and_fridge_contents(world: PlaceMap) -> None:
    menu = world.get(SUBWAY).menu
    assert menu is not None and menu.title == "SUBWAY"
    assert len(menu.items) >= 6
    prices = {i.item: i.price for i in menu.items}
    assert prices["Chili Chicken"] == "¥580"
    assert prices["Chicken Teriyaki"] == "¥620"
    assert all(p and p.startswith("¥") and p[1:].isdigit() for p in prices.values())

    fridge = world.get(FRIDGE).container
    assert fridge is not None and fridge.name == "fridge" and fridge.closed
    names = [i.item for i in fridge.items]
    for drink in (
        "Georgia Emerald Mountain Blend",
        "Wonda Wonderful Coffee Morning Shot",
        "Boss Coffee",
    ):
        assert drink in names
    assert len(names) == 5
    assert all(i.description for i in fridge.items)


def test_people_places_and_the_desk_surface(world: PlaceMap) -> None:
    people = {p.symbol for p in world.people_places()}
    assert DESK in people and "/eng2/7f/room73B1-nakanishi" in people
    assert FRIDGE not in people
    assert world.get(DESK).surface == {"width": 1.2, "depth": 0.7, "height": 0.72}


def test_every_floor_has_an_elevator_stop(world: PlaceMap) -> None:
    (elevator,) = world.elevators
    assert set(elevator.stops) == {"1F", "2F", "3F", "7F", "8F"}
    assert elevator.stops["7F"] == "/eng2/7f/elevator-outside"
    for floor, spot in elevator.stops.items():
        assert world.get(spot).floor == floor


# ------------------------------------------------------------------ resolve


@pytest.mark.parametrize(
    ("said", "symbol"),
    [
        ("the fridge", FRIDGE),
        ("refrigerator", FRIDGE),
        ("the 73B2 fridge", FRIDGE),
        ("The Fridge.", FRIDGE),
        ("Subway", SUBWAY),
        ("the sandwich shop", SUBWAY),
        ("subway shop", SUBWAY),
        ("my desk", DESK),
        ("your desk", DESK),
        ("the user's desk", DESK),
        ("Nakanishi\u2019s desk", "/eng2/7f/room73B1-nakanishi"),
        ("the TV desk", "/eng2/7f/room73B2-tv-desk"),
        (SUBWAY, SUBWAY),
        ("/ENG2/2F/SUBWAY-FRONT", SUBWAY),
        ("subway-front", SUBWAY),
        ("@user@", DESK),
    ],
)
def test_resolve_what_people_say(world: PlaceMap, said: str, symbol: str) -> None:
    assert world.resolve(said).symbol == symbol


@pytest.mark.parametrize("code", ["room 74A2", "room 31B", "the 9F elevator hall"])
def test_a_room_or_floor_code_is_never_a_typo_for_another(world: PlaceMap, code: str) -> None:
    """A slip in a room's number names another room: refused, not sent to the nearest."""
    with pytest.raises(UnknownPlaceError):
        world.resolve(code)


@pytest.mark.parametrize(("said", "symbol"), [
    ("the 7th floor elevator hall", "/eng2/7f/elevator-outside"),
    ("the 3rd floor elevator hall", "/eng2/3f/cross-road"),
    ("the elevator hall on floor 7", "/eng2/7f/elevator-outside"),
])
def test_a_floor_said_by_its_number(world: PlaceMap, said: str, symbol: str) -> None:
    assert world.resolve(said).symbol == symbol  # "7th" was a typo away from "8th" (8F)


@pytest.mark.parametrize("typo", ["the fridgee", "the frige", "the refridgerator", "the Subwway"])
def test_resolve_light_typos(world: PlaceMap, typo: str) -> None:
    assert world.resolve(typo).symbol in {FRIDGE, SUBWAY}


def test_a_name_said_with_a_modifier_dropped(world: PlaceMap) -> None:
    # "the non-burnable garbage bin" said without "garbage"; the noun it ends with is kept
    assert world.resolve("the non-burnable bin").symbol == "/eng2/7f/non-combustible-trashbox-front"
    assert world.resolve("the burnable bin").symbol == "/eng2/7f/combustible-trashbox-front"
    # the fewest words dropped wins: "the door of room 73B2", not "the kitchen door of room 73B2"
    assert world.resolve("the door of 73B2").symbol == "/eng2/7f/room73B2-door-front"
    # a last word no name ends with is not a place
    with pytest.raises(UnknownPlaceError):
        world.resolve("the non-burnable box")


def test_the_x_place_is_the_x_shop(world: PlaceMap) -> None:
    assert world.resolve("the sandwich place").symbol == SUBWAY
    assert world.resolve("Nakanishi's place").symbol == "/eng2/7f/room73B1-nakanishi"
    with pytest.raises(UnknownPlaceError):
        world.resolve("the noodle place")  # no noodle shop in the building


def test_the_table_is_ambiguous_with_its_candidates(world: PlaceMap) -> None:
    with pytest.raises(AmbiguousPlaceError) as info:
        world.resolve("the table")
    assert {p.symbol for p in info.value.candidates} == TABLES
    for symbol in TABLES:
        assert symbol in str(info.value)
    assert isinstance(info.value, InputError)
    # a more specific name is not ambiguous
    assert world.resolve("the big table").symbol == "/eng2/7f/room73B2-table-front1"


def test_floor_breaks_a_tie_between_floors(world: PlaceMap) -> None:
    with pytest.raises(AmbiguousPlaceError) as info:
        world.resolve("the elevator")
    assert len(info.value.candidates) == 5
    assert world.resolve("the elevator", floor="2F").symbol == "/eng2/2f/elevator-outside"
    assert world.resolve("the kitchen", floor="7F").symbol == "/eng2/7f/mini-kitchen-A-inside"
    with pytest.raises(AmbiguousPlaceError):
        world.resolve("the table", floor="7F")  # both tables are on 7F


def test_unknown_place_names_a_few_known_ones(world: PlaceMap) -> None:
    with pytest.raises(UnknownPlaceError) as info:
        world.resolve("the moon")
    message = str(info.value)
    assert message.startswith("unknown place 'the moon' (known places include: ")
    assert "Subway" in message and "the fridge" in message
    with pytest.raises(UnknownPlaceError):
        world.get("/eng2/9f/roof")
    with pytest.raises(UnknownPlaceError):
        world.resolve("   ")


def test_floor_only_places_resolve_by_symbol_only(world: PlaceMap) -> None:
    assert world.resolve("/eng2/7f").kind == "floor"
    assert world.resolve("/eng2/7f/floor-plane").symbol == "/eng2/7f/floor-plane"
    for vague in ("7F", "floor plane", "7F floor plane", "floor-plane"):
        with pytest.raises(UnknownPlaceError):
            world.resolve(vague)


def test_normalize() -> None:
    assert normalize("The User's Desk!") == "desk"
    assert normalize("my desk") == normalize("the desk") == "desk"
    assert normalize("Mini-Kitchen A") == "mini kitchen a"
    assert normalize("a fridge") == "fridge"
    assert normalize("Nakanishi's desk") == "nakanishis desk"


# ------------------------------------------------------------------ mentions


def test_mentions_in_order(world: PlaceMap) -> None:
    found = world.mentions("Go to the Subway and buy @food@, then bring it to my desk.")
    assert [p.symbol for p in found] == [SUBWAY, DESK]
    found = world.mentions("Take a drink from the refrigerator to Nakanishi's desk")
    assert [p.symbol for p in found] == [FRIDGE, "/eng2/7f/room73B1-nakanishi"]


def test_mentions_prefers_the_longest_alias_and_whole_words(world: PlaceMap) -> None:
    assert [p.symbol for p in world.mentions("put it on the TV desk")] == [
        "/eng2/7f/room73B2-tv-desk"
    ]
    assert [p.symbol for p in world.mentions("the fridge in 73B2 please")] == [FRIDGE]
    assert world.mentions("bring my tablet and say hello") == []
    assert world.mentions("") == []


def test_mentions_symbols_and_ambiguous_phrases(world: PlaceMap) -> None:
    found = [p.symbol for p in world.mentions(f"go to {SUBWAY}. Then the table.")]
    assert found[0] == SUBWAY
    assert set(found[1:]) == TABLES


# ------------------------------------------------------------------ route


def test_route_between_floors_rides_the_elevator(world: PlaceMap) -> None:
    legs = world.route("/eng2/7f/room73B2-base", SUBWAY)
    assert [leg.kind for leg in legs] == ["walk", "elevator", "walk"]
    walk, ride, last = legs
    assert walk == Leg("walk", "/eng2/7f/room73B2-base", "/eng2/7f/elevator-outside", "7F", None)
    assert (ride.floor, ride.to_floor) == ("7F", "2F")
    assert (ride.start, ride.end) == ("/eng2/7f/elevator-outside", "/eng2/2f/elevator-outside")
    assert last.end == SUBWAY and last.floor == "2F"
    assert ride.to_dict() == {
        "kind": "elevator",
        "start": "/eng2/7f/elevator-outside",
        "end": "/eng2/2f/elevator-outside",
        "floor": "7F",
        "to_floor": "2F",
    }


def test_route_on_one_floor_and_from_the_elevator(world: PlaceMap) -> None:
    assert world.route(world.start, FRIDGE) == [Leg("walk", world.start, FRIDGE, "7F", None)]
    assert world.route(FRIDGE, FRIDGE) == []
    legs = world.route("/eng2/2f/elevator-outside", "/eng2/3f/room-31A-center")
    assert [leg.kind for leg in legs] == ["elevator", "walk"]
    assert legs[1].start == "/eng2/3f/cross-road"
    with pytest.raises(UnknownPlaceError):
        world.route(FRIDGE, "/eng2/9f/roof")


# ------------------------------------------------------------------ world files

GOOD = """\
name: tiny
start: /t/1f/a
user_place: /t/1f/desk
floors:
  1F: {frame: /t/1f}
  2F: {frame: /t/2f}
elevators:
  - name: lift
    stops:
      1F: /t/1f/lift
      2F: /t/2f/lift
places:
  - {symbol: /t/1f/a, name: spot A, floor: 1F, x: 0, y: 0}
  - {symbol: /t/1f/desk, name: the desk, floor: 1F, x: 1, y: 0, people: true}
  - {symbol: /t/1f/lift, name: lift 1, floor: 1F, x: 2, y: 0}
  - {symbol: /t/2f/lift, name: lift 2, floor: 2F, x: 2, y: 0}
  - {symbol: /t/2f/b, name: spot B, floor: 2F, x: 5, y: 0, aliases: [the bee]}
"""


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "world.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_a_small_world_loads_and_routes(tmp_path: Path) -> None:
    world = PlaceMap.load(_write(tmp_path, GOOD))
    assert world.name == "tiny"
    assert world.resolve("the bee").symbol == "/t/2f/b"
    assert [leg.kind for leg in world.route("/t/1f/a", "/t/2f/b")] == ["walk", "elevator", "walk"]
    assert PlaceMap.named(str(tmp_path / "world.yaml")).name == "tiny"
    assert PlaceMap.named("eng2").name == "eng2"


@pytest.mark.parametrize(
    ("old", "new", "line", "words"),
    [
        ("x: 1, y: 0, people", "x: 1, y: 0, colour: red, people", 14, "unknown key 'colour'"),
        ("{symbol: /t/2f/b, name", "{name", 17, "missing 'symbol'"),
        ("{symbol: /t/2f/b,", "{symbol: /t/1f/a,", 17, "duplicate symbol /t/1f/a"),
        ("start: /t/1f/a", "start: /t/1f/nowhere", 2, "start /t/1f/nowhere"),
        ("user_place: /t/1f/desk", "user_place: /t/1f/a", 3, "not a person's place"),
        ("      2F: /t/2f/lift", "      2F: /t/2f/gone", 11, "/t/2f/gone"),
        ("      2F: /t/2f/lift", "      2F: /t/1f/a", 11, "is on 1F, not 2F"),
        ("floor: 2F, x: 5", "floor: 5F, x: 5", 17, "floor '5F' is not declared"),
        ("x: 5, y: 0", "x: five, y: 0", 17, "'x' must be a number"),
        ("name: lift\n", "name: lift\n    name: lift\n", 9, "duplicate key 'name'"),
        ("  2F: {frame: /t/2f}", "  2F: {frame: /t/2f", 7, ""),
        ("places:\n", "places:\n   - oops\n  bad: [\n", 14, ""),
    ],
)
def test_world_file_errors_name_file_and_line(
    tmp_path: Path, old: str, new: str, line: int, words: str
) -> None:
    assert old in GOOD
    path = _write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(WorldFileError) as info:
        PlaceMap.load(path)
    message = str(info.value)
    assert message.startswith(f"{path}:{line}: "), message
    assert words in message
    assert info.value.line == line


def test_world_file_that_is_missing_or_not_a_mapping(tmp_path: Path) -> None:
    with pytest.raises(WorldFileError, match="cannot read"):
        PlaceMap.load(tmp_path / "absent.yaml")
    with pytest.raises(WorldFileError, match=r":1: the world file must be a mapping"):
        PlaceMap.load(_write(tmp_path, "- just\n- a list\n"))
    with pytest.raises(WorldFileError, match="no packaged world"):
        PlaceMap.named("atlantis")


def test_places_are_hashable_values(world: PlaceMap) -> None:
    assert len(set(world.places())) == 71
    assert world.get(DESK) == PlaceMap.default().get(DESK)


def test_a_place_described_by_what_is_near_it_or_what_it_keeps() -> None:
    """The map's positions and stores say which place a description means, or nothing."""
    home = PlaceMap.load(Path(__file__).parent.parent / "benchmarks" / "data" / "home.yaml")
    assert home.described("the cupboard", "the fridge").symbol == "/home/1f/pantry"
    assert home.described("the cupboard", "the front door") is None  # none near it
    assert home.described("the man", "the fridge") is None  # no place is a man
    assert home.described("the cupboard", "the microwave") is None  # an unknown landmark
    assert home.keeping("the cupboard", "the crisps").symbol == "/home/1f/pantry"
    assert home.keeping("the room", "the washing machine").symbol == "/home/1f/laundry"
    assert home.keeping("the cupboard", "the milk") is None  # the fridge keeps it
