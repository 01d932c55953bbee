"""The tables errandbot keeps: stored tasks, and durable runs with their steps and questions.

Written as SQLAlchemy Core tables, not ORM classes: every read and write is a plain statement
inside a transaction that the caller opens (``Database.write()``), so it is visible where a
commit happens, which is what durability depends on. JSON is kept as text, times as UNIX
seconds (floats): both read the same on SQLite and PostgreSQL. Rejected alternative: ORM models
with a unit of work, whose flushes decide on their own when rows reach the database.
"""

from __future__ import annotations

from sqlalchemy import (
    Boolean,
    Column,
    Float,
    ForeignKey,
    Index,
    Integer,
    LargeBinary,
    MetaData,
    String,
    Table,
    Text,
)

metadata = MetaData()

tasks = Table(
    "tasks",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("instruction", Text, nullable=False),
    Column("canonical", Text, nullable=False),
    Column("variables", Text, nullable=False),
    Column("plan", Text, nullable=False),
    Column("script", Text, nullable=False),
    Column("approved", Boolean, nullable=False, default=True),
    Column("created_at", Text, nullable=False),
    Column("uses", Integer, nullable=False, default=0),
    Column("embedding", LargeBinary, nullable=False),
)

library_meta = Table(
    "library_meta",
    metadata,
    Column("id", Integer, primary_key=True),
    Column("generation", Integer, nullable=False),
    Column("edits", Integer, nullable=False),
)
"""One row (id 1): ``generation`` grows on every change to ``tasks``, ``edits`` on every change
that is not an append, so a cached recall matrix knows whether to load new rows or reload."""

runs = Table(
    "runs",
    metadata,
    Column("run_id", String(32), primary_key=True),
    Column("instruction", Text, nullable=False),
    Column("status", String(20), nullable=False),
    Column("task_id", Integer, nullable=True),
    Column("reused", Boolean, nullable=False, default=False),
    Column("recall", Text, nullable=True),
    Column("script", Text, nullable=False),
    Column("bindings", Text, nullable=False),
    Column("options", Text, nullable=False),
    Column("looks", Text, nullable=False),
    Column("approve", Boolean, nullable=False, default=False),
    Column("choices", Text, nullable=False),
    Column("error", Text, nullable=True),
    Column("world", String(200), nullable=False),
    Column("robot_state", Text, nullable=True),
    Column("owner", String(200), nullable=True),
    Column("cancel_requested", Boolean, nullable=False, default=False),
    Column("answer_timeout", Float, nullable=False),
    Column("created_at", Float, nullable=False),
    Column("updated_at", Float, nullable=False),
    Column("person", String(64), nullable=True),
    Column("sent_at", Float, nullable=True),
    Index("ix_runs_status", "status"),
)

run_steps = Table(
    "run_steps",
    metadata,
    Column("run_id", String(32), ForeignKey("runs.run_id", ondelete="CASCADE"),
           primary_key=True),
    Column("idx", Integer, primary_key=True),
    Column("skill", String(100), nullable=False),
    Column("args", Text, nullable=False),
    Column("status", String(20), nullable=False),
    Column("detail", Text, nullable=False),
    Column("started_at", Float, nullable=False),
    Column("finished_at", Float, nullable=True),
)

questions = Table(
    "questions",
    metadata,
    Column("id", String(32), primary_key=True),
    Column("run_id", String(32), ForeignKey("runs.run_id", ondelete="CASCADE"),
           nullable=False),
    Column("kind", String(20), nullable=False),
    Column("variable", String(200), nullable=True),
    Column("step", Integer, nullable=True),
    Column("prompt", Text, nullable=False),
    Column("options", Text, nullable=False),
    Column("options_hash", String(64), nullable=False),
    Column("image", Text, nullable=True),
    Column("status", String(20), nullable=False),
    Column("answer", Text, nullable=True),
    Column("item", Text, nullable=True),
    Column("asked_at", Float, nullable=False),
    Column("expires_at", Float, nullable=True),
    Column("answered_at", Float, nullable=True),
    Index("ix_questions_run", "run_id", "status"),
)

answers = Table(
    "answers",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("run_id", String(32), ForeignKey("runs.run_id", ondelete="CASCADE"),
           nullable=False),
    Column("question_id", String(32), nullable=True),
    Column("variable", String(200), nullable=True),
    Column("text", Text, nullable=False),
    Column("source", String(40), nullable=False),
    Column("outcome", String(20), nullable=False),
    Column("message", Text, nullable=True),
    Column("received_at", Float, nullable=False),
    Index("ix_answers_run", "run_id"),
)
"""Every answer received, applied or not, so that nothing the person said is lost."""

users = Table(
    "users",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("name", String(64), nullable=False, unique=True),
    Column("token_hash", String(64), nullable=False, unique=True),
    Column("created_at", Float, nullable=False),
    Column("revoked_at", Float, nullable=True),
    Column("assistant_token_hash", String(64), nullable=True, unique=True),
)
"""People who may use the web server; a token is stored only as its SHA-256 (``web.auth``);
``assistant_token_hash`` is the person's assistant token, good only for ``/api/mcp/``."""

web_runs = Table(
    "web_runs",
    metadata,
    Column("run_id", String(32), primary_key=True),
    Column("user_id", Integer, ForeignKey("users.id"), nullable=False),
    Column("instruction", Text, nullable=False),
    Column("status", String(20), nullable=False),
    Column("error", Text, nullable=True),
    Column("corrects", String(32), nullable=True),
    Column("correction", Text, nullable=True),
    Column("created_at", Float, nullable=False),
    Index("ix_web_runs_user", "user_id", "created_at"),
)
"""Whose run is whose; ``status`` is the web's own (``planning``, ``started``, ``refused``) until
the run is in ``runs``, whose status wins from then on."""

placements = Table(
    "placements",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("run_id", String(32), nullable=False),
    Column("question_id", String(32), nullable=False),
    Column("variable", String(200), nullable=False),
    Column("item", Text, nullable=False),
    Column("frame", String(200), nullable=False),
    Column("x", Float, nullable=False),
    Column("y", Float, nullable=False),
    Column("z", Float, nullable=False),
    Column("yaw", Float, nullable=False),
    Column("user_id", Integer, nullable=False),
    Column("placed_at", Float, nullable=False),
    Index("ix_placements_run", "run_id"),
)
"""Where the person placed a chosen object in the spatial view (metres and degrees, in the frame
of the destination's surface)."""

audit = Table(
    "audit",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("at", Float, nullable=False),
    Column("user", String(64), nullable=True),
    Column("action", String(40), nullable=False),
    Column("run_id", String(32), nullable=True),
    Column("outcome", String(20), nullable=False),
    Column("detail", Text, nullable=False),
    Index("ix_audit_user", "user", "at"),
)
"""Append-only: every errand, approval, choice, cancel and robot action, with who and when."""

interventions = Table(
    "interventions",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("run_id", String(32), nullable=False),
    Column("kind", String(20), nullable=False),
    Column("question_id", String(32), nullable=True),
    Column("variable", String(200), nullable=True),
    Column("item", Text, nullable=True),
    Column("source", String(40), nullable=False),
    Column("asked_at", Float, nullable=False),
    Column("at", Float, nullable=False),
    Column("waited", Float, nullable=False),
    Index("ix_interventions_run", "run_id", "id"),
)
"""Every action the person took for a run (``errandbot.interventions``): what, when it was
asked and answered, and how long the person had waited for the question."""

standing_approvals = Table(
    "standing_approvals",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("person", String(64), nullable=False),
    Column("task_id", Integer, nullable=False),
    Column("skills", Text, nullable=False),
    Column("places", Text, nullable=False),
    Column("max_price", Float, nullable=True),
    Column("created_at", Float, nullable=False),
    Column("revoked_at", Float, nullable=True),
    Column("script_hash", String(64), nullable=True),
    Index("ix_standing_person_task", "person", "task_id"),
)
"""A person's approval of a stored task for later runs, within its skills, places and a price
ceiling (``errandbot.approvals``)."""

task_settings = Table(
    "task_settings",
    metadata,
    Column("person", String(64), primary_key=True),
    Column("task_id", Integer, primary_key=True),
    Column("skip_choice", Boolean, nullable=False),
    Column("updated_at", Float, nullable=False),
)
"""Per person and stored task: whether the usual choice is made without asking
(``errandbot.usual``)."""
