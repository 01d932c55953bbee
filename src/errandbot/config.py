"""Configuration: which backends, which world, where the data lives.

One TOML file (``errandbot.toml`` in the working directory, else in the user config directory,
or ``--config PATH``), then environment variables (``ERRANDBOT_PLANNER_BACKEND``,
``ERRANDBOT_VISION_BASE_URL``, ...), then command-line flags, later ones winning. Secrets never
live in the file: a network backend names the environment variable that holds its key
(``api_key_env``), the key is read only when the backend connects, and ``masked`` shows only
whether that variable is set. Rejected alternative: YAML configuration, which would be a second
syntax beside the skills and world files for no gain, while TOML is read by the standard library.
"""

from __future__ import annotations

import dataclasses
import math
import os
import tomllib
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from platformdirs import user_config_dir, user_data_dir

from errandbot.errors import InputError
from errandbot.redact import MASK, redacted

PLANNERS = ("local", "openai")
VISIONS = ("reader", "openai")
ROBOTS = ("sim", "ros1", "ros2")


@dataclass
class PlannerConfig:
    """The planner backend: a local GGUF model, or an OpenAI-compatible server.

    ``parser`` puts the deterministic parser (``errandbot.planner.parse``) before the model:
    what it can read exactly is planned without the model. ``fallback`` says whether the rest
    goes to the model; unset, it does for ``openai`` (a capable model) and not for ``local``:
    Gemma 3 270M planned no errand right that the parser could not, and 8 wrong, on 510 people
    errands (benchmarks/plan.py), so by default an errand the parser does not read is refused
    with a line saying so, and a correction is read by the parser too.
    """

    backend: str = "local"
    model_path: str | None = None
    n_ctx: int = 2048
    parser: bool = True
    fallback: bool | None = None
    base_url: str | None = None
    model: str | None = None
    api_key_env: str | None = None
    timeout: float = 30.0
    retries: int = 3


@dataclass
class VisionConfig:
    """The vision backend: the offline OCR reader, or an OpenAI-compatible vision model."""

    backend: str = "reader"
    base_url: str | None = None
    model: str | None = None
    api_key_env: str | None = None
    max_side: int = 640
    """Longer side of the image sent to an ``openai`` backend: a 1280x960 frame goes as 640x480,
    the size the JSK VQA node sends GPT-4V (``errandbot.vision.openai.MAX_SIDE``)."""
    timeout: float = 60.0
    retries: int = 3


@dataclass
class ServeConfig:
    """``errandbot serve``: where it listens, which pages may call it, how much it takes on.

    ``allowed_origins`` are page origins besides the server's own (``https://robot.example``);
    ``rate_errands``, ``rate_answers`` and ``rate_auth`` are ``COUNT/SECONDS`` per person (failed
    logins: per address); unset ones keep the defaults of ``errandbot.web.limits``.
    ``max_body`` is the most bytes a request body may have; ``forwarded_allow_ips`` the proxies
    whose ``X-Forwarded-For`` is believed (none by default: the peer's address is the client's);
    ``plan_budget`` the seconds one errand may spend being recalled or planned; ``grace`` the
    seconds a stopping server gives running steps before it exits.
    """

    host: str = "127.0.0.1"
    port: int = 8000
    allowed_origins: list[str] = field(default_factory=list)
    workers: int = 16
    rate_errands: str | None = None
    rate_answers: str | None = None
    rate_auth: str | None = None
    max_body: int = 65536
    forwarded_allow_ips: list[str] = field(default_factory=list)
    plan_budget: float = 60.0
    grace: float = 10.0


@dataclass
class Config:
    """The effective configuration.

    ``robot`` is ``sim`` (the simulated world in this process) or ``ros1`` (a ROS 1 robot on the
    master ``ROS_MASTER_URI`` names, wired by ``ros_site``: a packaged name or a YAML path,
    default the one that ships for the world; see docs/ros.md) or ``ros2`` (a ROS 2 / Nav2 robot
    on the graph the environment's ``ROS_DOMAIN_ID`` names, wired by ``ros2_site`` likewise).
    """

    world: str = "eng2"
    skills: str | None = None
    db: str | None = None
    user_place: str | None = None
    robot: str = "sim"
    ros_site: str | None = None
    ros2_site: str | None = None
    receiver: str = "*ri*"
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    vision: VisionConfig = field(default_factory=VisionConfig)
    serve: ServeConfig = field(default_factory=ServeConfig)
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
    """The configuration file to read, if any: ``explicit``, ``ERRANDBOT_CONFIG``, the working
    directory's ``errandbot.toml``, then the user config directory's."""
    if explicit:
        path = Path(explicit)
        if not path.is_file():
            raise InputError(f"configuration file {explicit} does not exist")
        return path
    env = os.environ.get("ERRANDBOT_CONFIG")
    if env:
        if not Path(env).is_file():
            raise InputError(f"configuration file {env} (ERRANDBOT_CONFIG) does not exist")
        return Path(env)
    for path in (
        Path.cwd() / "errandbot.toml",
        Path(user_config_dir("errandbot")) / "errandbot.toml",
    ):
        if path.is_file():
            return path
    return None


def load_config(explicit: str | None = None) -> Config:
    """Read the file (if any) and the environment into a validated ``Config``."""
    cfg = Config()
    path = find_config_file(explicit)
    if path is not None:
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError as exc:
            raise InputError(f"{path}: {exc}") from exc
        except UnicodeDecodeError as exc:
            raise InputError(f"{path}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at "
                             f"offset {exc.start})") from None
        _apply(cfg, data, str(path))
        cfg.source = str(path)
    _apply_env(cfg)
    validate(cfg)
    return cfg


def _apply(cfg: Config, data: dict[str, Any], source: str) -> None:
    """Copy the settings of a parsed file onto ``cfg``, refusing unknown keys and wrong types."""
    sections: dict[str, Any] = {"planner": cfg.planner, "vision": cfg.vision, "serve": cfg.serve}
    for key, value in data.items():
        if key in sections:
            if not isinstance(value, dict):
                raise InputError(f"{source}: [{key}] must be a table")
            target = sections[key]
            for sub, subval in value.items():
                _set(target, sub, subval, source, f"{key}.{sub}")
        else:
            _set(cfg, key, value, source, key)


def _fields(obj: Any) -> dict[str, dataclasses.Field[Any]]:
    """The dataclass fields of ``obj`` by name."""
    return {f.name: f for f in dataclasses.fields(obj)}


def _set(target: Any, key: str, value: Any, source: str, name: str) -> None:
    """Set one setting after checking that it exists and has the field's type; ``source`` (a
    file or an environment variable) and the setting's ``name`` go into the message."""
    fields = _fields(target)
    if key not in fields or key in {"planner", "vision", "serve", "source"}:
        raise InputError(f"{source}: unknown setting {name}")
    typed = _typed(fields[key], value, f"{source}: {name}")
    known = _CHOICES.get(name)
    if known is not None and typed not in known:
        what = name.split(".")[0]
        raise InputError(f"{source}: unknown {what} backend {typed!r} (known: {', '.join(known)})")
    setattr(target, key, typed)


_CHOICES = {"robot": ROBOTS, "planner.backend": PLANNERS, "vision.backend": VISIONS}
"""Settings whose value must be one of a few names, checked where they are read."""


def _typed(f: dataclasses.Field[Any], value: Any, where: str) -> Any:
    """``value`` checked (and, from environment text, converted) against the field's type."""
    kind = str(f.type)
    from_env = isinstance(value, str)
    if kind.startswith("list"):
        items = [v.strip() for v in value.split(",") if v.strip()] if from_env else value
        if not isinstance(items, list) or not all(isinstance(v, str) for v in items):
            raise InputError(f"{where} must be a list of text, not {value!r}")
        return items
    if kind.startswith("bool"):
        if isinstance(value, bool):
            return value
        if from_env and value.strip().lower() in {"1", "true", "yes", "on", "0", "false", "no",
                                                  "off"}:
            return value.strip().lower() in {"1", "true", "yes", "on"}
        raise InputError(f"{where} must be true or false, not {value!r}")
    if kind.startswith(("int", "float")):
        number: Any = value
        if from_env:
            try:
                number = int(value) if kind.startswith("int") else float(value)
            except ValueError:
                raise InputError(f"{where} must be a number, not {value!r}") from None
        if isinstance(number, bool) or not isinstance(number, int | float):
            raise InputError(f"{where} must be a number, not {value!r}")
        if kind.startswith("int") and not isinstance(number, int):
            raise InputError(f"{where} must be a whole number, not {value!r}")
        return float(number) if kind.startswith("float") else number
    if value is None or isinstance(value, str):
        return value
    raise InputError(f"{where} must be text, not {value!r}")


def _apply_env(cfg: Config) -> None:
    """``ERRANDBOT_<SETTING>`` and ``ERRANDBOT_<SECTION>_<SETTING>`` override the file."""
    for key in ("world", "db", "user_place", "skills", "robot", "ros_site", "ros2_site",
                "receiver"):
        value = os.environ.get(f"ERRANDBOT_{key.upper()}")
        if value:
            _set(cfg, key, value, f"ERRANDBOT_{key.upper()}", key)
    if os.environ.get("ERRANDBOT_MODEL"):
        cfg.planner.model_path = os.environ["ERRANDBOT_MODEL"]
    for section, target in (("PLANNER", cfg.planner), ("VISION", cfg.vision),
                            ("SERVE", cfg.serve)):
        for name in _fields(target):
            var = f"ERRANDBOT_{section}_{name.upper()}"
            value = os.environ.get(var)
            if value:
                _set(target, name, value, var, f"{section.lower()}.{name}")


def validate(cfg: Config) -> None:
    """Refuse unknown backends, and network backends without a server, with a one-line message.

    A key variable that is not set is not refused here (``config show`` must still work); the
    backend refuses it when it connects.
    """
    for what, value, known in (
        ("planner", cfg.planner.backend, PLANNERS),
        ("vision", cfg.vision.backend, VISIONS),
        ("robot", cfg.robot, ROBOTS),
    ):
        if value not in known:
            raise InputError(f"unknown {what} backend {value!r} (known: {', '.join(known)})")
    for what, section in (("planner", cfg.planner), ("vision", cfg.vision)):
        if section.backend == "openai" and not section.base_url:
            raise InputError(
                f"{what} backend 'openai' needs base_url (in [{what}] or "
                f"ERRANDBOT_{what.upper()}_BASE_URL)"
            )
        if section.timeout <= 0:
            raise InputError(f"{what}.timeout must be more than 0 seconds")
        if section.retries < 0:
            raise InputError(f"{what}.retries must be 0 or more")
    if cfg.vision.max_side < 64:
        raise InputError("vision.max_side must be at least 64 pixels")
    if cfg.serve.workers < 1:
        raise InputError("serve.workers must be at least 1")
    if not 0 <= cfg.serve.port < 65536:
        raise InputError(f"serve.port {cfg.serve.port}: expected 1-65535 (or 0 for any free one)")
    if not 1024 <= cfg.serve.max_body <= 64 * 1024 * 1024:
        raise InputError(f"serve.max_body {cfg.serve.max_body}: expected 1024 to 67108864 bytes")
    for what, seconds in (("plan_budget", cfg.serve.plan_budget), ("grace", cfg.serve.grace)):
        if not (math.isfinite(seconds) and seconds > 0):
            raise InputError(f"serve.{what} {seconds}: a number of seconds above 0")


def masked(cfg: Config) -> dict[str, Any]:
    """The configuration for printing (``errandbot config show``), secrets masked.

    Each backend's ``api_key_env`` is shown by name with ``api_key_set`` (whether the variable is
    set); the key itself never appears: any setting whose text contains the value of such a
    variable (a key pasted into a URL) is replaced by ``***``, and a URL's password or secret
    query value is masked (``errandbot.redact``).
    """
    data = cfg.to_dict()
    secrets: list[str] = []
    for section in ("planner", "vision"):
        name = data[section].get("api_key_env")
        value = os.environ.get(name) if name else None
        data[section]["api_key_set"] = bool(value) if name else None
        if value:
            secrets.append(value)

    def hide(obj: Any) -> Any:
        if isinstance(obj, dict):
            return {k: hide(v) for k, v in obj.items()}
        if isinstance(obj, str) and any(s in obj for s in secrets):
            return MASK
        if isinstance(obj, str):
            return redacted(obj)  # "postgresql://bot:***@db/errandbot"
        return obj

    result: dict[str, Any] = hide(data)
    return result
