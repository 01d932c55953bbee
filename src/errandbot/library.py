"""The task library: stored instructions with their plans and scripts, recalled by meaning.

Each task keeps its instruction, a canonical text in which every ``@name@`` is replaced by a
neutral word (so "give me @drink@" and "give me @snack@" embed alike), and that text's
embedding. Recall ranks the approved tasks by cosine similarity, then accepts a hit only if it
also has the same number of variables, the same places (when the caller supplies a place
finder: "buy @food@ at the FamilyMart" and "... at the Subway" score close, and only the place
check keeps one from running the other's script), and mentions every object the stored script
acts on by name ("bring me the apple" does not run the stored "bring me the banana").

Design decision: the ranking runs on an in-memory index refreshed from the database when the
table changes (new rows are appended; an update or delete reloads it): every embedding as int8
with a per-row scale (384 bytes a task), and a 64-wide projection onto the stored vectors'
principal directions (256 bytes a task). A query scores the projection (one small matrix-vector
product), re-scores the best few hundred on the int8 rows, and the rows it judges are read back
with their float32 embeddings for the exact score it reports. At 100k tasks that is about 65 MB
and a few milliseconds. Rejected alternatives: a float32 scan of every row (150 MB, tens of
milliseconds at 100k on a busy machine), and a vector index (FAISS, pgvector), a native
dependency that PostgreSQL 15 here does not even package.
"""

from __future__ import annotations

import builtins
import itertools
import json
import re
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
from sqlalchemy import Connection, bindparam, delete, func, insert, select, update

from errandbot.embed import DIM, Embedder
from errandbot.errors import ErrandError, InputError
from errandbot.store import Database
from errandbot.store.models import library_meta, tasks
from errandbot.template import USER, is_variable, variables_in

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

    def ranked(self, query: np.ndarray) -> Iterator[tuple[int, float]]:
        """(task id, approximate score) pairs, best first, widening the shortlist as it goes."""
        n = len(self)
        if n == 0:
            return
        if n <= 2 * SHORTLIST:
            rows = np.arange(n)
            scores = self.dequantised(rows) @ query
            for i in np.argsort(-scores, kind="stable"):
                yield int(self.ids[rows[i]]), float(scores[i])
            return
        assert self.basis is not None
        coarse = self.proj @ (query @ self.basis)
        seen = np.zeros(n, dtype=bool)
        size = SHORTLIST
        while True:
            top = np.argpartition(-coarse, size - 1)[:size] if size < n else np.arange(n)
            rows = top[~seen[top]]
            seen[rows] = True
            scores = self.dequantised(rows) @ query
            for i in np.argsort(-scores, kind="stable"):
                yield int(self.ids[rows[i]]), float(scores[i])
            if size >= n:
                return
            size = min(n, size * 4)

    @property
    def nbytes(self) -> int:
        """Memory held by the index arrays."""
        return int(self.ids.nbytes + self.codes.nbytes + self.scales.nbytes + self.proj.nbytes)


class TaskLibrary:
    """Stored tasks in a database; ``recall`` finds a stored task that fits an instruction."""

    def __init__(self, db: str | Path | Database, embedder: Embedder | None = None) -> None:
        """Remember the database (a path, URL or shared ``Database``); nothing is opened yet."""
        self._owns_db = not isinstance(db, Database)
        self.db = db if isinstance(db, Database) else Database(db)
        self.embedder = embedder if embedder is not None else Embedder()
        self._index = _Index()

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
        """Delete the task with ``task_id``; ``InputError`` when there is none."""
        with self.db.write() as conn:
            self._bump(conn, edit=True)
            if conn.execute(delete(tasks).where(tasks.c.id == task_id)).rowcount == 0:
                raise InputError(f"no task with id {task_id}")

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

    def _fetch(self, conn: Connection,
               ids: Iterable[int]) -> dict[int, tuple[StoredTask, np.ndarray]]:
        wanted = builtins.list(ids)
        rows = conn.execute(
            select(*_COLUMNS, tasks.c.embedding)
            .where(tasks.c.id.in_(bindparam("ids", expanding=True))), {"ids": wanted}
        ).all()
        return {int(r.id): (self._task(r), np.frombuffer(bytes(r.embedding), np.float32))
                for r in rows}

    def _judge(
        self,
        task: StoredTask,
        score: float,
        instruction: str,
        places: Callable[[str], builtins.list[str]] | None,
        threshold: float,
        asked: builtins.list[str] | None = None,
    ) -> RecallHit:
        """Decide whether ``task`` may run for ``instruction``; every failed check is reported.

        ``asked`` is ``places(instruction)`` when the caller has it already.
        """
        old_vars = variables_in(task.instruction)
        new_vars = variables_in(instruction)
        problems: builtins.list[str] = []
        if score < threshold:
            problems.append(f"score {score:.2f} below threshold {threshold:.2f}")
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
            stored_order = builtins.list(dict.fromkeys(places(task.instruction)))
            asked_order = builtins.list(dict.fromkeys(
                places(instruction) if asked is None else asked))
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
        missing = [o for o in script_objects(task.script, task.instruction)
                   if not {w for w in _words(o) if w not in _FILLER} <= asked_words]
        if missing:
            problems.append("objects differ: the stored script acts on "
                            + ", ".join(repr(m) for m in missing) + ", which the asked one"
                            " does not mention")
        if problems:
            reason = f"refused task {task.id} {task.instruction!r}: " + "; ".join(problems)
            return RecallHit(task, score, renames, accepted=False, reason=reason)
        reason = f"matched task {task.id} {task.instruction!r} (score {score:.2f})"
        return RecallHit(task, score, renames, accepted=True, reason=reason)

    def _search(
        self,
        instruction: str,
        places: Callable[[str], builtins.list[str]] | None,
        threshold: float,
        enough: Callable[[builtins.list[RecallHit]], bool],
    ) -> builtins.list[RecallHit]:
        """Judged candidates, best first, until ``enough`` says so: ranked in memory, then read
        back and scored exactly in small chunks, all in one read transaction."""
        query = self.embedder.embed([canonical_text(instruction)])[0].astype(np.float32)
        asked = places(instruction) if places is not None else None
        hits: builtins.list[RecallHit] = []
        with self.db.read() as conn:
            self.refresh(conn)
            ranked = self._index.ranked(query)
            while not enough(hits):
                chunk = builtins.list(itertools.islice(ranked, _JUDGE_CHUNK))
                if not chunk:
                    break
                found = self._fetch(conn, (t for t, _ in chunk))
                scored = [(float(found[t][1] @ query), found[t][0])
                          for t, _ in chunk if t in found]
                scored.sort(key=lambda pair: -pair[0])
                for score, task in scored:
                    if task.approved:
                        hits.append(self._judge(task, score, instruction, places, threshold,
                                                asked))
        return hits

    def candidates(
        self,
        instruction: str,
        k: int = 5,
        places: Callable[[str], builtins.list[str]] | None = None,
        threshold: float = 0.72,
    ) -> builtins.list[RecallHit]:
        """The ``k`` best-scoring approved tasks, each marked accepted or refused with a reason.

        ``renames`` lists only the stored variables whose name changes.
        """
        if k <= 0:
            return []
        return self._search(instruction, places, threshold, lambda hits: len(hits) >= k)[:k]

    def recall(
        self,
        instruction: str,
        places: Callable[[str], builtins.list[str]] | None = None,
        threshold: float = 0.72,
    ) -> RecallHit | None:
        """The best-scoring accepted task for ``instruction``, or ``None`` if none passes."""

        def enough(hits: builtins.list[RecallHit]) -> bool:
            return bool(hits) and (hits[-1].score < threshold
                                   or any(h.accepted for h in hits))

        for hit in self._search(instruction, places, threshold, enough):
            if hit.score < threshold:
                return None
            if hit.accepted:
                return hit
        return None
