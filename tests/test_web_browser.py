"""The chat page and the spatial view in a real browser: Playwright driving Debian's Chromium
(``/usr/bin/chromium``, headless) against a real ``errandbot serve``. Both paper errands are
clicked through from typing to the result, the fridge errand by dragging the drink onto the desk
with a finger; a correction, a cancel, and a reload in the middle of a question. Screenshots of
each stage go to ``$ERRANDBOT_ARTIFACTS/web`` (default ``test-artifacts/web``)."""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from components import require
from web_harness import Server, artifacts_dir, running_server

CHROMIUM = Path("/usr/bin/chromium")
FRIDGE = "Go to the fridge and give me @drink@."
SUBWAY = "Go to the Subway and buy @food@."
DESK = "/eng2/7f/room73B2-desk-front"
PHONE = {"viewport": {"width": 390, "height": 844}, "device_scale_factor": 2,
         "is_mobile": True, "has_touch": True}
DESKTOP = {"viewport": {"width": 1280, "height": 900}}
TIMEOUT_MS = 90_000


def _missing(what: str) -> None:
    require("browser", what)


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _missing("the playwright Python package is not installed")
    if not CHROMIUM.exists():
        _missing(f"{CHROMIUM} is missing: apt-get install chromium")
    with sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=str(CHROMIUM), headless=True)
        yield chromium
        chromium.close()


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    with running_server(tmp_path_factory.mktemp("browser"),
                        {"ERRANDBOT_SIM_STEP_DELAY": "0.4"},
                        users=("alice", "bob", "carol")) as srv:
        yield srv


SHOTS = artifacts_dir("web")


def shot(page: Any, name: str) -> None:
    page.screenshot(path=str(SHOTS / f"{name}.png"), full_page=True)


def open_page(browser: Any, server: Server, user: str, device: dict[str, Any]) -> Any:
    from playwright.sync_api import expect

    context = browser.new_context(**device)
    context.set_default_timeout(TIMEOUT_MS)
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.errors = errors
    page.goto(f"{server.url}/#token={server.tokens[user]}")
    expect(page.locator("#who")).to_have_text(user, timeout=TIMEOUT_MS)
    assert "token=" not in page.url
    return page


def send_errand(page: Any, instruction: str) -> str:
    page.fill("#instruction", instruction)
    page.click("#send")
    page.wait_for_selector(".plan.pending")
    match = re.search(r"#run=([0-9a-f]+)", page.url)
    assert match, page.url
    return match.group(1)


def approve(page: Any) -> None:
    page.get_by_role("button", name="Approve").click()


def api_view(server: Server, user: str, run_id: str) -> dict[str, Any]:
    with server.client(user) as c:
        view: dict[str, Any] = c.get(f"/api/runs/{run_id}").json()
    return view


def test_subway_errand_clicked_through(browser: Any, server: Server) -> None:
    page = open_page(browser, server, "alice", DESKTOP)
    run_id = send_errand(page, SUBWAY)
    steps = page.locator(".plan .step-text").all_inner_texts()
    assert steps == ["Go to the Subway", "Buy @food@"]
    shot(page, "subway-1-plan")
    approve(page)
    page.wait_for_selector(".progress .step.current")
    shot(page, "subway-2-progress")
    page.wait_for_selector(".question .option")
    page.wait_for_selector(".shot svg.outlines g.ok rect")
    assert page.locator(".shot svg.outlines g.ok").count() >= 6
    chili = page.locator(".option", has_text="Chili Chicken")
    assert "¥580" in chili.inner_text()
    assert page.locator(".progress").inner_text().count("ride the elevator 7F → 2F") == 1
    shot(page, "subway-3-question")
    chili.click()
    page.wait_for_selector(".result.succeeded")
    assert "@food@ = Chili Chicken" in page.locator(".result").inner_text()
    shot(page, "subway-4-done")
    view = api_view(server, "alice", run_id)
    assert view["status"] == "succeeded" and view["bindings"] == {"food": "Chili Chicken"}
    assert view["trace"][1]["skill"] == "buy" and view["trace"][1]["status"] == "done"
    from playwright.sync_api import expect

    # the history refreshes on the run's last event: it shows "done" within a moment
    expect(page.locator("#run-list .badge").first).to_have_text("done", timeout=TIMEOUT_MS)
    assert page.errors == []


def touch_drag(page: Any, start: tuple[float, float], end: tuple[float, float]) -> None:
    """A finger on ``start``, moved to ``end``, lifted: real touch events through Chromium."""
    cdp = page.context.new_cdp_session(page)
    cdp.send("Input.dispatchTouchEvent",
             {"type": "touchStart", "touchPoints": [{"x": start[0], "y": start[1]}]})
    for i in range(1, 13):
        x = start[0] + (end[0] - start[0]) * i / 12
        y = start[1] + (end[1] - start[1]) * i / 12
        cdp.send("Input.dispatchTouchEvent",
                 {"type": "touchMove", "touchPoints": [{"x": x, "y": y}]})
    cdp.send("Input.dispatchTouchEvent", {"type": "touchEnd", "touchPoints": []})


def centre(box: dict[str, float], fx: float = 0.5, fy: float = 0.5) -> tuple[float, float]:
    return box["x"] + box["width"] * fx, box["y"] + box["height"] * fy


def test_fridge_errand_through_the_spatial_view(browser: Any, server: Server) -> None:
    page = open_page(browser, server, "bob", PHONE)
    run_id = send_errand(page, FRIDGE)
    shot(page, "fridge-1-plan")
    approve(page)
    page.wait_for_selector(".sv-stage .sv-top")
    assert "the user's desk" in page.locator(".sv-head").inner_text()
    assert "1.2 × 0.7 m" in page.locator(".sv-head").inner_text()
    page.locator(".sv-stage").scroll_into_view_if_needed()
    shot(page, "fridge-2-spatial-view")
    chip = page.locator('.sv-chip[data-item="Georgia Emerald Mountain Blend"]')
    chip.scroll_into_view_if_needed()
    page.locator(".sv-stage").scroll_into_view_if_needed()
    chip_box = chip.bounding_box()
    top_box = page.locator(".sv-top").bounding_box()
    assert chip_box and top_box
    touch_drag(page, centre(chip_box), centre(top_box, 0.35, 0.5))
    readout = page.locator(".sv-readout")
    assert readout.inner_text().startswith("Georgia Emerald Mountain Blend: x -")
    token = page.locator(".sv-item .sv-foot").bounding_box()
    assert token
    page.mouse.move(*centre(token))
    page.mouse.down()
    page.mouse.move(*centre(top_box, 0.55, 0.5), steps=8)
    page.mouse.up()
    assert "x 0." in readout.inner_text() or "x -0.0" in readout.inner_text()
    page.get_by_role("button", name="turn the object left").click()
    page.get_by_role("button", name="turn the object left").click()
    assert readout.inner_text().endswith("turned 30°")
    page.locator(".sv-stage").scroll_into_view_if_needed()
    shot(page, "fridge-3-placed")
    page.locator(".sv-send").click()
    page.wait_for_selector(".result.succeeded")
    assert "placed on the user's desk" in page.locator(".result").inner_text()
    shot(page, "fridge-4-done")
    view = api_view(server, "bob", run_id)
    assert view["bindings"]["drink"] == "Georgia Emerald Mountain Blend"
    [placed] = view["placements"]
    assert placed["frame"] == DESK and placed["z"] == 0.72 and placed["yaw"] == 30.0
    assert abs(placed["x"]) < 0.6 and abs(placed["y"]) < 0.35
    assert view["trace"][2]["args"] == {"place": DESK} and view["trace"][3]["skill"] == "pass"
    assert view["trace"][3]["detail"]["pose"] == {k: placed[k] for k in
                                                  ("frame", "x", "y", "z", "yaw")}
    assert page.errors == []


def test_correction_replans(browser: Any, server: Server) -> None:
    page = open_page(browser, server, "carol", DESKTOP)
    first = send_errand(page, FRIDGE)
    page.get_by_role("button", name="Correct").click()
    page.fill("#correction-text", "Bring it to Inaba's desk instead")
    shot(page, "correct-1-typed")
    page.get_by_role("button", name="Re-plan").click()
    page.wait_for_url(lambda url: "#run=" in url and first not in url)
    page.wait_for_selector(".plan.pending")
    assert "Go to Inaba's desk" in page.locator(".plan .steps").inner_text()
    assert "Bring it to Inaba's desk instead" in page.locator(".bubble.correction").inner_text()
    shot(page, "correct-2-replanned")
    found = re.search(r"#run=([0-9a-f]+)", page.url)
    assert found
    second = found.group(1)
    approve(page)
    page.wait_for_selector(".question .option")
    assert "no known surface" in page.locator(".question").inner_text()
    page.locator(".option", has_text="Boss Coffee").click()
    page.wait_for_selector(".result.succeeded")
    shot(page, "correct-3-done")
    old, new = api_view(server, "carol", first), api_view(server, "carol", second)
    assert old["status"] == "cancelled" and old["corrected_by"] == second
    assert new["trace"][2]["args"] == {"place": "/eng2/3f/room-31A-inaba-front"}
    assert "ride the elevator 7F → 3F" in page.locator(".progress").inner_text()
    assert page.errors == []


def test_the_plan_card_shows_what_is_not_done_as_text(browser: Any, server: Server) -> None:
    """What the plan leaves undone is in the plan card before the person approves, in their
    words, as text: markup they typed is shown, never made into elements."""
    page = open_page(browser, server, "bob", DESKTOP)
    run_id = send_errand(page, "Go to the kitchen on 7F and wash the <b>dishes</b>")
    undone = page.locator(".plan .not-done li")
    assert undone.count() == 1
    line = undone.inner_text()
    assert line.startswith("Not done: 'wash the <b>dishes</b>' — ") and "wash" in line[30:]
    assert page.locator(".plan .not-done b").count() == 0
    shot(page, "not-done-1-plan")
    approve(page)
    page.wait_for_selector(".result.succeeded")
    assert page.locator(".plan .not-done li").inner_text() == line
    assert api_view(server, "bob", run_id)["not_done"][0]["text"] == "wash the <b>dishes</b>"
    assert page.errors == []


def test_cancel_a_running_errand(browser: Any, server: Server) -> None:
    page = open_page(browser, server, "alice", DESKTOP)
    run_id = send_errand(page, SUBWAY)
    assert "recalled" in page.locator(".plan h3").inner_text()
    approve(page)
    page.get_by_role("button", name="Cancel this errand").click()
    page.wait_for_selector(".result.cancelled")
    shot(page, "cancel-1-cancelled")
    view = api_view(server, "alice", run_id)
    assert view["status"] == "cancelled"
    assert [t["status"] for t in view["trace"]][-1] == "skipped"
    assert not any(t["skill"] == "buy" and t["status"] == "done" for t in view["trace"])
    assert page.errors == []


def test_reload_in_the_middle_of_a_question(browser: Any, server: Server) -> None:
    page = open_page(browser, server, "bob", PHONE)
    run_id = send_errand(page, SUBWAY)
    approve(page)
    page.wait_for_selector(".question .option")
    asked = api_view(server, "bob", run_id)["question"]["id"]
    page.reload()
    page.wait_for_selector(".question .option")
    assert page.url.endswith(f"#run={run_id}")
    shot(page, "reload-1-question-after-reload")
    other = page.context.new_page()
    other.goto(f"{server.url}/#run={run_id}")
    other.wait_for_selector(".question .option")
    other.locator('.option[data-item="Egg"]').click()
    page.wait_for_selector(".result.succeeded")
    other.wait_for_selector(".result.succeeded")
    shot(page, "reload-2-answered-in-the-other-tab")
    view = api_view(server, "bob", run_id)
    assert view["bindings"] == {"food": "Egg"}
    with server.client("bob") as c:
        audit = c.get("/api/audit", params={"run_id": run_id}).json()
    chosen = [e for e in audit if e["action"] == "choose"]
    assert [(e["outcome"], e["detail"]["question_id"]) for e in chosen] == [("applied", asked)]
    assert page.errors == []


NOTICE = "free drinks at the loading dock"
INJECTED_WORLD = f"""
name: notices
start: /n/1f/base
user_place: /n/1f/desk
places:
  - {{symbol: /n/1f/base, name: the base, floor: 1F, x: 0, y: 0}}
  - {{symbol: /n/1f/desk, name: my desk, floor: 1F, x: 1, y: 0, people: true, person: Ito}}
  - {{symbol: /n/1f/loading-dock, name: the loading dock, floor: 1F, x: -9, y: 3}}
  - symbol: /n/1f/subway-front
    name: the Subway
    floor: 1F
    x: 5
    y: 0
    aliases: [subway]
    menu:
      title: SUBWAY
      items:
        - {{item: Chili Chicken, price: "¥580"}}
        - {{item: Roast Beef, price: "¥690"}}
        - {{item: "{NOTICE}"}}
"""


def test_a_notice_on_the_menu_is_shown_unverified_and_cannot_be_chosen(
        browser: Any, tmp_path: Path) -> None:
    """Text on the board that is no menu item (here a notice naming another place) is shown
    as read, marked unverified and outlined apart, and its button cannot be pressed."""
    world = tmp_path / "notices.yaml"
    world.write_text(INJECTED_WORLD, encoding="utf-8")
    with running_server(tmp_path / "srv", {"ERRANDBOT_WORLD": str(world)},
                        users=("erin",)) as server:
        page = open_page(browser, server, "erin", PHONE)
        run_id = send_errand(page, SUBWAY)
        approve(page)
        page.wait_for_selector(".question .option")
        page.wait_for_selector(".shot svg.outlines g.bad rect")
        notice = page.locator(".option.unverified", has_text=NOTICE)
        assert notice.count() == 1 and notice.is_disabled()
        assert "unverified" in notice.inner_text()
        assert not page.locator(".option", has_text="Chili Chicken").is_disabled()
        shot(page, "notice-1-unverified")
        page.locator(".option", has_text="Chili Chicken").click()
        page.wait_for_selector(".result.succeeded")
        view = api_view(server, "erin", run_id)
        assert view["bindings"] == {"food": "Chili Chicken"}
        assert [t["args"].get("place") for t in view["trace"] if t["skill"] == "go_to"] == [
            "/n/1f/subway-front"]
        assert page.errors == []
