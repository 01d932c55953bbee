"""Standing approvals keep the hash of the approved task's script (its calls: skills and every
literal argument), so an approval covers only that very script.

Revision ID: 0005_approval_script
Revises: 0004_assistant
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0005_approval_script"
down_revision = "0004_assistant"
branch_labels = None
depends_on = None


def upgrade() -> None:
    """Add the script hash (none for an approval given before: it covers nothing any more)."""
    op.add_column("standing_approvals", sa.Column("script_hash", sa.String(64), nullable=True))


def downgrade() -> None:
    """Drop what ``upgrade`` added."""
    with op.batch_alter_table("standing_approvals") as batch:
        batch.drop_column("script_hash")
