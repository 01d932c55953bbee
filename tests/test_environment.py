"""The tests run in a clean environment: none of the developer's ``ERRANDBOT_*`` settings reach
a test or an ``errandbot`` process it starts, and the data directory is a throw-away one."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

import conftest


def test_no_errandbot_setting_reaches_the_tests() -> None:
    left = {k for k in os.environ if k.startswith("ERRANDBOT_")}
    assert left <= conftest.KEEP | {"ERRANDBOT_DATA_DIR"}
    data = Path(os.environ["ERRANDBOT_DATA_DIR"])
    assert data.parent == Path(tempfile.gettempdir())


def test_cleaning_removes_a_developer_setting(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ERRANDBOT_DATA_DIR", os.environ["ERRANDBOT_DATA_DIR"])  # restored after
    monkeypatch.setenv("ERRANDBOT_ROBOT", "ros1")
    monkeypatch.setenv("ERRANDBOT_PG_BIN", "/opt/pg/bin")
    conftest._clean_environment()
    assert "ERRANDBOT_ROBOT" not in os.environ
    assert os.environ["ERRANDBOT_PG_BIN"] == "/opt/pg/bin"


def test_a_subprocess_sees_the_default_configuration(tmp_path: Path) -> None:
    out = subprocess.run([sys.executable, "-m", "errandbot", "config", "show"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=60, check=True, env=os.environ)
    config = json.loads(out.stdout)
    assert config["robot"] == "sim" and config["planner"]["backend"] == "local"


def test_a_missing_component_skips_here_and_fails_under_ci(
        monkeypatch: pytest.MonkeyPatch) -> None:
    from components import require

    require("eus", None)  # present: nothing happens
    monkeypatch.delenv("CI", raising=False)
    with pytest.raises(pytest.skip.Exception, match="eus is required: not installed"):
        require("eus", "not installed")
    for value in ("true", "TRUE", " true "):
        monkeypatch.setenv("CI", value)
        with pytest.raises(pytest.fail.Exception, match="under CI=true"):
            require("eus", "not installed")
    monkeypatch.setenv("CI", "1")  # one rule: only CI=true makes it fail
    with pytest.raises(pytest.skip.Exception):
        require("eus", "not installed")
