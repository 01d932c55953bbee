"""Users and tokens (``errandbot.web.auth``) on a real SQLite database, and ``errandbot users``
as a subprocess."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from sqlalchemy import select

from errandbot.errors import InputError
from errandbot.store import Database
from errandbot.store.models import users
from errandbot.web.auth import UserStore, token_hash


@pytest.fixture()
def store(tmp_path: Path) -> UserStore:
    return UserStore(Database(tmp_path / "users.sqlite3"))


def test_a_token_is_stored_only_as_its_hash(store: UserStore) -> None:
    user, token = store.add("alice")
    assert token.startswith("eb_") and len(token) > 40
    with store.db.read() as conn:
        row = conn.execute(select(users).where(users.c.name == "alice")).one()
    assert row.token_hash == token_hash(token) and token not in json.dumps(list(row))
    assert store.authenticate(token) == user
    assert store.authenticate(token + "x") is None
    assert store.authenticate("") is None and store.authenticate(None) is None
    assert store.authenticate(token[3:]) is None


def test_names_are_checked_and_unique(store: UserStore) -> None:
    store.add("bob")
    with pytest.raises(InputError, match="exists"):
        store.add("bob")
    for bad in ["", "with space", "-dash", "x" * 65, "a/b"]:
        with pytest.raises(InputError, match="user name"):
            store.add(bad)
    assert [u.name for u in store.list()] == ["bob"]


def test_revoke_and_new_token(store: UserStore) -> None:
    _, old = store.add("carol")
    store.revoke("carol")
    assert store.authenticate(old) is None
    new = store.new_token("carol")
    assert store.authenticate(new) is not None and store.authenticate(old) is None
    with pytest.raises(InputError, match="no user 'nobody'"):
        store.revoke("nobody")


def test_an_assistant_token_is_a_second_token_of_its_own_kind(store: UserStore) -> None:
    user, own = store.add("dora")
    assistant = store.new_token("dora", "assistant")
    assert assistant != own
    found = store.authenticate(assistant)
    assert found is not None and found.name == "dora" and found.kind == "assistant"
    mine = store.authenticate(own)
    assert mine is not None and mine.kind == "person"  # the person's own token still works
    with store.db.read() as conn:
        row = conn.execute(select(users).where(users.c.name == "dora")).one()
    assert row.assistant_token_hash == token_hash(assistant)
    store.revoke("dora")
    assert store.authenticate(assistant) is None and store.authenticate(own) is None
    with pytest.raises(InputError, match="is revoked"):
        store.new_token("dora", "assistant")  # it does not bring the person's token back
    assert store.authenticate(own) is None
    with pytest.raises(InputError, match="no user 'nobody'"):
        store.new_token("nobody", "assistant")


def run_cli(*args: str, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "errandbot", *args], env=env,
                          capture_output=True, text=True, timeout=120)


def test_users_command(tmp_path: Path) -> None:
    env = {**os.environ, "ERRANDBOT_DATA_DIR": str(tmp_path)}
    db = str(tmp_path / "cli.sqlite3")
    out = run_cli("users", "add", "alice", "--json", "--db", db, env=env)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert set(data) == {"name", "token", "kind"} and data["name"] == "alice"
    assert data["kind"] == "person"
    again = run_cli("users", "add", "alice", "--db", db, env=env)
    assert again.returncode == 2
    assert again.stderr.strip().splitlines() == [
        "errandbot: user 'alice' exists (errandbot users token alice makes a new token for it)"]
    listed = run_cli("users", "list", "--json", "--db", db, env=env)
    assert json.loads(listed.stdout)[0]["name"] == "alice"
    assert run_cli("users", "revoke", "--db", db, env=env).returncode == 2
    assert UserStore(Database(db)).authenticate(data["token"]) is not None
    refused = run_cli("users", "add", "eve", "--assistant", "--db", db, env=env)
    assert refused.returncode == 2 and len(refused.stderr.strip().splitlines()) == 1
    made = run_cli("users", "token", "alice", "--assistant", "--json", "--db", db, env=env)
    assistant = json.loads(made.stdout)
    assert assistant["kind"] == "assistant"
    found = UserStore(Database(db)).authenticate(assistant["token"])
    assert found is not None and found.kind == "assistant"
    assert UserStore(Database(db)).authenticate(data["token"]) is not None  # still works
    audit = run_cli("users", "audit", "--json", "--db", db, env=env)
    entries = json.loads(audit.stdout)
    assert [(e["action"], e["outcome"]) for e in entries] == [("user", "new-token"),
                                                              ("user", "added")]
    assert data["token"] not in audit.stdout and assistant["token"] not in audit.stdout


def test_serve_refuses_a_bad_port_in_one_line(tmp_path: Path) -> None:
    env = {**os.environ, "ERRANDBOT_DATA_DIR": str(tmp_path)}
    out = run_cli("serve", "--port", "70000", "--db", str(tmp_path / "x.sqlite3"), env=env)
    assert out.returncode == 2
    assert out.stderr.strip() == "errandbot: port 70000: expected 1-65535 (or 0 for any free port)"
    bad = run_cli("serve", "--port", "0", "--allow-origin", "evil.example", env=env)
    assert bad.returncode == 2 and "expected scheme://host[:port]" in bad.stderr
