"""What the plan does not do reaches the person: ``plan``, ``run`` (refused with ``--yes``, run
with ``--allow-partial``), the stored and recalled task, and the terminal before approving.

The real command line on a temporary data folder; the errand is one the parser reads (going to
the kitchen is a skill, washing is not), so no model is loaded.
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

from test_cli_e2e import _converse, errandbot

WASH = "Go to the kitchen on 7F and wash the dishes"
KITCHEN = "/eng2/7f/mini-kitchen-A-inside"


def _count(data: Path, table: str) -> int:
    db = data / "errandbot.sqlite3"
    if not db.exists():
        return 0
    with sqlite3.connect(db) as conn:
        return int(conn.execute(f"select count(*) from {table}").fetchone()[0])


def _washing(not_done: list[dict]) -> None:
    assert len(not_done) == 1, not_done
    assert set(not_done[0]) == {"text", "reason"}
    assert not_done[0]["text"] == "wash the dishes"
    assert "wash" in not_done[0]["reason"]


def test_plan_names_what_it_does_not_do(tmp_path: Path) -> None:
    proc = errandbot("plan", WASH, "--json", data=tmp_path)
    assert proc.returncode == 0, proc.stderr
    plan = json.loads(proc.stdout)
    assert plan["steps"] == ["Go to the kitchen on 7F"] and plan["variables"] == []
    _washing(plan["not_done"])
    proc = errandbot("plan", WASH, data=tmp_path)
    lines = proc.stdout.splitlines()
    assert lines[0] == "1. Go to the kitchen on 7F"
    assert lines[1].startswith("Not done: 'wash the dishes' — ") and "wash" in lines[1][30:]
    proc = errandbot("plan", "Go to the fridge and give me @drink@.", "--json", data=tmp_path)
    assert json.loads(proc.stdout)["not_done"] == []


def test_run_yes_refuses_a_partial_plan_and_stores_nothing(tmp_path: Path) -> None:
    for extra in ([], ["--json"]):
        proc = errandbot("run", WASH, "--yes", *extra, data=tmp_path)
        assert proc.returncode == 5, proc.stderr
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1, proc.stderr
        assert "'wash the dishes'" in lines[0] and "--allow-partial runs the rest" in lines[0]
        assert "step 1" not in proc.stdout and "arrived" not in proc.stdout
    assert proc.stdout == ""
    assert _count(tmp_path, "tasks") == 0 and _count(tmp_path, "runs") == 0


def test_allow_partial_runs_the_rest_and_the_recall_shows_it_again(tmp_path: Path) -> None:
    proc = errandbot("run", WASH, "--yes", "--allow-partial", "--json", data=tmp_path)
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)
    assert report["status"] == "succeeded" and report["reused"] is False
    assert report["script"] == [{"skill": "go_to", "args": {"place": KITCHEN}}]
    assert [t["status"] for t in report["trace"]] == ["done"]
    _washing(report["not_done"])
    shown = json.loads(errandbot("runs", "show", report["run_id"], "--json", data=tmp_path).stdout)
    _washing(shown["not_done"])
    stored = json.loads(errandbot("library", "list", "--json", data=tmp_path).stdout)
    assert len(stored) == 1
    _washing(stored[0]["script"]["not_done"])
    # Recalled, the task still says what it does not do, and --yes alone still refuses it.
    proc = errandbot("run", WASH, "--yes", data=tmp_path)
    assert proc.returncode == 5 and "'wash the dishes'" in proc.stderr, proc.stderr
    assert _count(tmp_path, "runs") == 1
    proc = errandbot("run", WASH, "--yes", "--allow-partial", data=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "Recalled from the task library" in proc.stdout
    assert "Not done: 'wash the dishes'" in proc.stdout
    assert ";; not done: wash the dishes" in proc.stdout
    proc = errandbot("export", WASH, "--format", "json", data=tmp_path)
    _washing(json.loads(proc.stdout)["not_done"])


def test_the_terminal_shows_what_is_not_done_before_asking(tmp_path: Path) -> None:
    code, shown = _converse(["run", WASH], tmp_path, [("Run this plan?", "n")])
    assert code == 2, shown[-2000:]
    assert "Not done: 'wash the dishes' — " in shown, shown[-2000:]
    assert shown.index("Not done: 'wash the dishes'") < shown.index("Run this plan?")
    assert _count(tmp_path, "tasks") == 0
