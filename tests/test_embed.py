"""The real MiniLM int8 embedder: shape, unit rows, meaning, and speed."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from errandbot.embed import DIM, Embedder


@pytest.fixture(scope="module")
def embedder() -> Embedder:
    e = Embedder()
    e.start()
    return e


def test_constructor_loads_nothing() -> None:
    assert not Embedder().started


def test_embed_starts_on_demand() -> None:
    e = Embedder()
    out = e.embed(["hello robot"])
    assert e.started
    assert out.shape == (1, DIM)


def test_shape_dtype_and_unit_rows(embedder: Embedder) -> None:
    out = embedder.embed(["Go to the fridge", "Buy a sandwich at the Subway", "x"])
    assert out.shape == (3, DIM)
    assert out.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-5)
    assert np.all(np.isfinite(out))


def test_empty_input(embedder: Embedder) -> None:
    assert embedder.embed([]).shape == (0, DIM)


def test_single_string_is_refused(embedder: Embedder) -> None:
    with pytest.raises(TypeError):
        embedder.embed("Go to the fridge")


def test_batch_equals_single(embedder: Embedder) -> None:
    """A stored task embedded in a batch matches the same text embedded alone as a query."""
    texts = ["Go to the fridge and give me something to drink", "hi"]
    batch = embedder.embed(texts)
    for i, t in enumerate(texts):
        np.testing.assert_allclose(batch[i], embedder.embed([t])[0], atol=1e-6)


def test_case_insensitive_uncased_tokenizer(embedder: Embedder) -> None:
    a, b = embedder.embed(["Go to the SUBWAY", "go to the subway"])
    assert float(a @ b) > 0.999


def test_paraphrase_closer_than_unrelated(embedder: Embedder) -> None:
    v = embedder.embed(
        [
            "Go to the fridge and give me something to drink",
            "Bring me something to drink from the fridge",
            "Say hello to the visitor at the entrance",
        ]
    )
    para = float(v[0] @ v[1])
    other = float(v[0] @ v[2])
    assert para > 0.75
    assert other < 0.5


def test_long_input_is_truncated(embedder: Embedder) -> None:
    out = embedder.embed(["go to the fridge " * 200])
    assert out.shape == (1, DIM)
    assert abs(float(np.linalg.norm(out[0])) - 1.0) < 1e-5


def test_the_int8_copy_is_made_once_and_reused(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, embedder: Embedder) -> None:
    """The first start writes the model with int8 weights (a quarter of the float size) to
    the cache; a later start loads that copy; both embed alike."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    sentence = ["Go to the fridge and give me something"]
    first = Embedder()
    vector = first.embed(sentence)
    [folder] = (tmp_path / "errandbot" / "models").iterdir()
    assert sorted(p.name for p in folder.iterdir()) == ["model-int8.onnx"]
    assert 15 * 2**20 < (folder / "model-int8.onnx").stat().st_size < 30 * 2**20
    made = (folder / "model-int8.onnx").stat().st_mtime_ns
    second = Embedder()
    np.testing.assert_allclose(second.embed(sentence), vector, atol=1e-6)
    assert (folder / "model-int8.onnx").stat().st_mtime_ns == made
    np.testing.assert_allclose(embedder.embed(sentence), vector, atol=1e-6)


def test_damaged_copy_is_rebuilt(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    Embedder().start()
    [folder] = (tmp_path / "errandbot" / "models").iterdir()
    (folder / "model-int8.onnx").write_bytes(b"not a model")
    out = Embedder().embed(["hello robot"])
    assert out.shape == (1, DIM) and abs(float(np.linalg.norm(out[0])) - 1.0) < 1e-5
    assert (folder / "model-int8.onnx").stat().st_size > 15 * 2**20


def test_copies_of_an_earlier_layout_are_removed(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    old = tmp_path / "errandbot" / "models" / "minilm-0000000000000000"
    old.mkdir(parents=True)
    (old / "model.onnx").write_bytes(b"float copy")
    (old / "model.data").write_bytes(b"float weights")
    Embedder().start()
    folders = list((tmp_path / "errandbot" / "models").iterdir())
    assert old not in folders and len(folders) == 1


def test_processes_starting_together_on_a_fresh_machine_share_one_copy(tmp_path: Path) -> None:
    """The test suite's workers, or a server and a CLI started at once, each make the int8
    copy when the cache is empty: none may remove a copy another is still making (a first
    ``make test`` on a fresh machine failed that way), and one copy is left."""
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path)}
    code = "from errandbot.embed import Embedder; Embedder().start(); print('ok')"
    procs = [subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(3)]
    results = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0, 0], [err[-2000:] for _, err in results]
    folders = list((tmp_path / "errandbot" / "models").iterdir())
    assert len(folders) == 1 and (folders[0] / "model-int8.onnx").is_file()
