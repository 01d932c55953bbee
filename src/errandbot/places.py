"""The world model: named places (map symbols) with aliases, floors, contents, and routes.

People name places the way they speak ("the fridge", "my desk", "the sandwich shop"); the robot
needs the map symbol (``/eng2/7f/room73B2-fridge-front``). ``PlaceMap.resolve`` bridges the two
with a small, predictable matcher: exact symbol, then aliases compared after normalising articles,
possessives and punctuation, then a name with a modifier left out, then light typos. When
several places fit equally well it refuses with the candidates instead of guessing, because a
robot sent to the wrong table wastes a trip.

Design decision: aliases are written by hand in the world YAML, and the ambiguity they create
("the table" for two spots at the same table, "the kitchen" on three floors) is kept and
reported. Rejected alternative: resolving by sentence-embedding similarity, which would always
return *some* place (the moon would resolve to the nearest spot) and cannot tell places apart.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import yaml

from errandbot.errors import InputError

__all__ = [
    "AmbiguousPlaceError",
    "Container",
    "Item",
    "Leg",
    "Menu",
    "Place",
    "PlaceMap",
    "UnknownPlaceError",
    "WorldFileError",
    "normalize",
]

FUZZY_CUTOFF = 0.85
"""The least difflib ratio between a spoken name and an alias that still counts as a typo."""
NEAR_M = 5.0
"""How far, in metres on one floor, a place may be from another and still be near it: a place
a step names right after a move there ("at the register" after "Go to the Subway"), or one said
to be next to a landmark ("the cupboard next to the fridge")."""

USER_VARIABLE = "@user@"

_TRADES = ("shop", "store", "cafe", "bar", "restaurant")
"""The last words of a shop's name that "the X place" stands for."""
_APOSTROPHES = re.compile(r"['\u2019`]")
_NON_ALNUM = re.compile(r"[^a-z0-9]+")
_DROPPED = frozenset({"the", "my", "your", "our", "users"})
_LEADING = frozenset({"a", "an"})
_SCAN = re.compile(r"(?P<sym>/[A-Za-z0-9_./-]+)|(?P<word>[A-Za-z0-9_'\u2019`-]+)")


# ---------------------------------------------------------------------------- data


@dataclass(frozen=True)
class Pose:
    """Where something stands in a place's frame: ``x``/``y`` metres (from the centre of the
    place's surface, for an object the person placed there), ``z`` its height (None: not said,
    on the surface), ``yaw`` degrees counter-clockwise. The one pose type of errandbot: the web's
    placements, the robot's hand-over and the ROS goals use it; JSON only where it is stored or
    sent (``to_dict``, ``from_dict``)."""

    frame: str
    x: float
    y: float
    z: float | None = None
    yaw: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """``{"frame", "x", "y", "z", "yaw"}`` (``z`` left out when not said)."""
        data: dict[str, Any] = {"frame": self.frame, "x": self.x, "y": self.y}
        if self.z is not None:
            data["z"] = self.z
        data["yaw"] = self.yaw
        return data

    @classmethod
    def from_dict(cls, data: Any) -> Pose:
        """The pose in ``data`` (other keys, such as the placed ``item``, are ignored);
        ``InputError`` unless it has a frame and numbers for x and y (and z, yaw if given)."""
        try:
            z = data.get("z")
            return cls(str(data["frame"]), float(data["x"]), float(data["y"]),
                       None if z is None else float(z), float(data.get("yaw", 0.0)))
        except (AttributeError, KeyError, TypeError, ValueError):
            raise InputError(f"not a pose (frame, x, y[, z, yaw]): {data!r}") from None


@dataclass(frozen=True)
class Item:
    """One thing that can be offered: a dish on a menu or a drink in a fridge."""

    item: str
    price: str | None = None
    description: str | None = None

    def to_dict(self) -> dict[str, str | None]:
        """The item as the plain dict the renderer, the vision stage and saved state use."""
        return {"item": self.item, "price": self.price, "description": self.description}


@dataclass(frozen=True)
class Container:
    """A closable store at a place (a fridge), with what is in it when the world starts."""

    name: str
    items: tuple[Item, ...]
    closed: bool = True


@dataclass(frozen=True)
class Menu:
    """A shop's menu board: what can be bought at a place, with prices."""

    title: str
    items: tuple[Item, ...]


@dataclass(frozen=True)
class Place:
    """One named spot of the map: where the robot stands, on which floor, and what is there.

    ``yaw`` is in degrees, counter-clockwise from the map frame's x axis. ``people`` marks a
    person's place (the reserved variable ``@user@`` may bind to one); ``person`` names who is
    usually there. ``kind`` is ``"floor"`` for symbols that only define a floor: those resolve
    by exact symbol only, never by a vague name.
    """

    symbol: str
    name: str
    floor: str
    x: float
    y: float
    yaw: float
    frame: str
    aliases: tuple[str, ...]
    people: bool = False
    menu: Menu | None = None
    container: Container | None = None
    surface: dict[str, float] | None = field(default=None, hash=False)
    person: str | None = None
    kind: str = "spot"

    def on_surface(self, x: float, y: float) -> bool:
        """Whether (``x``, ``y``) metres from the centre of this place's surface lie on it
        (False where the place has no surface or a number is not finite)."""
        if not self.surface or not (math.isfinite(x) and math.isfinite(y)):
            return False
        return abs(x) <= float(self.surface["width"]) / 2 \
            and abs(y) <= float(self.surface["depth"]) / 2


@dataclass(frozen=True)
class Leg:
    """One part of a route: a walk on one floor, or an elevator ride between two floors."""

    kind: Literal["walk", "elevator"]
    start: str
    end: str
    floor: str
    to_floor: str | None

    def to_dict(self) -> dict[str, Any]:
        """The leg as a JSON-ready dict (as it appears in ``navigate``'s ``detail["route"]``)."""
        return {
            "kind": self.kind,
            "start": self.start,
            "end": self.end,
            "floor": self.floor,
            "to_floor": self.to_floor,
        }


@dataclass(frozen=True)
class Elevator:
    """An elevator and the spot where it is boarded on each floor it serves."""

    name: str
    stops: dict[str, str] = field(hash=False)


# ---------------------------------------------------------------------------- errors


class UnknownPlaceError(InputError):
    """A name or symbol that matches no place; the message suggests a few known ones."""

    def __init__(self, name: str, suggestions: Iterable[str] = ()) -> None:
        shown = ", ".join(repr(s) for s in suggestions)
        tail = f" (known places include: {shown})" if shown else ""
        super().__init__(f"unknown place {name!r}{tail}")
        self.name = name


class AmbiguousPlaceError(InputError):
    """A name that fits several places equally well; ``candidates`` lists them."""

    def __init__(self, name: str, candidates: list[Place]) -> None:
        listed = ", ".join(f"{p.symbol} ({p.name})" for p in candidates)
        super().__init__(f"ambiguous place {name!r}: could be {listed}")
        self.name = name
        self.candidates = candidates


class WorldFileError(InputError):
    """A malformed world file; the message starts with ``file:line:``."""

    def __init__(self, source: str, line: int | None, reason: str) -> None:
        where = f"{source}:{line}" if line is not None else source
        super().__init__(f"{where}: {reason}")
        self.source = source
        self.line = line
        self.reason = reason


# ---------------------------------------------------------------------------- names


def _tokens(text: str) -> list[str]:
    """Lower-cased alphanumeric words of ``text``, apostrophes removed ("user's" -> "users")."""
    return [t for t in _NON_ALNUM.split(_APOSTROPHES.sub("", text.lower())) if t]


def _strip(tokens: list[str]) -> list[str]:
    """Drop articles and possessives that do not change which place is meant."""
    kept = [t for t in tokens if t not in _DROPPED]
    while kept and kept[0] in _LEADING:
        kept = kept[1:]
    return kept


def _plural_too(words: set[str]) -> set[str]:
    """``words`` with their plurals ("crisp" and "crisps" for "crisp")."""
    return words | {f"{w}s" for w in words} | {f"{w}es" for w in words}


def normalize(name: str) -> str:
    """How names are compared: "the User's Desk!" -> "desk", "Mini-Kitchen" -> "mini kitchen".

    Articles and the possessives my/your/our/the user's are dropped, since "my desk" and "the
    desk" mean the same spot; other possessives stay ("Nakanishi's desk" is someone else's).
    """
    return " ".join(_strip(_tokens(name)))


# ---------------------------------------------------------------------------- YAML


class _MarkedDict(dict[Any, Any]):
    """A YAML mapping that remembers its own line and the line of each key."""

    line: int = 0
    key_lines: dict[Any, int]


class _MarkedList(list[Any]):
    """A YAML sequence that remembers its line."""

    line: int = 0


_SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
"""libyaml's safe loader where PyYAML has it (the world file loads several times faster, which
is most of what ``errandbot compile`` takes), else PyYAML's own; both give nodes line marks."""


class _Loader(_SafeLoader):  # type: ignore[misc,valid-type]
    """A safe loader that keeps line numbers (for messages) and rejects duplicate keys."""


def _construct_mapping(loader: _Loader, node: yaml.MappingNode) -> _MarkedDict:
    loader.flatten_mapping(node)
    result = _MarkedDict()
    result.line = node.start_mark.line + 1
    result.key_lines = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in result:
            raise yaml.MarkedYAMLError(
                problem=f"duplicate key {key!r}", problem_mark=key_node.start_mark
            )
        result[key] = loader.construct_object(value_node, deep=True)
        result.key_lines[key] = key_node.start_mark.line + 1
    return result


def _construct_sequence(loader: _Loader, node: yaml.SequenceNode) -> _MarkedList:
    result = _MarkedList(loader.construct_sequence(node, deep=True))
    result.line = node.start_mark.line + 1
    return result


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)

_TOP_KEYS = {"name", "start", "user_place", "floors", "elevators", "places"}
_PLACE_KEYS = {
    "symbol",
    "name",
    "floor",
    "x",
    "y",
    "yaw",
    "frame",
    "aliases",
    "people",
    "person",
    "menu",
    "container",
    "surface",
    "kind",
}
_ITEM_KEYS = {"item", "price", "description"}
_SURFACE_KEYS = {"width", "depth", "height"}


class _Parser:
    """Turns the YAML text of a world into places, checking every field with its line."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, line: int | None, reason: str) -> WorldFileError:
        return WorldFileError(self.source, line, reason)

    def line_of(self, data: Any, key: Any = None) -> int | None:
        if isinstance(data, _MarkedDict):
            if key is not None and key in data.key_lines:
                return data.key_lines[key]
            return data.line
        if isinstance(data, _MarkedList):
            return data.line
        return None

    def mapping(self, data: Any, what: str, keys: set[str], line: int | None) -> _MarkedDict:
        if not isinstance(data, _MarkedDict):
            raise self.fail(line, f"{what} must be a mapping")
        for key in data:
            if key not in keys:
                allowed = ", ".join(sorted(keys))
                raise self.fail(
                    self.line_of(data, key), f"unknown key {key!r} in {what} (allowed: {allowed})"
                )
        return data

    def text(self, data: _MarkedDict, key: str, what: str, required: bool = True) -> str | None:
        if key not in data or data[key] is None:
            if required:
                raise self.fail(data.line, f"{what}: missing {key!r}")
            return None
        value = data[key]
        if not isinstance(value, str) or not value.strip():
            raise self.fail(self.line_of(data, key), f"{what}: {key!r} must be a non-empty string")
        return value.strip()

    def number(self, data: _MarkedDict, key: str, what: str, default: float | None) -> float:
        if key not in data:
            if default is None:
                raise self.fail(data.line, f"{what}: missing {key!r}")
            return default
        value = data[key]
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(self.line_of(data, key), f"{what}: {key!r} must be a number")
        return float(value)

    def flag(self, data: _MarkedDict, key: str, what: str, default: bool) -> bool:
        if key not in data:
            return default
        value = data[key]
        if not isinstance(value, bool):
            raise self.fail(self.line_of(data, key), f"{what}: {key!r} must be true or false")
        return value

    def items(self, data: Any, what: str, line: int | None) -> tuple[Item, ...]:
        if not isinstance(data, list):
            raise self.fail(line, f"{what}: 'items' must be a list")
        items: list[Item] = []
        for entry in data:
            if isinstance(entry, str) and entry.strip():
                items.append(Item(item=entry.strip()))
                continue
            entry = self.mapping(entry, f"an item of {what}", _ITEM_KEYS, self.line_of(data))
            label = f"an item of {what}"
            name = self.text(entry, "item", label)
            assert name is not None
            items.append(
                Item(
                    item=name,
                    price=self.text(entry, "price", f"{what} item {name!r}", required=False),
                    description=self.text(
                        entry, "description", f"{what} item {name!r}", required=False
                    ),
                )
            )
        return tuple(items)

    def place(
        self, data: Any, floors: dict[str, str] | None, world: str, line: int | None
    ) -> Place:
        label = "a place"
        if isinstance(data, dict) and isinstance(data.get("symbol"), str):
            label = f"place {data['symbol']}"
        data = self.mapping(data, label, _PLACE_KEYS, line)
        symbol = self.text(data, "symbol", "a place")
        assert symbol is not None
        what = f"place {symbol}"
        floor = self.text(data, "floor", what)
        assert floor is not None
        if floors is not None and floor not in floors:
            raise self.fail(
                self.line_of(data, "floor"),
                f"{what}: floor {floor!r} is not declared under 'floors' ({', '.join(floors)})",
            )
        name = self.text(data, "name", what, required=False) or symbol.rsplit("/", 1)[-1]
        frame = self.text(data, "frame", what, required=False)
        if frame is None:
            frame = floors[floor] if floors is not None else f"/{world}/{floor.lower()}"
        aliases_raw = data.get("aliases", [])
        if not isinstance(aliases_raw, list) or not all(
            isinstance(a, str) and a.strip() for a in aliases_raw
        ):
            raise self.fail(
                self.line_of(data, "aliases"), f"{what}: 'aliases' must be a list of names"
            )
        kind = self.text(data, "kind", what, required=False) or "spot"
        if kind not in ("spot", "floor"):
            raise self.fail(self.line_of(data, "kind"), f"{what}: 'kind' must be spot or floor")
        menu = None
        if "menu" in data:
            raw = self.mapping(
                data["menu"],
                f"the menu of {symbol}",
                {"title", "items"},
                self.line_of(data, "menu"),
            )
            title = self.text(raw, "title", f"the menu of {symbol}")
            assert title is not None
            menu = Menu(
                title=title,
                items=self.items(
                    raw.get("items"), f"the menu of {symbol}", self.line_of(raw, "items")
                ),
            )
        container = None
        if "container" in data:
            raw = self.mapping(
                data["container"],
                f"the container of {symbol}",
                {"name", "closed", "items"},
                self.line_of(data, "container"),
            )
            cname = self.text(raw, "name", f"the container of {symbol}")
            assert cname is not None
            container = Container(
                name=cname,
                items=self.items(
                    raw.get("items", []), f"the container of {symbol}", self.line_of(raw, "items")
                ),
                closed=self.flag(raw, "closed", f"the container of {symbol}", True),
            )
        surface = None
        if "surface" in data:
            raw = self.mapping(
                data["surface"],
                f"the surface of {symbol}",
                _SURFACE_KEYS,
                self.line_of(data, "surface"),
            )
            surface = {
                key: self.number(raw, key, f"the surface of {symbol}", None)
                for key in ("width", "depth", "height")
            }
        return Place(
            symbol=symbol,
            name=name,
            floor=floor,
            x=self.number(data, "x", what, None),
            y=self.number(data, "y", what, None),
            yaw=self.number(data, "yaw", what, 0.0),
            frame=frame,
            aliases=tuple(a.strip() for a in aliases_raw),
            people=self.flag(data, "people", what, False),
            menu=menu,
            container=container,
            surface=surface,
            person=self.text(data, "person", what, required=False),
            kind=kind,
        )

    def world(self, text: str) -> PlaceMap:
        try:
            data = yaml.load(text, Loader=_Loader)  # _Loader is a SafeLoader
        except yaml.MarkedYAMLError as exc:
            mark = exc.problem_mark or exc.context_mark
            line = mark.line + 1 if mark is not None else None
            raise self.fail(line, str(exc.problem or exc.context or "invalid YAML")) from None
        except yaml.YAMLError as exc:
            raise self.fail(None, f"invalid YAML: {exc}") from None
        top = self.mapping(data, "the world file", _TOP_KEYS, 1)
        world = self.text(top, "name", "the world file", required=False) or Path(self.source).stem
        floors: dict[str, str] | None = None
        if "floors" in top:
            raw = top["floors"]
            if not isinstance(raw, _MarkedDict) or not raw:
                raise self.fail(
                    self.line_of(top, "floors"), "'floors' must map floor names to {frame: ...}"
                )
            floors = {}
            for floor, spec in raw.items():
                spec = self.mapping(spec, f"floor {floor}", {"frame"}, self.line_of(raw, floor))
                floors[str(floor)] = self.text(spec, "frame", f"floor {floor}") or ""
        raw_places = top.get("places")
        if not isinstance(raw_places, list) or not raw_places:
            raise self.fail(self.line_of(top, "places"), "'places' must be a non-empty list")
        places: dict[str, Place] = {}
        lines: dict[str, int | None] = {}
        for entry in raw_places:
            line = self.line_of(entry) or self.line_of(raw_places)
            place = self.place(entry, floors, world, line)
            if place.symbol in places:
                raise self.fail(
                    line,
                    f"duplicate symbol {place.symbol} (first defined on line "
                    f"{lines[place.symbol]})",
                )
            places[place.symbol] = place
            lines[place.symbol] = line
        elevators: list[Elevator] = []
        raw_elevators = top.get("elevators", [])
        if not isinstance(raw_elevators, list):
            raise self.fail(self.line_of(top, "elevators"), "'elevators' must be a list")
        for entry in raw_elevators:
            entry = self.mapping(
                entry,
                "an elevator",
                {"name", "stops"},
                self.line_of(entry) or self.line_of(raw_elevators),
            )
            ename = self.text(entry, "name", "an elevator", required=False) or "elevator"
            stops_raw = entry.get("stops")
            if not isinstance(stops_raw, _MarkedDict) or len(stops_raw) < 2:
                raise self.fail(
                    self.line_of(entry, "stops"),
                    f"elevator {ename!r}: 'stops' must map at least two floors to spots",
                )
            stops: dict[str, str] = {}
            for floor, spot in stops_raw.items():
                line = self.line_of(stops_raw, floor)
                if not isinstance(spot, str) or spot not in places:
                    raise self.fail(
                        line, f"elevator {ename!r}: stop {spot!r} on {floor} is not a defined place"
                    )
                if places[spot].floor != str(floor):
                    raise self.fail(
                        line,
                        f"elevator {ename!r}: stop {spot} is on {places[spot].floor}, not {floor}",
                    )
                stops[str(floor)] = spot
            elevators.append(Elevator(name=ename, stops=stops))
        start = self.text(top, "start", "the world file")
        user_place = self.text(top, "user_place", "the world file")
        assert start is not None and user_place is not None
        for key, symbol in (("start", start), ("user_place", user_place)):
            if symbol not in places:
                raise self.fail(self.line_of(top, key), f"{key} {symbol} is not a defined place")
        if not places[user_place].people:
            raise self.fail(
                self.line_of(top, "user_place"),
                f"user_place {user_place} is not a person's place (set people: true on it)",
            )
        return PlaceMap(
            name=world,
            places=list(places.values()),
            start=start,
            user_place=user_place,
            elevators=elevators,
            source=self.source,
        )


# ---------------------------------------------------------------------------- the map


_ORDINAL_FLOOR = re.compile(r"\b(?P<n>\d{1,2})(?:st|nd|rd|th)\s+floor\b|\bfloor\s+(?P<m>\d{1,2})\b")
"""A floor said by its number ("the 7th floor", "floor 7"): the map's "7F"."""


def _within(part: Place, whole: Place) -> bool:
    """Whether one of ``part``'s names places it in ``whole`` ("the table in the living
    room" is in the living room)."""
    names = {normalize(n) for n in (whole.name, *whole.aliases)} - {""}
    return any(re.search(rf"\b(?:in|inside|of)\s+(?:the\s+)?{re.escape(n)}\b", alias.lower())
               for alias in (part.name, *part.aliases) for n in names)


def _codes(text: str) -> list[str]:
    """The words of ``text`` with digits in them: a room's or a floor's code ("73a2", "7f")."""
    return [word for word in text.split() if any(ch.isdigit() for ch in word)]


class PlaceMap:
    """The places of one world, with name resolution and routes between them."""

    def __init__(
        self,
        *,
        name: str,
        places: list[Place],
        start: str,
        user_place: str,
        elevators: list[Elevator] | None = None,
        source: str = "<memory>",
    ) -> None:
        self.name = name
        self.start = start
        self.user_place = user_place
        self.elevators = list(elevators or [])
        self.source = source
        self._places = {p.symbol: p for p in places}
        self._lower = {p.symbol.lower(): p.symbol for p in places}
        self._index: dict[str, list[str]] = {}
        for place in places:
            if place.kind == "floor":
                continue
            tail = place.symbol.rstrip("/").rsplit("/", 1)[-1]
            for label in (place.name, *place.aliases, tail):
                key = normalize(label)
                if key and place.symbol not in self._index.setdefault(key, []):
                    self._index[key].append(place.symbol)
        self._phrases = {tuple(key.split()): syms for key, syms in self._index.items()}
        self._longest = max((len(k) for k in self._phrases), default=0)

    @classmethod
    def load(cls, path: str | Path) -> PlaceMap:
        """Read a world YAML file; any problem is a ``WorldFileError`` naming file and line."""
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise WorldFileError(str(path), None, f"cannot read: {exc.strerror}") from None
        except UnicodeDecodeError as exc:
            raise WorldFileError(str(path), None, "not UTF-8 text (byte "
                                 f"0x{exc.object[exc.start]:02x} at offset {exc.start})") from None
        return _Parser(str(path)).world(text)

    @classmethod
    def default(cls) -> PlaceMap:
        """The packaged world: JSK Engineering Building 2 (``data/eng2.yaml``)."""
        return cls.named("eng2")

    @classmethod
    def named(cls, name_or_path: str) -> PlaceMap:
        """A packaged world by name ("eng2"), or else a world file by path."""
        resource = resources.files("errandbot").joinpath("data", f"{name_or_path}.yaml")
        if "/" not in name_or_path and resource.is_file():
            return _Parser(f"{name_or_path}.yaml").world(resource.read_text(encoding="utf-8"))
        path = Path(name_or_path)
        if not path.exists():
            raise WorldFileError(
                name_or_path, None, "no packaged world by that name (try 'eng2') and no such file"
            )
        return cls.load(path)

    # -------------------------------------------------------------- lookup

    def places(self) -> list[Place]:
        """Every place, in the order of the world file."""
        return list(self._places.values())

    def floors(self) -> list[str]:
        """The floors that have places, in the order they first appear."""
        return list(dict.fromkeys(p.floor for p in self._places.values()))

    def get(self, symbol: str) -> Place:
        """The place with exactly this symbol (case-insensitive); else ``UnknownPlaceError``."""
        found = self._places.get(symbol) or self._places.get(self._lower.get(symbol.lower(), ""))
        if found is None:
            raise UnknownPlaceError(symbol, self._suggest(symbol))
        return found

    def people_places(self) -> list[Place]:
        """The places marked as a person's place (where ``@user@`` may bind)."""
        return [p for p in self._places.values() if p.people]

    def resolve(self, name: str, floor: str | None = None) -> Place:
        """The one place a person means by ``name``; ``floor`` breaks ties between floors.

        Order: ``@user@`` (the user's place), exact symbol, normalised name or alias, a name
        said with a modifier dropped, then a light typo (difflib ratio >= 0.85).
        Several equally good: ``AmbiguousPlaceError``.
        """
        said = name.strip()
        if said == USER_VARIABLE:
            return self._places[self.user_place]
        exact = self._lower.get(said.lower())
        if exact is not None:
            return self._places[exact]
        key = normalize(said)
        if not key:
            raise UnknownPlaceError(name, self._suggest(name))
        symbols = self._index.get(key)
        floored = _ORDINAL_FLOOR.sub(lambda m: f"{m['n'] or m['m']}f", key)
        if symbols is None and floored != key:  # "the 7th floor elevator hall": the 7F one
            symbols = self._index.get(floored) or self._shortened(floored)
            key = floored
        if symbols is None or not symbols:
            symbols = self._shortened(key) or self._establishment(key) or self._fuzzy(key)
        if not symbols:
            raise UnknownPlaceError(name, self._suggest(name))
        candidates = [self._places[s] for s in symbols]
        if len(candidates) > 1 and floor is not None:
            same_floor = [p for p in candidates if p.floor.lower() == floor.lower()]
            if len(same_floor) == 1:
                return same_floor[0]
        if len(candidates) > 1:
            raise AmbiguousPlaceError(name, candidates)
        return candidates[0]

    def _shortened(self, key: str) -> list[str]:
        """Places whose name is ``key`` with a word or two more before its last ("the
        non-burnable bin" for "the non-burnable garbage bin"), the fewest more first: people
        drop a modifier, never the noun the name ends with, so the last word must be the same."""
        said = key.split()
        if len(said) < 2:
            return []
        found: dict[int, list[str]] = {}
        for alias, symbols in self._index.items():
            words = alias.split()
            if words[-1] != said[-1] or not len(said) < len(words) <= len(said) + 2:
                continue
            rest = iter(words)
            if all(word in rest for word in said):
                more = found.setdefault(len(words) - len(said), [])
                more.extend(s for s in symbols if s not in more)
        return found[min(found)] if found else []

    def _establishment(self, key: str) -> list[str]:
        """The shop meant by "the X place" ("the sandwich place", "the coffee place"): in
        English a place named by what it sells is that trade's shop, here the place called "the
        X shop", "X store", "X cafe" or "X bar"."""
        said = key.split()
        if len(said) < 2 or said[-1] != "place":
            return []
        found: list[str] = []
        for trade in _TRADES:
            named = " ".join((*said[:-1], trade))
            for symbol in self._index.get(named) or self._shortened(named):
                if symbol not in found:
                    found.append(symbol)
        return found

    def _fuzzy(self, key: str) -> list[str]:
        """Places a light typo away from ``key``; never one whose numbers differ ("room 74A2"
        is not room 73A2, nor "31B" 31A: a slip in a room's code names another room), nor one
        that is ``key`` with a word more or less ("the TV desk in 73B2" is not "the desk in
        73B2": a word said is no slip)."""
        best = 0.0
        found: list[str] = []
        matcher = difflib.SequenceMatcher(None, "", key)
        codes = _codes(key)
        said = set(key.split())
        for alias, symbols in self._index.items():
            if _codes(alias) != codes:
                continue
            words = set(alias.split())
            if words < said or said < words:
                continue
            matcher.set_seq1(alias)
            if matcher.real_quick_ratio() < FUZZY_CUTOFF or matcher.quick_ratio() < FUZZY_CUTOFF:
                continue
            ratio = matcher.ratio()
            if ratio < FUZZY_CUTOFF or ratio < best - 1e-9:
                continue
            if ratio > best + 1e-9:
                best, found = ratio, []
            found.extend(s for s in symbols if s not in found)
        return found

    def _suggest(self, name: str, count: int = 4) -> list[str]:
        """Names of the places closest to ``name``, topped up with places that hold things."""
        key = normalize(name)
        score: dict[str, float] = {}
        for alias, symbols in self._index.items():
            ratio = difflib.SequenceMatcher(None, key, alias).ratio() if key else 0.0
            for symbol in symbols:
                score[symbol] = max(score.get(symbol, 0.0), ratio)
        ranked = sorted((s for s in score if score[s] >= 0.6), key=lambda s: -score[s])
        places = self._places.values()
        notable = [
            *(p.symbol for p in places if p.menu or p.container),
            self.user_place,
            *(p.symbol for p in places if p.people),
        ]
        chosen = list(dict.fromkeys([*ranked[:count], *notable]))[:count]
        return [self._places[s].name for s in chosen]

    def described(self, head: str, landmark: str) -> Place | None:
        """The one place a person means by "``head`` next to ``landmark``" ("the cupboard next
        to the fridge": the pantry, whose names say cupboard, 2.6 m from the fridge): of the
        places whose names hold the last word of ``head``, the nearest to the landmark on its
        floor, within ``NEAR_M`` and nearer than any other by a metre; else None (an unknown
        landmark, nothing near, two as near). The map's positions decide, never a guess."""
        try:
            mark = self.resolve(landmark)
        except InputError:
            return None
        noun = _tokens(head)[-1:]
        # the room a landmark is in is not next to it: "the printer in 73A3" is in room 73A3
        inside = {c for n in (mark.name, *mark.aliases) for c in _codes(" ".join(_tokens(n)))
                  if c.lower() != mark.floor.lower()}
        near = sorted(
            (math.hypot(p.x - mark.x, p.y - mark.y), p.symbol) for p in self._places.values()
            if p.kind != "floor" and p.symbol != mark.symbol and p.floor == mark.floor
            and noun and any(noun[0] in _tokens(n) for n in (p.name, *p.aliases))
            and not inside & set(_codes(" ".join(_tokens(p.name))))
            and not _within(p, mark) and not _within(mark, p))
        if not near or near[0][0] > NEAR_M or (len(near) > 1 and near[1][0] - near[0][0] < 1.0):
            return None
        return self._places[near[0][1]]

    def keeping(self, head: str, what: str) -> Place | None:
        """The one place a person means by "``head`` where we keep ``what``" or "``head`` with
        ``what``" ("the cupboard where we keep the crisps": the pantry, whose store holds Salted
        Crisps; "the room with the washing machine": the laundry room): of the places whose
        names hold the last word of ``head``, the one whose store or names hold every word of
        ``what``; else None."""
        noun = _tokens(head)[-1:]
        want = set(_strip(_tokens(what)))
        if not noun or not want:
            return None
        found = []
        for place in self._places.values():
            names = [set(_tokens(n)) for n in (place.name, *place.aliases)]
            if place.kind == "floor" or not any(noun[0] in n for n in names):
                continue
            store = place.container or place.menu
            items = [set(_tokens(f"{i.item} {i.description or ''}")) for i in store.items] \
                if store is not None else []
            if any(want <= _plural_too(n) for n in [*names, *items]):
                found.append(place)
        return found[0] if len(found) == 1 else None

    def named_exactly(self, name: str) -> str | None:
        """The symbol of the one place whose name or alias is ``name`` (normalised), else
        None: no typo tolerance, no shortening, no guess among several."""
        symbols = {p.symbol for p in self._places.values() if p.kind != "floor" and
                   normalize(name) in {normalize(n) for n in (p.name, *p.aliases)}}
        return symbols.pop() if len(symbols) == 1 else None

    def mentions(self, text: str) -> list[Place]:
        """Places named anywhere in a free sentence, in order (longest alias wins, whole words).

        An ambiguous phrase ("the table") contributes all its candidates at that position.
        """
        return [place for group in self.mention_groups(text) for place in group]

    def mention_groups(self, text: str) -> list[list[Place]]:
        """The place phrases of a free sentence, in order, each as the places it may name (one,
        or the candidates of an ambiguous phrase)."""
        tokens: list[str | tuple[str]] = []
        for match in _SCAN.finditer(text):
            if match.group("sym"):
                symbol = self._lower.get(match.group("sym").rstrip(".").lower())
                if symbol is not None:
                    tokens.append((symbol,))
                    continue
            tokens.extend(t for t in _tokens(match.group(0)) if t not in _DROPPED)
        found: list[list[Place]] = []
        i = 0
        while i < len(tokens):
            token = tokens[i]
            if isinstance(token, tuple):
                found.append([self._places[token[0]]])
                i += 1
                continue
            for length in range(min(self._longest, len(tokens) - i), 0, -1):
                window = tokens[i : i + length]
                if any(isinstance(t, tuple) for t in window):
                    continue
                symbols = self._phrases.get(tuple(str(t) for t in window))
                if symbols:
                    found.append([self._places[s] for s in symbols])
                    i += length
                    break
            else:
                i += 1
        return found

    # -------------------------------------------------------------- routes

    def route(self, start: str, end: str) -> list[Leg]:
        """The legs from ``start`` to ``end`` (symbols): a walk, or walk-elevator-walk.

        Going nowhere (``start == end``) is no legs. Floors that no elevator connects are an
        ``InputError``.
        """
        a, b = self.get(start), self.get(end)
        if a.symbol == b.symbol:
            return []
        if a.floor == b.floor:
            return [Leg("walk", a.symbol, b.symbol, a.floor, None)]
        for elevator in self.elevators:
            if a.floor in elevator.stops and b.floor in elevator.stops:
                board, leave = elevator.stops[a.floor], elevator.stops[b.floor]
                legs: list[Leg] = []
                if a.symbol != board:
                    legs.append(Leg("walk", a.symbol, board, a.floor, None))
                legs.append(Leg("elevator", board, leave, a.floor, b.floor))
                if leave != b.symbol:
                    legs.append(Leg("walk", leave, b.symbol, b.floor, None))
                return legs
        raise InputError(f"no elevator connects {a.floor} and {b.floor} (from {start} to {end})")
