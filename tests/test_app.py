"""The composition: every backend the configuration can name is in the one registry, made the
same way, and an unknown name is one clear error."""

from __future__ import annotations

from pathlib import Path

import pytest

from errandbot.app import BACKENDS, App, store_name
from errandbot.channels.scripted import ScriptedChannel
from errandbot.config import PLANNERS, ROBOTS, VISIONS, Config
from errandbot.errors import InputError
from errandbot.robot.sim import SimRobot


def test_the_registry_holds_every_backend_the_configuration_accepts() -> None:
    assert tuple(BACKENDS["planner"]) == PLANNERS
    assert tuple(BACKENDS["vision"]) == VISIONS
    assert tuple(BACKENDS["robot"]) == ROBOTS
    assert set(BACKENDS) == {"planner", "vision", "robot", "store", "channel"}


def test_an_unknown_backend_names_the_known_ones() -> None:
    app = App(Config())
    with pytest.raises(InputError,
                       match=r"unknown robot backend 'ros9' \(known: sim, ros1, ros2\)"):
        app.make("robot", "ros9")
    with pytest.raises(InputError, match="unknown part 'arm'"):
        app.make("arm", "sim")


def test_the_store_is_chosen_by_the_database_target() -> None:
    assert store_name("/tmp/errandbot.sqlite3") == "sqlite"
    assert store_name("sqlite:///tmp/x.db") == "sqlite"
    assert store_name("postgresql://errandbot@db.lab/errandbot") == "postgresql"
    assert store_name("postgresql+psycopg://h/db") == "postgresql"


def test_backends_are_made_by_name(tmp_path: Path) -> None:
    app = App(Config(), db=str(tmp_path / "db.sqlite3"))
    robot = app.robot()
    assert isinstance(robot, SimRobot)
    moved = app.robot(robot.state())
    assert moved.state() == robot.state()
    channel = app.channel("scripted", {"food": "Tuna"}, approve=True)
    assert isinstance(channel, ScriptedChannel) and channel.choices == {"food": "Tuna"}
    with pytest.raises(InputError, match="needs a transcript"):
        app.channel("terminal", {})
    assert app.database.dialect == "sqlite"
    assert app.database.path == tmp_path / "db.sqlite3"


def test_each_planner_name_makes_its_own_backend() -> None:
    from errandbot.planner.openai import OpenAIPlanner
    from errandbot.planner.parse import RulesFirst

    config = Config()
    config.planner.base_url = "http://127.0.0.1:9/v1"
    app = App(config)
    made = app.make("planner", "openai")
    assert isinstance(made, RulesFirst) and isinstance(made.backend, OpenAIPlanner)
    assert not isinstance(app.make("planner", "local").backend, OpenAIPlanner)
