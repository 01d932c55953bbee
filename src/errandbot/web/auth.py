"""People and their tokens: ``errandbot users add NAME`` makes a token, the database keeps its hash.

A token is 32 random bytes (``secrets.token_urlsafe``) with an ``eb_`` prefix; only its SHA-256
is stored, and a request is authenticated by looking that hash up. Design decision: a plain,
fast hash, because the token is random and long (256 bits), so there is nothing for a slow
password hash to protect against brute force, and each request pays microseconds instead of the
tens of milliseconds of a key-stretching hash. Rejected alternative: bcrypt/argon2 as for
passwords, which would add a dependency and a per-request cost that the benchmark's 50 clients
would feel, for no gain with a random token. The token is shown once, at creation, and is never
written to a log or the audit table.

A person may also have an assistant token (``errandbot users token NAME --assistant``), stored
the same way in a column of their own row: it acts as that person, but only on the MCP tools at
``/api/mcp/``, which in turn take no other token, so an assistant cannot reach the page's API
(and approve a purchase there). Rejected alternative: a scope list per token in a tokens table,
more than the two kinds the server has.
"""

from __future__ import annotations

import hashlib
import re
import secrets
import time
from dataclasses import dataclass
from typing import Any

from sqlalchemy import insert, or_, select, update
from sqlalchemy.exc import IntegrityError

from errandbot.errors import InputError
from errandbot.store import Database
from errandbot.store.models import users

TOKEN_PREFIX = "eb_"
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")


@dataclass(frozen=True)
class User:
    """A person who may use the web server."""

    id: int
    name: str
    created_at: float
    revoked_at: float | None = None
    kind: str = "person"
    """``person`` for the person's own token, ``assistant`` for their assistant's (MCP only)."""


PERSON = "person"
ASSISTANT = "assistant"


def token_hash(token: str) -> str:
    """The stored form of a token: its SHA-256, hex."""
    return hashlib.sha256(token.encode("utf-8")).hexdigest()


def bearer_token(header: str | None) -> str | None:
    """The token of an ``Authorization: Bearer TOKEN`` header value, or None."""
    scheme, _, token = (header or "").partition(" ")
    return token.strip() or None if scheme.lower() == "bearer" else None


def _user(row: Any, kind: str = PERSON) -> User:
    return User(id=int(row.id), name=str(row.name), created_at=float(row.created_at),
                revoked_at=row.revoked_at, kind=kind)


class UserStore:
    """The users in one errandbot database."""

    def __init__(self, db: Database) -> None:
        """Use ``db`` (opened and migrated on first use)."""
        self.db = db

    def add(self, name: str) -> tuple[User, str]:
        """Create ``name`` and return it with its new token (shown once, stored hashed)."""
        if not _NAME.match(name):
            raise InputError(f"user name {name!r}: use 1-64 letters, digits, '.', '_' or '-'")
        token = TOKEN_PREFIX + secrets.token_urlsafe(32)
        now = time.time()
        try:
            with self.db.write() as conn:
                existing = conn.execute(select(users.c.id).where(users.c.name == name)).first()
                if existing is not None:
                    raise InputError(f"user {name!r} exists (errandbot users token {name} "
                                     "makes a new token for it)")
                conn.execute(insert(users).values(name=name, token_hash=token_hash(token),
                                                  created_at=now, revoked_at=None))
                row = conn.execute(select(users).where(users.c.name == name)).one()
        except IntegrityError as exc:
            raise InputError(f"user {name!r} exists") from exc
        return _user(row), token

    def new_token(self, name: str, kind: str = PERSON) -> str:
        """A new token of ``kind`` (``person`` or ``assistant``) for ``name``; the old one of
        that kind stops working at once."""
        token = TOKEN_PREFIX + secrets.token_urlsafe(32)
        if kind == ASSISTANT:
            with self.db.write() as conn:
                row = conn.execute(select(users).where(users.c.name == name)).first()
                if row is not None and row.revoked_at is not None:
                    raise InputError(f"user {name!r} is revoked (errandbot users token {name} "
                                     "gives them a token again first)")
                result = conn.execute(update(users).where(users.c.name == name).values(
                    assistant_token_hash=token_hash(token)))
                if result.rowcount == 0:
                    raise InputError(f"no user {name!r} (errandbot users list shows them)")
            return token
        with self.db.write() as conn:
            result = conn.execute(update(users).where(users.c.name == name).values(
                token_hash=token_hash(token), revoked_at=None))
            if result.rowcount == 0:
                raise InputError(f"no user {name!r} (errandbot users list shows them)")
        return token

    def revoke(self, name: str) -> User:
        """Stop ``name``'s token from working (the user and their runs stay)."""
        with self.db.write() as conn:
            result = conn.execute(update(users).where(users.c.name == name)
                                  .values(revoked_at=time.time()))
            if result.rowcount == 0:
                raise InputError(f"no user {name!r} (errandbot users list shows them)")
            row = conn.execute(select(users).where(users.c.name == name)).one()
        return _user(row)

    def list(self) -> list[User]:
        """Every user, oldest first."""
        with self.db.read() as conn:
            rows = conn.execute(select(users).order_by(users.c.id)).all()
        return [_user(r) for r in rows]

    def get(self, user_id: int) -> User | None:
        """The user with id ``user_id``, if any."""
        with self.db.read() as conn:
            row = conn.execute(select(users).where(users.c.id == user_id)).first()
        return _user(row) if row is not None else None

    def live_hashes(self, hashes: set[str]) -> set[str]:
        """Those of the token hashes ``hashes`` that still belong to a user who is not revoked
        (a token rotated or revoked since it logged in is not among them)."""
        if not hashes:
            return set()
        with self.db.read() as conn:
            rows = conn.execute(select(users.c.token_hash).where(
                users.c.token_hash.in_(sorted(hashes)), users.c.revoked_at.is_(None))).all()
        return {str(r[0]) for r in rows}

    def authenticate(self, token: str | None) -> User | None:
        """The user whose live token is ``token``, or None (unknown, revoked or malformed);
        its ``kind`` says whether it is the person's own token or their assistant's."""
        if not token or not token.startswith(TOKEN_PREFIX) or len(token) > 200:
            return None
        hashed = token_hash(token)
        with self.db.read() as conn:
            row = conn.execute(select(users).where(
                or_(users.c.token_hash == hashed, users.c.assistant_token_hash == hashed),
                users.c.revoked_at.is_(None))).first()
        if row is None:
            return None
        return _user(row, PERSON if row.token_hash == hashed else ASSISTANT)
