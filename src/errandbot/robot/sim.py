"""A simulated robot in a ``PlaceMap`` world: it moves, opens the fridge, picks, buys, hands over.

The simulation is small but honest about physics the runtime must respect: a closed fridge
hides its drinks, a picked drink is gone from the fridge, hands hold one thing, a shop sells
only what is on its menu, and ``capture()`` returns a rendered picture (not the world's data),
so the vision stage has to read it like a camera image.

Design decision: the action log is the idempotency store. An action called with a ``key``
already logged as done is not carried out again; the logged result is returned with
``replayed: True``, and the log travels inside ``state()`` so a resumed run keeps that memory.
Rejected alternative: a separate set of finished keys, which would need its own persistence and
could drift from the log that reports what the robot actually did.
"""

from __future__ import annotations

import copy
import os
import re
import time
import zlib
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from PIL import Image

from errandbot import lexicon
from errandbot.errors import InputError, RobotError
from errandbot.places import Item, Place, PlaceMap, Pose, normalize
from errandbot.robot.base import ActionResult
from errandbot.robot.common import ActionLog, route_floors

if TYPE_CHECKING:
    from errandbot.robot.base import Robot

__all__ = ["SimRobot", "STEP_DELAY_ENV"]

STEP_DELAY_ENV = "ERRANDBOT_SIM_STEP_DELAY"
"""Environment variable: seconds every simulated action takes (default 0)."""

_PEOPLE_WORDS = lexicon.PERSON_NOUNS | lexicon.PERSON_DESCRIPTIONS | lexicon.FIRST_PERSON
"""Words that make a sought thing a person (the lexicon's, as the planner and compiler read)."""
_WORDS = re.compile(r"[a-z0-9]+")


def _step_delay_from_env() -> float:
    raw = os.environ.get(STEP_DELAY_ENV, "").strip()
    if not raw:
        return 0.0
    try:
        value = float(raw)
    except ValueError:
        raise InputError(f"{STEP_DELAY_ENV}={raw!r}: expected seconds, e.g. 0.5") from None
    if value < 0:
        raise InputError(f"{STEP_DELAY_ENV}={raw!r}: must not be negative")
    return value


def _words(text: str) -> list[str]:
    return _WORDS.findall(text.casefold().replace("'", "").replace("\u2019", ""))


def _contains(outer: list[str], inner: list[str]) -> bool:
    """Whether ``inner`` occurs as a contiguous run of words in ``outer``."""
    n = len(inner)
    return n > 0 and any(outer[i : i + n] == inner for i in range(len(outer) - n + 1))


def match_items(query: str, names: list[str]) -> list[str]:
    """Names that ``query`` refers to: an exact name, else whole-word overlap, else substring.

    "green tea" finds "Oi Ocha Green Tea"; "a can of Boss Coffee" finds "Boss Coffee"; "coffee"
    finds every coffee (the caller reports that as ambiguous).
    """
    q = query.strip().casefold()
    if not q:
        return []
    exact = [n for n in names if n.casefold() == q]
    if exact:
        return exact[:1]
    qw = _words(q)
    by_words = [n for n in names if _contains(_words(n), qw) or _contains(qw, _words(n))]
    if by_words:
        return list(dict.fromkeys(by_words))
    return list(dict.fromkeys(n for n in names if q in n.casefold()))


class SimRobot:
    """A ``Robot`` that acts in a simulated ``PlaceMap`` world and renders what it sees."""

    def __init__(
        self, world: PlaceMap, start: str | None = None, step_delay: float | None = None,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        """A robot at ``start`` (default: the world's start) whose every action lasts
        ``step_delay`` seconds (default: ``ERRANDBOT_SIM_STEP_DELAY``, else 0), waited with
        ``sleep``."""
        self.world = world
        self.sleep = sleep
        self.step_delay = _step_delay_from_env() if step_delay is None else float(step_delay)
        if self.step_delay < 0:
            raise InputError("step_delay must not be negative")
        self._location = world.get(start or world.start).symbol
        self._holding: dict[str, str | None] | None = None
        self._containers: dict[str, dict[str, Any]] = {
            p.symbol: {
                "closed": p.container.closed,
                "items": [i.to_dict() for i in p.container.items],
            }
            for p in world.places()
            if p.container is not None
        }
        self._placed: dict[str, list[dict[str, Any]]] = {}
        self.log = ActionLog()
        self.last_view: dict[str, Any] = {}
        self.connected = False

    # ------------------------------------------------------------------ state

    def connect(self) -> None:
        """Start the simulation (nothing to open); actions before this fail."""
        self.connected = True

    def location(self) -> str:
        """The symbol of the place the robot is at."""
        return self._location

    @property
    def holding(self) -> str | None:
        """The name of what the robot holds, or None when its hands are empty."""
        return self._holding["item"] if self._holding else None

    def container_items(self, symbol: str | None = None) -> list[str]:
        """What is in the container at ``symbol`` (default: here) now, open or closed."""
        box = self._containers.get(symbol or self._location)
        return [i["item"] for i in box["items"]] if box else []

    def state(self) -> dict[str, Any]:
        """Everything needed to resume later, as JSON-ready data."""
        return copy.deepcopy(
            {
                "world": self.world.name,
                "location": self._location,
                "holding": self._holding,
                "containers": self._containers,
                "placed": self._placed,
                "log": self.log,
            }
        )

    @classmethod
    def from_state(
        cls, world: PlaceMap, state: dict[str, Any], step_delay: float | None = None
    ) -> SimRobot:
        """A robot in the saved ``state`` (from ``state()``); call ``connect()`` before acting."""
        if state.get("world") != world.name:
            raise InputError(
                f"saved robot state is for world {state.get('world')!r}, not {world.name!r}"
            )
        try:
            robot = cls(world, start=state["location"], step_delay=step_delay)
            holding = state.get("holding")
            if isinstance(holding, str):
                holding = {"item": holding, "price": None, "description": None}
            robot._holding = copy.deepcopy(holding)
            for symbol, box in state.get("containers", {}).items():
                if symbol not in robot._containers:
                    raise InputError(f"saved robot state: no container at {symbol}")
                robot._containers[symbol] = {
                    "closed": bool(box["closed"]),
                    "items": [dict(i) for i in box["items"]],
                }
            for symbol in state.get("placed", {}):
                world.get(symbol)
            robot._placed = copy.deepcopy(state.get("placed", {}))
            robot.log = ActionLog(state.get("log", []))
        except (KeyError, TypeError) as exc:
            raise InputError(f"saved robot state is incomplete: {exc}") from None
        return robot

    def cancel(self) -> int:
        """Stop what the robot is doing: a simulated action ends before its call returns, so
        nothing is ever in flight to stop (0)."""
        return 0

    # ------------------------------------------------------------------ machinery

    def _here(self) -> Place:
        return self.world.get(self._location)

    def _act(
        self, action: str, args: dict[str, Any], key: str | None, body: Callable[[], ActionResult]
    ) -> ActionResult:
        """Run one action once: replay a finished key, sleep the step delay, log the outcome."""
        if not self.connected:
            return ActionResult(False, error=f"{action}: robot not connected (call connect())")
        replayed = self.log.replay(action, key)
        if replayed is not None:
            return replayed
        at = self._location
        if self.step_delay:
            self.sleep(self.step_delay)
        result = body()
        self.log.record(action, args, key, at, result)
        return result

    def _refers_to_container(self, place: Place, target: str | None) -> bool:
        if target is None:
            return True
        assert place.container is not None
        said = normalize(target)
        names = {normalize(n) for n in (place.container.name, place.name, *place.aliases)}
        return said in names or _contains(_words(said), _words(place.container.name))

    # ------------------------------------------------------------------ actions

    def navigate(self, symbol: str, key: str | None = None) -> ActionResult:
        """Go to the place ``symbol``; the detail lists the route legs and floors passed."""

        def body() -> ActionResult:
            try:
                target = self.world.get(symbol)
                legs = self.world.route(self._location, target.symbol)
            except InputError as exc:
                return ActionResult(False, error=str(exc))
            start = self._location
            floors = route_floors(self.world.get(start).floor, legs)
            self._location = target.symbol
            return ActionResult(
                True,
                {
                    "from": start,
                    "to": target.symbol,
                    "route": [leg.to_dict() for leg in legs],
                    "floors": floors,
                },
            )

        return self._act("navigate", {"symbol": symbol}, key, body)

    def capture(self, view: str | None = None) -> Image.Image:
        """A rendered picture of what is in front: the menu board, the fridge, or a plain scene.

        ``view`` chooses between a menu and a container when a place has both. The items shown
        are kept in ``last_view`` (a closed fridge shows none).
        """
        if not self.connected:
            raise RobotError("capture: robot not connected (call connect())")
        try:
            from errandbot.robot import scenes
        except ImportError as exc:  # pragma: no cover - scenes ships with the package
            raise RobotError(f"capture: scene renderer unavailable ({exc})") from None
        place = self._here()
        seed = zlib.crc32(place.symbol.encode("utf-8"))
        box = self._containers.get(place.symbol)
        wants_menu = (
            place.menu is not None
            and view is not None
            and bool(
                set(_words(view)) & ({"menu", "board", "shop"} | set(_words(place.menu.title)))
            )
        )
        if place.menu is not None and (box is None or wants_menu):
            items = [i.to_dict() for i in place.menu.items]
            image = scenes.render_menu(place.menu.title, items, seed=seed)
            self.last_view = {
                "place": place.symbol,
                "kind": "menu",
                "title": place.menu.title,
                "items": items,
                "open": True,
            }
        elif box is not None:
            is_open = not box["closed"]
            items = copy.deepcopy(box["items"]) if is_open else []
            image = scenes.render_fridge(items, open=is_open, seed=seed)
            self.last_view = {
                "place": place.symbol,
                "kind": "fridge",
                "items": items,
                "open": is_open,
            }
        else:
            image = scenes.render_blank(None, seed=seed)
            self.last_view = {"place": place.symbol, "kind": "blank", "items": [], "open": True}
        seen = {"kind": self.last_view["kind"],
                "items": [i["item"] for i in self.last_view["items"]]}
        self.log.record("capture", {"view": view}, None, place.symbol, ActionResult(True, seen))
        return image

    def _open_or_close(self, action: str, target: str | None, key: str | None) -> ActionResult:
        closing = action == "close"

        def body() -> ActionResult:
            place = self._here()
            box = self._containers.get(place.symbol)
            if place.container is None or box is None:
                what = f" {target!r}" if target else ""
                return ActionResult(False, error=f"nothing{what} to {action} at {place.name}")
            if not self._refers_to_container(place, target):
                return ActionResult(
                    False,
                    error=f"no {target!r} to {action} at {place.name} "
                    f"(there is the {place.container.name})",
                )
            was = bool(box["closed"]) == closing
            box["closed"] = closing
            return ActionResult(
                True, {"container": place.container.name, "at": place.symbol, "already": was}
            )

        return self._act(action, {"target": target}, key, body)

    def open(self, target: str | None = None, key: str | None = None) -> ActionResult:
        """Open the container here (the fridge); fails where there is none."""
        return self._open_or_close("open", target, key)

    def close(self, target: str | None = None, key: str | None = None) -> ActionResult:
        """Close the container here."""
        return self._open_or_close("close", target, key)

    def pick(self, item: str, key: str | None = None) -> ActionResult:
        """Take ``item`` from the open container here (or from where it was put down)."""

        def body() -> ActionResult:
            place = self._here()
            if self._holding is not None:
                return ActionResult(False, error=f"hands full: already holding {self.holding}")
            box = self._containers.get(place.symbol)
            placed = self._placed.get(place.symbol, [])
            sources: list[tuple[str, list[dict[str, str | None]]]] = []
            if box is not None and not box["closed"]:
                sources.append(
                    (str(place.container.name if place.container else "container"), box["items"])
                )
            if placed:
                sources.append((place.name, placed))
            names = [str(i["item"]) for _, items in sources for i in items]
            found = match_items(item, names)
            if not found:
                if box is not None and box["closed"] and place.container is not None:
                    return ActionResult(
                        False, error=f"the {place.container.name} is closed: open it first"
                    )
                if not sources:
                    return ActionResult(False, error=f"there is nothing to pick at {place.name}")
                listing = ", ".join(names) or "nothing"
                where = " or ".join(name for name, _ in sources)
                return ActionResult(
                    False, error=f"no {item!r} in the {where} (there is: {listing})"
                )
            if len(found) > 1:
                return ActionResult(
                    False, error=f"{item!r} matches several items: {', '.join(found)}"
                )
            for source, items in sources:
                for index, entry in enumerate(items):
                    if entry["item"] == found[0]:
                        self._holding = dict(items.pop(index))
                        self._holding.pop("pose", None)   # where it stood: no longer
                        self._holding.pop("bought_at", None)  # no longer in the shop's bag
                        if place.symbol in self._placed and not self._placed[place.symbol]:
                            del self._placed[place.symbol]
                        return ActionResult(
                            True,
                            {
                                "item": found[0],
                                "from": source,
                                "at": place.symbol,
                                "description": self._holding.get("description"),
                            },
                        )
            raise AssertionError("matched item vanished")  # pragma: no cover

        return self._act("pick", {"item": item}, key, body)

    def place(self, target: str | None = None, item: str | None = None,
              key: str | None = None) -> ActionResult:
        """Put down what is held: into the open container if named, else on the spot."""
        wanted = item

        def body() -> ActionResult:
            place = self._here()
            if self._holding is None:
                return ActionResult(False, error="nothing to place: the robot holds nothing")
            held = str(self._holding["item"])
            if wanted is not None and not match_items(wanted, [held]):
                return ActionResult(
                    False, error=f"cannot place {wanted!r}: the robot holds {held!r}"
                )
            box = self._containers.get(place.symbol)
            if (
                target is not None
                and box is not None
                and place.container is not None
                and self._refers_to_container(place, target)
            ):
                if box["closed"]:
                    return ActionResult(
                        False, error=f"the {place.container.name} is closed: open it first"
                    )
                box["items"].append(self._holding)
                on = place.container.name
            else:
                self._placed.setdefault(place.symbol, []).append(self._holding)
                on = target or place.name
            item = self._holding["item"]
            self._holding = None
            return ActionResult(True, {"item": item, "on": on, "at": place.symbol})

        return self._act("place", {"target": target, "item": item}, key, body)

    def hand_over(self, person: str | None = None, key: str | None = None,
                  pose: Pose | None = None) -> ActionResult:
        """Give what the robot holds to ``person`` or to whoever's place this is; with ``pose``,
        set it down on this place's surface where the person placed it."""

        def body() -> ActionResult:
            place = self._here()
            if self._holding is None:
                return ActionResult(False, error="nothing to hand over: the robot holds nothing")
            if pose is not None:
                return self._set_down(place, pose)
            if person is None and not place.people:
                return ActionResult(
                    False, error=f"nobody to hand it to at {place.name} (not a person's place)"
                )
            to = person or place.person or place.name
            item = self._holding["item"]
            self._holding = None
            return ActionResult(True, {"item": item, "to": to, "at": place.symbol})

        args: dict[str, Any] = {"person": person}
        if pose is not None:
            args["pose"] = pose.to_dict()
        return self._act("hand_over", args, key, body)

    def _set_down(self, place: Place, pose: Pose) -> ActionResult:
        """Put what is held on ``place``'s surface at ``pose`` (checked: this place, on it)."""
        assert self._holding is not None
        if pose.frame != place.symbol:
            return ActionResult(False, error=f"the object was placed on {pose.frame}, "
                                f"but the robot is at {place.symbol}")
        if not place.surface:
            return ActionResult(False, error=f"{place.name} has no surface to set it down on")
        if not place.on_surface(pose.x, pose.y):
            return ActionResult(False, error=f"({pose.x:.2f}, {pose.y:.2f}) m is off {place.name}")
        item = self._holding["item"]
        at = pose.to_dict()
        self._placed.setdefault(place.symbol, []).append({**self._holding, "pose": at})
        self._holding = None
        return ActionResult(True, {"item": item, "on": place.name, "at": place.symbol,
                                   "pose": at})

    def buy(self, item: str, key: str | None = None) -> ActionResult:
        """Buy ``item`` at the shop here; it must be on the menu and the hands must be free."""

        def body() -> ActionResult:
            place = self._here()
            if place.menu is None:
                return ActionResult(False, error=f"there is no shop at {place.name}")
            bag = self._holding if self._holding is not None and \
                self._holding.get("bought_at") == place.symbol else None
            if self._holding is not None and bag is None:
                return ActionResult(False, error=f"hands full: already holding {self.holding}")
            names = [i.item for i in place.menu.items]
            found = match_items(item, names)
            if not found:
                return ActionResult(
                    False,
                    error=f"{item!r} is not on the {place.menu.title} menu "
                    f"(it has: {', '.join(names)})",
                )
            if len(found) > 1:
                return ActionResult(
                    False, error=f"{item!r} matches several dishes: {', '.join(found)}"
                )
            dish: Item = next(i for i in place.menu.items if i.item == found[0])
            if bag is not None:  # "bread and eggs": one shop's bag, handed over as one thing
                self._holding = {"item": f"{bag['item']} and {dish.item}", "price": None,
                                 "bought_at": place.symbol}
            else:
                self._holding = {**dish.to_dict(), "bought_at": place.symbol}
            return ActionResult(
                True,
                {
                    "item": dish.item,
                    "price": dish.price,
                    "shop": place.menu.title,
                    "at": place.symbol,
                },
            )

        return self._act("buy", {"item": item}, key, body)

    def say(self, text: str, person: str | None = None, key: str | None = None) -> ActionResult:
        """Say ``text`` (to ``person`` if given); recorded in the log."""
        detail: dict[str, Any] = {"text": text}
        if person:
            detail["to"] = person
        return self._act("say", {"text": text, "person": person}, key,
                         lambda: ActionResult(True, detail))

    def find_person(self, person: str, key: str | None = None) -> ActionResult:
        """Look for a person here: found at a person's place or when it names who is here."""

        def body() -> ActionResult:
            place = self._here()
            words = set(_words(person))
            known = set(_words(place.person or "")) - {"the"}
            found = bool(place.people and (words & known or words & _PEOPLE_WORDS))
            return ActionResult(True, {"person": person, "at": place.symbol, "found": found,
                                       "who": (place.person or place.name) if found else None})

        return self._act("find_person", {"person": person}, key, body)

    def greet(self, person: str | None = None, key: str | None = None) -> ActionResult:
        """Greet the person here."""
        to = person or "everyone here"
        return self._act("greet", {"person": person}, key,
                         lambda: ActionResult(True, {"text": f"Hello, {to}!", "to": to}))

    def answer(self, question: str | None = None, key: str | None = None) -> ActionResult:
        """Listen for a question and answer it; the simulation has nobody asking, so it says so."""
        return self._act("answer", {"question": question}, key, lambda: ActionResult(
            True, {"question": question, "heard": None,
                   "text": "I am ready for your question, but I did not hear one."}))

    def observe(self, thing: str, key: str | None = None) -> ActionResult:
        """Look at ``thing`` here and report what is there (what can be seen at this place)."""

        def body() -> ActionResult:
            place = self._here()
            seen = self._visible(place)
            return ActionResult(True, {"thing": thing, "at": place.symbol, "seen": seen})

        return self._act("observe", {"thing": thing}, key, body)

    def count(self, thing: str, key: str | None = None) -> ActionResult:
        """Count the visible things here that match ``thing``."""

        def body() -> ActionResult:
            place = self._here()
            seen = self._visible(place)
            matches = match_items(thing, seen) if seen else []
            return ActionResult(True, {"thing": thing, "at": place.symbol,
                                       "count": len(matches), "matches": matches})

        return self._act("count", {"thing": thing}, key, body)

    def follow(self, person: str | None = None, place: str | None = None,
               key: str | None = None) -> ActionResult:
        """Follow a person; with a place, the robot ends up there."""

        def body() -> ActionResult:
            detail: dict[str, Any] = {"person": person or "the person", "from": self._location}
            if place is not None:
                detail["route"] = [leg.to_dict() for leg in self.world.route(self._location, place)]
                self._location = place
            detail["to"] = self._location
            return ActionResult(True, detail)

        return self._act("follow", {"person": person, "place": place}, key, body)

    def guide(self, person: str | None, place: str, key: str | None = None) -> ActionResult:
        """Lead a person to ``place``; the robot ends up there."""

        def body() -> ActionResult:
            route = [leg.to_dict() for leg in self.world.route(self._location, place)]
            start = self._location
            self._location = place
            return ActionResult(True, {"person": person or "the person", "from": start,
                                       "to": place, "route": route})

        return self._act("guide", {"person": person, "place": place}, key, body)

    def bring(self, thing: str, place: str | None = None, key: str | None = None) -> ActionResult:
        """Pick ``thing`` here and carry it to ``place`` (held if no place is given)."""

        def body() -> ActionResult:
            picked = self.pick(thing)
            if not picked.ok:
                return picked
            detail: dict[str, Any] = {"item": picked.detail.get("item"), "from": self._location}
            if place is not None:
                detail["route"] = [leg.to_dict() for leg in self.world.route(self._location, place)]
                self._location = place
                put = self.place()
                if not put.ok:
                    return put
            detail["to"] = self._location
            return ActionResult(True, detail)

        return self._act("bring", {"thing": thing, "place": place}, key, body)

    def _visible(self, place: Place) -> list[str]:
        """Names of what can be seen here: open container, menu, things put down, the person."""
        seen: list[str] = []
        box = self._containers.get(place.symbol)
        if box is not None and not box["closed"]:
            seen += [str(i["item"]) for i in box["items"]]
        if place.menu is not None:
            seen += [i.item for i in place.menu.items]
        seen += [str(i["item"]) for i in self._placed.get(place.symbol, [])]
        if place.people and place.person:
            seen.append(place.person)
        return seen

    def find(self, thing: str, key: str | None = None) -> ActionResult:
        """Look for an object (in the open container, on the menu, put down here) or a person."""

        def body() -> ActionResult:
            place = self._here()
            base: dict[str, Any] = {"thing": thing, "at": place.symbol}
            words = set(_words(thing))
            person_words = set(_words(place.person or "")) - {"the"}
            if place.people and (words & _PEOPLE_WORDS or words & person_words):
                return ActionResult(
                    True,
                    {**base, "found": True, "kind": "person", "person": place.person or place.name},
                )
            box = self._containers.get(place.symbol)
            if box is not None and not box["closed"]:
                found = match_items(thing, [i["item"] for i in box["items"]])
                if found:
                    return ActionResult(
                        True,
                        {
                            **base,
                            "found": True,
                            "kind": "object",
                            "in": self._container_name(place),
                            "matches": found,
                        },
                    )
            if place.menu is not None:
                menu = {i.item: i.price for i in place.menu.items}
                found = match_items(thing, list(menu))
                if found:
                    return ActionResult(
                        True,
                        {
                            **base,
                            "found": True,
                            "kind": "menu item",
                            "matches": found,
                            "prices": [menu[f] for f in found],
                        },
                    )
            placed = self._placed.get(place.symbol, [])
            found = match_items(thing, [str(i["item"]) for i in placed])
            if found:
                return ActionResult(
                    True,
                    {**base, "found": True, "kind": "object", "in": place.name, "matches": found},
                )
            try:
                if self.world.resolve(thing, floor=place.floor).symbol == place.symbol:
                    return ActionResult(True, {**base, "found": True, "kind": "place"})
            except InputError:
                pass
            detail: dict[str, Any] = {**base, "found": False}
            if box is not None and box["closed"]:
                detail["closed"] = self._container_name(place)
            return ActionResult(True, detail)

        return self._act("find", {"thing": thing}, key, body)

    def _container_name(self, place: Place) -> str:
        return place.container.name if place.container else "container"


if TYPE_CHECKING:

    def _satisfies_protocol(robot: SimRobot) -> Robot:
        """Lets mypy check that ``SimRobot`` implements the ``Robot`` protocol."""
        return robot
