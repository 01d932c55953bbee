"""The task library on a real SQLite file with the real embedder: storage and recall rules."""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from errandbot.embed import Embedder
from errandbot.errors import InputError
from errandbot.library import (
    RecallHit,
    StoredTask,
    TaskLibrary,
    canonical_text,
    rename_script,
)

FRIDGE = "Go to the fridge and give me @drink@"
SUBWAY = "Go to the Subway and buy @food@"

PLACES = {
    "subway": "/eng2/2f/subway-front",
    "familymart": "/eng2/2f/familymart",
    "fridge": "/eng2/7f/room73B2-fridge-front",
    "kitchen": "/eng2/3f/small-kitchen",
}


def places(sentence: str) -> list[str]:
    """The place symbols a sentence mentions, from a small word table."""
    words = re.findall(r"[a-z]+", sentence.lower())
    return [PLACES[w] for w in words if w in PLACES]


@pytest.fixture(scope="module")
def embedder() -> Embedder:
    e = Embedder()
    e.start()
    return e


@pytest.fixture
def lib(tmp_path: Path, embedder: Embedder) -> Iterator[TaskLibrary]:
    library = TaskLibrary(tmp_path / "sub" / "tasks.db", embedder)
    library.open()
    yield library
    library.close()


def fridge_task(approved: bool = True) -> StoredTask:
    return StoredTask(
        instruction=FRIDGE,
        variables=["drink"],
        plan=[
            "Go to the fridge.",
            "Find @drink@.",
            "Pick @drink@.",
            "Go to @user@.",
            "Pass @drink@.",
        ],
        script={
            "calls": [
                {"skill": "go", "args": {"place": "/eng2/7f/room73B2-fridge-front"}},
                {"skill": "find", "args": {"object": "@drink@"}},
                {"skill": "pass", "args": {"object": "@drink@"}},
            ]
        },
        approved=approved,
    )


def subway_task() -> StoredTask:
    return StoredTask(
        instruction=SUBWAY,
        variables=["food"],
        plan=["Go to the Subway.", "Buy @food@.", "Go to @user@.", "Pass @food@."],
        script={
            "calls": [
                {"skill": "go", "args": {"place": "/eng2/2f/subway-front"}},
                {"skill": "buy", "args": {"item": "@food@"}},
            ]
        },
    )


def test_constructor_opens_nothing(tmp_path: Path) -> None:
    TaskLibrary(tmp_path / "a" / "tasks.db")
    assert not (tmp_path / "a").exists()


def test_open_creates_folder_and_schema(tmp_path: Path, embedder: Embedder) -> None:
    path = tmp_path / "deep" / "er" / "tasks.db"
    with TaskLibrary(path, embedder) as library:
        assert library.list() == []
    assert path.is_file()


def test_canonical_text_neutralises_variables() -> None:
    assert canonical_text("give me @drink@") == canonical_text("give me @snack@")
    assert canonical_text("bring @food@ to @user@") == "bring something to me"


def test_save_get_roundtrip(lib: TaskLibrary) -> None:
    task = fridge_task()
    task_id = lib.save(task)
    assert task.id == task_id
    got = lib.get(task_id)
    assert got.instruction == FRIDGE
    assert got.variables == ["drink"]
    assert got.plan == task.plan
    assert got.script == task.script
    assert got.approved is True
    assert got.uses == 0
    assert got.created_at and got.created_at == task.created_at


def test_get_unknown_id(lib: TaskLibrary) -> None:
    with pytest.raises(InputError, match="no task with id 99"):
        lib.get(99)


def test_paraphrase_recalled(lib: TaskLibrary) -> None:
    fid = lib.save(fridge_task())
    hit = lib.recall("Bring me @drink@ from the fridge")
    assert isinstance(hit, RecallHit)
    assert hit.accepted and hit.task.id == fid
    assert hit.renames == {}
    assert 0.72 <= hit.score < 1.0
    assert f"matched task {fid}" in hit.reason and f"{hit.score:.2f}" in hit.reason
    print(f"paraphrase score (drink): {hit.score:.3f}")


def test_paraphrase_with_renamed_variable(lib: TaskLibrary) -> None:
    lib.save(fridge_task())
    hit = lib.recall("Bring me @snack@ from the fridge", places=places)
    assert hit is not None and hit.accepted
    assert hit.renames == {"drink": "snack"}
    print(f"paraphrase score (snack): {hit.score:.3f}")
    renamed = rename_script(hit.task.script, hit.renames)
    assert renamed["calls"][1]["args"]["object"] == "@snack@"
    assert "@drink@" not in str(renamed)


def test_subway_not_recalled_as_fridge(lib: TaskLibrary) -> None:
    lib.save(fridge_task())
    sid = lib.save(subway_task())
    hit = lib.recall("Buy @food@ at the Subway")
    assert hit is not None and hit.task.id == sid
    print(f"paraphrase score (subway): {hit.score:.3f}")
    again = lib.recall("Go to the Subway and buy @lunch@")
    assert again is not None and again.task.id == sid


def test_subway_alone_does_not_recall_fridge(lib: TaskLibrary) -> None:
    lib.save(fridge_task())
    assert lib.recall(SUBWAY) is None
    assert lib.recall(SUBWAY, places=places) is None


def test_familymart_refused_for_places(lib: TaskLibrary) -> None:
    sid = lib.save(subway_task())
    ask = "Go to the FamilyMart and buy @food@"
    assert lib.recall(ask, places=places) is None
    assert lib.recall(ask, places=places, threshold=0.3) is None
    [hit] = lib.candidates(ask, places=places, threshold=0.3)
    assert hit.task.id == sid and not hit.accepted
    assert "places differ" in hit.reason
    assert "/eng2/2f/subway-front" in hit.reason and "/eng2/2f/familymart" in hit.reason
    print(f"subway vs familymart score: {hit.score:.3f}")
    assert lib.recall(ask, threshold=0.3) is not None


def test_places_refuse_above_threshold(lib: TaskLibrary) -> None:
    lib.save(fridge_task())
    ask = "Go to the kitchen and give me @drink@"
    without = lib.recall(ask)
    assert without is not None and without.score >= 0.72
    assert lib.recall(ask, places=places) is None
    [hit] = lib.candidates(ask, places=places)
    assert not hit.accepted and "places differ" in hit.reason
    assert "below threshold" not in hit.reason


def test_variable_count_must_match(lib: TaskLibrary) -> None:
    lib.save(fridge_task())
    ask = "Go to the fridge and give me @drink@ and @snack@"
    assert lib.recall(ask, threshold=0.3) is None
    [hit] = lib.candidates(ask, threshold=0.3)
    assert "variables differ" in hit.reason


def test_candidates_top_k_sorted(lib: TaskLibrary) -> None:
    lib.save(fridge_task())
    lib.save(subway_task())
    lib.save(StoredTask("Say hello to @person@", ["person"], ["Greet @person@."], {}))
    hits = lib.candidates("Bring me @drink@ from the fridge", k=2)
    assert len(hits) == 2
    assert hits[0].score >= hits[1].score
    assert hits[0].accepted and not hits[1].accepted
    assert "below threshold" in hits[1].reason
    assert lib.candidates("anything", k=0) == []


def test_unapproved_never_recalled(lib: TaskLibrary) -> None:
    task = fridge_task(approved=False)
    lib.save(task)
    assert lib.recall(FRIDGE) is None
    assert lib.candidates(FRIDGE) == []
    assert [t.approved for t in lib.list()] == [False]
    task.approved = True
    lib.save(task)
    hit = lib.recall(FRIDGE)
    assert hit is not None and hit.task.id == task.id and hit.score > 0.99


def test_forget(lib: TaskLibrary) -> None:
    fid = lib.save(fridge_task())
    lib.save(subway_task())
    lib.forget(fid)
    assert [t.instruction for t in lib.list()] == [SUBWAY]
    assert lib.recall("Bring me @drink@ from the fridge") is None
    with pytest.raises(InputError, match=f"no task with id {fid}"):
        lib.forget(fid)


def test_mark_used(lib: TaskLibrary) -> None:
    fid = lib.save(fridge_task())
    lib.mark_used(fid)
    lib.mark_used(fid)
    assert lib.get(fid).uses == 2
    with pytest.raises(InputError):
        lib.mark_used(fid + 100)


def test_update_unknown_id_refused(lib: TaskLibrary) -> None:
    task = fridge_task()
    task.id = 42
    with pytest.raises(InputError, match="no task with id 42"):
        lib.save(task)


def test_persistence_across_reopen(tmp_path: Path, embedder: Embedder) -> None:
    path = tmp_path / "tasks.db"
    first = TaskLibrary(path, embedder)
    first.open()
    fid = first.save(fridge_task())
    first.mark_used(fid)
    first.close()
    second = TaskLibrary(path, embedder)
    second.open()
    try:
        got = second.get(fid)
        assert got.uses == 1 and got.script == fridge_task().script
        hit = second.recall("Bring me @snack@ from the fridge")
        assert hit is not None and hit.task.id == fid and hit.renames == {"drink": "snack"}
    finally:
        second.close()


def test_rename_script_whole_variables_only() -> None:
    script: dict[str, Any] = {
        "say": "I brought @drink@, not @drinks@ or drink or @drink_can@",
        "nested": [{"@drink@": ["@drink@", 3, None]}, ("@a@", "@b@")],
        "swap": "@a@ then @b@",
    }
    out = rename_script(script, {"drink": "snack", "a": "b", "b": "a"})
    assert out["say"] == "I brought @snack@, not @drinks@ or drink or @drink_can@"
    assert out["nested"] == [{"@snack@": ["@snack@", 3, None]}, ("@b@", "@a@")]
    assert out["swap"] == "@b@ then @a@"
    assert script["say"] == "I brought @drink@, not @drinks@ or drink or @drink_can@"


def test_open_refuses_a_file_that_is_not_a_database(tmp_path: Path, embedder: Embedder) -> None:
    path = tmp_path / "tasks.db"
    path.write_text("these are not the tasks you are looking for\n" * 100)
    with pytest.raises(InputError, match="cannot open task library"):
        TaskLibrary(path, embedder).open()
