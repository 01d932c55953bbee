"""The composition: the parts of errandbot built from configuration, each backend chosen by name.

``App`` holds the world, the skills, the database (task library and durable runs) and the
backends, each made on first use, so a command pays only for what it touches (``compile``
loads no model; ``tests/test_cli_cold.py``). Every backend (planner, vision, robot, store,
channel) is made the same way: ``make(part, name)`` looks the name up in ``BACKENDS`` (where the
configuration's names are the keys) and calls the factory found there; a new backend is one
entry in that table and one name in ``errandbot.config``. The errand flow itself is in
``errandbot.errands``; the command line and the web server both build one ``App`` and hand it
to that module.

Design decision: a table of factories that import their backend inside the call, so choosing
``openai`` never imports llama.cpp. Rejected alternative: entry-point plugins, more machinery
than two or three backends per part need.
"""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from errandbot.config import Config, default_db
from errandbot.errors import InputError

if TYPE_CHECKING:
    from errandbot.channels.base import Channel
    from errandbot.library import TaskLibrary
    from errandbot.places import PlaceMap
    from errandbot.planner.checker import Planner
    from errandbot.robot.base import Robot
    from errandbot.runs import RunStore
    from errandbot.skills import SkillLibrary
    from errandbot.store import Database
    from errandbot.web.channel import Turns

Factory = Callable[..., Any]
"""``factory(app, **options)``: one backend, made (not started) from the app's configuration."""


def _planner(name: str) -> Factory:
    """The factory of the planner backend ``name``: ``planner.factory.make_backend`` over the
    ``[planner]`` settings with that backend (it also puts the parser first)."""

    def make(app: App) -> Any:
        from errandbot.planner.factory import make_backend

        return make_backend(dataclasses.replace(app.config.planner, backend=name))

    return make


def _reader_vision(app: App) -> Any:
    from errandbot.vision.reader import ReaderVision

    return ReaderVision()


def _openai_vision(app: App) -> Any:
    from errandbot.vision.openai import OpenAIVision

    cfg = app.config.vision
    assert cfg.base_url is not None  # config.validate() refuses openai without it
    return OpenAIVision(cfg.base_url, model=cfg.model, api_key_env=cfg.api_key_env,
                        timeout=cfg.timeout, retries=cfg.retries, max_side=cfg.max_side)


def _sim_robot(app: App, state: dict[str, Any] | None = None,
               on_progress: Callable[[dict[str, Any]], None] | None = None) -> Robot:
    from errandbot.robot.sim import SimRobot

    return SimRobot.from_state(app.world, state) if state else SimRobot(app.world)


def _ros1_robot(app: App, state: dict[str, Any] | None = None,
                on_progress: Callable[[dict[str, Any]], None] | None = None) -> Robot:
    from errandbot.robot.ros1 import Ros1Robot

    site = app.config.ros_site
    return (Ros1Robot.from_state(app.world, state, site, on_progress=on_progress) if state
            else Ros1Robot(app.world, site, on_progress=on_progress))


def _ros2_robot(app: App, state: dict[str, Any] | None = None,
                on_progress: Callable[[dict[str, Any]], None] | None = None) -> Robot:
    from errandbot.robot.ros2 import Ros2Robot

    site = app.config.ros2_site
    return (Ros2Robot.from_state(app.world, state, site, on_progress=on_progress) if state
            else Ros2Robot(app.world, site, on_progress=on_progress))


def _database(app: App, target: str) -> Any:
    from errandbot.store import Database

    return Database(target)


def _scripted_channel(app: App, choices: dict[str, str], approve: bool = False,
                      transcript: Any = None) -> Any:
    from errandbot.channels.scripted import ScriptedChannel

    return ScriptedChannel(approve=approve, choices=choices,
                           on_event=transcript.event if transcript else None)


def _terminal_channel(app: App, choices: dict[str, str], approve: bool = False,
                      transcript: Any = None) -> Any:
    from errandbot.channels.terminal import TerminalChannel

    if transcript is None:
        raise InputError("the terminal channel needs a transcript to ask on")
    return TerminalChannel(transcript, choices, approve=approve)


BACKENDS: dict[str, dict[str, Factory]] = {
    "planner": {"local": _planner("local"), "openai": _planner("openai")},
    "vision": {"reader": _reader_vision, "openai": _openai_vision},
    "robot": {"sim": _sim_robot, "ros1": _ros1_robot, "ros2": _ros2_robot},
    "store": {"sqlite": _database, "postgresql": _database},
    "channel": {"scripted": _scripted_channel, "terminal": _terminal_channel},
}
"""Every backend of every part, by the name the configuration uses for it."""


def store_name(target: str) -> str:
    """The store backend a database target names: ``postgresql`` for a ``postgresql://`` URL,
    else ``sqlite`` (a file path or ``sqlite://`` URL)."""
    return "postgresql" if target.split(":", 1)[0].startswith("postgres") else "sqlite"


@dataclass
class App:
    """The parts of errandbot, built from configuration and started lazily."""

    config: Config
    db: str | None = None
    world_name: str | None = None
    answer_timeout: float | None = None
    _world: PlaceMap | None = None
    _skills: SkillLibrary | None = None
    _planner: Planner | None = None
    _database: Database | None = None
    _library: TaskLibrary | None = None
    _runs: RunStore | None = None
    _vision: Any = None
    _embedder: Any = None
    extra: dict[str, Any] = field(default_factory=dict)

    def make(self, part: str, name: str, **options: Any) -> Any:
        """The ``part`` backend called ``name``, made from the configuration (not started);
        an unknown one is an ``InputError`` naming the known ones."""
        known = BACKENDS.get(part)
        if known is None:
            raise InputError(f"unknown part {part!r} (known: {', '.join(BACKENDS)})")
        factory = known.get(name)
        if factory is None:
            raise InputError(f"unknown {part} backend {name!r} (known: {', '.join(known)})")
        return factory(self, **options)

    @property
    def world(self) -> PlaceMap:
        """The world model."""
        if self._world is None:
            from errandbot.places import PlaceMap

            self._world = PlaceMap.named(self.world_name or self.config.world)
        return self._world

    @property
    def skills(self) -> SkillLibrary:
        """The skill library."""
        if self._skills is None:
            from errandbot.skills import SkillLibrary

            self._skills = (SkillLibrary.load(self.config.skills) if self.config.skills
                            else SkillLibrary.builtin())
        return self._skills

    @property
    def embedder(self) -> Any:
        """The sentence embedder shared by recall."""
        if self._embedder is None:
            from errandbot.embed import Embedder

            self._embedder = Embedder()
        return self._embedder

    @property
    def database(self) -> Database:
        """The database of tasks and runs: ``--db``, the configuration, or the default file."""
        if self._database is None:
            target = self.db or self.config.db or str(default_db())
            self._database = self.make("store", store_name(target), target=target)
            self._database.open()
        return self._database

    @property
    def library(self) -> TaskLibrary:
        """The task library, in the database."""
        if self._library is None:
            from errandbot.library import TaskLibrary

            self._library = TaskLibrary(self.database, self.embedder)
            self._library.open()
        return self._library

    @property
    def runs(self) -> RunStore:
        """The durable runs, in the database."""
        if self._runs is None:
            from errandbot.runs import RunStore

            self._runs = RunStore(self.database)
        return self._runs

    @property
    def timeout(self) -> float:
        """Seconds a question may stay unanswered before its run is ``waiting-expired``."""
        from errandbot.runs import answer_timeout

        return answer_timeout(self.answer_timeout)

    @property
    def planner(self) -> Planner:
        """The checked planner over the configured backend (``[planner] backend``), started."""
        if self._planner is None:
            self._planner = self._make_planner()
        return self._planner

    def _make_planner(self) -> Planner:
        from errandbot.planner.checker import Planner

        backend = self.make("planner", self.config.planner.backend)
        backend.start()
        return Planner(backend, self.skills, self.world, examples=self._examples)

    @property
    def vision(self) -> Any:
        """The configured vision backend (``[vision] backend``), started."""
        if self._vision is None:
            self._vision = self._make_vision()
        return self._vision

    def _make_vision(self) -> Any:
        vision = self.make("vision", self.config.vision.backend)
        vision.start()
        return vision

    def places_in(self, text: str) -> list[str]:
        """Symbols of the places a sentence mentions (for place-aware recall)."""
        return [p.symbol for p in self.world.mentions(text)]

    def _examples(self, instruction: str) -> list[tuple[str, list[str]]]:
        """Approved tasks most similar to ``instruction``, as few-shot examples."""
        hits = self.library.candidates(instruction, k=3)
        return [(h.task.instruction, h.task.plan) for h in hits if h.score >= 0.5]

    def robot(self, state: dict[str, Any] | None = None,
              on_progress: Callable[[dict[str, Any]], None] | None = None) -> Robot:
        """The configured robot (``robot``), connected: the simulated one fresh at the world's
        start or as a run left it (``state``), or a ROS 1 robot (which keeps its own state)."""
        robot: Robot = self.make("robot", self.config.robot, state=state,
                                 on_progress=on_progress)
        robot.connect()
        return robot

    def channel(self, name: str, choices: dict[str, str], approve: bool = False,
                transcript: Any = None) -> Channel:
        """A channel to the person: ``scripted`` (answers given up front) or ``terminal``
        (asks on the terminal ``transcript`` prints to)."""
        channel: Channel = self.make("channel", name, choices=choices, approve=approve,
                                     transcript=transcript)
        return channel

    def share_between_threads(self, turns: Turns) -> None:
        """Make the app safe for the web server's worker threads: the task library's calls
        take one lock (its in-memory index is not thread-safe), and the planner and the vision
        backend are made now and run on threads of their own at a lower CPU priority than
        answers and events (a job waiting for one lends its turn at background work)."""
        from errandbot.web.workers import OnOneThread, Serialized

        self.embedder.start()
        self._library = Serialized(self.library, threading.RLock())  # type: ignore[assignment]
        planner = self._planner
        self._planner = OnOneThread(lambda: planner or self._make_planner(),  # type: ignore[assignment]
                                    "planner", turns)
        vision = self._vision
        self._vision = OnOneThread(lambda: vision or self._make_vision(), "vision", turns)
