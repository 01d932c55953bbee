"""Recall benchmark: does the task library find the right stored script, and only the right one,
fast enough and in little memory, with 1k, 10k and 100k stored tasks?

    .venv/bin/python benchmarks/recall.py [--sizes 1000,10000,100000] [--repeat 3] [--out FILE]

Stored tasks: the RoboCup@Home GPSR commands and HuRIC sentences of ``../shared/corpora`` (their
scripts built from the corpora's own step and frame annotations, places as symbols), a few
errands of the paper's building in this benchmark's own words, and, up to 10k, GPSR commands
recombined with other objects, people and places of the same corpus (the near misses a real
library fills up with). Above that the library is filled with synthetic tasks: copies of those
tasks (their text, so the recall rules judge them as such) whose embeddings are the original's
plus Gaussian noise (cosine 0.8-0.96 to it), inserted with ``TaskLibrary.save_many`` and
precomputed vectors, since embedding 100k sentences takes an hour on two busy cores. The copies
add density around every stored errand except the ones queried; they never score above their
original, so accuracy at 100k is an upper bound, while latency and memory are close to what
100k real rows would cost (the library judges tasks with the same instruction and script once
per recall, which the copies profit from).

Queries, in this benchmark's own phrasings (nothing is copied into the package): paraphrases of
stored tasks (a polite frame, another verb for the same action, the clause moved) that must
recall that task, and near misses (the same words with another object, person or place) that
must recall no task, or the stored task that says exactly that. Reported per size: top-1
accuracy on paraphrases, false reuse (a different errand recalled; over all queries and over
near misses), misses, p50/p95 of the whole ``recall()`` call and of the query embedding alone,
agreement of the in-memory ranking with an exact float32 scan, and the resident memory of a
fresh process that opened the library and answered the queries (VmHWM). The machine is shared,
so each size is measured ``--repeat`` times in fresh processes, the timings and memory are the
medians of those runs, and ``os.getloadavg()`` is recorded around each run.

A recall is right when the recalled task is the errand the query asks for: the stored task it
must recall, another stored task that asks for the same in the corpus's own reading (GPSR: command
type, follow-ups and slot values; HuRIC: the sentence), or a stored task whose reference script is
exactly the query's (every call, every argument). So "Look for a dubbelfris in the office then
take it and deliver it to me" recalled for "Go to the office then find a dubbelfris and take it
and deliver it to me" is right: the corpus files the two under different command types, but the
robot would do the same, step by step. False reuse is a recall of a task whose script is not the
query's. The stricter corpus reading alone (command type and sentence, whatever the script) is
reported beside it as ``top1_accuracy_corpus_reading`` and ``false_reuse_corpus_reading_rate``.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import random
import re
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from errandbot.embed import MODEL, Embedder
from errandbot.library import StoredTask, TaskLibrary, canonical_text

CORPORA = Path(os.environ.get("ERRANDBOT_CORPORA")
               or Path(__file__).resolve().parents[2] / "shared" / "corpora")
"""The project's corpora: ``../shared/corpora`` beside the checkout, or ``ERRANDBOT_CORPORA``."""
PLACE_ACTIONS = {"go", "guide", "place"}
PLACE_KINDS = {"plcmtLoc", "plcmtLoc2", "loc", "loc2", "room", "room2"}
THING_KINDS = {"obj", "singCat", "plurCat", "name", "colorClothe", "colorClothes", "talk"}
HURIC_PLACE_ROLES = {"Goal", "Source", "Location", "Ground", "Area"}
NOT_PLACES = {"it", "here", "there", "right", "left", "item", "me", "a", "an", "the", "he", "she",
              "out", "over", "down", "up", "around"}
"""HuRIC place-role heads that are no place: pronouns, articles and particles the annotation
took for a head ("the", "a" and "out" were read as places in every sentence before)."""
HURIC_THING_ROLES = {"Theme", "Sought_entity", "Item", "Phenomenon"}

OWN_ERRANDS = [
    ("Go to the Subway and buy @food@", "/eng2/2f/subway-front",
     ["Buy @meal@ at the Subway", "Could you get me @food@ from the sandwich shop",
      "Please head to the Subway and buy @lunch@"],
     ["Go to the Subway register and buy @food@", "Go to the Subway and buy a BLT"]),
    ("Go to the fridge and give me @drink@", "/eng2/7f/room73B2-fridge-front",
     ["Bring me @drink@ from the fridge", "Fetch @snack@ from the refrigerator for me",
      "Could you go to the fridge and hand me @beverage@"],
     ["Go to the microwave and give me @drink@", "Go to the fridge and give me a Boss Coffee"]),
    ("Go to the printer and bring me @document@", "/eng2/7f/room73A3-printer-front",
     ["Bring me @document@ from the printer", "Please fetch @paper@ from the lab printer"],
     ["Go to the trash box and bring me @document@"]),
    ("Take @item@ to the garbage station", "/eng2/1f/garbage_front",
     ["Please bring @item@ to the garbage collection point", "Carry @thing@ to the garbage area"],
     ["Take @item@ to the burnable trash"]),
    ("Go to Inaba's desk and say @message@", "/eng2/3f/room-31A-inaba-front",
     ["Please go to Professor Inaba's desk and say @text@", "Say @message@ at Inaba's desk"],
     ["Go to Inoue's desk and say @message@"]),
]

PREFIXES = ["Please {s}", "Could you {s}", "Robot, {s}", "I need you to {s}",
            "Can you please {s}", "{s}, please", "{s} for me", "Would you {s}"]
VERBS = {
    "take": ["grab", "pick up"], "get": ["fetch", "grab"], "fetch": ["get", "bring"],
    "grasp": ["grab", "take"], "bring": ["fetch", "carry"], "give": ["hand", "pass"],
    "deliver": ["bring", "hand"], "go": ["head", "move"], "navigate": ["go", "head"],
    "find": ["look for", "search for"], "locate": ["find", "look for"],
    "look for": ["search for", "find"], "tell": ["let me know", "say"],
    "greet": ["say hello to", "welcome"], "salute": ["greet", "say hi to"],
    "say hello to": ["greet"], "introduce yourself to": ["say hello to"],
    "follow": ["go after", "walk behind"], "guide": ["lead", "escort"],
    "lead": ["guide", "escort"], "escort": ["guide", "accompany"],
    "meet": ["go and meet", "find"], "answer": ["respond to", "reply to"],
    "say": ["tell"], "put": ["place", "leave"], "place": ["put", "set"],
}


@dataclass
class Query:
    """One recall query: what it asks and the stored instruction it must recall (or None)."""

    text: str
    kind: str
    expected: str | None
    errand: str | None = None
    """What the query asks for (``Corpus.identity``): recalling any stored task that asks for
    the same is right, since the corpus states some errands in several ways."""
    script: str | None = None
    """The corpus's reference script for what the query asks (``key``), where there is one: not
    used to score, only to tell which false reuses ran the very script the query needs."""


@dataclass
class Corpus:
    """The stored tasks (text -> script) and the queries, built from the corpora."""

    tasks: dict[str, dict[str, Any]]
    targets: list[str]
    variants: dict[str, dict[str, Any]]
    queries: list[Query]
    identity: dict[str, str]
    """Stored instruction -> what it asks for (GPSR: command type and non-verb slot values)."""


def norm(text: str) -> str:
    """Lower case, words only: how instructions are compared for being the same errand."""
    return " ".join(re.findall(r"[a-z0-9@_-]+", text.lower()))


def slug(text: str) -> str:
    """A place name as a symbol (``/gpsr/kitchen-cabinet``)."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")


class PlaceFinder:
    """Finds place names in a sentence (longest phrase first) and maps them to symbols."""

    def __init__(self, phrases: dict[str, str]) -> None:
        self.phrases = phrases
        ordered = sorted(phrases, key=lambda p: (-len(p.split()), p))
        self.pattern = re.compile(r"\b(" + "|".join(re.escape(p) for p in ordered) + r")\b")

    def __call__(self, sentence: str) -> list[str]:
        found = [self.phrases[m.group(1)] for m in self.pattern.finditer(sentence.lower())]
        return list(dict.fromkeys(found))


def _rows(name: str) -> list[dict[str, Any]]:
    with open(CORPORA / name, encoding="utf-8") as fh:
        return [json.loads(line) for line in fh if line.strip()]


def place_finder() -> PlaceFinder:
    """Places of the GPSR arena, of HuRIC's rooms and of the paper's building (its aliases)."""
    phrases: dict[str, str] = {}
    for row in _rows("gpsr-eindhoven2024.jsonl"):
        for s in row["slots"]:
            if s["kind"] in PLACE_KINDS:
                phrases[s["value"].lower()] = "/gpsr/" + slug(s["value"])
    for row in _rows("huric-en.jsonl"):
        for frame in row["frames"]:
            for e in frame["elements"]:
                head = (e.get("head") or "").lower()
                if e["type"] in HURIC_PLACE_ROLES and head.isalpha() and head not in NOT_PLACES:
                    phrases[head] = "/huric/" + head
    from errandbot.places import PlaceMap

    world = PlaceMap.named("eng2")
    owners: dict[str, set[str]] = {}
    for place in world.places():
        for alias in (place.name, *place.aliases):
            owners.setdefault(alias.lower().removeprefix("the "), set()).add(place.symbol)
    for alias, symbols in owners.items():
        if len(symbols) == 1 and len(alias) > 2:
            phrases[alias] = next(iter(symbols))
    return PlaceFinder(phrases)


def gpsr_errand(row: dict[str, Any], swapped: tuple[str, str, str] | None = None) -> str:
    """What a GPSR command asks for: its command type and follow-ups with the values of its
    slots other than the verbs (the generator draws "say" or "tell" for the same errand);
    ``swapped`` (kind, old, new) is a recombination."""
    slots = []
    for s in row["slots"]:
        if s["kind"].endswith("Verb"):
            continue
        value = s["value"]
        if swapped and s["kind"] == swapped[0] and value == swapped[1]:
            value = swapped[2]
        slots.append((s["kind"].rstrip("2"), value))
    return json.dumps([row["cmd_type"], row["followups"], sorted(slots)])


def gpsr_script(row: dict[str, Any]) -> dict[str, Any]:
    calls = []
    for step in row["expected_steps"]:
        arg = step["arg"]
        if not arg:
            calls.append({"skill": step["action"], "args": {}})
        elif step["action"] in PLACE_ACTIONS:
            calls.append({"skill": step["action"], "args": {"place": "/gpsr/" + slug(arg)}})
        else:
            calls.append({"skill": step["action"], "args": {"object": arg}})
    return {"calls": calls}


def huric_script(row: dict[str, Any]) -> dict[str, Any]:
    calls = []
    for frame in row["frames"]:
        args = {}
        for e in frame["elements"]:
            head = (e.get("head") or "").lower()
            if not head:
                continue
            if e["type"] in HURIC_PLACE_ROLES:
                args[e["type"].lower()] = "/huric/" + head
            elif e["type"] in HURIC_THING_ROLES:
                args[e["type"].lower()] = head
        calls.append({"skill": frame["frame"].lower(), "args": args})
    return {"calls": calls}


def key(script: dict[str, Any]) -> str:
    """A script as comparable text."""
    return json.dumps(script, sort_keys=True)


def paraphrase(text: str, rng: random.Random) -> str:
    """The same errand in other words: maybe another verb for the first action, in a frame."""
    sentence = text.strip().rstrip(".")
    lower = sentence[0].lower() + sentence[1:]
    for verb in sorted(VERBS, key=len, reverse=True):
        if lower.startswith(verb + " ") and rng.random() < 0.7:
            lower = rng.choice(VERBS[verb]) + lower[len(verb):]
            break
    frame = rng.choice(PREFIXES)
    out = frame.format(s=lower)
    return out[0].upper() + out[1:]


def swap(text: str, old: str, new: str) -> str | None:
    pattern = re.compile(r"\b" + re.escape(old) + r"\b", re.IGNORECASE)
    if not pattern.search(text):
        return None
    return pattern.sub(new, text, count=1)


def build(n_targets: int, n_variants: int, seed: int) -> Corpus:
    """Stored tasks, recombined variants and the queries (deterministic for a seed)."""
    rng = random.Random(seed)
    tasks: dict[str, dict[str, Any]] = {}
    gpsr = _rows("gpsr-eindhoven2024.jsonl")
    values: dict[str, list[str]] = {}
    for row in gpsr:
        for s in row["slots"]:
            values.setdefault(s["kind"], [])
            if s["value"] not in values[s["kind"]]:
                values[s["kind"]].append(s["value"])
    by_text: dict[str, dict[str, Any]] = {}
    for row in gpsr:
        by_text.setdefault(row["text"], row)
    identity: dict[str, str] = {}
    for text, row in by_text.items():
        tasks[text] = gpsr_script(row)
        identity[text] = gpsr_errand(row)
    for row in _rows("huric-en.jsonl"):
        tasks.setdefault(row["sentence"], huric_script(row))
        identity.setdefault(row["sentence"], "text:" + norm(row["sentence"]))
    own_queries: list[Query] = []
    for instruction, symbol, paraphrases, misses in OWN_ERRANDS:
        tasks[instruction] = {"calls": [{"skill": "go_to", "args": {"place": symbol}},
                                        {"skill": "act", "args": {"object": "@x@"}}]}
        identity[instruction] = "text:" + norm(instruction)
        own_queries += [Query(p, "paraphrase", instruction, identity[instruction],
                              key(tasks[instruction])) for p in paraphrases]
        own_queries += [Query(m, "near miss", None, "text:" + norm(m)) for m in misses]
    known = {norm(t): t for t in tasks}

    def kinds_of(row: dict[str, Any]) -> list[tuple[str, str]]:
        return [(s["kind"], s["value"]) for s in row["slots"]
                if s["kind"] in PLACE_KINDS | THING_KINDS and len(values.get(s["kind"], [])) > 1]

    def recombine(row: dict[str, Any]) -> tuple[str, str] | None:
        options = kinds_of(row)
        if not options:
            return None
        kind, value = rng.choice(options)
        other = rng.choice([v for v in values[kind] if v != value])
        text = swap(row["text"], value, other)
        return (text, gpsr_errand(row, (kind, value, other))) if text else None

    def script_of(row: dict[str, Any], text: str) -> dict[str, Any]:
        return gpsr_script({**row, "expected_steps": [
            {"action": st["action"], "arg": _swap_arg(st["arg"], row["text"], text)}
            for st in row["expected_steps"]]})

    gpsr_texts = sorted(by_text)
    huric_texts = sorted({r["sentence"] for r in _rows("huric-en.jsonl")} - set(by_text))
    chosen = rng.sample(gpsr_texts, int(n_targets * 0.75)) + rng.sample(
        huric_texts, n_targets - int(n_targets * 0.75))
    queries = list(own_queries)
    for text in chosen:
        queries.append(Query(paraphrase(text, rng), "paraphrase", text, identity[text],
                             key(tasks[text])))
    for text in rng.sample(gpsr_texts, n_targets // 2):
        made = recombine(by_text[text])
        if made is not None:
            queries.append(Query(made[0], "near miss", known.get(norm(made[0])), made[1],
                                 key(script_of(by_text[text], made[0]))))
    targets = sorted({q.expected for q in queries if q.expected} | {e[0] for e in OWN_ERRANDS})
    variants: dict[str, dict[str, Any]] = {}
    attempts = 0
    while len(variants) < n_variants and attempts < n_variants * 20:
        attempts += 1
        row = by_text[rng.choice(gpsr_texts)]
        made = recombine(row)
        if made is None or norm(made[0]) in known or made[0] in variants:
            continue
        variants[made[0]] = script_of(row, made[0])
        identity[made[0]] = made[1]
    return Corpus(tasks, targets, variants, queries, identity)


def _swap_arg(arg: str | None, before: str, after: str) -> str | None:
    """The step argument after a recombination: the value that was swapped, if it was this one."""
    if not arg:
        return arg
    a, b = before.split(), after.split()
    if arg.lower() in before.lower() and arg.lower() not in after.lower():
        gone = [w for w in a if w not in b]
        came = [w for w in b if w not in a]
        return swap(arg, " ".join(gone), " ".join(came)) or arg
    return arg


def embed_cached(embedder: Embedder, texts: list[str], cache: Path) -> np.ndarray:
    """Embeddings of the canonical texts, cached on disk by the list's hash."""
    digest = hashlib.sha256("\n".join([MODEL, *texts]).encode()).hexdigest()[:16]
    path = cache / f"embeddings-{digest}.npy"
    if path.is_file():
        return np.load(path)
    out = np.zeros((len(texts), 384), dtype=np.float32)
    for i in range(0, len(texts), 64):
        out[i:i + 64] = embedder.embed([canonical_text(t) for t in texts[i:i + 64]])
        if i % 2048 == 0:
            print(f"  embedded {i}/{len(texts)}", file=sys.stderr, flush=True)
    cache.mkdir(parents=True, exist_ok=True)
    np.save(path, out)
    return out


def library_for(size: int, corpus: Corpus, vectors: dict[str, np.ndarray], path: Path,
                rng: np.random.Generator) -> dict[str, Any]:
    """Fill a fresh SQLite library with ``size`` tasks: every query target first, then real
    tasks, recombined variants, and synthetic noisy copies of non-targets."""
    real = [t for t in corpus.tasks if t not in set(corpus.targets)]
    order = list(corpus.targets) + real + list(corpus.variants)
    scripts = {**corpus.tasks, **corpus.variants}
    texts = order[:size]
    matrix = np.stack([vectors[t] for t in texts])
    synthetic = max(0, size - len(texts))
    sources = [t for t in order if t not in set(corpus.targets)]
    if synthetic:
        pick = rng.integers(0, len(sources), synthetic)
        base = np.stack([vectors[sources[i]] for i in pick])
        radius = rng.uniform(0.3, 0.75, synthetic).astype(np.float32)
        noise = rng.standard_normal(base.shape).astype(np.float32)
        noise *= (radius / np.linalg.norm(noise, axis=1))[:, None]
        fake = base + noise
        fake /= np.linalg.norm(fake, axis=1, keepdims=True)
        texts = texts + [sources[i] for i in pick]
        matrix = np.concatenate([matrix, fake])
    items = [StoredTask(t, [], [], scripts[t]) for t in texts]
    start = time.perf_counter()
    with TaskLibrary(path, Embedder()) as library:
        library.save_many(items, matrix)
    return {"tasks": len(items), "real": size - synthetic, "synthetic": synthetic,
            "insert_s": round(time.perf_counter() - start, 1),
            "db_mb": round(path.stat().st_size / 2**20, 1)}


def _status_mb(field: str) -> float:
    with open("/proc/self/status", encoding="ascii") as fh:
        for line in fh:
            if line.startswith(field + ":"):
                return int(line.split()[1]) / 1024
    return 0.0


def measure(db: str, queries_file: str, agreement: bool = True) -> dict[str, Any]:
    """In a fresh process: open the library, answer every query, report figures."""
    queries = [Query(**q) for q in json.loads(Path(queries_file).read_text())]
    finder: Callable[[str], list[str]] = place_finder()
    embedder = Embedder()
    embedder.start()
    library = TaskLibrary(db, embedder)
    start = time.perf_counter()
    library.open()
    library.refresh()
    load_s = time.perf_counter() - start
    for i in range(5):   # not the queries: the library keeps the embeddings of recent ones
        library.recall(f"Warm up errand number {i}", places=finder)
    total, embed_only, results = [], [], []
    for q in queries:
        t0 = time.perf_counter()
        hit = library.recall(q.text, places=finder)
        total.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        embedder.embed([canonical_text(q.text)])
        embed_only.append(time.perf_counter() - t0)
        results.append([hit.task.instruction, key(hit.task.script)] if hit else None)
    rss = {"rss_mb": round(_status_mb("VmRSS"), 1), "peak_rss_mb": round(_status_mb("VmHWM"), 1),
           "index_mb": round(library.index_bytes / 2**20, 1)}
    agree = _agreement(library, queries[:150]) if agreement else None
    library.close()
    return {"results": results, "recall_ms": [round(x * 1000, 3) for x in total],
            "embed_ms": [round(x * 1000, 3) for x in embed_only], "load_s": round(load_s, 2),
            "ranking_agrees_with_exact_scan": agree, **rss}


def _agreement(library: TaskLibrary, queries: list[Query]) -> float:
    """Share of queries whose first candidate is the exact float32 scan's best task."""
    from sqlalchemy import select

    from errandbot.store.models import tasks

    with library.db.read() as conn:
        rows = conn.execute(select(tasks.c.id, tasks.c.embedding).order_by(tasks.c.id)).all()
    ids = np.array([r.id for r in rows])
    matrix = np.frombuffer(b"".join(bytes(r.embedding) for r in rows),
                           dtype=np.float32).reshape(len(rows), 384)
    same = 0
    for q in queries:
        vector = library.embedder.embed([canonical_text(q.text)])[0]
        [first] = library.candidates(q.text, k=1)
        same += int(first.task.id == int(ids[int(np.argmax(matrix @ vector))]))
    return round(same / max(1, len(queries)), 4)


TIMINGS = ("recall_p50_ms", "recall_p95_ms", "embed_p50_ms", "search_p50_ms")
"""The figures that vary from run to run on a shared machine; reported as medians of runs."""


def score(queries: list[Query], m: dict[str, Any], identity: dict[str, str]) -> dict[str, Any]:
    """Accuracy and false reuse from a measurement."""
    pairs = list(zip(queries, m["results"], strict=True))
    paras = [(q, r) for q, r in pairs if q.kind == "paraphrase"]
    misses = [(q, r) for q, r in pairs if q.kind != "paraphrase"]

    def same_reading(q: Query, r: list[str] | None) -> bool:
        return r is not None and (norm(r[0]) == norm(q.expected or "")
                                  or identity.get(r[0]) == q.errand)

    def right(q: Query, r: list[str] | None) -> bool:
        return r is not None and (same_reading(q, r)
                                  or (q.script is not None and r[1] == q.script))

    def wrong(q: Query, r: list[str] | None) -> bool:
        return r is not None and not right(q, r)

    correct = sum(1 for q, r in paras if right(q, r))
    false = [(q, r) for q, r in pairs if wrong(q, r)]
    strict_false = [(q, r) for q, r in pairs if r is not None and not same_reading(q, r)]
    total = np.array(m["recall_ms"])
    embed = np.array(m["embed_ms"])
    return {
        "queries": len(queries), "paraphrases": len(paras), "near_misses": len(misses),
        "top1_accuracy": round(correct / max(1, len(paras)), 4),
        "false_reuse_rate": round(len(false) / max(1, len(queries)), 4),
        "near_miss_false_reuse_rate": round(sum(wrong(q, r) for q, r in misses)
                                            / max(1, len(misses)), 4),
        "top1_accuracy_corpus_reading": round(sum(1 for q, r in paras if same_reading(q, r))
                                              / max(1, len(paras)), 4),
        "false_reuse_corpus_reading_rate": round(len(strict_false) / max(1, len(queries)), 4),
        "paraphrase_missed": sum(1 for _, r in paras if r is None),
        "recall_p50_ms": round(float(np.percentile(total, 50)), 2),
        "recall_p95_ms": round(float(np.percentile(total, 95)), 2),
        "embed_p50_ms": round(float(np.percentile(embed, 50)), 2),
        "search_p50_ms": round(float(np.percentile(total - embed, 50)), 2),
        "examples_false_reuse": [{"query": q.text, "expected": q.expected,
                                  "got": r[0] if r else None} for q, r in false[:12]],
        "examples_same_script_other_reading": [
            {"query": q.text, "expected": q.expected, "got": r[0] if r else None}
            for q, r in strict_false if right(q, r)][:6],
        "examples_missed": [{"query": q.text, "expected": q.expected}
                            for q, r in paras if r is None][:5],
    }


def main() -> int:
    """Run the benchmark and print its figures (one JSON object)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1000,10000,100000")
    parser.add_argument("--targets", type=int, default=400, help="paraphrased stored tasks")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", help="also write the JSON here")
    parser.add_argument("--repeat", type=int, default=3,
                        help="measurements per size (fresh processes); timings are their medians")
    parser.add_argument("--measure", nargs=2, metavar=("DB", "QUERIES"), help=argparse.SUPPRESS)
    parser.add_argument("--no-agreement", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure:
        db, queries = args.measure
        print(json.dumps(measure(db, queries, agreement=not args.no_agreement)))
        return 0
    load_before = os.getloadavg()
    sizes = [int(s) for s in args.sizes.split(",")]
    corpus = build(args.targets, max(0, min(10_000, max(sizes)) - 2600), args.seed)
    texts = sorted(set(corpus.tasks) | set(corpus.variants))
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "errandbot" / "bench"
    print(f"embedding {len(texts)} stored texts (cached after the first run)", file=sys.stderr)
    embedder = Embedder()
    matrix = embed_cached(embedder, texts, cache)
    vectors = dict(zip(texts, matrix, strict=True))
    rng = np.random.default_rng(args.seed)
    report: dict[str, Any] = {"loadavg_before": [round(x, 2) for x in load_before],
                              "cpus": os.cpu_count(), "sizes": {}}
    with tempfile.TemporaryDirectory(prefix="errandbot-bench-") as tmp:
        qfile = Path(tmp) / "queries.json"
        qfile.write_text(json.dumps([asdict(q) for q in corpus.queries]))
        for size in sizes:
            path = Path(tmp) / f"lib-{size}.sqlite3"
            print(f"building a library of {size} tasks", file=sys.stderr, flush=True)
            built = library_for(size, corpus, vectors, path, rng)
            runs: list[dict[str, Any]] = []
            first: dict[str, Any] | None = None
            for run in range(args.repeat):
                load = os.getloadavg()[0]
                command = [sys.executable, __file__, "--measure", str(path), str(qfile)]
                proc = subprocess.run(command + ([] if run == 0 else ["--no-agreement"]),
                                      capture_output=True, text=True, check=True)
                m = json.loads(proc.stdout)
                scored = score(corpus.queries, m, corpus.identity)
                if first is None:
                    first = {**m, **scored}
                elif m["results"] != first["results"]:
                    raise SystemExit(f"recall results differ between runs at {size} tasks")
                runs.append({k: scored[k] for k in TIMINGS} | {
                    "peak_rss_mb": m["peak_rss_mb"], "loadavg_1m_before": round(load, 2),
                    "loadavg_1m_after": round(os.getloadavg()[0], 2)})
            assert first is not None
            entry = {**built, **{k: v for k, v in first.items()
                                 if k not in {"results", "recall_ms", "embed_ms"}}}
            for k in [*TIMINGS, "peak_rss_mb"]:
                entry[k] = round(float(np.median([r[k] for r in runs])), 2)
            entry["rss_mb"] = first["rss_mb"]
            entry["runs"] = runs
            entry["loadavg"] = [round(x, 2) for x in os.getloadavg()]
            report["sizes"][str(size)] = entry
            print(f"{size:>7} tasks: top-1 {entry['top1_accuracy']:.3f}  false reuse "
                  f"{entry['false_reuse_rate']:.4f}  p50 {entry['recall_p50_ms']} ms "
                  f"(search {entry['search_p50_ms']} ms)  p95 {entry['recall_p95_ms']} ms  "
                  f"peak RSS {entry['peak_rss_mb']} MB  (medians of {len(runs)} runs, load "
                  + ", ".join(str(r["loadavg_1m_before"]) for r in runs) + ")",
                  file=sys.stderr, flush=True)
            path.unlink()
    report["loadavg_after"] = [round(x, 2) for x in os.getloadavg()]
    text = json.dumps(report, indent=2, ensure_ascii=False)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
