"""The task library with the real embedder, on a SQLite file and on a real PostgreSQL server:
storage, recall rules, the in-memory index and its refresh when another process changes the table.
"""

from __future__ import annotations

import re
import socket
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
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
from pg import BACKENDS, database_for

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


@pytest.fixture(params=BACKENDS)
def target(request: pytest.FixtureRequest, tmp_path: Path) -> str:
    """A fresh database of each backend (a file in a folder that does not exist yet)."""
    if request.param == "sqlite":
        return str(tmp_path / "sub" / "tasks.db")
    return database_for(request.param, tmp_path)


@pytest.fixture
def lib(target: str, embedder: Embedder) -> Iterator[TaskLibrary]:
    library = TaskLibrary(target, embedder)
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
    # without a place finder the names still differ as words
    assert lib.recall(ask, threshold=0.3) is None
    [blind] = lib.candidates(ask, threshold=0.3)
    assert "words differ: stored says subway, asked says familymart" in blind.reason


def test_places_refuse_above_threshold(lib: TaskLibrary) -> None:
    lib.save(fridge_task())
    ask = "Go to the kitchen and give me @drink@"
    [without] = lib.candidates(ask)
    assert without.score >= 0.72 and not without.accepted
    assert "words differ: stored says fridge, asked says kitchen" in without.reason
    assert lib.recall(ask, places=places) is None
    [hit] = lib.candidates(ask, places=places)
    assert not hit.accepted and "places differ" in hit.reason
    assert "below threshold" not in hit.reason
    assert "words differ" not in hit.reason   # place names are compared as places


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


def test_persistence_across_reopen(target: str, embedder: Embedder) -> None:
    path = target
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


def kitchen_task(thing: str) -> StoredTask:
    return StoredTask(
        instruction=f"Bring me the {thing} from the kitchen",
        variables=[],
        plan=["Go to the kitchen.", f"Pick the {thing}.", "Go to @user@.", "Pass."],
        script={"calls": [{"skill": "go_to", "args": {"place": "/eng2/3f/small-kitchen"}},
                          {"skill": "pick", "args": {"item": thing}},
                          {"skill": "go_to", "args": {"place": "@user@"}},
                          {"skill": "pass", "args": {}}]},
    )


def test_objects_of_the_script_must_be_mentioned(lib: TaskLibrary) -> None:
    cid = lib.save(kitchen_task("red cup"))
    hit = lib.recall("Could you fetch the red cup from the kitchen for me", places=places)
    assert hit is not None and hit.task.id == cid
    assert lib.recall("Bring me the blue cup from the kitchen", places=places) is None
    [refused] = lib.candidates("Bring me the blue cup from the kitchen", k=1, places=places)
    assert refused.score >= 0.72 and not refused.accepted
    assert "objects differ" in refused.reason and "'red cup'" in refused.reason
    assert "below threshold" not in refused.reason


def test_index_follows_changes_made_by_another_library(target: str, embedder: Embedder) -> None:
    first = TaskLibrary(target, embedder)
    second = TaskLibrary(target, embedder)
    try:
        assert first.recall("Bring me @drink@ from the fridge") is None
        fid = second.save(fridge_task())
        hit = first.recall("Bring me @drink@ from the fridge")
        assert hit is not None and hit.task.id == fid
        second.forget(fid)
        assert first.recall("Bring me @drink@ from the fridge") is None
        task = fridge_task(approved=False)
        second.save(task)
        assert first.recall(FRIDGE) is None
        task.approved = True
        second.save(task)
        again = first.recall(FRIDGE)
        assert again is not None and again.task.id == task.id
    finally:
        first.close()
        second.close()


def test_large_library_ranks_like_a_full_scan(lib: TaskLibrary, embedder: Embedder) -> None:
    rng = np.random.default_rng(7)
    real = [fridge_task(), subway_task(), kitchen_task("banana"), kitchen_task("apple")]
    real_vectors = embedder.embed([canonical_text(t.instruction) for t in real])
    near = real_vectors[rng.integers(0, len(real), 1500)]
    noise = rng.standard_normal(near.shape).astype(np.float32) * 0.05
    fake = near + noise
    fake /= np.linalg.norm(fake, axis=1, keepdims=True)
    fillers = [StoredTask(f"Errand number {i}", [], [], {}) for i in range(len(fake))]
    ids = lib.save_many(fillers, fake)
    real_ids = lib.save_many(real, real_vectors)
    assert len(ids) == 1500 and ids == sorted(ids) and real_ids[0] > ids[-1]
    assert lib.count() == 1504
    hit = lib.recall("Bring me @snack@ from the fridge", places=places)
    assert hit is not None and hit.task.id == real_ids[0] and hit.renames == {"drink": "snack"}
    query = embedder.embed([canonical_text("Bring me the apple from the kitchen")])[0]
    full = np.concatenate([fake, real_vectors]) @ query
    best = [ids + real_ids][0][int(np.argmax(full))]
    [top] = lib.candidates("Bring me the apple from the kitchen", k=1)
    assert top.task.id == best
    assert abs(top.score - float(full.max())) < 1e-4
    assert 0 < lib.index_bytes < 1504 * 700


def test_unreachable_postgresql_is_a_clean_error(embedder: Embedder) -> None:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    library = TaskLibrary(f"postgresql://nobody:secret@127.0.0.1:{port}/x", embedder)
    with pytest.raises(InputError, match="cannot open task library") as info:
        library.open()
    assert "secret" not in str(info.value)


# --- what an errand asks for beyond its wording (errandbot.gist) ------------------------------

HOUSE = {"tv table": "/h/tv-table", "living room": "/h/living-room", "office": "/h/office",
         "kitchen": "/h/kitchen", "lamp": "/h/lamp", "fridge": "/h/fridge",
         "refrigerator": "/h/fridge"}
_HOUSE = re.compile(r"\b(" + "|".join(sorted(HOUSE, key=len, reverse=True)) + r")\b")


def house(sentence: str) -> list[str]:
    """Place symbols of a small house, found by phrase (two names for the fridge)."""
    return [HOUSE[m.group(1)] for m in _HOUSE.finditer(sentence.lower())]


def plain(instruction: str) -> StoredTask:
    return StoredTask(instruction, [], [], {"calls": []})


@pytest.fixture
def errands(lib: TaskLibrary) -> dict[str, int]:
    stored = ["Follow Liam from the TV table to the living room",
              "Could you pick up the telephone",
              "Lead the person wearing a white coat from the lamp to the kitchen",
              "Take the red cup to the kitchen",
              "Locate a lying person in the office and follow them"]
    return {text: lib.save(plain(text)) for text in stored}


@pytest.mark.parametrize("ask, stored, why", [
    ("Escort Liam from the TV table to the living room",
     "Follow Liam from the TV table to the living room",
     "actions differ: stored follow to a place, asked guide to a place"),
    ("Can you bring me the telephone", "Could you pick up the telephone",
     "actions differ: stored pick, asked bring/guide"),
    ("Locate a lying person in the office and follow them to the office",
     "Locate a lying person in the office and follow them",
     "actions differ: stored find/find_person, follow, asked find/find_person, follow to a place"),
    ("Lead the person wearing a white shirt from the lamp to the kitchen",
     "Lead the person wearing a white coat from the lamp to the kitchen",
     "words differ: stored says coat, asked says shirt"),
])
def test_another_errand_that_reads_alike_is_refused(lib: TaskLibrary, errands: dict[str, int],
                                                    ask: str, stored: str, why: str) -> None:
    assert lib.recall(ask, places=house) is None
    [hit] = lib.candidates(ask, k=1, places=house)
    assert hit.task.id == errands[stored] and not hit.accepted
    assert hit.score >= 0.75, "the embedding alone would have taken it"
    assert why in hit.reason and "below threshold" not in hit.reason


@pytest.mark.parametrize("ask, stored", [
    ("Could you please carry the red cup to the kitchen for me", "Take the red cup to the kitchen"),
    ("Please follow Liam from the TV table to the living room",
     "Follow Liam from the TV table to the living room"),
    ("I need you to find a lying person in the office and follow them",
     "Locate a lying person in the office and follow them"),
])
def test_other_wording_of_the_same_errand_is_recalled(lib: TaskLibrary, errands: dict[str, int],
                                                       ask: str, stored: str) -> None:
    hit = lib.recall(ask, places=house)
    assert hit is not None and hit.task.id == errands[stored], lib.candidates(ask, places=house)


def test_place_names_are_compared_as_places(lib: TaskLibrary) -> None:
    fid = lib.save(fridge_task())
    ask = "Fetch @snack@ from the refrigerator for me"
    hit = lib.recall(ask, places=house)
    assert hit is not None and hit.task.id == fid and hit.renames == {"drink": "snack"}
    [blind] = lib.candidates(ask, k=1)   # no place finder: "refrigerator" is just a word
    assert not blind.accepted and "asked says refrigerator" in blind.reason


def test_query_embedding_is_reused(lib: TaskLibrary, monkeypatch: pytest.MonkeyPatch) -> None:
    lib.save(fridge_task())
    calls: list[list[str]] = []
    real = lib.embedder.embed

    def counting(texts: Any) -> np.ndarray:
        calls.append(list(texts))
        return real(texts)

    monkeypatch.setattr(lib.embedder, "embed", counting)
    first = lib.recall("Bring me @drink@ from the fridge")
    again = lib.candidates("Bring me @snack@ from the fridge", k=1)
    assert first is not None and again[0].task.id == first.task.id
    assert calls == [["Bring me something from the fridge"]]


def test_one_blas_thread_is_restored() -> None:
    from errandbot.library import _openblas, one_blas_thread

    blas = _openblas()
    if blas is None:   # numpy on another BLAS: the block runs as it is
        with one_blas_thread():
            assert float(np.ones(3) @ np.ones(3)) == 3.0
        return
    getter, _ = blas
    before = getter()
    with one_blas_thread():
        assert getter() == 1
    assert getter() == before


def test_recall_judges_only_the_best_few(lib: TaskLibrary, embedder: Embedder,
                                         monkeypatch: pytest.MonkeyPatch) -> None:
    """Lookalikes that are all refused keep recall from looking further than ``DEPTH``."""
    import errandbot.library

    ask = "Bring me @snack@ from the fridge"
    query = embedder.embed([canonical_text(ask)])[0]
    fid = lib.save(fridge_task())
    rng = np.random.default_rng(3)
    near = query + rng.standard_normal((12, query.shape[0])).astype(np.float32) * 0.005
    near /= np.linalg.norm(near, axis=1, keepdims=True)
    lib.save_many([plain(f"Errand number {i}") for i in range(12)], near)
    monkeypatch.setattr(errandbot.library, "DEPTH", 16)
    hit = lib.recall(ask, places=places)
    assert hit is not None and hit.task.id == fid
    monkeypatch.setattr(errandbot.library, "DEPTH", 8)
    assert lib.recall(ask, places=places) is None
    assert fid in [h.task.id for h in lib.candidates(ask, k=13, places=places)]
