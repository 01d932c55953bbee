"""Initial schema: tasks (kept if an earlier errandbot made it), library_meta, runs and steps,
questions and answers.

Revision ID: 0001_initial
Revises:
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0001_initial"
down_revision = None
branch_labels = None
depends_on = None


def upgrade() -> None:
    """Create every table; a ``tasks`` table from before migrations is adopted as it is."""
    bind = op.get_bind()
    existing = set(sa.inspect(bind).get_table_names())
    if "tasks" not in existing:
        op.create_table(
            "tasks",
            sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
            sa.Column("instruction", sa.Text, nullable=False),
            sa.Column("canonical", sa.Text, nullable=False),
            sa.Column("variables", sa.Text, nullable=False),
            sa.Column("plan", sa.Text, nullable=False),
            sa.Column("script", sa.Text, nullable=False),
            sa.Column("approved", sa.Boolean, nullable=False),
            sa.Column("created_at", sa.Text, nullable=False),
            sa.Column("uses", sa.Integer, nullable=False),
            sa.Column("embedding", sa.LargeBinary, nullable=False),
        )
    op.create_table(
        "library_meta",
        sa.Column("id", sa.Integer, primary_key=True),
        sa.Column("generation", sa.Integer, nullable=False),
        sa.Column("edits", sa.Integer, nullable=False),
    )
    op.execute("INSERT INTO library_meta (id, generation, edits) VALUES (1, 0, 0)")
    op.create_table(
        "runs",
        sa.Column("run_id", sa.String(32), primary_key=True),
        sa.Column("instruction", sa.Text, nullable=False),
        sa.Column("status", sa.String(20), nullable=False),
        sa.Column("task_id", sa.Integer, nullable=True),
        sa.Column("reused", sa.Boolean, nullable=False),
        sa.Column("recall", sa.Text, nullable=True),
        sa.Column("script", sa.Text, nullable=False),
        sa.Column("bindings", sa.Text, nullable=False),
        sa.Column("options", sa.Text, nullable=False),
        sa.Column("looks", sa.Text, nullable=False),
        sa.Column("approve", sa.Boolean, nullable=False),
        sa.Column("choices", sa.Text, nullable=False),
        sa.Column("error", sa.Text, nullable=True),
        sa.Column("world", sa.String(200), nullable=False),
        sa.Column("robot_state", sa.Text, nullable=True),
        sa.Column("owner", sa.String(200), nullable=True),
        sa.Column("cancel_requested", sa.Boolean, nullable=False),
        sa.Column("answer_timeout", sa.Float, nullable=False),
        sa.Column("created_at", sa.Float, nullable=False),
        sa.Column("updated_at", sa.Float, nullable=False),
    )
    op.create_index("ix_runs_status", "runs", ["status"])
    op.create_table(
        "run_steps",
        sa.Column("run_id", sa.String(32), sa.ForeignKey("runs.run_id", ondelete="CASCADE"),
                  primary_key=True),
        sa.Column("idx", sa.Integer, primary_key=True),
        sa.Column("skill", sa.String(100), nullable=False),
        sa.Column("args", sa.Text, nullable=False),
        sa.Column("status", sa.String(20), nullable=False),
        sa.Column("detail", sa.Text, nullable=False),
        sa.Column("started_at", sa.Float, nullable=False),
        sa.Column("finished_at", sa.Float, nullable=True),
    )
    op.create_table(
        "questions",
        sa.Column("id", sa.String(32), primary_key=True),
        sa.Column("run_id", sa.String(32), sa.ForeignKey("runs.run_id", ondelete="CASCADE"),
                  nullable=False),
        sa.Column("kind", sa.String(20), nullable=False),
        sa.Column("variable", sa.String(200), nullable=True),
        sa.Column("step", sa.Integer, nullable=True),
        sa.Column("prompt", sa.Text, nullable=False),
        sa.Column("options", sa.Text, nullable=False),
        sa.Column("options_hash", sa.String(64), nullable=False),
        sa.Column("image", sa.Text, nullable=True),
        sa.Column("status", sa.String(20), nullable=False),
        sa.Column("answer", sa.Text, nullable=True),
        sa.Column("item", sa.Text, nullable=True),
        sa.Column("asked_at", sa.Float, nullable=False),
        sa.Column("expires_at", sa.Float, nullable=True),
        sa.Column("answered_at", sa.Float, nullable=True),
    )
    op.create_index("ix_questions_run", "questions", ["run_id", "status"])
    op.create_table(
        "answers",
        sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
        sa.Column("run_id", sa.String(32), sa.ForeignKey("runs.run_id", ondelete="CASCADE"),
                  nullable=False),
        sa.Column("question_id", sa.String(32), nullable=True),
        sa.Column("variable", sa.String(200), nullable=True),
        sa.Column("text", sa.Text, nullable=False),
        sa.Column("source", sa.String(40), nullable=False),
        sa.Column("outcome", sa.String(20), nullable=False),
        sa.Column("message", sa.Text, nullable=True),
        sa.Column("received_at", sa.Float, nullable=False),
    )
    op.create_index("ix_answers_run", "answers", ["run_id"])


def downgrade() -> None:
    """Drop what ``upgrade`` created (the tasks table too)."""
    for name in ("answers", "questions", "run_steps", "runs", "library_meta", "tasks"):
        op.drop_table(name)
