"""One rule for a real component a test needs and this machine lacks: skip the test here, with
the reason, and fail it under ``CI=true``, where ``make test`` has installed everything and a
missing part is a broken set-up, not a choice.

Every helper that finds a component (``eus_harness.require_eus``, ``pg.require_server``, the
ROS master of ``test_ros1``, Chromium of ``test_web_browser``) ends in ``require``, so they read
``CI`` one way. Rejected alternative: skipping everywhere, which lets a CI run pass with the
ROS, PostgreSQL or browser tests silently not run.
"""

from __future__ import annotations

import os

import pytest

COMPONENTS = ("model", "ros", "ros2", "postgres", "browser", "eus", "ocr")
"""The heavy real parts, one pytest marker each (registered in ``pyproject.toml``)."""


def under_ci() -> bool:
    """Whether the tests run under CI (``CI=true``, any case; ``.ci/run`` sets it)."""
    return os.environ.get("CI", "").strip().lower() == "true"


def require(component: str, missing: str | None) -> None:
    """Go on if ``missing`` is None; else skip the test (fail it under CI), saying that
    ``component`` is missing and why (``missing``)."""
    if missing is None:
        return
    message = f"{component} is required: {missing} (scripts/setup.sh installs it)"
    if under_ci():
        pytest.fail(f"{message}; under CI=true a missing component fails", pytrace=False)
    pytest.skip(message)
