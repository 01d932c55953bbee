"""The people corpora (benchmarks/data/people.jsonl, people2.jsonl to people7.jsonl) are well
formed: fast checks, no model.

Each file is checked on its own: every row parses, ids are unique, every place symbol an
expected call names exists in the row's world, every expected skill is a built-in skill, every
variable an expected call names is in the row's text, and both worlds and both halves of the
fixed split (dev / held-out) have rows. No errand text is in two files. people4 (written blind
to stress several errands at once) and people5 (written blind in the voices of ten kinds of
sender), people6 and people7 (written blind in ten more voices each) are also checked for their
stated make-up.
"""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path
from typing import Any

import pytest

from errandbot.places import PlaceMap
from errandbot.skills import SkillLibrary

ROOT = Path(__file__).resolve().parents[1]
CORPORA = [ROOT / "benchmarks" / "data" / name for name in ("people.jsonl", "people2.jsonl",
                                                                "people3.jsonl", "people4.jsonl",
                                                                "people5.jsonl", "people6.jsonl",
                                                                "people7.jsonl")]
HOME = ROOT / "benchmarks" / "data" / "home.yaml"
KEYS = {"id", "world", "text", "expect", "not_done", "tags", "alt"}
TOKEN = re.compile(r"^(?P<skill>[a-z_]+)(?::(?P<arg>[^?]+))?(?P<optional>\?)?$")


def _rows(corpus: Path) -> list[dict[str, Any]]:
    lines = corpus.read_text(encoding="utf-8").splitlines()
    rows = []
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError as exc:  # pragma: no cover - the message is the point
            pytest.fail(f"{corpus.name}:{number}: not JSON: {exc}")
        assert isinstance(row, dict), f"{corpus.name}:{number}: not an object"
        rows.append(row)
    return rows


def _half(text: str) -> str:
    return "dev" if hashlib.sha256(text.encode("utf-8")).digest()[0] % 2 == 0 else "held-out"


@pytest.fixture(scope="module", params=CORPORA, ids=[c.name for c in CORPORA])
def rows(request: pytest.FixtureRequest) -> list[dict[str, Any]]:
    return _rows(request.param)


@pytest.fixture(scope="module")
def worlds() -> dict[str, PlaceMap]:
    return {"eng2": PlaceMap.named("eng2"), "home": PlaceMap.load(HOME)}


def _readings(row: dict[str, Any]) -> list[list[str]]:
    if row["expect"] == "refuse":
        return []
    return [row["expect"], *row.get("alt", [])]


def test_rows_are_well_formed(rows: list[dict[str, Any]]) -> None:
    assert len(rows) >= 150
    for row in rows:
        where = row.get("id", row)
        assert {"id", "world", "text", "expect", "not_done", "tags"} <= set(row), where
        assert set(row) <= KEYS, f"{where}: unknown keys {set(row) - KEYS}"
        assert isinstance(row["id"], str) and row["id"], where
        assert row["world"] in {"eng2", "home"}, where
        assert isinstance(row["text"], str) and row["text"].strip(), where
        assert row["not_done"] in (0, 1, 2), where
        assert isinstance(row["tags"], list) and row["tags"], where
        assert all(isinstance(t, str) and t for t in row["tags"]), where
        if row["expect"] == "refuse":
            assert "alt" not in row, f"{where}: a refusal has no alternative readings"
            continue
        for reading in _readings(row):
            assert isinstance(reading, list) and reading, where
            assert any(not t.endswith("?") for t in reading), f"{where}: all tokens optional"
            for token in reading:
                assert isinstance(token, str) and TOKEN.match(token), f"{where}: {token!r}"


def test_ids_and_texts_are_unique(rows: list[dict[str, Any]]) -> None:
    ids = [r["id"] for r in rows]
    assert len(ids) == len(set(ids)), sorted({i for i in ids if ids.count(i) > 1})
    texts = [r["text"] for r in rows]
    assert len(texts) == len(set(texts))


def test_skills_are_builtin(rows: list[dict[str, Any]]) -> None:
    names = set(SkillLibrary.builtin().names())
    for row in rows:
        for reading in _readings(row):
            for token in reading:
                match = TOKEN.match(token)
                assert match and match["skill"] in names, f"{row['id']}: {token!r}"


def test_symbols_exist_in_the_world(rows: list[dict[str, Any]],
                                    worlds: dict[str, PlaceMap]) -> None:
    for row in rows:
        world = worlds[row["world"]]
        for reading in _readings(row):
            for token in reading:
                match = TOKEN.match(token)
                assert match
                arg = match["arg"]
                if arg and arg.startswith("/"):
                    world.get(arg)  # UnknownPlaceError names the row's symbol


def test_variables_come_from_the_text(rows: list[dict[str, Any]]) -> None:
    for row in rows:
        for reading in _readings(row):
            for token in reading:
                match = TOKEN.match(token)
                assert match
                arg = match["arg"] or ""
                if arg.startswith("@"):
                    assert arg in row["text"], f"{row['id']}: {arg} is not in the text"


def test_both_worlds_and_both_halves_have_rows(rows: list[dict[str, Any]]) -> None:
    for world in ("eng2", "home"):
        mine = [r for r in rows if r["world"] == world]
        assert mine, world
        assert {_half(r["text"]) for r in mine} == {"dev", "held-out"}, world
    assert any(r["expect"] == "refuse" for r in rows)
    assert any(r["not_done"] for r in rows)


def test_the_corpora_share_no_text() -> None:
    seen: dict[str, str] = {}
    for corpus in CORPORA:
        for row in _rows(corpus):
            text = " ".join(row["text"].lower().split())
            assert text not in seen, f"{corpus.name} {row['id']}: also {seen[text]}"
            seen[text] = f"{corpus.name} {row['id']}"


def _made_up_of(name: str, prefix: str, kinds: tuple[int, int, int],
                voices: set[str] | None = None, variables: int = 30) -> None:
    """``name`` has ids ``prefix``001-200, 001-100 in eng2 and 101-200 in home, each world
    ``kinds`` (doable, partly doable, refusals), at least ``variables`` with an @variable@,
    refusals with no ``not_done``; with ``voices``, 20 rows in each (the first tag names the
    sender)."""
    rows = _rows(ROOT / "benchmarks" / "data" / name)
    assert [r["id"] for r in rows] == [f"{prefix}{i:03d}" for i in range(1, 201)]
    for world, ids in (("eng2", range(1, 101)), ("home", range(101, 201))):
        mine = [r for r in rows if int(r["id"][1:]) in ids]
        assert {r["world"] for r in mine} == {world}
        made = [("refuse" if r["expect"] == "refuse" else "partly" if r["not_done"] else "doable")
                for r in mine]
        assert (made.count("doable"), made.count("partly"), made.count("refuse")) == kinds
        assert sum("@" in r["text"] for r in mine) >= variables, world
        assert all(r["not_done"] == 0 for r in mine if r["expect"] == "refuse"), world
    if voices is not None:
        said = [r["tags"][0] for r in rows]
        assert set(said) == voices
        assert all(said.count(v) == 20 for v in voices), {v: said.count(v) for v in voices}


def test_people4_has_its_stated_make_up() -> None:
    """people4: 55 doable, 30 partly doable and 15 refusals per world."""
    _made_up_of("people4.jsonl", "r", (55, 30, 15))


def test_people5_has_its_stated_make_up() -> None:
    """people5: 55 doable, 30 partly doable and 15 refusals per world, in ten voices."""
    _made_up_of("people5.jsonl", "s", (55, 30, 15), {
        "professor", "student", "visitor", "parent", "teen", "elderly", "child", "receptionist",
        "cleaner", "labtech"})


def test_people6_has_its_stated_make_up() -> None:
    """people6: 60 doable, 25 partly doable and 15 refusals per world, in ten more voices."""
    _made_up_of("people6.jsonl", "t", (60, 25, 15), {
        "engineer", "nurse", "grandparent", "manager", "nonnative", "walking", "formal",
        "texter", "teacher", "guest"})


def test_people7_has_its_stated_make_up() -> None:
    """people7: 60 doable, 25 partly doable and 15 refusals per world, in ten more voices."""
    _made_up_of("people7.jsonl", "u", (60, 25, 15), {
        "night-guard", "chef", "stt-disfluent", "bullets", "landmarks", "british",
        "american-casual", "passive", "rambler", "self-correcting"}, variables=29)
