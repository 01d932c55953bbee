"""A cold command line loads only what the command needs: no model, OCR or database for
``--help``, ``compile``, ``skills``, ``world`` or a plan the parser reads.

Each command runs through ``errandbot.cli.main`` in a fresh interpreter (a temporary data
directory, no configuration file), which then reports the modules it imported. This is a
structural check; the timings it buys are in the README.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

NEVER = ("llama_cpp", "onnxruntime", "rapidocr", "sqlalchemy", "alembic")
"""Packages none of these commands may import (the model, the embedder and OCR, the database)."""

HELP_ALSO = ("numpy", "PIL", "rich", "errandbot.library", "errandbot.runtime")
"""What ``--help`` in particular does not need either."""

PROBE = """
import contextlib, io, json, sys
from errandbot.cli import main
out = io.StringIO()
try:
    with contextlib.redirect_stdout(out):
        code = main(json.loads(sys.argv[1]))
except SystemExit as exc:
    code = exc.code
print(json.dumps({"code": code, "out": out.getvalue(), "modules": sorted(sys.modules)}))
"""


def _cold(args: list[str], tmp: Path) -> dict:
    env = {k: v for k, v in os.environ.items()
           if not k.startswith("ERRANDBOT_") or k == "ERRANDBOT_DATA_DIR"}
    env["ERRANDBOT_DATA_DIR"] = str(tmp / "data")
    proc = subprocess.run([sys.executable, "-c", PROBE, json.dumps(args)], capture_output=True,
                          text=True, cwd=tmp, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr
    result: dict = json.loads(proc.stdout.splitlines()[-1])
    assert result["code"] == 0, (args, proc.stderr)
    return result


def _loaded(modules: list[str], packages: tuple[str, ...]) -> list[str]:
    return [m for m in modules if m.split(".")[0] in packages or m in packages]


@pytest.mark.parametrize("args", [
    ["--help"],
    ["compile", "Go to the Subway", "Buy @food@", "--json"],
    ["skills", "list"],
    ["world", "show"],
    ["plan", "Go to the fridge and give me @drink@.", "--json"],
], ids=["help", "compile", "skills", "world", "plan"])
def test_a_cold_command_loads_no_model_ocr_or_database(args: list[str], tmp_path: Path) -> None:
    result = _cold(args, tmp_path)
    assert _loaded(result["modules"], NEVER) == [], args
    if args == ["--help"]:
        assert "usage: errandbot" in result["out"]
        assert _loaded(result["modules"], HELP_ALSO) == []


def test_the_cold_commands_still_do_their_work(tmp_path: Path) -> None:
    """What the cold commands print (a plan the parser reads, compiled calls) is the real thing."""
    plan = json.loads(_cold(["plan", "Go to the fridge and give me @drink@.", "--json"],
                            tmp_path)["out"])
    assert plan["steps"] == ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]
    assert plan["variables"] == ["drink"] and plan["not_done"] == []
    calls = json.loads(_cold(["compile", "Go to the Subway", "Buy @food@", "--json"],
                             tmp_path)["out"])
    assert calls == [{"skill": "go_to", "args": {"place": "/eng2/2f/subway-front"}},
                     {"skill": "buy", "args": {"item": "@food@"}}]
    assert "subway-front" in _cold(["world", "show"], tmp_path)["out"]
    assert "buy" in _cold(["skills", "list"], tmp_path)["out"]
