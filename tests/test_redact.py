"""No password or key of a URL is printed: the one masking function and the places it guards."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from errandbot.redact import redacted


@pytest.mark.parametrize("text,shown", [
    ("postgresql://bot:hunter2@db.lab/errandbot", "postgresql://bot:***@db.lab/errandbot"),
    ("cannot reach http://me:s3cret@10.0.0.2:8080/v1 (refused)",
     "cannot reach http://me:***@10.0.0.2:8080/v1 (refused)"),
    ("https://api.example/v1?api_key=abc123&model=x", "https://api.example/v1?api_key=***&model=x"),
    ("https://h/x?a=1&token=t0k3n", "https://h/x?a=1&token=***"),
    ("http://localhost:11434/v1", "http://localhost:11434/v1"),
    ("sqlite:////tmp/errandbot.sqlite3", "sqlite:////tmp/errandbot.sqlite3"),
    ("mailto user@example.org", "mailto user@example.org"),
])
def test_secrets_in_urls_are_masked(text: str, shown: str) -> None:
    assert redacted(text) == shown


def _errandbot(*args: str, env: dict[str, str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "errandbot.cli", *args], capture_output=True,
                          text=True, timeout=120, env={**os.environ, **env}, cwd=cwd)


def test_config_show_masks_the_database_password(tmp_path: Path) -> None:
    proc = _errandbot("config", "show", env={
        "ERRANDBOT_DB": "postgresql://bot:hunter2@db.lab/errandbot"}, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "hunter2" not in proc.stdout
    assert json.loads(proc.stdout)["db"] == "postgresql://bot:***@db.lab/errandbot"


def test_an_error_line_masks_the_server_password(tmp_path: Path) -> None:
    proc = _errandbot("plan", "Swap the fridge's Boss Coffee for whatever is coldest", env={
        "ERRANDBOT_PLANNER_BACKEND": "openai",
        "ERRANDBOT_PLANNER_BASE_URL": "http://me:s3cret@127.0.0.1:9/v1",
        "ERRANDBOT_PLANNER_TIMEOUT": "2", "ERRANDBOT_PLANNER_RETRIES": "0"}, cwd=tmp_path)
    assert proc.returncode == 7, proc.stderr  # the server cannot be reached: it is named
    assert "http://me:***@127.0.0.1:9/v1" in proc.stderr
    assert "s3cret" not in proc.stderr + proc.stdout, proc.stderr
