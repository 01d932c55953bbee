"""The person's effort: who sent each run and when, every intervention, standing approvals and
the per-task "usual" setting.

Revision ID: 0003_person
Revises: 0002_web
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0003_person"
down_revision = "0002_web"
branch_labels = None
depends_on = None


def upgrade() -> None:
    """Add the run's person and sending time; create the interventions, standing approvals
    and task settings tables."""
    op.add_column("runs", sa.Column("person", sa.String(64), nullable=True))
    op.add_column("runs", sa.Column("sent_at", sa.Float, nullable=True))
    op.create_table(
        "interventions",
        sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
        sa.Column("run_id", sa.String(32), nullable=False),
        sa.Column("kind", sa.String(20), nullable=False),
        sa.Column("question_id", sa.String(32), nullable=True),
        sa.Column("variable", sa.String(200), nullable=True),
        sa.Column("item", sa.Text, nullable=True),
        sa.Column("source", sa.String(40), nullable=False),
        sa.Column("asked_at", sa.Float, nullable=False),
        sa.Column("at", sa.Float, nullable=False),
        sa.Column("waited", sa.Float, nullable=False),
    )
    op.create_index("ix_interventions_run", "interventions", ["run_id", "id"])
    op.create_table(
        "standing_approvals",
        sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
        sa.Column("person", sa.String(64), nullable=False),
        sa.Column("task_id", sa.Integer, nullable=False),
        sa.Column("skills", sa.Text, nullable=False),
        sa.Column("places", sa.Text, nullable=False),
        sa.Column("max_price", sa.Float, nullable=True),
        sa.Column("created_at", sa.Float, nullable=False),
        sa.Column("revoked_at", sa.Float, nullable=True),
    )
    op.create_index("ix_standing_person_task", "standing_approvals", ["person", "task_id"])
    op.create_table(
        "task_settings",
        sa.Column("person", sa.String(64), primary_key=True),
        sa.Column("task_id", sa.Integer, primary_key=True),
        sa.Column("skip_choice", sa.Boolean, nullable=False),
        sa.Column("updated_at", sa.Float, nullable=False),
    )


def downgrade() -> None:
    """Drop what ``upgrade`` added."""
    for name in ("task_settings", "standing_approvals", "interventions"):
        op.drop_table(name)
    with op.batch_alter_table("runs") as batch:
        batch.drop_column("sent_at")
        batch.drop_column("person")
