"""Rate limits (``errandbot.web.limits``), on a clock the test moves on by hand."""

from __future__ import annotations

import pytest

from errandbot.errors import InputError
from errandbot.web.limits import Rate, RateLimiter, rates_from_env


def test_a_bucket_allows_a_burst_then_refills() -> None:
    now = [100.0]
    limiter = RateLimiter({"errands": Rate(3, 0.3)}, clock=lambda: now[0])
    assert [limiter.take("errands", "alice") for _ in range(3)] == [0.0, 0.0, 0.0]
    wait = limiter.take("errands", "alice")
    assert wait == pytest.approx(0.1)
    assert limiter.take("errands", "bob") == 0.0
    now[0] += wait / 2
    assert limiter.take("errands", "alice") == pytest.approx(wait / 2)
    now[0] += wait
    assert limiter.take("errands", "alice") == 0.0
    assert limiter.take("errands", "alice") > 0.0


def test_rates_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ERRANDBOT_RATE_ERRANDS", "5/10")
    monkeypatch.delenv("ERRANDBOT_RATE_ANSWERS", raising=False)
    rates = rates_from_env()
    assert rates["errands"] == Rate(5, 10.0) and rates["answers"] == Rate(60, 60.0)
    for bad in ["5", "x/10", "0/10", "5/0", "5/inf"]:
        monkeypatch.setenv("ERRANDBOT_RATE_ERRANDS", bad)
        with pytest.raises(InputError, match="ERRANDBOT_RATE_ERRANDS"):
            rates_from_env()


def test_configured_rates_sit_between_the_defaults_and_the_environment(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("ERRANDBOT_RATE_ERRANDS", raising=False)
    monkeypatch.delenv("ERRANDBOT_RATE_ANSWERS", raising=False)
    rates = rates_from_env({"errands": "3/30", "answers": None})
    assert rates["errands"] == Rate(3, 30.0) and rates["answers"] == Rate(60, 60.0)
    monkeypatch.setenv("ERRANDBOT_RATE_ERRANDS", "5/10")
    assert rates_from_env({"errands": "3/30"})["errands"] == Rate(5, 10.0)
    monkeypatch.delenv("ERRANDBOT_RATE_ERRANDS")
    with pytest.raises(InputError, match="serve.rate_errands"):
        rates_from_env({"errands": "often"})
