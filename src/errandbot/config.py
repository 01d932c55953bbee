"""Configuration: which backends, which world, where the data lives.

One TOML file (``errandbot.toml`` in the working directory, else in the user config directory,
or ``--config PATH``), then environment variables, then command-line flags, later ones winning.
Secrets never live in the file: a backend names the environment variable that holds its key.
Rejected alternative: YAML configuration, which would be a second syntax beside the skills and
world files for no gain, while TOML is read by the standard library.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from platformdirs import user_config_dir, user_data_dir

from errandbot.errors import InputError

PLANNERS = ("local",)
VISIONS = ("reader",)
ROBOTS = ("sim",)


@dataclass
class PlannerConfig:
    """The planner backend and its model."""

    backend: str = "local"
    model_path: str | None = None
    n_ctx: int = 2048


@dataclass
class VisionConfig:
    """The vision backend."""

    backend: str = "reader"


@dataclass
class Config:
    """The effective configuration."""

    world: str = "eng2"
    skills: str | None = None
    db: str | None = None
    user_place: str | None = None
    robot: str = "sim"
    receiver: str = "*ri*"
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    vision: VisionConfig = field(default_factory=VisionConfig)
    source: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """The configuration as plain data (no secrets are held here)."""
        return asdict(self)


def data_dir() -> Path:
    """Where the task library lives: ``ERRANDBOT_DATA_DIR`` or the user data directory."""
    env = os.environ.get("ERRANDBOT_DATA_DIR")
    return Path(env) if env else Path(user_data_dir("errandbot"))


def default_db() -> Path:
    """The default SQLite task library file."""
    return data_dir() / "errandbot.sqlite3"


def find_config_file(explicit: str | None = None) -> Path | None:
    """The configuration file to read, if any."""
    if explicit:
        path = Path(explicit)
        if not path.is_file():
            raise InputError(f"configuration file {explicit} does not exist")
        return path
    env = os.environ.get("ERRANDBOT_CONFIG")
    candidates = [Path(env)] if env else []
    candidates.append(Path.cwd() / "errandbot.toml")
    candidates.append(Path(user_config_dir("errandbot")) / "errandbot.toml")
    for path in candidates:
        if path.is_file():
            return path
    return None


def load_config(explicit: str | None = None) -> Config:
    """Read the file (if any) and the environment into a ``Config``."""
    cfg = Config()
    path = find_config_file(explicit)
    if path is not None:
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError as exc:
            raise InputError(f"{path}: {exc}") from exc
        _apply(cfg, data, str(path))
        cfg.source = str(path)
    env = {
        "world": os.environ.get("ERRANDBOT_WORLD"),
        "db": os.environ.get("ERRANDBOT_DB"),
        "user_place": os.environ.get("ERRANDBOT_USER_PLACE"),
    }
    for key, value in env.items():
        if value:
            setattr(cfg, key, value)
    if os.environ.get("ERRANDBOT_MODEL"):
        cfg.planner.model_path = os.environ["ERRANDBOT_MODEL"]
    validate(cfg)
    return cfg


def _apply(cfg: Config, data: dict[str, Any], source: str) -> None:
    sections = {"planner": cfg.planner, "vision": cfg.vision}
    for key, value in data.items():
        if key in sections:
            if not isinstance(value, dict):
                raise InputError(f"{source}: [{key}] must be a table")
            target = sections[key]
            for sub, subval in value.items():
                if not hasattr(target, sub):
                    raise InputError(f"{source}: unknown setting {key}.{sub}")
                setattr(target, sub, subval)
        elif hasattr(cfg, key) and key != "source":
            setattr(cfg, key, value)
        else:
            raise InputError(f"{source}: unknown setting {key!r}")


def validate(cfg: Config) -> None:
    """Refuse unknown backends with a one-line message."""
    for what, value, known in (
        ("planner", cfg.planner.backend, PLANNERS),
        ("vision", cfg.vision.backend, VISIONS),
        ("robot", cfg.robot, ROBOTS),
    ):
        if value not in known:
            raise InputError(f"unknown {what} backend {value!r} (known: {', '.join(known)})")
