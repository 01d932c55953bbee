"""What every test shares: a clean environment, and the markers of the heavy real parts.

**Environment.** The developer's ``ERRANDBOT_*`` variables (a configuration file, a robot, a
network planner, a data directory) are removed before any test runs, from this process and so
from every ``errandbot`` subprocess a test starts with ``os.environ``; the data directory is a
fresh temporary one for the session, so no test reads or writes the developer's task library.
Only the variables that configure the tests themselves are kept (``KEEP``). A test that wants a
setting sets it itself (``monkeypatch.setenv``, or the ``env`` it gives a subprocess).

**Markers.** A test that needs a heavy real part carries its marker: ``model`` (the local
language model, directly or through a llama.cpp server), ``ocr`` (the offline OCR reader, also
inside the ``errandbot`` processes a test runs), ``postgres``, ``ros``, ``browser`` and ``eus``.
They are given here, from tables of modules and fixtures and the PostgreSQL parameter, rather
than in each file, so that the list of what is heavy is in one place; ``slow`` marks the few
light tests that still take seconds each. ``make check`` runs the tests that carry none of
these markers. A missing part skips its tests, or fails them under ``CI=true``
(``components.require``).
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

KEEP = frozenset({"ERRANDBOT_PG_BIN", "ERRANDBOT_ARTIFACTS"})
"""``ERRANDBOT_*`` variables that configure the tests (where PostgreSQL's binaries are, where
tests save what a person would look at), not errandbot: left as they are."""

MODULE_MARKS: dict[str, tuple[str, ...]] = {
    "test_planner_local.py": ("model",),
    "test_planner_openai.py": ("model",),
    "test_vision_openai.py": ("model", "ocr"),
    "test_ros1.py": ("ros", "ocr"),
    "test_web_browser.py": ("browser", "ocr"),
    "test_eus.py": ("eus",),
    "test_scenes_reader.py": ("ocr",),
    "test_scenegen.py": ("ocr",),
    "test_options.py": ("ocr",),
    "test_expansion.py": ("ocr",),
    "test_injection.py": ("ocr",),
    "test_runs.py": ("ocr",),
    "test_crash.py": ("ocr",),
    "test_cli_e2e.py": ("ocr",),
    "test_web_server.py": ("ocr",),
    "test_interventions.py": ("ocr",),
    "test_approvals.py": ("ocr",),
    "test_usual.py": ("ocr",),
    "test_mcp.py": ("ocr",),
}
"""The heavy parts each test module runs, for every test in it."""

FIXTURE_MARKS: dict[str, tuple[str, ...]] = {
    "reader": ("ocr",),
}
"""The heavy parts behind a fixture, for every test that uses it (in any module)."""

TEST_MARKS: dict[str, tuple[str, ...]] = {
    "test_storefront.py::test_a_fridge_door_with_two_line_labels_reads_whole_names": ("ocr",),
    "test_embed.py::test_damaged_copy_is_rebuilt": ("slow",),
    "test_embed.py::test_the_int8_copy_is_made_once_and_reused": ("slow",),
    "test_embed.py::test_copies_of_an_earlier_layout_are_removed": ("slow",),
    "test_cli_not_done.py::test_allow_partial_runs_the_rest_and_the_recall_shows_it_again":
        ("slow",),
    "test_web_audit.py::test_three_identical_answers_at_once_end_the_run_once_in_the_audit":
        ("ocr",),
    "test_web_audit.py::test_a_kill_9_loses_no_robot_action_from_the_audit": ("ocr",),
    "test_hardening.py::test_sigterm_stops_in_a_bounded_grace_and_leaves_the_rest_durable":
        ("ocr",),
    **{f"test_hardening.py::{name}": ("slow",) for name in (
        "test_an_unauthenticated_huge_post_is_refused_before_its_body_is_read",
        "test_malformed_json_without_a_token_gets_401_with_one_gets_a_one_line_400",
        "test_a_body_over_the_limit_is_refused_while_it_streams",
        "test_a_websocket_message_over_the_limit_closes_the_socket",
        "test_revoking_or_replacing_a_token_closes_its_open_websockets",
        "test_a_spoofed_forwarded_address_gets_no_fresh_login_allowance",
        "test_forwarded_addresses_are_believed_only_from_configured_proxies",
        "test_the_websocket_login_is_throttled_without_http",
        "test_a_read_only_database_is_one_line_and_nonzero",
        "test_planning_is_fair_bounded_and_cancellable")},
}
"""Markers of single tests: a heavy part a test uses without a fixture, and ``slow`` for tests
that need none of the heavy parts but take several seconds each on 2 cores (they rebuild the
embedder's int8 copy, or run ``errandbot`` many times), left out of ``make check`` so that it
stays within a minute."""

def _clean_environment() -> None:
    for name in list(os.environ):
        if name.startswith("ERRANDBOT_") and name not in KEEP:
            del os.environ[name]
    os.environ["ERRANDBOT_DATA_DIR"] = tempfile.mkdtemp(prefix="errandbot-tests-")


_clean_environment()


LONGEST_FIRST = ("test_crash.py", "test_usual.py", "test_web_browser.py", "test_ros2.py",
                 "test_mcp.py", "test_hardening.py", "test_web_audit.py", "test_ros1.py",
                 "test_web_server.py", "test_approvals.py", "test_planner_local.py",
                 "test_planner_openai.py", "test_durable.py", "test_cli_e2e.py", "test_runs.py",
                 "test_interventions.py", "test_scenegen.py")
"""The modules that take longest, longest first: with a file to a worker (``make test``), a
long file started last would keep one worker busy while the others wait; order only, so a
stale entry costs time, never a result. ``make test`` passes ``--no-loadscope-reorder``: by
default pytest-xdist reorders the files by how many tests each has, which put the long files
with few tests (a browser, a crash loop) last."""


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Give each test the markers of the heavy parts it runs; the longest modules first."""
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))
    for item in items:
        names = set(MODULE_MARKS.get(item.path.name, ()))
        for fixture in getattr(item, "fixturenames", ()):
            names.update(FIXTURE_MARKS.get(fixture, ()))
        names.update(TEST_MARKS.get(f"{item.path.name}::{item.name.split('[')[0]}", ()))
        callspec = getattr(item, "callspec", None)
        if callspec is not None and "postgresql" in callspec.params.values():
            names.add("postgres")
        for name in sorted(names):
            item.add_marker(getattr(pytest.mark, name))
