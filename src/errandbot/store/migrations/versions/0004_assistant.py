"""Assistant tokens: a person's second token, good only for the MCP tools at ``/api/mcp/``.

Revision ID: 0004_assistant
Revises: 0003_person
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0004_assistant"
down_revision = "0003_person"
branch_labels = None
depends_on = None


def upgrade() -> None:
    """Add the hash of the person's assistant token (none until one is made)."""
    with op.batch_alter_table("users") as batch:
        batch.add_column(sa.Column("assistant_token_hash", sa.String(64), nullable=True))
        batch.create_unique_constraint("uq_users_assistant_token_hash",
                                       ["assistant_token_hash"])


def downgrade() -> None:
    """Drop what ``upgrade`` added."""
    with op.batch_alter_table("users") as batch:
        batch.drop_constraint("uq_users_assistant_token_hash", type_="unique")
        batch.drop_column("assistant_token_hash")
