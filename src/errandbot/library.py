"""The task library: stored instructions with their plans and scripts, recalled by meaning.

Each task keeps its instruction, a canonical text in which every ``@name@`` is replaced by a
neutral word (so "give me @drink@" and "give me @snack@" embed alike), and that text's
embedding. Recall scores all approved tasks with one matrix multiply, then accepts a hit only if
it also has the same number of variables and, when the caller supplies a place finder, mentions
the same places: "buy @food@ at the FamilyMart" and "... at the Subway" score close, and only
the place check keeps one from running the other's script.
Design decision: a single SQLite file through the standard library, embeddings as float32 BLOBs
scanned in numpy. Rejected alternative: a vector index (FAISS, pgvector), which a library of a few
hundred tasks does not need and which would add a native dependency.
"""

from __future__ import annotations

import builtins
import json
import re
import sqlite3
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from errandbot.embed import DIM, Embedder
from errandbot.errors import ErrandError, InputError
from errandbot.template import USER, variables_in

NEUTRAL = "something"
"""The word that stands in for an ordinary variable in the canonical text."""

_USER_WORD = "me"
_VAR = re.compile(r"@([A-Za-z0-9_-]+)@")

_SCHEMA = """
CREATE TABLE IF NOT EXISTS tasks (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    instruction TEXT NOT NULL,
    canonical TEXT NOT NULL,
    variables TEXT NOT NULL,
    plan TEXT NOT NULL,
    script TEXT NOT NULL,
    approved INTEGER NOT NULL DEFAULT 1,
    created_at TEXT NOT NULL,
    uses INTEGER NOT NULL DEFAULT 0,
    embedding BLOB NOT NULL
)
"""

_COLUMNS = "id, instruction, variables, plan, script, approved, created_at, uses"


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


def _places_text(symbols: set[str]) -> str:
    return ", ".join(sorted(symbols)) if symbols else "none"


class TaskLibrary:
    """Stored tasks in one SQLite file; ``recall`` finds a stored task that fits an instruction."""

    def __init__(self, path: str | Path, embedder: Embedder | None = None) -> None:
        """Remember where the database lives; nothing is opened or loaded yet."""
        self.path = path if str(path) == ":memory:" else Path(path)
        self.embedder = embedder if embedder is not None else Embedder()
        self._db: sqlite3.Connection | None = None

    def open(self) -> None:
        """Open the database, creating its folder and schema when new; a second call is a no-op."""
        if self._db is not None:
            return
        if isinstance(self.path, Path):
            self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            db = sqlite3.connect(str(self.path), check_same_thread=False)
            db.execute(_SCHEMA)
            db.commit()
        except sqlite3.DatabaseError as exc:
            raise InputError(f"cannot open task library {self.path}: {exc}") from exc
        self._db = db

    def close(self) -> None:
        """Close the database; the library can be opened again."""
        if self._db is not None:
            self._db.close()
            self._db = None

    def __enter__(self) -> TaskLibrary:
        """Open on entering a ``with`` block."""
        self.open()
        return self

    def __exit__(self, *exc: object) -> None:
        """Close on leaving a ``with`` block."""
        self.close()

    def _conn(self) -> sqlite3.Connection:
        self.open()
        assert self._db is not None
        return self._db

    def save(self, task: StoredTask) -> int:
        """Insert ``task`` (or update it when its id is set) and return its id.

        The task's ``id`` and ``created_at`` are filled in on the object passed.
        """
        canonical = canonical_text(task.instruction)
        vector = self.embedder.embed([canonical])[0].astype(np.float32)
        values = (
            task.instruction,
            canonical,
            json.dumps(task.variables),
            json.dumps(task.plan),
            json.dumps(task.script),
            int(task.approved),
            task.uses,
            vector.tobytes(),
        )
        db = self._conn()
        if task.id is None:
            created = task.created_at or datetime.now(UTC).isoformat(timespec="seconds")
            cursor = db.execute(
                "INSERT INTO tasks (instruction, canonical, variables, plan, script, approved,"
                " uses, embedding, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (*values, created),
            )
            assert cursor.lastrowid is not None
            task.id = int(cursor.lastrowid)
            task.created_at = created
        else:
            cursor = db.execute(
                "UPDATE tasks SET instruction = ?, canonical = ?, variables = ?, plan = ?,"
                " script = ?, approved = ?, uses = ?, embedding = ? WHERE id = ?",
                (*values, task.id),
            )
            if cursor.rowcount == 0:
                raise InputError(f"no task with id {task.id}")
        db.commit()
        return task.id

    @staticmethod
    def _task(row: tuple[Any, ...]) -> StoredTask:
        task_id, instruction, variables, plan, script, approved, created_at, uses = row
        return StoredTask(
            instruction=instruction,
            variables=json.loads(variables),
            plan=json.loads(plan),
            script=json.loads(script),
            approved=bool(approved),
            id=int(task_id),
            created_at=created_at,
            uses=int(uses),
        )

    def get(self, task_id: int) -> StoredTask:
        """The task with ``task_id``; ``InputError`` when there is none."""
        row = (
            self._conn()
            .execute(f"SELECT {_COLUMNS} FROM tasks WHERE id = ?", (task_id,))
            .fetchone()
        )
        if row is None:
            raise InputError(f"no task with id {task_id}")
        return self._task(row)

    def list(self) -> builtins.list[StoredTask]:
        """Every stored task, approved or not, oldest first."""
        rows = self._conn().execute(f"SELECT {_COLUMNS} FROM tasks ORDER BY id").fetchall()
        return [self._task(r) for r in rows]

    def forget(self, task_id: int) -> None:
        """Delete the task with ``task_id``; ``InputError`` when there is none."""
        db = self._conn()
        if db.execute("DELETE FROM tasks WHERE id = ?", (task_id,)).rowcount == 0:
            raise InputError(f"no task with id {task_id}")
        db.commit()

    def mark_used(self, task_id: int) -> None:
        """Count one more run of the task with ``task_id``; ``InputError`` when there is none."""
        db = self._conn()
        cursor = db.execute("UPDATE tasks SET uses = uses + 1 WHERE id = ?", (task_id,))
        if cursor.rowcount == 0:
            raise InputError(f"no task with id {task_id}")
        db.commit()

    def _scored(self, instruction: str) -> tuple[builtins.list[int], np.ndarray]:
        """Ids of approved tasks and their cosine scores against ``instruction``, best first."""
        rows = self._conn().execute("SELECT id, embedding FROM tasks WHERE approved = 1").fetchall()
        if not rows:
            return [], np.zeros(0, dtype=np.float32)
        blobs = [r[1] for r in rows]
        if any(len(b) != DIM * 4 for b in blobs):
            raise ErrandError(f"task library {self.path} holds embeddings of another width")
        matrix = np.frombuffer(b"".join(blobs), dtype=np.float32).reshape(len(rows), DIM)
        query = self.embedder.embed([canonical_text(instruction)])[0]
        scores = matrix @ query
        order = np.argsort(-scores, kind="stable")
        return [int(rows[i][0]) for i in order], scores[order]

    def _judge(
        self,
        task: StoredTask,
        score: float,
        instruction: str,
        places: Callable[[str], builtins.list[str]] | None,
        threshold: float,
    ) -> RecallHit:
        """Decide whether ``task`` may run for ``instruction``; every failed check is reported."""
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
            stored_places: set[str] = set(places(task.instruction))
            asked_places: set[str] = set(places(instruction))
            if stored_places != asked_places:
                problems.append(
                    f"places differ: stored {_places_text(stored_places)},"
                    f" asked {_places_text(asked_places)}"
                )
        if problems:
            reason = f"refused task {task.id} {task.instruction!r}: " + "; ".join(problems)
            return RecallHit(task, score, renames, accepted=False, reason=reason)
        reason = f"matched task {task.id} {task.instruction!r} (score {score:.2f})"
        return RecallHit(task, score, renames, accepted=True, reason=reason)

    def _hits(
        self,
        instruction: str,
        places: Callable[[str], builtins.list[str]] | None,
        threshold: float,
    ) -> Iterator[RecallHit]:
        ids, scores = self._scored(instruction)
        for position, task_id in enumerate(ids):
            score = float(scores[position])
            yield self._judge(self.get(task_id), score, instruction, places, threshold)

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
        hits: builtins.list[RecallHit] = []
        if k <= 0:
            return hits
        for hit in self._hits(instruction, places, threshold):
            hits.append(hit)
            if len(hits) >= k:
                break
        return hits

    def recall(
        self,
        instruction: str,
        places: Callable[[str], builtins.list[str]] | None = None,
        threshold: float = 0.72,
    ) -> RecallHit | None:
        """The best-scoring accepted task for ``instruction``, or ``None`` if none passes."""
        for hit in self._hits(instruction, places, threshold):
            if hit.score < threshold:
                return None
            if hit.accepted:
                return hit
        return None
