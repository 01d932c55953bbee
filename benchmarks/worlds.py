"""Worlds built from the benchmark corpora's own place names, so that resolution is measured.

GPSR: one place per room and location named in the commands' slots (all on one floor, the
operator's start place marked as a person's place). HuRIC: one world per command from its
semantic map, each entity a place whose aliases are the entity's names.
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from pathlib import Path
from typing import Any

import yaml

from errandbot.places import PlaceMap

CORPORA = Path(os.environ.get("ERRANDBOT_CORPORA")
               or Path(__file__).resolve().parents[2] / "shared" / "corpora")
"""The project's corpora: ``../shared/corpora`` beside the checkout, or ``ERRANDBOT_CORPORA``."""
GPSR = CORPORA / "gpsr-eindhoven2024.jsonl"
HURIC = CORPORA / "huric-en.jsonl"
PLACE_KINDS = {"room", "plcmtLoc", "loc", "plcmtLoc2", "loc2", "room2"}


def read_jsonl(path: Path) -> list[dict[str, Any]]:
    """Rows of a JSON-lines corpus file."""
    with path.open(encoding="utf-8") as handle:
        return [json.loads(line) for line in handle if line.strip()]


def slug(text: str) -> str:
    """A symbol-safe form of a name."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "x"


def _world(name: str, places: list[dict[str, Any]], directory: Path) -> PlaceMap:
    start = {"symbol": f"/{name}/operator", "name": "the operator's place", "floor": "1F",
             "x": 0.0, "y": 0.0, "people": True, "aliases": []}
    data = {"name": name, "start": start["symbol"], "user_place": start["symbol"],
            "places": [start, *places]}
    path = directory / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return PlaceMap.load(path)


def gpsr_world(rows: list[dict[str, Any]], directory: Path | None = None) -> PlaceMap:
    """One world with every room and location the GPSR commands name."""
    names: dict[str, None] = {}
    for row in rows:
        for slot in row["slots"]:
            if slot["kind"] in PLACE_KINDS:
                names[slot["value"]] = None
    places = []
    for i, name in enumerate(names):
        places.append({"symbol": f"/arena/{slug(name)}", "name": f"the {name}", "floor": "1F",
                       "x": float(i % 10), "y": float(i // 10), "aliases": [name]})
    return _world("arena", places, Path(directory or tempfile.mkdtemp(prefix="gpsr-world-")))


def huric_world(row: dict[str, Any], directory: Path) -> PlaceMap:
    """The world of one HuRIC command: its semantic map's entities as places."""
    places = []
    seen: set[str] = set()
    for entity in row["semantic_map"]:
        symbol = f"/huric/{slug(entity['atom'])}"
        if symbol in seen:
            continue
        seen.add(symbol)
        names = [n for n in entity["names"] if n]
        places.append({"symbol": symbol, "name": f"the {names[0]}" if names else symbol,
                       "floor": "1F", "x": float(entity["xy"][0]), "y": float(entity["xy"][1]),
                       "aliases": names})
    return _world(f"huric{slug(str(row['id']))}", places, directory)
