"""Configuration: where the file is found, what overrides it, what is refused, what is masked.

Each test runs in an empty working directory with every ``ERRANDBOT_*`` variable removed and the
user config directory pointed at an empty folder, so that the machine's own settings do not leak
in. Errors must be one line, as the command line prints them.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from errandbot.config import Config, PlannerConfig, load_config, masked
from errandbot.errors import InputError
from errandbot.http import BackendError
from errandbot.planner.base import PlanRequest
from errandbot.planner.factory import make_backend
from errandbot.planner.local import LocalPlanner
from errandbot.planner.openai import OpenAIPlanner
from errandbot.planner.parse import RulesFirst
from llama_server import free_port


@pytest.fixture(autouse=True)
def clean(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """An empty working directory and user config directory, no ERRANDBOT_* variables."""
    for name in list(os.environ):
        if name.startswith("ERRANDBOT_"):
            monkeypatch.delenv(name)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "xdg"))
    return work


def _one_line(exc: BaseException) -> str:
    message = str(exc)
    assert message and "\n" not in message, message
    return message


def test_defaults_without_a_file() -> None:
    cfg = load_config()
    assert cfg.source is None
    assert cfg.planner.backend == "local" and cfg.planner.parser is True
    assert cfg.vision.backend == "reader" and cfg.vision.max_side == 640


def test_file_in_the_working_directory(clean: Path) -> None:
    (clean / "errandbot.toml").write_text(
        'world = "eng2"\n[planner]\nbackend = "openai"\nbase_url = "http://127.0.0.1:8000/v1"\n'
        'model = "gemma"\napi_key_env = "LAB_KEY"\ntimeout = 5\nretries = 1\n'
        '[vision]\nbackend = "openai"\nbase_url = "http://127.0.0.1:8001/v1"\nmax_side = 768\n',
        encoding="utf-8",
    )
    cfg = load_config()
    assert cfg.source == str(clean / "errandbot.toml")
    assert cfg.planner == PlannerConfig(backend="openai", base_url="http://127.0.0.1:8000/v1",
                                        model="gemma", api_key_env="LAB_KEY", timeout=5.0,
                                        retries=1)
    assert cfg.vision.backend == "openai" and cfg.vision.max_side == 768


def test_user_config_directory_and_explicit_path(tmp_path: Path, clean: Path) -> None:
    user = tmp_path / "xdg" / "errandbot"
    user.mkdir(parents=True)
    (user / "errandbot.toml").write_text('world = "from-user-dir"\n', encoding="utf-8")
    assert load_config().world == "from-user-dir"
    (clean / "errandbot.toml").write_text('world = "from-cwd"\n', encoding="utf-8")
    assert load_config().world == "from-cwd"
    other = tmp_path / "other.toml"
    other.write_text('world = "from-flag"\n[planner]\nparser = false\n', encoding="utf-8")
    cfg = load_config(str(other))
    assert cfg.world == "from-flag" and cfg.planner.parser is False
    with pytest.raises(InputError) as info:
        load_config(str(tmp_path / "missing.toml"))
    assert "missing.toml" in _one_line(info.value)


def test_environment_overrides_the_file(clean: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (clean / "errandbot.toml").write_text('[planner]\nbackend = "local"\ntimeout = 9\n',
                                          encoding="utf-8")
    monkeypatch.setenv("ERRANDBOT_PLANNER_BACKEND", "openai")
    monkeypatch.setenv("ERRANDBOT_PLANNER_BASE_URL", "http://127.0.0.1:9999/v1")
    monkeypatch.setenv("ERRANDBOT_PLANNER_TIMEOUT", "2.5")
    monkeypatch.setenv("ERRANDBOT_PLANNER_PARSER", "no")
    monkeypatch.setenv("ERRANDBOT_VISION_MAX_SIDE", "512")
    cfg = load_config()
    assert cfg.planner.backend == "openai" and cfg.planner.base_url == "http://127.0.0.1:9999/v1"
    assert cfg.planner.timeout == 2.5 and cfg.planner.parser is False
    assert cfg.vision.max_side == 512
    monkeypatch.setenv("ERRANDBOT_PLANNER_RETRIES", "many")
    with pytest.raises(InputError) as info:
        load_config()
    assert "ERRANDBOT_PLANNER_RETRIES" in _one_line(info.value)


def test_the_serve_section(clean: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (clean / "errandbot.toml").write_text(
        '[serve]\nhost = "0.0.0.0"\nport = 8443\nworkers = 4\nrate_answers = "30/60"\n'
        'allowed_origins = ["https://robot.example:8443", "https://lab.example"]\n',
        encoding="utf-8")
    cfg = load_config()
    assert (cfg.serve.host, cfg.serve.port, cfg.serve.workers) == ("0.0.0.0", 8443, 4)
    assert cfg.serve.allowed_origins == ["https://robot.example:8443", "https://lab.example"]
    assert cfg.serve.rate_answers == "30/60" and cfg.serve.rate_errands is None
    monkeypatch.setenv("ERRANDBOT_SERVE_ALLOWED_ORIGINS", "https://a.example, https://b.example")
    monkeypatch.setenv("ERRANDBOT_SERVE_WORKERS", "2")
    cfg = load_config()
    assert cfg.serve.allowed_origins == ["https://a.example", "https://b.example"]
    assert cfg.serve.workers == 2


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ('[serve]\nworkers = 0\n', ["serve.workers must be at least 1"]),
        ('[serve]\nport = 70000\n', ["serve.port 70000"]),
        ('[serve]\nallowed_origins = [5]\n', ["serve.allowed_origins must be a list of text"]),
        ('[serve]\nthreads = 3\n', ["unknown setting serve.threads"]),
        ('[planner]\nbackend = "gpt5"\n', ["unknown planner backend 'gpt5'", "local, openai"]),
        ('[vision]\nbackend = "eyes"\n', ["unknown vision backend 'eyes'"]),
        ('[planner]\nbackend = "openai"\n', ["needs base_url"]),
        ('[planner]\ntemperature = 0.2\n', ["unknown setting planner.temperature"]),
        ('[planner]\ntimeout = "fast"\n', ["planner.timeout must be a number"]),
        ('colour = "red"\n', ["unknown setting colour"]),
        ('[planner\n', ["errandbot.toml"]),
    ],
)
def test_bad_settings_are_one_line(clean: Path, text: str, words: list[str]) -> None:
    (clean / "errandbot.toml").write_text(text, encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_config()
    message = _one_line(info.value)
    assert all(w in message for w in words), message


def test_unknown_backend_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ERRANDBOT_PLANNER_BACKEND", "magic")
    with pytest.raises(InputError) as info:
        load_config()
    assert "unknown planner backend 'magic'" in _one_line(info.value)
    with pytest.raises(InputError) as info:
        make_backend(PlannerConfig(backend="magic"))
    assert "unknown planner backend 'magic'" in _one_line(info.value)


def test_masked_never_shows_the_key(clean: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    secret = "sk-live-0123456789abcdef"
    monkeypatch.setenv("LAB_KEY", secret)
    (clean / "errandbot.toml").write_text(
        '[planner]\nbackend = "openai"\napi_key_env = "LAB_KEY"\n'
        f'base_url = "http://127.0.0.1:8000/v1?key={secret}"\n'
        '[vision]\nbackend = "openai"\nbase_url = "http://127.0.0.1:8001/v1"\n'
        'api_key_env = "VISION_KEY"\n',
        encoding="utf-8",
    )
    shown = masked(load_config())
    text = json.dumps(shown)
    assert secret not in text
    assert shown["planner"]["api_key_env"] == "LAB_KEY" and shown["planner"]["api_key_set"]
    assert shown["planner"]["base_url"] == "***"
    assert shown["vision"]["api_key_env"] == "VISION_KEY"
    assert shown["vision"]["api_key_set"] is False
    assert masked(Config())["planner"]["api_key_set"] is None


def test_config_show_prints_the_masked_configuration(clean: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    secret = "sk-test-fedcba9876543210"
    monkeypatch.setenv("LAB_KEY", secret)
    (clean / "errandbot.toml").write_text(
        f'robot = "ros1"\n[planner]\nbackend = "openai"\napi_key_env = "LAB_KEY"\n'
        f'base_url = "http://127.0.0.1:9/v1?k={secret}"\n', encoding="utf-8")
    proc = subprocess.run([sys.executable, "-m", "errandbot", "config", "show"], cwd=clean,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert secret not in proc.stdout
    shown = json.loads(proc.stdout)
    assert shown["robot"] == "ros1" and shown["planner"]["api_key_set"] is True
    assert shown["source"] == str(clean / "errandbot.toml")
    bad = subprocess.run([sys.executable, "-m", "errandbot", "config", "show"], cwd=clean,
                         capture_output=True, text=True, timeout=60,
                         env={**os.environ, "ERRANDBOT_ROBOT": "pr2"})
    assert bad.returncode == 2
    assert bad.stderr.strip() == ("errandbot: ERRANDBOT_ROBOT: unknown robot backend 'pr2' "
                                  "(known: sim, ros1, ros2)")


def test_factory_builds_each_backend_without_starting_it() -> None:
    local = make_backend(PlannerConfig())
    assert isinstance(local, RulesFirst) and isinstance(local.backend, LocalPlanner)
    assert not local.backend.model.started
    plain = make_backend(PlannerConfig(parser=False, model_path="/no/such/model.gguf"))
    assert isinstance(plain, LocalPlanner)
    with pytest.raises(InputError) as info:
        plain.start()
    assert "/no/such/model.gguf" in _one_line(info.value)
    remote = make_backend(PlannerConfig(backend="openai", base_url="http://127.0.0.1:1/v1",
                                        parser=False))
    assert isinstance(remote, OpenAIPlanner)


def test_missing_key_variable_is_refused_on_start(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ERRANDBOT_PLANNER_BACKEND", "openai")
    monkeypatch.setenv("ERRANDBOT_PLANNER_BASE_URL", "http://127.0.0.1:8000/v1")
    monkeypatch.setenv("ERRANDBOT_PLANNER_API_KEY_ENV", "ERRANDBOT_TEST_NO_SUCH_KEY")
    cfg = load_config()
    assert masked(cfg)["planner"]["api_key_set"] is False
    with pytest.raises(InputError) as info:
        make_backend(cfg.planner).start()
    assert "ERRANDBOT_TEST_NO_SUCH_KEY" in _one_line(info.value)


def test_unreachable_server_is_one_line() -> None:
    cfg = PlannerConfig(backend="openai", base_url=f"http://127.0.0.1:{free_port()}/v1",
                        retries=1, timeout=2.0, parser=False)
    backend = make_backend(cfg)
    backend.start()
    with pytest.raises(BackendError) as info:
        backend.plan_steps(PlanRequest("Go to the lab.", [], [], []))
    message = _one_line(info.value)
    assert "cannot reach" in message and "127.0.0.1" in message
