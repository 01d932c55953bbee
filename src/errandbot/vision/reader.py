"""The offline vision backend ("reader"): OCR, then a layout reading of names, prices, descriptions.

It plays the vision-language model's part without a network or a GPU: rapidocr finds and reads the
text lines, and a layout pass (on ``vision.layout``'s rows, columns and bound prices) groups them
into entries the way a person reads a menu or a
shelf label: a price belongs to the name on its row (rows follow the slope of the text, so a
tilted or foreshortened board still lines up; each row's prices stand after or before the names,
whichever pairs more), words the detector cut apart are joined, a smaller line right under a name
is its description, a same-size line right under a name is the rest of a wrapped name unless it
sits a full row below (a title-case line measured a little smaller still is; a line read with low
confidence never is); a price that a tilted row brings level with both a name and the smaller
description under it is the name's. When the text is small for the detector, or a price was read
with no name beside it, the text region is read a second time, contrast-stretched and enlarged.

Speed, on two shared cores: the models load once, in ``start``; each look runs onnxruntime on
as many threads as other work leaves cores free (``errandbot.cores``: two on an idle 2-core
machine, which halves a look's time; one while the planner or another process keeps a core
busy, where a second, spin-waiting thread cost more than it gave), with one engine loaded per
thread count (47 MB more for the second); the recognizer pads short lines to 160 px, not 320;
the unread-ink check of the first look is not run again when no second look was taken.
Rejected: a smaller detector input (800 px instead of 960 cut a third of the detector's time
and lost names and prices on family B's dev half).

Design decision: group by geometry that holds for any printed list (rows by overlap along the
text's slope, columns by horizontal overlap, relative text size), not by the pixel layout of our
own rendered scenes, so that a photographed menu reads the same way. Rejected: a small local VLM,
which on two CPU cores takes tens of seconds per image and invents items, the failure the paper
reports.
"""

from __future__ import annotations

import difflib
import math
import re
import statistics
import threading
import time
from dataclasses import dataclass, field
from typing import Any

from PIL import Image, ImageDraw, ImageFont, ImageOps

from errandbot.cores import Contention, cores
from errandbot.errors import ErrandError
from errandbot.vision.base import NOTHING_READ, TextBox, VisionAnswer
from errandbot.vision.ink import unread_bands
from errandbot.vision.layout import (
    BELOW_LINES,
    NEXT_LINE,
    Box,
    Segment,
    assign_prices,
    assign_sizes,
    in_japanese,
    is_badge,
    line_step,
    orphan_prices,
    quad_of,
    same_column,
    segments,
    share_row,
    unstacked_parts,
)

__all__ = ["NOTHING_READ", "ReaderVision", "answer_from", "answer_text", "group_entries",
           "merge_looks", "wants_prices"]

SMALL_TEXT_PX = 14.0
"""Text lines lower than this, in the detector's pixels, get a second, enlarged look."""
REC_WIDTH = 160
"""The recognizer's narrowest input, px at 48 px high (rapidocr's default is 320): a batch of
lines is padded to its widest, and most lines here are short (a price, a one-word name), so
a narrower floor skips work on padding (a sixth less CPU time on 24 family-B dev scenes, the
same figures; 96 px lost a name)."""
MAX_THREADS = 2
"""The most onnxruntime threads a look runs with (where the cores allow). On an idle 2-core
machine two threads took a look from 2.2-2.4 s to 1.1-1.4 s (p50, 16 scenes); at load 4-6 one
thread took a third less wall and CPU time per image than two, so a busy core gets one."""
LOW_SCORE = 0.8
"""A line read with less confidence than this does not extend an item's name (a garbled
description under a name must not make the name wrong); it can still be a description."""


def _name_reference(names: list[Segment], priced: dict[int, str]) -> float:
    """The typical size of item names in this image: the priced names' median, else the
    upper quartile of all name pieces (descriptions are smaller, headings rarer)."""
    if priced:
        return statistics.median(names[i].size for i in priced)
    sizes = sorted(seg.size for seg in names)
    return sizes[(3 * len(sizes)) // 4]


@dataclass
class _Entry:
    """One item being assembled: name lines, description lines, the price on its row."""

    names: list[Segment]
    descriptions: list[Segment] = field(default_factory=list)
    price: str | None = None
    sizes: list[tuple[str, str]] = field(default_factory=list)
    """(size, price) for an entry printed with sizes ("S ¥300 M ¥350 L ¥400")."""

    @property
    def last(self) -> Segment:
        """The lowest line of the entry so far."""
        return (self.descriptions or self.names)[-1]

    @property
    def name_size(self) -> float:
        """Typical font size of the entry's name lines."""
        return statistics.median(seg.size for seg in self.names)

    def as_dicts(self) -> list[dict[str, str | None]]:
        """The entry as answer dicts: one per size when it has sizes ("Latte (M)", its price),
        since the person chooses a size as they choose an item; else one."""
        entry = self.as_dict()
        if not self.sizes:
            return [entry]
        return [{**entry, "item": f"{entry['item']} ({size})", "price": price}
                for size, price in self.sizes]

    def as_dict(self) -> dict[str, str | None]:
        """The entry as the answer's ``item``/``price``/``description`` dict."""
        description = " ".join(seg.text for seg in self.descriptions) or None
        return {
            "item": " ".join(seg.text for seg in self.names),
            "price": self.price,
            "description": description,
        }


def group_entries(lines: list[TextBox]) -> tuple[list[dict[str, str | None]], list[str]]:
    """Group OCR lines into item entries; also return the headings that were left out."""
    segs = segments(lines)
    names = [seg for seg in segs if not seg.price]
    prices = [seg for seg in segs if seg.price]
    if not names:
        return [], []
    priced = assign_prices(names, prices)
    sizes = assign_sizes(names, prices)
    for i, listed in sizes.items():
        priced.setdefault(i, listed[0][1])
    reference = _name_reference(names, priced)
    pitch = _row_pitch([names[i] for i in priced])
    limit = 1.25 * reference if len(names) > 1 else float("inf")
    order = sorted(range(len(names)), key=lambda i: (names[i].box[1], names[i].box[0]))
    entries: list[_Entry] = []
    headings: list[str] = []
    for index in order:
        seg = names[index]
        price = priced.get(index)
        parent = None if price else _parent(entries, seg, reference, pitch)
        if parent is None and price is None and seg.size >= limit:
            headings.append(seg.text)
            continue
        if parent is None:
            entries.append(_Entry([seg], price=price, sizes=sizes.get(index, [])))
        elif parent.descriptions or seg.score < LOW_SCORE or _badge_under(seg, parent) or (
                _smaller(seg, parent, reference) and not _wrapped_title(seg, parent)):
            parent.descriptions.append(seg)
        else:
            parent.names.append(seg)
    return [row for entry in _reading_order(entries) for row in entry.as_dicts()], headings


def _badge_under(seg: Segment, entry: _Entry) -> bool:
    """Whether ``seg`` is a short capitalised word ("BIG", "SALT") under a name set in other
    case: a badge on the pack, not the rest of the name (a name's lines share one case)."""
    return is_badge(seg) and not is_badge(entry.names[-1])


def _title_case(text: str) -> bool:
    """Whether every word of ``text`` that has letters starts with a capital ("Oolong Tea")."""
    words = [w for w in text.split() if any(ch.isalpha() for ch in w)]
    return bool(words) and all(next(ch for ch in w if ch.isalpha()).isupper() for w in words)


def _wrapped_title(seg: Segment, entry: _Entry) -> bool:
    """Whether a line that measures a little smaller than the name above it is still the rest of
    that name: both in title case, and not much smaller (a short word's size estimate is noisy;
    a description is set clearly smaller, and in sentence case)."""
    return (seg.size >= 0.7 * entry.name_size and _title_case(seg.text)
            and all(_title_case(n.text) for n in entry.names))


def _smaller(seg: Segment, entry: _Entry, reference: float) -> bool:
    """Whether ``seg`` is set smaller than the entry's name and than item names in general (a
    description line); the second test keeps a short wrapped word, whose size estimate is
    noisy, from passing for a description when the entry's first line was estimated large."""
    return seg.size < 0.85 * entry.name_size and seg.size < 0.85 * reference


def _reading_order(entries: list[_Entry]) -> list[_Entry]:
    """Entries row by row (first name lines sharing a row), left to right within a row."""
    rows: list[list[_Entry]] = []
    for entry in sorted(entries, key=lambda e: e.names[0].box[1]):
        if rows and share_row(rows[-1][0].names[0], entry.names[0]):
            rows[-1].append(entry)
        else:
            rows.append([entry])
    return [entry for row in rows for entry in sorted(row, key=lambda e: e.names[0].box[0])]


def _row_pitch(priced: list[Segment]) -> float | None:
    """The step from one priced row to the next in a column (centre to centre; the lower
    quartile, as a row left unpriced doubles a step), when at least two steps are seen: a line
    under a name that far down is the next row."""
    steps = []
    for upper in priced:
        below = [
            line_step(upper, other)
            for other in priced
            if other is not upper and same_column(upper.box, other.box)
            and line_step(upper, other) >= NEXT_LINE * max(1.0, upper.size)
        ]
        if below:
            steps.append(min(below))
    return sorted(steps)[len(steps) // 4] if len(steps) >= 2 else None


def _parent(
    entries: list[_Entry], seg: Segment, reference: float, pitch: float | None = None
) -> _Entry | None:
    """The entry ``seg`` continues (wrapped name or description line under it), if any; a
    same-size line as far below as the list's row pitch starts a row of its own."""
    best: _Entry | None = None
    best_step = float("inf")
    for entry in entries:
        last = entry.last
        if not same_column(last.box, seg.box) or in_japanese(last.text) != in_japanese(seg.text):
            continue  # a name's lines share one script: a Japanese line is not an English one's
        step = line_step(last, seg)
        em = max(1.0, last.size)
        if step < NEXT_LINE * em:
            continue
        if _smaller(seg, entry, reference):
            limit = 2.0 * em if not entry.descriptions else 1.6 * em
        elif not entry.descriptions:
            limit = 1.7 * em
            if pitch is not None and step >= 0.85 * pitch:
                continue
        else:
            continue
        if step <= limit and step < best_step:
            best, best_step = entry, step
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


def _thickness(line: TextBox) -> float:
    """The line's height across the text, in px."""
    tl, tr, br, bl = quad_of(line)
    return (math.dist(tl, bl) + math.dist(tr, br)) / 2


def _overlap(a: Box, b: Box) -> float:
    """How much two boxes overlap, as a fraction of the smaller one's area."""
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    if w <= 0 or h <= 0:
        return 0.0
    smaller = min((a[2] - a[0]) * (a[3] - a[1]), (b[2] - b[0]) * (b[3] - b[1]))
    return w * h / max(1, smaller)


SAME_PLACE = 0.8
"""Two readings whose boxes overlap this much are of one place whatever they read; between
half and this, only when their letters are alike (``_alike``): a tilted line's upright box
reaches over the next line of a tightly set label ("Seaweed470円" over "Snack")."""


def _letters(text: str) -> str:
    """The letters of ``text``, lower case (what two readings of one line share)."""
    return "".join(ch for ch in text.lower() if ch.isalpha())


def _alike(a: str, b: str) -> bool:
    """Whether two readings could be of the same text: one's letters inside the other's, or
    half of them in common (difflib ratio)."""
    a, b = _letters(a), _letters(b)
    if not a or not b:
        return True
    return a in b or b in a or difflib.SequenceMatcher(None, a, b).ratio() >= 0.5


def _same_place(old: TextBox, new: TextBox) -> bool:
    """Whether a closer-look line reads the place of a first-look line again."""
    overlap = _overlap(old.box, new.box)
    return overlap >= SAME_PLACE or (overlap >= 0.5 and _alike(old.text, new.text))


def _at_edge(box: Box, region: Box, width: int, height: int, margin: int = 3) -> bool:
    """Whether ``box`` touches an edge of ``region`` that is not an edge of the image."""
    x0, y0, x1, y1 = region
    return ((x0 > 0 and box[0] <= x0 + margin) or (y0 > 0 and box[1] <= y0 + margin)
            or (x1 < width and box[2] >= x1 - margin) or (y1 < height and box[3] >= y1 - margin))


def _better(old: TextBox, new: TextBox) -> bool:
    """Whether a first-look line beats the closer look's reading of the same place: longer
    and read as confidently (the closer look cut it short), or read more confidently."""
    return (len(old.text) > len(new.text) and old.score >= new.score - 0.02) or (
        old.score > new.score + 0.05)


def merge_looks(first: list[TextBox], closer: list[TextBox]) -> list[TextBox]:
    """The closer look's lines, each in place of the first-look lines it reads again, unless one
    of those was read longer or surer (``_better``); first-look lines it did not read again stay."""
    closer = [new for new in closer if not any(
        _same_place(old, new) and _better(old, new) for old in first)]
    kept = [old for old in first if not any(_same_place(old, new) for new in closer)]
    return closer + kept


def _warm_up_image() -> Image.Image:
    """A small picture of a printed word, enough for the detector and the recognizer to run."""
    image = Image.new("RGB", (160, 64), "white")
    ImageDraw.Draw(image).text((12, 14), "Tea", fill="black", font=ImageFont.load_default(32))
    return image


class ReaderVision:
    """The offline default vision backend (name "reader"): rapidocr plus a layout reading.

    ``second_look``: when the text found is small for the detector (a board far away in a wide
    frame), the region holding it is cropped, enlarged and read again, and that reading is the
    evidence (lines only the first look found are kept).
    """

    name = "reader"

    def __init__(
        self,
        min_score: float = 0.6,
        det_side: int = 960,
        upright: bool = True,
        second_look: bool = True,
        small_text: float = SMALL_TEXT_PX,
        threads: int | None = None,
    ) -> None:
        self.min_score = min_score
        self.det_side = det_side
        self.upright = upright
        self.second_look = second_look
        self.small_text = small_text
        self.threads = threads  # None: as many as other work leaves cores free
        self._engines: dict[int, Any] = {}
        self._contention: Contention | None = None
        self._mark = (0, 0.0)  # the thread that last read, and its CPU time when it finished
        self.last_threads = 0  # the threads the last reading ran with, for benchmarks
        self.last_seconds: float | None = None  # the last ask's OCR time, for benchmarks
        self.last_looks = 0  # how many readings the last ask took
        self.first_look: list[TextBox] = []  # the last ask's first reading, for benchmarks
        self.last_region: Box | None = None  # the region the last ask read again, if any
        self._bands: list[tuple[Box, Box]] | None = None  # the first look's unread bands

    def start(self) -> None:
        """Create the OCR engine and load its models (they ship in the rapidocr wheel; nothing
        is downloaded): rapidocr loads a model on its first use, so one warm-up reading of a
        drawn word here keeps that second out of the first look at a menu."""
        if self._engines:
            return
        try:
            from rapidocr import RapidOCR
        except ImportError as exc:  # pragma: no cover - depends on the installation
            raise ErrandError(
                "the reader vision backend needs rapidocr: pip install rapidocr onnxruntime"
            ) from exc
        counts = [self.threads] if self.threads else sorted(
            {1, max(1, min(MAX_THREADS, len(cores())))})
        for threads in counts:
            params = {
                "Global.log_level": "critical",
                "Global.use_cls": not self.upright,
                "Det.limit_type": "max",
                "Det.limit_side_len": self.det_side,
                "Rec.rec_img_shape": [3, 48, REC_WIDTH],
                "EngineConfig.onnxruntime.intra_op_num_threads": threads,
            }
            engine = RapidOCR(params=params)
            engine(_warm_up_image())
            self._engines[threads] = engine
        self.last_threads = max(self._engines)
        self._contention = Contention()  # the loading was this process's own work
        self._mark = (threading.get_ident(), time.thread_time())

    def _threads_now(self) -> int:
        """The engine's thread count for the next reading: one per core other work leaves
        free since the last reading (at least one); the last count where too little time
        passed to tell."""
        if len(self._engines) == 1 or self._contention is None:
            return next(iter(self._engines))
        if self._mark[0] == threading.get_ident():  # this thread's work since (the layout)
            self._contention.add_own(max(0.0, time.thread_time() - self._mark[1]), 1)
        others = self._contention.others()
        if others is not None:
            free = len(cores()) - others
            self.last_threads = max(1, min(max(self._engines), int(free + 0.2)))
        return self.last_threads

    def read(self, image: Image.Image) -> list[TextBox]:
        """All text lines in ``image`` with score at least ``min_score``, in image pixels."""
        if not self._engines:
            self.start()
        rgb = image.convert("RGB")
        threads = self._threads_now()
        started, cpu = time.perf_counter(), time.thread_time()
        result = self._engines[threads](rgb)
        self.last_seconds = time.perf_counter() - started
        if self._contention is not None:  # the engine's other thread did about as much
            self._contention.add_own(time.thread_time() - cpu, threads)
            self._mark = (threading.get_ident(), time.thread_time())
        if result.txts is None or result.boxes is None:
            return []
        boxes = []
        for points, text, score in zip(result.boxes, result.txts, result.scores, strict=True):
            if float(score) < self.min_score or not str(text).strip():
                continue
            xs = [float(p[0]) for p in points]
            ys = [float(p[1]) for p in points]
            box = (int(min(xs)), int(min(ys)), int(max(xs)), int(max(ys)))
            quad = ((xs[0], ys[0]), (xs[1], ys[1]), (xs[2], ys[2]), (xs[3], ys[3]))
            boxes.append(TextBox(str(text).strip(), float(score), box, quad))
        return boxes

    def closer_region(self, image: Image.Image, lines: list[TextBox]) -> Box | None:
        """The region worth a second, enlarged look, or None. It is worth one when the text is
        small for the detector, when a price was read with no name beside it (a name that
        was there but not read; the region then reaches as far above the price as a name over
        a price tag may stand), or when a name has unread text-like ink right above or below
        it (``ink.unread_bands``: a label's other line not read) or was read with low
        confidence (``unsure_names``); then only around those."""
        if not lines:
            return None
        heights = sorted(_thickness(line) for line in lines)
        median = heights[len(heights) // 2]
        width, height = image.size
        shrink = min(1.0, self.det_side / max(width, height))
        small = median * shrink < self.small_text
        orphans = orphan_prices(lines)
        if not small and not orphans:
            self._bands = unread_bands(image, lines)
            unread = [box for pair in self._bands for box in pair]
            boxes = unread + unsure_names(lines)
            if not boxes:
                return None
            pad = 2 * median
            return (max(0, int(min(b[0] for b in boxes) - pad)),
                    max(0, int(min(b[1] for b in boxes) - pad)),
                    min(width, int(max(b[2] for b in boxes) + pad)),
                    min(height, int(max(b[3] for b in boxes) + pad)))
        pad = max(3 * median, 0.12 * max(width, height))
        x0 = max(0, int(min(b.box[0] for b in lines) - pad))
        y0 = max(0, int(min([b.box[1] - pad for b in lines]
                            + [p.box[1] - BELOW_LINES * p.height for p in orphans])))
        x1 = min(width, int(max(b.box[2] for b in lines) + pad))
        y1 = min(height, int(max(b.box[3] for b in lines) + pad))
        if small and max(x1 - x0, y1 - y0) * shrink >= 0.9 * self.det_side:
            return None
        return (x0, y0, x1, y1)

    def look_closer(self, image: Image.Image, lines: list[TextBox]) -> list[TextBox]:
        """Read the text region again, contrast stretched and enlarged towards the detector's
        size (at most 3x); the new reading in image pixels, plus first-look lines it did not
        cover. A closer line cut by the crop's inner edge is dropped, and one the first look
        read longer or surer leaves the first reading in place. Returns ``lines`` itself when
        no second look is worth taking."""
        region = self.closer_region(image, lines)
        self.last_region = region
        if region is None:
            return lines
        first_seconds = self.last_seconds or 0.0
        x0, y0, x1, y1 = region
        factor = max(1.0, min(3.0, self.det_side / max(x1 - x0, y1 - y0)))
        crop = image.crop(region).convert("RGB")
        crop = ImageOps.autocontrast(crop, cutoff=1).resize(
            (round((x1 - x0) * factor), round((y1 - y0) * factor)), Image.Resampling.BICUBIC
        )
        closer = []
        for line in self.read(crop):
            quad = line.quad or quad_of(line)
            mapped = tuple((x0 + x / factor, y0 + y / factor) for x, y in quad)
            xs = [p[0] for p in mapped]
            ys = [p[1] for p in mapped]
            box = (int(min(xs)), int(min(ys)), int(max(xs)), int(max(ys)))
            closer.append(TextBox(line.text, line.score, box, mapped))  # type: ignore[arg-type]
        self.last_seconds = first_seconds + (self.last_seconds or 0.0)
        self.last_looks = 2
        width, height = image.size
        inner = [e for e, edge in zip(region, (0, 0, width, height), strict=True) if e != edge]
        if inner:  # a crop's inner edge may cut a label: a line touching it is a part
            closer = [new for new in closer if not _at_edge(new.box, region, width, height)]
        return merge_looks(lines, closer)

    def ask(self, image: Image.Image, prompt: str) -> VisionAnswer:
        """Read ``image`` and answer ``prompt`` with the items listed (prices when asked)."""
        boxes = self.read(image)
        self._bands = None
        self.first_look = boxes
        self.last_looks = 1
        self.last_region = None
        if self.second_look:
            boxes = self.look_closer(image, boxes)
        if boxes is self.first_look and self._bands is not None:
            bands = self._bands  # no second look: the first look's check stands
        else:
            bands = unread_bands(image, boxes)
        unsure = [name for name, _ in bands] + unsure_names(boxes)
        return answer_from(boxes, prompt, unsure)


UNSURE_SCORE = 0.9
"""A name read with less confidence than this (after a closer look) is offered as unsure: the
recognizer's doubtful readings are where its misreadings are ("Butter Cokkes", 0.82)."""


def unsure_names(lines: list[TextBox]) -> list[Box]:
    """The regions of names (a label's lines joined) read with low confidence, or read
    beside a label's other line but not stacked with it (``layout.unstacked_parts``)."""
    segs = segments(lines)
    merged = {id(seg) for seg in unstacked_parts(segs)}
    return [seg.box for seg in segs
            if not seg.price and (seg.score < UNSURE_SCORE or id(seg) in merged)]


def answer_from(boxes: list[TextBox], prompt: str,
                unsure: list[Box] | None = None) -> VisionAnswer:
    """The reader's answer to ``prompt`` from the lines read: entries, text and the evidence;
    ``unsure``: names read beside unread text (their options are offered as unsure)."""
    entries, _ = group_entries(boxes)
    return VisionAnswer(answer_text(entries, wants_prices(prompt)), boxes, entries,
                        unsure=list(unsure or []))
