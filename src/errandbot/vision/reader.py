"""The offline vision backend ("reader"): OCR, then a layout reading of names, prices, descriptions.

It plays the vision-language model's part without a network or a GPU: rapidocr finds and reads the
text lines, and a small layout pass groups them into entries the way a person reads a menu or a
shelf label: a price belongs to the name on its row, a smaller line right under a name is its
description, a same-size line right under a name is the rest of a wrapped name.

Design decision: group by geometry that holds for any printed list (rows by vertical overlap,
columns by horizontal overlap, relative text size), not by the pixel layout of our own rendered
scenes, so that a photographed menu reads the same way. Rejected: a small local VLM, which on two
CPU cores takes tens of seconds per image and invents items, the failure the paper reports.
"""

from __future__ import annotations

import math
import re
import statistics
import time
from dataclasses import dataclass, field
from typing import Any

from PIL import Image

from errandbot.errors import ErrandError
from errandbot.vision.base import TextBox, VisionAnswer

NOTHING_READ = "I cannot read any items in this image."

_PRICE = re.compile(
    r"[¥￥]\s?\d[\d,]*(?:\.\d+)?"
    r"|\$\s?\d[\d,]*(?:\.\d{1,2})?"
    r"|\b\d[\d,]*\s?(?:[Yy][Ee][Nn]\b|円)"
    r"|(?<![A-Za-z])Y\d{2,}[\d,]*\b"
)
_EDGE = " \t.·•…:;|_-–—=*~,"


def normalize_price(raw: str) -> str:
    """One spelling per price: "580 yen", "580円", "￥ 580", "Y580" -> "¥580"; "$ 4.5" -> "$4.5"."""
    text = raw.strip()
    number = re.sub(r"[^\d,.]", "", text).strip(",.")
    if "$" in text:
        return f"${number}"
    return f"¥{number}"


def find_prices(text: str) -> list[tuple[int, int, str]]:
    """Every price in ``text`` as (start, end, normalised price)."""
    return [(m.start(), m.end(), normalize_price(m.group())) for m in _PRICE.finditer(text)]


def clean_name(text: str) -> str:
    """A name without leader dots, separators and surrounding spaces."""
    return re.sub(r"\s+", " ", text).strip(_EDGE)


def _alnum_count(text: str) -> int:
    """How many letters and digits ``text`` has."""
    return sum(ch.isalnum() for ch in text)


@dataclass
class Segment:
    """A piece of one OCR line: a name part or a price part, with its (approximate) box."""

    text: str
    box: tuple[int, int, int, int]
    price: bool

    @property
    def height(self) -> int:
        """Box height in px."""
        return self.box[3] - self.box[1]

    @property
    def size(self) -> float:
        """Estimated font size: box width over the text's width in ems; box height blends in
        for short texts, whose width says little. Box height alone varies with descenders and
        the detector's padding more than with the font."""
        ems = sum(_char_width(ch) for ch in self.text) or 1.0
        by_width = (self.box[2] - self.box[0]) / ems
        if len(self.text) >= 5:
            return by_width
        return math.sqrt(by_width * self.height)


def _char_width(ch: str) -> float:
    """Rough advance width of a character in ems, for a sans-serif font."""
    if ch in "il.,:;!|'`":
        return 0.28
    if ch in "fjrtI()[]- ":
        return 0.36
    if ch in "mwMW":
        return 0.9
    if ch.isupper():
        return 0.7
    if ch.isdigit():
        return 0.6
    return 0.56


@dataclass
class _Entry:
    """One item being assembled: name lines, description lines, the price on its row."""

    names: list[Segment]
    descriptions: list[Segment] = field(default_factory=list)
    price: str | None = None

    @property
    def last(self) -> Segment:
        """The lowest line of the entry so far."""
        return (self.descriptions or self.names)[-1]

    @property
    def name_size(self) -> float:
        """Typical font size of the entry's name lines."""
        return statistics.median(seg.size for seg in self.names)

    def as_dict(self) -> dict[str, str | None]:
        """The entry as the answer's ``item``/``price``/``description`` dict."""
        description = " ".join(seg.text for seg in self.descriptions) or None
        return {
            "item": " ".join(seg.text for seg in self.names),
            "price": self.price,
            "description": description,
        }


def split_line(line: TextBox) -> list[Segment]:
    """Cut one OCR line into name and price parts; boxes are split by estimated text width."""
    x0, y0, x1, y1 = line.box
    text = line.text
    offsets = [0.0]
    for ch in text:
        offsets.append(offsets[-1] + _char_width(ch))
    total = offsets[-1] or 1.0

    def part(piece: str, start: int, end: int, price: bool) -> Segment:
        begin = text.find(piece, start, end)
        if begin >= 0:
            start, end = begin, begin + len(piece)
        left = x0 + round((x1 - x0) * offsets[start] / total)
        right = x0 + round((x1 - x0) * offsets[end] / total)
        return Segment(piece, (left, y0, max(right, left + 1), y1), price)

    segs: list[Segment] = []
    cursor = 0
    for start, end, price in find_prices(text):
        name = clean_name(text[cursor:start])
        if _alnum_count(name) >= 2:
            segs.append(part(name, cursor, start, False))
        segs.append(part(price, start, end, True))
        cursor = end
    rest = clean_name(text[cursor:])
    if _alnum_count(rest) >= 2:
        segs.append(part(rest, cursor, len(text), False))
    return segs


def same_row(a: tuple[int, int, int, int], b: tuple[int, int, int, int]) -> bool:
    """Whether two boxes share a text row: they overlap by half the smaller height."""
    overlap = min(a[3], b[3]) - max(a[1], b[1])
    return overlap >= 0.5 * min(a[3] - a[1], b[3] - b[1])


def same_column(a: tuple[int, int, int, int], b: tuple[int, int, int, int]) -> bool:
    """Whether ``b`` sits under ``a``: left edges close, or widths overlapping by half."""
    overlap = min(a[2], b[2]) - max(a[0], b[0])
    near_left = abs(a[0] - b[0]) <= 0.6 * (a[3] - a[1])
    return near_left or overlap >= 0.5 * min(a[2] - a[0], b[2] - b[0])


def assign_prices(names: list[Segment], prices: list[Segment]) -> dict[int, str]:
    """Map name index -> price: each price goes to the nearest name on its row, left first."""
    result: dict[int, str] = {}
    for price in prices:
        row = [i for i, seg in enumerate(names) if same_row(seg.box, price.box)]
        left = [i for i in row if names[i].box[2] <= price.box[0] + 4]
        pool = left or row
        if not pool:
            continue
        best = min(pool, key=lambda i: abs(price.box[0] - names[i].box[2]))
        result.setdefault(best, price.text)
    return result


def _heading_limit(names: list[Segment], priced: dict[int, str]) -> float:
    """Text at least this large, with no price, is a heading (a shop's title), not an item."""
    if priced:
        reference = statistics.median(names[i].size for i in priced)
    else:
        sizes = sorted(seg.size for seg in names)
        reference = sizes[(3 * len(sizes)) // 4]
    return 1.25 * reference


def group_entries(lines: list[TextBox]) -> tuple[list[dict[str, str | None]], list[str]]:
    """Group OCR lines into item entries; also return the headings that were left out."""
    segs = [seg for line in lines for seg in split_line(line)]
    names = [seg for seg in segs if not seg.price]
    prices = [seg for seg in segs if seg.price]
    if not names:
        return [], []
    priced = assign_prices(names, prices)
    limit = _heading_limit(names, priced) if len(names) > 1 else float("inf")
    order = sorted(range(len(names)), key=lambda i: (names[i].box[1], names[i].box[0]))
    entries: list[_Entry] = []
    headings: list[str] = []
    for index in order:
        seg = names[index]
        price = priced.get(index)
        if price is None and seg.size >= limit:
            headings.append(seg.text)
            continue
        parent = None if price else _parent(entries, seg)
        if parent is None:
            entries.append(_Entry([seg], price=price))
        elif seg.size < 0.85 * parent.name_size:
            parent.descriptions.append(seg)
        else:
            parent.names.append(seg)
    return [entry.as_dict() for entry in _reading_order(entries)], headings


def _reading_order(entries: list[_Entry]) -> list[_Entry]:
    """Entries row by row (first name lines sharing a row), left to right within a row."""
    rows: list[list[_Entry]] = []
    for entry in sorted(entries, key=lambda e: e.names[0].box[1]):
        if rows and same_row(rows[-1][0].names[0].box, entry.names[0].box):
            rows[-1].append(entry)
        else:
            rows.append([entry])
    return [entry for row in rows for entry in sorted(row, key=lambda e: e.names[0].box[0])]


def _parent(entries: list[_Entry], seg: Segment) -> _Entry | None:
    """The entry ``seg`` continues (wrapped name or description line under it), if any."""
    best: _Entry | None = None
    best_gap = float("inf")
    for entry in entries:
        last = entry.last
        if not same_column(last.box, seg.box):
            continue
        gap = seg.box[1] - last.box[3]
        if gap < -0.4 * last.height:
            continue
        smaller = seg.size < 0.85 * entry.name_size
        if smaller:
            allowed = 0.8 * last.height if not entry.descriptions else 0.4 * last.height
        elif not entry.descriptions:
            allowed = 0.45 * last.height
        else:
            continue
        if gap <= allowed and gap < best_gap:
            best, best_gap = entry, gap
    return best


def wants_prices(prompt: str) -> bool:
    """Whether the prompt asks for prices ("... with name and price")."""
    return re.search(r"\bpric(e|es|ed|ing)\b|\bcost", prompt, re.IGNORECASE) is not None


def answer_text(entries: list[dict[str, str | None]], prices: bool) -> str:
    """The entries as a numbered list, phrased like a vision-language model's answer."""
    if not entries:
        return NOTHING_READ
    lines = []
    for number, entry in enumerate(entries, start=1):
        line = f"{number}. {entry['item']}"
        if prices and entry.get("price"):
            line += f" - {entry['price']}"
        if entry.get("description"):
            line += f" ({entry['description']})"
        lines.append(line)
    return "\n".join(lines)


class ReaderVision:
    """The offline default vision backend (name "reader"): rapidocr plus a layout reading."""

    name = "reader"

    def __init__(self, min_score: float = 0.6, det_side: int = 960, upright: bool = True) -> None:
        self.min_score = min_score
        self.det_side = det_side
        self.upright = upright
        self._engine: Any = None
        self.last_seconds: float | None = None  # the last OCR call, for transcripts and benchmarks

    def start(self) -> None:
        """Create the OCR engine (models ship in the rapidocr wheel; nothing is downloaded)."""
        if self._engine is not None:
            return
        try:
            from rapidocr import RapidOCR
        except ImportError as exc:  # pragma: no cover - depends on the installation
            raise ErrandError(
                "the reader vision backend needs rapidocr: pip install rapidocr onnxruntime"
            ) from exc
        params = {
            "Global.log_level": "critical",
            "Global.use_cls": not self.upright,
            "Det.limit_type": "max",
            "Det.limit_side_len": self.det_side,
        }
        self._engine = RapidOCR(params=params)

    def read(self, image: Image.Image) -> list[TextBox]:
        """All text lines in ``image`` with score at least ``min_score``, in image pixels."""
        if self._engine is None:
            self.start()
        rgb = image.convert("RGB")
        started = time.perf_counter()
        result = self._engine(rgb)
        self.last_seconds = time.perf_counter() - started
        if result.txts is None or result.boxes is None:
            return []
        boxes = []
        for points, text, score in zip(result.boxes, result.txts, result.scores, strict=True):
            if float(score) < self.min_score or not str(text).strip():
                continue
            xs = [float(p[0]) for p in points]
            ys = [float(p[1]) for p in points]
            box = (int(min(xs)), int(min(ys)), int(max(xs)), int(max(ys)))
            boxes.append(TextBox(str(text).strip(), float(score), box))
        return boxes

    def ask(self, image: Image.Image, prompt: str) -> VisionAnswer:
        """Read ``image`` and answer ``prompt`` with the items listed (prices when asked)."""
        boxes = self.read(image)
        entries, _ = group_entries(boxes)
        return VisionAnswer(answer_text(entries, wants_prices(prompt)), boxes, entries)
