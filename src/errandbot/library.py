"""The task library: stored instructions with their plans and scripts, recalled by meaning.

Each task keeps its instruction, a canonical text in which every ``@name@`` is replaced by a
neutral word (so "give me @drink@" and "give me @snack@" embed alike), and that text's
embedding. Recall ranks the approved tasks by cosine similarity, then accepts a hit only if its
score passes ``THRESHOLD`` and it also has the same number of variables, the same places (when
the caller supplies a place finder: "buy @food@ at the Lawson" and "... at the Subway" score
close, and only the place check keeps one from running the other's script), mentions every
object the stored script acts on by name ("bring me the apple" does not run the stored "bring me
the banana"), and asks for the same actions and names the same things (``errandbot.gist``:
"escort Ken to the lab" is not "follow Ken to the lab", "the man in the grey jacket" is not
"... in the grey coat"). Every check that fails is given in the hit's reason. Those checks, not
the score, are what refuse a different errand that reads alike, so the threshold is lower than a
score-only rule would need. Recall judges at most the ``DEPTH`` best-scoring tasks.

Design decision: the ranking runs on an in-memory index refreshed from the database when the
table changes (new rows are appended; an update or delete reloads it): every embedding as int8
with a per-row scale (384 bytes a task), and a 64-wide projection onto the stored vectors'
principal directions (256 bytes a task). A query scores the projection (one small matrix-vector
product, on one BLAS thread), re-scores the best few hundred on the int8 rows, and the rows it
judges are read back with their float32 embeddings for the exact score it reports, in chunks
that grow while candidates are refused; tasks stored with the same instruction and script are
judged once a query. At 100k tasks that is about 65 MB and a few milliseconds. Rejected
alternatives: a float32 scan of every row (150 MB, tens of milliseconds at 100k on a busy
machine), and a vector index (FAISS, pgvector), a native dependency that PostgreSQL 15 here does
not even package.
"""

from __future__ import annotations

import builtins
import contextlib
import ctypes
import itertools
import json
import re
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Generator, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
from sqlalchemy import Connection, bindparam, delete, func, insert, select, update

from errandbot.embed import DIM, Embedder, release_freed_memory
from errandbot.errors import ErrandError, InputError
from errandbot.gist import GistReader, action_difference, word_difference
from errandbot.skills import SkillLibrary
from errandbot.store import Database
from errandbot.store.models import (
    audit,
    library_meta,
    runs,
    standing_approvals,
    task_settings,
    tasks,
)
from errandbot.template import USER, is_variable, variables_in

THRESHOLD = 0.65
"""The score a stored task needs before the other checks are asked; the checks of places,
objects, actions and words (``errandbot.gist``) are what refuse a different errand that reads
alike, so the score only has to keep out what reads differently."""

DEPTH = 128
"""How many of the best-scoring tasks recall judges before it gives up. A large library holds
many tasks that read like any instruction (1,800 above the threshold for some GPSR commands among
100k tasks), all refused when the errand is new; judging them all took 100 ms. The task recall
takes was never below the 17th in the benchmark at 100k tasks."""

NEUTRAL = "something"
"""The word that stands in for an ordinary variable in the canonical text."""

PROJECTION = 64
"""Width of the projection that pre-ranks all tasks."""

SHORTLIST = 256
"""How many pre-ranked tasks are re-scored on their full (int8) embedding per round."""

_USER_WORD = "me"
_VAR = re.compile(r"@([A-Za-z0-9_-]+)@")
_WORD = re.compile(r"[a-z0-9]+")
_FILLER = frozenset({"a", "an", "the", "some", "of", "to", "me", "my", "your", "this", "that"})
_FIT_ROWS = 8192
_LOAD_CHUNK = 4096
_JUDGE_CHUNK = 8
_JUDGE_CHUNK_MAX = 64
_QUERY_CACHE = 256

_COLUMNS = (tasks.c.id, tasks.c.instruction, tasks.c.variables, tasks.c.plan, tasks.c.script,
            tasks.c.approved, tasks.c.created_at, tasks.c.uses)


@dataclass
class StoredTask:
    """One task as the library keeps it: the instruction, its plan steps and compiled script."""

    instruction: str
    variables: list[str]
    plan: list[str]
    script: dict[str, Any]
    approved: bool = True
    id: int | None = None
    created_at: str | None = None
    uses: int = 0


@dataclass
class RecallHit:
    """A stored task scored against a new instruction, with why it was accepted or refused."""

    task: StoredTask
    score: float
    renames: dict[str, str] = field(default_factory=dict)
    accepted: bool = False
    reason: str = ""


def canonical_text(instruction: str) -> str:
    """``instruction`` with ``@user@`` read as "me" and every other variable as "something"."""
    return _VAR.sub(lambda m: _USER_WORD if m.group(1) == USER else NEUTRAL, instruction).strip()


def rename_script(script: dict[str, Any], renames: dict[str, str]) -> dict[str, Any]:
    """A copy of ``script`` with whole ``@old@`` variables renamed to ``@new@`` in every string.

    Keys and values, at any depth, are rewritten in one pass, so swaps (a->b, b->a) work and
    ``@drinks@`` is untouched by a rename of ``drink``.
    """

    def sub(text: str) -> str:
        return _VAR.sub(lambda m: f"@{renames.get(m.group(1), m.group(1))}@", text)

    def walk(value: Any) -> Any:
        if isinstance(value, str):
            return sub(value)
        if isinstance(value, dict):
            return {(sub(k) if isinstance(k, str) else k): walk(v) for k, v in value.items()}
        if isinstance(value, list):
            return [walk(v) for v in value]
        if isinstance(value, tuple):
            return tuple(walk(v) for v in value)
        return value

    result: dict[str, Any] = walk(script)
    return result


def _words(text: str) -> list[str]:
    return _WORD.findall(text.casefold())


def script_objects(script: dict[str, Any], instruction: str) -> builtins.list[str]:
    """The literal arguments of ``script`` that name something the instruction says.

    Map symbols (``/eng2/...``) and variables are left out; so is any argument whose words the
    instruction does not contain (text the planner made up), since a new instruction could not
    be expected to repeat it either.
    """
    said = set(_words(instruction))
    found: builtins.list[str] = []
    for call in script.get("calls", []) if isinstance(script, dict) else []:
        args = call.get("args", {}) if isinstance(call, dict) else {}
        for value in args.values() if isinstance(args, dict) else []:
            if not isinstance(value, str) or is_variable(value) or value.startswith("/"):
                continue
            words = [w for w in _words(value) if w not in _FILLER]
            if words and set(words) <= said and value not in found:
                found.append(value)
    return found


def _places_text(symbols: set[str]) -> str:
    return ", ".join(sorted(symbols)) if symbols else "none"


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


_BLAS_LOCK = threading.Lock()
_BLAS_THREADS: tuple[Any, Any] | None | bool = False   # False: not looked up yet


def _openblas() -> tuple[Any, Any] | None:
    """The (get, set) thread-count functions of the OpenBLAS that numpy loaded, if any."""
    global _BLAS_THREADS
    if _BLAS_THREADS is not False:
        return _BLAS_THREADS  # type: ignore[return-value]
    found: tuple[Any, Any] | None = None
    try:
        with open("/proc/self/maps", encoding="utf-8", errors="replace") as fh:
            paths = sorted({fields[-1] for fields in (line.split() for line in fh)
                            if len(fields) >= 6 and fields[-1].startswith("/")
                            and "openblas" in Path(fields[-1]).name.lower()})
        for path in paths:
            lib = ctypes.CDLL(path)
            for name in ("scipy_openblas", "openblas"):
                for suffix in ("64_", ""):
                    getter = getattr(lib, f"{name}_get_num_threads{suffix}", None)
                    setter = getattr(lib, f"{name}_set_num_threads{suffix}", None)
                    if getter is not None and setter is not None and found is None:
                        setter.argtypes = [ctypes.c_int]
                        getter.restype = ctypes.c_int
                        found = (getter, setter)
    except OSError:
        found = None
    _BLAS_THREADS = found
    return found


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """Run the block with numpy's OpenBLAS on one thread (elsewhere a no-op).

    The scans here are matrix-vector products of a few megabytes: one thread does them in about
    a millisecond, while OpenBLAS's own pool of two threads took 12 ms on two cores that other
    processes kept busy (it waits for a core for each half). The setting is process-wide, so it
    is held under a lock and restored.
    """
    blas = _openblas()
    if blas is None:
        yield
        return
    getter, setter = blas
    with _BLAS_LOCK:
        before = int(getter())
        if before != 1:
            setter(1)
        try:
            yield
        finally:
            if before != 1:
                setter(before)


class _Index:
    """The in-memory ranking index over the approved tasks (see the module docstring)."""

    def __init__(self) -> None:
        self.generation = -1
        self.edits = -1
        self.max_id = 0
        self.ids = np.zeros(0, dtype=np.int64)
        self.codes = np.zeros((0, DIM), dtype=np.int8)
        self.scales = np.zeros(0, dtype=np.float32)
        self.basis: np.ndarray | None = None
        self.fitted_rows = 0
        self.proj = np.zeros((0, PROJECTION), dtype=np.float32)

    def __len__(self) -> int:
        return int(self.ids.shape[0])

    @staticmethod
    def quantise(vectors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rows as int8 codes and the float scale of each row."""
        scales = np.abs(vectors).max(axis=1).astype(np.float32) / 127.0
        scales[scales == 0] = 1.0
        codes = np.rint(vectors / scales[:, None]).astype(np.int8)
        return codes, scales

    def dequantised(self, rows: np.ndarray | slice) -> np.ndarray:
        """Float32 approximations of the stored rows ``rows``."""
        return self.codes[rows].astype(np.float32) * self.scales[rows][:, None]

    def grow(self, extra: int) -> int:
        """Make room for ``extra`` more rows; returns the position of the first new row."""
        start = len(self)
        self.ids = np.concatenate([self.ids, np.zeros(extra, dtype=np.int64)])
        self.codes = np.concatenate([self.codes, np.zeros((extra, DIM), dtype=np.int8)])
        self.scales = np.concatenate([self.scales, np.ones(extra, dtype=np.float32)])
        return start

    def put(self, at: int, ids: np.ndarray, vectors: np.ndarray) -> None:
        """Store rows (float32 unit vectors) from position ``at``."""
        end = at + len(ids)
        self.ids[at:end] = ids
        self.codes[at:end], self.scales[at:end] = self.quantise(vectors)
        if len(ids):
            self.max_id = max(self.max_id, int(ids.max()))

    def shrink(self, size: int) -> None:
        """Drop rows from position ``size`` on (room that was not filled), and project the
        rows the projection does not cover yet."""
        self.ids, self.codes, self.scales = self.ids[:size], self.codes[:size], self.scales[:size]
        have = self.proj.shape[0]
        if self.basis is not None and have < size:
            self.proj = np.concatenate([self.proj[:have], self._project(self.dequantised(
                slice(have, size)))])

    def fit_if_grown(self) -> None:
        """Refit the projection when there is none yet or the rows have doubled since the fit;
        a small index is scanned whole and needs none."""
        if len(self) <= 2 * SHORTLIST:
            return
        if self.basis is None or len(self) > 2 * max(self.fitted_rows, SHORTLIST):
            self.fit()

    def _project(self, vectors: np.ndarray) -> np.ndarray:
        assert self.basis is not None
        return np.ascontiguousarray(vectors @ self.basis, dtype=np.float32)

    def fit(self) -> None:
        """Fit the projection to (a sample of) the rows and project every row again."""
        n = len(self)
        self.fitted_rows = n
        if n == 0:
            self.basis = np.eye(DIM, PROJECTION, dtype=np.float32)
            self.proj = np.zeros((0, PROJECTION), dtype=np.float32)
            return
        step = max(1, n // _FIT_ROWS)
        sample = self.dequantised(slice(0, n, step))
        _, vectors = np.linalg.eigh(sample.T @ sample)
        self.basis = np.ascontiguousarray(vectors[:, ::-1][:, :PROJECTION], dtype=np.float32)
        proj = np.empty((n, PROJECTION), dtype=np.float32)
        for i in range(0, n, _LOAD_CHUNK):
            proj[i:i + _LOAD_CHUNK] = self._project(self.dequantised(slice(i, i + _LOAD_CHUNK)))
        self.proj = proj

    def ranked(self, query: np.ndarray) -> Iterator[np.ndarray]:
        """Task ids, best approximate score first, in rounds that widen the shortlist."""
        n = len(self)
        if n == 0:
            return
        if n <= 2 * SHORTLIST:
            with one_blas_thread():
                scores = self.dequantised(slice(0, n)) @ query
            yield self.ids[np.argsort(-scores, kind="stable")]
            return
        assert self.basis is not None
        with one_blas_thread():
            coarse = self.proj @ (query @ self.basis)
        coarse = np.negative(coarse, out=coarse)
        seen = np.zeros(n, dtype=bool)
        size = SHORTLIST
        while True:
            top = np.argpartition(coarse, size - 1)[:size] if size < n else np.arange(n)
            rows = top[~seen[top]]
            seen[rows] = True
            with one_blas_thread():
                scores = self.dequantised(rows) @ query
            yield self.ids[rows[np.argsort(-scores, kind="stable")]]
            if size >= n:
                return
            size = min(n, size * 4)

    @property
    def nbytes(self) -> int:
        """Memory held by the index arrays."""
        return int(self.ids.nbytes + self.codes.nbytes + self.scales.nbytes + self.proj.nbytes)


class TaskLibrary:
    """Stored tasks in a database; ``recall`` finds a stored task that fits an instruction."""

    def __init__(self, db: str | Path | Database, embedder: Embedder | None = None,
                 skills: SkillLibrary | None = None) -> None:
        """Remember the database (a path, URL or shared ``Database``); nothing is opened yet.

        ``skills`` (the built-in library by default) gives the phrases that recall reads an
        instruction's actions with.
        """
        self._owns_db = not isinstance(db, Database)
        self.db = db if isinstance(db, Database) else Database(db)
        self.embedder = embedder if embedder is not None else Embedder()
        self._skills = skills
        self._reader: GistReader | None = None
        self._index = _Index()
        self._queries: OrderedDict[str, np.ndarray] = OrderedDict()
        self._queries_lock = threading.Lock()

    @property
    def reader(self) -> GistReader:
        """What reads an instruction's actions and naming words (built on first use)."""
        if self._reader is None:
            self._reader = GistReader(self._skills if self._skills is not None
                                      else SkillLibrary.builtin())
        return self._reader

    @property
    def path(self) -> str:
        """Where the library lives (a path or URL, as given)."""
        return self.db.target

    def open(self) -> None:
        """Open (creating and migrating) the database; a second call is a no-op."""
        self.db.open()

    def close(self) -> None:
        """Close the database if this library opened it; the library can be opened again."""
        if self._owns_db:
            self.db.close()
        self._index = _Index()

    def __enter__(self) -> TaskLibrary:
        """Open on entering a ``with`` block."""
        self.open()
        return self

    def __exit__(self, *exc: object) -> None:
        """Close on leaving a ``with`` block."""
        self.close()

    @staticmethod
    def _bump(conn: Connection, edit: bool) -> None:
        """Count a change first in the transaction (on PostgreSQL this orders the inserts)."""
        values: dict[str, Any] = {"generation": library_meta.c.generation + 1}
        if edit:
            values["edits"] = library_meta.c.edits + 1
        conn.execute(update(library_meta).where(library_meta.c.id == 1).values(**values))

    @staticmethod
    def _row(task: StoredTask, vector: np.ndarray) -> dict[str, Any]:
        return {
            "instruction": task.instruction,
            "canonical": canonical_text(task.instruction),
            "variables": json.dumps(task.variables),
            "plan": json.dumps(task.plan),
            "script": json.dumps(task.script),
            "approved": bool(task.approved),
            "uses": task.uses,
            "embedding": np.asarray(vector, dtype=np.float32).tobytes(),
        }

    def save(self, task: StoredTask) -> int:
        """Insert ``task`` (or update it when its id is set) and return its id.

        The task's ``id`` and ``created_at`` are filled in on the object passed.
        """
        vector = self.embedder.embed([canonical_text(task.instruction)])[0]
        values = self._row(task, vector)
        with self.db.write() as conn:
            self._bump(conn, edit=task.id is not None)
            if task.id is None:
                created = task.created_at or _now()
                result = conn.execute(insert(tasks).values(**values, created_at=created)
                                      .returning(tasks.c.id))
                task.id = int(result.scalar_one())
                task.created_at = created
            else:
                result = conn.execute(update(tasks).where(tasks.c.id == task.id).values(**values))
                if result.rowcount == 0:
                    raise InputError(f"no task with id {task.id}")
        return task.id

    def save_many(self, items: Sequence[StoredTask], vectors: np.ndarray | None = None,
                  batch: int = 2000) -> builtins.list[int]:
        """Insert many new tasks at once, embedding them unless ``vectors`` (one unit row per
        task, from ``embed`` of their canonical texts) is given; returns their ids in order."""
        if vectors is None:
            vectors = self.embedder.embed([canonical_text(t.instruction) for t in items])
        if len(vectors) != len(items):
            raise InputError(f"{len(items)} tasks but {len(vectors)} embeddings")
        ids: builtins.list[int] = []
        created = _now()
        for start in range(0, len(items), batch):
            chunk = items[start:start + batch]
            rows = [{**self._row(t, vectors[start + i]), "created_at": t.created_at or created}
                    for i, t in enumerate(chunk)]
            with self.db.write() as conn:
                self._bump(conn, edit=False)
                first = int(conn.execute(select(func.coalesce(func.max(tasks.c.id), 0)))
                            .scalar_one())
                conn.execute(insert(tasks), rows)
                new = conn.execute(select(tasks.c.id).where(tasks.c.id > first)
                                   .order_by(tasks.c.id)).scalars().all()
            if len(new) != len(chunk):
                raise ErrandError("concurrent inserts while importing tasks; import again")
            for task, task_id in zip(chunk, new, strict=True):
                task.id = int(task_id)
                task.created_at = task.created_at or created
                ids.append(int(task_id))
        return ids

    @staticmethod
    def _task(row: Any) -> StoredTask:
        return StoredTask(
            instruction=row.instruction,
            variables=json.loads(row.variables),
            plan=json.loads(row.plan),
            script=json.loads(row.script),
            approved=bool(row.approved),
            id=int(row.id),
            created_at=row.created_at,
            uses=int(row.uses),
        )

    def get(self, task_id: int) -> StoredTask:
        """The task with ``task_id``; ``InputError`` when there is none."""
        with self.db.read() as conn:
            row = conn.execute(select(*_COLUMNS).where(tasks.c.id == task_id)).first()
        if row is None:
            raise InputError(f"no task with id {task_id}")
        return self._task(row)

    def list(self) -> builtins.list[StoredTask]:
        """Every stored task, approved or not, oldest first."""
        with self.db.read() as conn:
            rows = conn.execute(select(*_COLUMNS).order_by(tasks.c.id)).all()
        return [self._task(r) for r in rows]

    def count(self) -> int:
        """How many tasks are stored."""
        with self.db.read() as conn:
            return int(conn.execute(select(func.count()).select_from(tasks)).scalar_one())

    def forget(self, task_id: int) -> None:
        """Delete the task with ``task_id``, and with it what is keyed by its id: its standing
        approvals are revoked (audited), its usual settings deleted and its runs no longer
        counted toward the usual, so a later task given the same id inherits none of them;
        ``InputError`` when there is none."""
        now = time.time()
        with self.db.write() as conn:
            self._bump(conn, edit=True)
            if conn.execute(delete(tasks).where(tasks.c.id == task_id)).rowcount == 0:
                raise InputError(f"no task with id {task_id}")
            revoked = conn.execute(select(standing_approvals.c.id, standing_approvals.c.person)
                                   .where(standing_approvals.c.task_id == task_id,
                                          standing_approvals.c.revoked_at.is_(None))).all()
            for approval_id, person in revoked:
                conn.execute(update(standing_approvals)
                             .where(standing_approvals.c.id == approval_id)
                             .values(revoked_at=now))
                conn.execute(insert(audit).values(
                    at=now, user=person, action="approve", run_id=None, outcome="revoked",
                    detail=json.dumps({"standing_approval": approval_id, "task_id": task_id,
                                       "reason": "task forgotten"})))
            conn.execute(delete(task_settings).where(task_settings.c.task_id == task_id))
            conn.execute(update(runs).where(runs.c.task_id == task_id).values(task_id=None))

    def mark_used(self, task_id: int) -> None:
        """Count one more run of the task with ``task_id``; ``InputError`` when there is none."""
        with self.db.write() as conn:
            result = conn.execute(update(tasks).where(tasks.c.id == task_id)
                                  .values(uses=tasks.c.uses + 1))
            if result.rowcount == 0:
                raise InputError(f"no task with id {task_id}")

    def _load(self, conn: Connection, after: int) -> None:
        """Add the approved rows with an id above ``after`` to the index, read in chunks into
        arrays sized once (a 100k-task library never holds two copies of its index)."""
        approved = (tasks.c.approved.is_(True), tasks.c.id > after)
        count = int(conn.execute(select(func.count()).select_from(tasks).where(*approved))
                    .scalar_one())
        if count == 0:
            return
        index = self._index
        start = index.grow(count)
        filled, last = 0, after
        while filled < count:
            rows = conn.execute(
                select(tasks.c.id, tasks.c.embedding)
                .where(tasks.c.approved.is_(True), tasks.c.id > last)
                .order_by(tasks.c.id).limit(min(_LOAD_CHUNK, count - filled))
            ).all()
            if not rows:
                break
            blobs = [bytes(r.embedding) for r in rows]
            if any(len(b) != DIM * 4 for b in blobs):
                raise ErrandError(f"task library {self.path} holds embeddings of another width")
            vectors = np.frombuffer(b"".join(blobs), dtype=np.float32).reshape(len(rows), DIM)
            index.put(start + filled, np.array([r.id for r in rows], dtype=np.int64), vectors)
            filled += len(rows)
            last = int(rows[-1].id)
        index.shrink(start + filled)
        index.fit_if_grown()
        if count >= _LOAD_CHUNK:
            release_freed_memory()   # the read buffers, so a loaded library keeps only its index

    def refresh(self, conn: Connection | None = None) -> None:
        """Bring the in-memory index up to date with the table (cheap when nothing changed)."""
        if conn is None:
            with self.db.read() as own:
                self.refresh(own)
            return
        meta = conn.execute(select(library_meta.c.generation, library_meta.c.edits)
                            .where(library_meta.c.id == 1)).one()
        if meta.generation == self._index.generation:
            return
        if meta.edits != self._index.edits:
            self._index = _Index()
        self._load(conn, self._index.max_id)
        self._index.generation, self._index.edits = int(meta.generation), int(meta.edits)

    @property
    def index_bytes(self) -> int:
        """Memory the recall index holds now."""
        return self._index.nbytes

    def _fetch(self, conn: Connection, ids: Iterable[int]) -> dict[int, Any]:
        wanted = builtins.list(ids)
        rows = conn.execute(
            select(*_COLUMNS, tasks.c.embedding)
            .where(tasks.c.id.in_(bindparam("ids", expanding=True))), {"ids": wanted}
        ).all()
        return {int(r.id): r for r in rows}

    def _problems(
        self,
        stored: str,
        script: dict[str, Any],
        instruction: str,
        places: Callable[[str], builtins.list[str]] | None,
    ) -> tuple[builtins.list[str], dict[str, str]]:
        """What keeps the task stored as ``stored`` with ``script`` from running for
        ``instruction`` apart from its score (variables, places, objects, actions, words), and
        the variable renames."""
        old_vars = variables_in(stored)
        new_vars = variables_in(instruction)
        problems: builtins.list[str] = []
        renames: dict[str, str] = {}
        if len(old_vars) != len(new_vars):
            problems.append(
                f"variables differ: stored {len(old_vars)} ({', '.join(old_vars) or 'none'}),"
                f" asked {len(new_vars)} ({', '.join(new_vars) or 'none'})"
            )
        else:
            for old, new in zip(old_vars, new_vars, strict=True):
                if (old == USER) != (new == USER):
                    problems.append(f"variables differ: stored @{old}@ where asked @{new}@")
                elif old != new:
                    renames[old] = new
        if places is not None:
            stored_order = builtins.list(dict.fromkeys(places(stored)))
            asked_order = builtins.list(dict.fromkeys(places(instruction)))
            stored_places, asked_places = set(stored_order), set(asked_order)
            if stored_places != asked_places:
                problems.append(
                    f"places differ: stored {_places_text(stored_places)},"
                    f" asked {_places_text(asked_places)}"
                )
            elif stored_order != asked_order:
                problems.append(
                    f"places in another order: stored {' then '.join(stored_order)},"
                    f" asked {' then '.join(asked_order)}"
                )
        asked_words = set(_words(instruction))
        missing = [o for o in script_objects(script, stored)
                   if not {w for w in _words(o) if w not in _FILLER} <= asked_words]
        if missing:
            problems.append("objects differ: the stored script acts on "
                            + ", ".join(repr(m) for m in missing) + ", which the asked one"
                            " does not mention")
        stored_gist, asked_gist = self.reader.read(stored), self.reader.read(instruction)
        for difference in (action_difference(stored_gist, asked_gist, places),
                           word_difference(stored_gist, asked_gist, places)):
            if difference is not None:
                problems.append(difference)
        return problems, renames

    @staticmethod
    def _verdict(task: StoredTask, score: float, threshold: float,
                 problems: builtins.list[str], renames: dict[str, str]) -> RecallHit:
        """The hit for ``task``: accepted when its score passes and nothing else is wrong."""
        if score < threshold:
            problems = [f"score {score:.2f} below threshold {threshold:.2f}", *problems]
        if problems:
            reason = f"refused task {task.id} {task.instruction!r}: " + "; ".join(problems)
            return RecallHit(task, score, dict(renames), accepted=False, reason=reason)
        reason = f"matched task {task.id} {task.instruction!r} (score {score:.2f})"
        return RecallHit(task, score, dict(renames), accepted=True, reason=reason)

    def _query(self, instruction: str) -> np.ndarray:
        """The embedding of ``instruction``'s canonical text, from a small cache of recent ones
        (an errand is recalled, then its few-shot examples are looked up with the same text)."""
        text = canonical_text(instruction)
        with self._queries_lock:
            vector = self._queries.get(text)
            if vector is not None:
                self._queries.move_to_end(text)
                return vector
        vector = self.embedder.embed([text])[0].astype(np.float32)
        with self._queries_lock:
            self._queries[text] = vector
            while len(self._queries) > _QUERY_CACHE:
                self._queries.popitem(last=False)
        return vector

    def _judged(
        self,
        instruction: str,
        places: Callable[[str], builtins.list[str]] | None,
    ) -> Generator[tuple[float, Any, builtins.list[str], dict[str, str]], None, None]:
        """(exact score, row, problems apart from the score, renames) of the approved tasks, best
        first: ranked in memory, then read back and scored exactly in chunks (each sorted by the
        exact score), all in one read transaction.

        Tasks stored with the same instruction and script are judged once, every text is given
        to ``places`` once, and a task's plan is not parsed until a hit is made of it.
        """
        query = self._query(instruction)
        if places is not None:
            found_places: dict[str, builtins.list[str]] = {}
            finder = places

            def places(text: str) -> builtins.list[str]:
                if text not in found_places:
                    found_places[text] = finder(text)
                return found_places[text]

        judged: dict[tuple[str, str], tuple[builtins.list[str], dict[str, str]]] = {}
        with self.db.read() as conn:
            self.refresh(conn)
            size = _JUDGE_CHUNK
            for ids in self._index.ranked(query):
                for at in range(0, len(ids), size):
                    wanted = [int(t) for t in ids[at:at + size]]
                    rows = self._fetch(conn, wanted)
                    scored = sorted(
                        ((float(np.frombuffer(bytes(rows[t].embedding), np.float32) @ query),
                          rows[t]) for t in wanted if t in rows),
                        key=lambda pair: -pair[0])
                    for score, row in scored:
                        if not row.approved:
                            continue
                        key = (row.instruction, row.script)
                        if key not in judged:
                            judged[key] = self._problems(row.instruction, json.loads(row.script),
                                                         instruction, places)
                        yield score, row, *judged[key]
                    size = min(size * 2, _JUDGE_CHUNK_MAX)

    def _hit(self, row: Any, score: float, threshold: float, problems: builtins.list[str],
             renames: dict[str, str]) -> RecallHit:
        return self._verdict(self._task(row), score, threshold, problems, renames)

    def candidates(
        self,
        instruction: str,
        k: int = 5,
        places: Callable[[str], builtins.list[str]] | None = None,
        threshold: float = THRESHOLD,
    ) -> builtins.list[RecallHit]:
        """The ``k`` best-scoring approved tasks, each marked accepted or refused with a reason.

        ``renames`` lists only the stored variables whose name changes.
        """
        if k <= 0:
            return []
        judged = self._judged(instruction, places)
        with contextlib.closing(judged):
            return [self._hit(row, score, threshold, problems, renames)
                    for score, row, problems, renames in itertools.islice(judged, k)]

    def recall(
        self,
        instruction: str,
        places: Callable[[str], builtins.list[str]] | None = None,
        threshold: float = THRESHOLD,
    ) -> RecallHit | None:
        """The best-scoring accepted task for ``instruction``, or ``None`` if none passes among
        the ``DEPTH`` best-scoring ones."""
        judged = self._judged(instruction, places)
        with contextlib.closing(judged):
            for score, row, problems, renames in itertools.islice(judged, DEPTH):
                if score < threshold:
                    return None
                if not problems:
                    return self._hit(row, score, threshold, problems, renames)
        return None
