"""Bad input on the command line: one line naming what is wrong, exit 2, before anything runs."""

from __future__ import annotations

from pathlib import Path

import pytest

from errandbot.cli import main


@pytest.mark.parametrize("extra,says", [
    (["--choose", "food="], "--choose food=: give the text"),
    (["--db", ""], "--db '': give a SQLite file path"),
    (["--answer-timeout", "nan"], "--answer-timeout nan"),
    (["--answer-timeout", "-1"], "--answer-timeout -1.0"),
])
def test_bad_flags_are_refused_in_one_line(extra: list[str], says: str, tmp_path: Path,
                                           monkeypatch: pytest.MonkeyPatch,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    code = main(["run", "Go to the Subway and buy @food@.", "--yes", *extra])
    err = capsys.readouterr().err
    assert code == 2 and says in err and len(err.strip().splitlines()) == 1, err


def test_an_instruction_with_escape_sequences_is_refused(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    code = main(["plan", "Go to the \x1b[31mSubway\x1b[0m"])
    assert code == 2 and "control characters" in capsys.readouterr().err
