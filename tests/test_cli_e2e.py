"""The paper's two errands through the command line, with the real model, OCR and embedder."""

from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

MENU = {
    "Chili Chicken": "¥580",
    "Chicken Teriyaki": "¥620",
}
COFFEES = [
    "Georgia Emerald Mountain Blend",
    "Wonda Wonderful Coffee Morning Shot",
    "Boss Coffee",
]


def errandbot(*args: str, data: Path, stdin: str | None = "") -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "ERRANDBOT_DATA_DIR": str(data)}
    return subprocess.run(
        [sys.executable, "-m", "errandbot.cli", *args], capture_output=True, text=True,
        env=env, input=stdin, timeout=300,
    )


def _norm(steps: list[str]) -> list[str]:
    return [s.rstrip(".").lower() for s in steps]


def _tasks(data: Path) -> int:
    db = data / "errandbot.sqlite3"
    if not db.exists():
        return 0
    with sqlite3.connect(db) as conn:
        return int(conn.execute("select count(*) from tasks").fetchone()[0])


@pytest.fixture(scope="module")
def data(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("data")


@pytest.fixture(scope="module")
def subway(data: Path) -> dict:
    proc = errandbot("run", "Go to the Subway and buy @food@.", "--yes",
                     "--choose", "food=Chili Chicken", "--json", data=data)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


@pytest.fixture(scope="module")
def fridge(data: Path, subway: dict) -> dict:
    proc = errandbot("run", "Go to the fridge and give me @drink@.", "--yes",
                     "--choose", "drink=Georgia", "--json", data=data)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def test_subway_errand(subway: dict) -> None:
    assert subway["status"] == "succeeded"
    assert subway["reused"] is False
    assert _norm(subway["plan"]) == ["go to the subway", "buy @food@"]
    assert subway["script"] == [
        {"skill": "go_to", "args": {"place": "/eng2/2f/subway-front"}},
        {"skill": "buy", "args": {"item": "@food@"}},
    ]
    go = subway["trace"][0]
    assert go["status"] == "done"
    rides = [leg for leg in go["detail"]["route"] if leg["kind"] == "elevator"]
    assert [(r["floor"], r["to_floor"]) for r in rides] == [("7F", "2F")]
    offered = {o["item"]: o["price"] for o in subway["options"]["food"]}
    for dish, price in MENU.items():
        assert offered.get(dish) == price
    assert len(offered) >= 6
    assert subway["bindings"] == {"food": "Chili Chicken"}
    assert subway["trace"][1]["args"] == {"item": "Chili Chicken"}
    assert subway["error"] is None


def test_fridge_errand(fridge: dict) -> None:
    assert fridge["status"] == "succeeded"
    assert _norm(fridge["plan"]) == ["go to the fridge", "pick @drink@", "go to the @user@", "pass"]
    assert fridge["script"][0]["args"] == {"place": "/eng2/7f/room73B2-fridge-front"}
    offered = [o["item"] for o in fridge["options"]["drink"]]
    for coffee in COFFEES:
        assert coffee in offered
    assert fridge["bindings"]["drink"] == "Georgia Emerald Mountain Blend"
    assert fridge["bindings"]["user"] == "/eng2/7f/room73B2-desk-front"
    assert [t["status"] for t in fridge["trace"]] == ["done"] * 4
    assert fridge["trace"][2]["args"] == {"place": "/eng2/7f/room73B2-desk-front"}


def test_paraphrase_is_recalled(data: Path, fridge: dict) -> None:
    proc = errandbot("run", "Bring me @snack@ from the fridge", "--yes",
                     "--choose", "snack=Boss", "--json", data=data)
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)
    assert report["reused"] is True
    assert report["recall"]["score"] > 0.7
    assert report["bindings"]["snack"] == "Boss Coffee"
    assert report["status"] == "succeeded"


def test_other_shop_is_not_the_subway_script(data: Path, subway: dict) -> None:
    proc = errandbot("library", "recall", "Go to the FamilyMart and buy @food@", "--json",
                     data=data)
    assert proc.returncode == 0, proc.stderr
    assert not any(c["accepted"] for c in json.loads(proc.stdout))


def test_waiting_without_a_choice(tmp_path: Path) -> None:
    proc = errandbot("run", "Go to the Subway and buy @food@.", "--yes", "--json", data=tmp_path)
    assert proc.returncode == 4, proc.stderr
    report = json.loads(proc.stdout)
    assert report["status"] == "waiting"
    assert report["question"]["variable"] == "food"
    assert "Chili Chicken" in [o["item"] for o in report["question"]["options"]]
    assert report["run_id"]


def test_choice_not_among_the_options(tmp_path: Path) -> None:
    proc = errandbot("run", "Go to the Subway and buy @food@.", "--yes",
                     "--choose", "food=Pizza", "--json", data=tmp_path)
    assert proc.returncode == 3
    assert "Chili Chicken" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    report = json.loads(proc.stdout)
    assert [t["status"] for t in report["trace"]] == ["done", "failed"]
    assert _tasks(tmp_path) == 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["Go to the fridge and give me @drink"], "unclosed variable"),
        (["   "], "empty instruction"),
        (["Go to the moon and buy @food@"], "unknown place"),
        (["Go to the Subway and buy @food@.", "--choose", "drink=Georgia"], "no @drink@"),
    ],
)
def test_bad_input_changes_nothing(tmp_path: Path, args: list[str], message: str) -> None:
    proc = errandbot("run", *args, "--yes", "--json", data=tmp_path)
    assert proc.returncode not in (0, 4)
    assert message in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert proc.stdout == ""
    assert _tasks(tmp_path) == 0


def test_bad_world_file_names_file_and_line(tmp_path: Path) -> None:
    bad = tmp_path / "world.yaml"
    bad.write_text("name: test\nplaces:\n  - symbol: /a\n    aliases: [x\n")
    proc = errandbot("run", "Go to x and buy @food@", "--yes", "--world", str(bad), data=tmp_path)
    assert proc.returncode == 2
    assert f"{bad}:" in proc.stderr


def test_plan_compile_export(tmp_path: Path) -> None:
    proc = errandbot("plan", "Go to the Subway and buy @food@.", "--json", data=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["variables"] == ["food"]
    proc = errandbot("compile", "Go to the Subway", "Buy @food@", "--json", data=tmp_path)
    assert json.loads(proc.stdout)[0] == {"skill": "go_to",
                                          "args": {"place": "/eng2/2f/subway-front"}}
    proc = errandbot("compile", "Go to the Subway", "Fly to the roof", data=tmp_path)
    assert proc.returncode == 2
    assert "step 2 'Fly to the roof'" in proc.stderr
    proc = errandbot("export", "Go to the Subway and buy @food@.", "--format", "eus",
                     data=tmp_path)
    assert '(send *ri* :go-to "/eng2/2f/subway-front")' in proc.stdout
    assert '(send *ri* :buy "@food@")' in proc.stdout


def test_perceive_a_menu_image(tmp_path: Path) -> None:
    from errandbot.robot.scenes import render_menu

    path = tmp_path / "menu.png"
    render_menu("SUBWAY", [{"item": "Chili Chicken", "price": "¥580", "description": None},
                           {"item": "Egg", "price": "¥450", "description": None}]).save(path)
    proc = errandbot("perceive", str(path), "--skill", "buy", "--var", "food", "--json",
                     data=tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["prompt"] == "List the food on the menu with name and price."
    assert {(o["item"], o["price"]) for o in out["options"]} == {("Chili Chicken", "¥580"),
                                                                  ("Egg", "¥450")}


def test_demo_runs_both_errands(tmp_path: Path) -> None:
    proc = errandbot("demo", "--auto", data=tmp_path, stdin=None)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    out = proc.stdout
    for text in ["Go to the Subway and buy @food@.", "(send *ri* :go-to \"/eng2/2f/subway-front\")",
                 "List the food on the menu with name and price.", "Chili Chicken",
                 "Georgia Emerald Mountain Blend", "elevator 7F→2F", "succeeded"]:
        assert text in out, text


def _converse(args: list[str], data: Path, replies: list[tuple[str, str]],
              timeout: float = 300) -> tuple[int, str]:
    """Run ``errandbot`` on a pseudo-terminal (so it asks, as for a person at a terminal) and
    type each reply after its prompt appears; returns the exit code and everything shown."""
    import pty
    import select
    import time

    leader, follower = pty.openpty()
    env = {**os.environ, "ERRANDBOT_DATA_DIR": str(data), "COLUMNS": "200", "TERM": "dumb"}
    proc = subprocess.Popen([sys.executable, "-m", "errandbot.cli", *args], stdin=follower,
                            stdout=follower, stderr=follower, env=env, close_fds=True)
    os.close(follower)
    shown = ""
    mark = 0
    pending = list(replies)
    deadline = time.monotonic() + timeout
    try:
        while time.monotonic() < deadline:
            ready, _, _ = select.select([leader], [], [], 0.2)
            if ready:
                try:
                    chunk = os.read(leader, 4096).decode(errors="replace")
                except OSError:
                    break
                if not chunk:
                    break
                shown += chunk
            if pending and pending[0][0] in shown[mark:]:
                os.write(leader, (pending.pop(0)[1] + "\n").encode())
                mark = len(shown)
            elif proc.poll() is not None and not ready:
                break
        code = proc.wait(timeout=max(1.0, deadline - time.monotonic()))
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(leader)
    assert not pending, f"never asked {pending[0][0]!r}:\n{shown[-3000:]}"
    return code, shown


def test_a_person_corrects_the_plan_at_the_terminal(tmp_path: Path) -> None:
    """Without --yes, on a terminal: a correction in words re-plans, then approval runs it."""
    code, shown = _converse(
        ["run", "Go to the fridge and give me @drink@."], tmp_path,
        [("Run this plan?", "no, bring it to Inaba's desk"), ("Run this plan?", "y"),
         ("Which drink?", "1")])
    assert code == 0, shown[-3000:]
    assert "/eng2/3f/room-31A-inaba-front" in shown, shown[-3000:]
    assert "succeeded" in shown
    with sqlite3.connect(tmp_path / "errandbot.sqlite3") as conn:
        plans = [row[0] for row in conn.execute("select plan from tasks")]
    assert len(plans) == 1 and "Inaba" in plans[0], plans


def test_a_person_rejects_the_plan_at_the_terminal(tmp_path: Path) -> None:
    code, shown = _converse(["run", "Go to the Subway and buy @food@."], tmp_path,
                            [("Run this plan?", "n")])
    assert code == 2 and "plan rejected" in shown, shown[-2000:]
    assert _tasks(tmp_path) == 0


def test_an_ambiguous_place_is_asked_about_at_the_terminal(tmp_path: Path) -> None:
    """"the table" names two places in eng2: a person at a terminal is asked which one."""
    code, shown = _converse(
        ["run", "Take @cup@ from the fridge to the table", "--world", "eng2"], tmp_path,
        [("Which one?", "2"), ("Run this plan?", "n")])
    assert "could mean several places" in shown, shown[-3000:]
    assert "the side of the table" in shown, shown[-3000:]
    assert code == 2 and "plan rejected" in shown


def test_without_a_terminal_an_ambiguous_place_is_one_line(tmp_path: Path) -> None:
    proc = errandbot("run", "Take @cup@ from the fridge to the table", "--yes", data=tmp_path)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "ambiguous place 'the table'" in lines[0], proc.stderr
    assert _tasks(tmp_path) == 0
