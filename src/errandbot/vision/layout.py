"""Text layout on a picture: lines cut into name and price pieces, rows, columns, prices bound.

The geometry a person uses to read a printed list, as functions of OCR lines (``TextBox``): a
line is cut into name and price ``Segment``s (by estimated text width, so a price glued to its
name is cut off too); pieces of one name the detector split are joined; rows follow the slope of
the text (a tilted or foreshortened board still lines up); columns by horizontal overlap; font
size estimated from width; each price is bound to a name by layout (``assign_prices``). Both the
offline reader (``vision.reader``, which groups the pieces into entries) and the options stage
(``options``, which checks every option against them) use these, so the two read one layout the
same way.

Design decision: a module of plain functions on plain data, apart from any OCR engine, so that a
remote model's answer is checked with the same geometry the reader used. Rejected: the options
stage importing these from the reader's module, which tied verification to one backend's
internals.
"""

from __future__ import annotations

import math
import re
import statistics
from dataclasses import dataclass

from errandbot.vision.base import TextBox

NEXT_LINE = 0.6
"""A line whose middle is at least this many ems below another's is on the next line."""
BOX_PADDING = 0.45
"""The detector's box runs past the ink at both ends by about this fraction of its height."""

_PRICE = re.compile(
    r"[¥￥]\s?\d[\d,]*(?:\.\d+)?"
    r"|\$\s?\d[\d,]*(?:\.\d{1,2})?"
    r"|\b\d[\d,]*\s?(?:[Yy][Ee][Nn](?![a-z])|円)"
    r"|(?<![A-Za-z])Y\d{2,}[\d,]*\b"
    r"|(?<![A-Za-z])V\d[\d,]{2,}\b"
)
_EDGE = " \t.·•…:;|_-–—=*~,"
_CAMEL = re.compile(r"(?<=[a-z])(?=[A-Z][a-z])")
_ZERO_AS_O = re.compile(r"(?P<start>(?<!\w)0(?=[a-z]+\b))|(?<=[A-Za-z])0(?=[a-z])")
"""A zero the OCR read for the letter O: starting a lower-case word ("0cha") or between
letters ("C0ffee"); a zero next to other digits ("C1000", "100%") is a digit."""

Box = tuple[int, int, int, int]
Quad = tuple[tuple[float, float], tuple[float, float], tuple[float, float], tuple[float, float]]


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
    """A name without leader dots, separators and surrounding spaces; words the OCR ran
    together at a case change ("BanhMi") are split again, and a zero read for the letter O in a
    word ("0i 0cha") is the letter."""
    text = _ZERO_AS_O.sub(lambda m: "O" if m.group("start") else "o", text)
    return _CAMEL.sub(" ", re.sub(r"\s+", " ", text)).strip(_EDGE)


def _letter_count(text: str) -> int:
    """How many letters ``text`` has."""
    return sum(ch.isalpha() for ch in text)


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


def quad_of(line: TextBox) -> Quad:
    """The line's rotated rectangle, or its box's corners when none was read."""
    if line.quad is not None:
        return line.quad
    x0, y0, x1, y1 = line.box
    return ((x0, y0), (x1, y0), (x1, y1), (x0, y1))


def _lerp(a: tuple[float, float], b: tuple[float, float], t: float) -> tuple[float, float]:
    """The point a fraction ``t`` of the way from ``a`` to ``b``."""
    return (a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)


@dataclass
class Segment:
    """A piece of one OCR line: a name part or a price part.

    ``box`` is its axis-aligned box in image pixels (approximate: cut by estimated text width);
    ``slope`` (dy/dx), ``length`` (along the line) and ``thickness`` (across it) describe the
    line it was read on, so that rows are found on a tilted or foreshortened board too.
    """

    text: str
    box: Box
    price: bool
    slope: float = 0.0
    length: float = 0.0
    thickness: float = 0.0
    score: float = 1.0
    """The OCR confidence of the line it was read on (the lowest, for joined pieces)."""

    def __post_init__(self) -> None:
        if not self.length:
            self.length = float(self.box[2] - self.box[0])
        if not self.thickness:
            self.thickness = float(self.box[3] - self.box[1])

    @property
    def height(self) -> float:
        """Line height in px, across the text."""
        return self.thickness

    @property
    def center(self) -> tuple[float, float]:
        """The middle of the box."""
        return ((self.box[0] + self.box[2]) / 2, (self.box[1] + self.box[3]) / 2)

    @property
    def size(self) -> float:
        """Estimated font size: the length, less the detector's padding at the ends (about
        0.45 of the line height), over the text's width in ems. The padding varies, so a word
        under five letters takes half of it, and for one or two letters height blends in.
        Height alone varies with ascenders and descenders more than with the font."""
        ems = sum(_char_width(ch) for ch in self.text) or 1.0
        by_width = max(1.0, self.length - BOX_PADDING * self.thickness) / ems
        if len(self.text) >= 5:
            return by_width
        halfway = (by_width + self.length / ems) / 2
        if len(self.text) >= 3:
            return halfway
        return math.sqrt(halfway * self.height)


def split_line(line: TextBox) -> list[Segment]:
    """Cut one OCR line into name and price parts, along the line by estimated text width."""
    tl, tr, br, bl = quad_of(line)
    text = line.text
    run = tr[0] - tl[0]
    slope = (tr[1] - tl[1]) / run if abs(run) > 1e-6 else 0.0
    length = math.dist(tl, tr)
    thickness = (math.dist(tl, bl) + math.dist(tr, br)) / 2
    offsets = [0.0]
    for ch in text:
        offsets.append(offsets[-1] + _char_width(ch))
    total = offsets[-1] or 1.0

    def part(piece: str, start: int, end: int, price: bool) -> Segment:
        begin = text.find(piece, start, end)
        if begin >= 0:
            start, end = begin, begin + len(piece)
        f0, f1 = offsets[start] / total, offsets[end] / total
        corners = [_lerp(tl, tr, f0), _lerp(tl, tr, f1), _lerp(bl, br, f1), _lerp(bl, br, f0)]
        xs = [p[0] for p in corners]
        ys = [p[1] for p in corners]
        box = (round(min(xs)), round(min(ys)), round(max(xs)), round(max(ys)))
        box = (box[0], box[1], max(box[2], box[0] + 1), max(box[3], box[1] + 1))
        return Segment(piece, box, price, slope, max(1.0, length * (f1 - f0)), thickness,
                       line.score)

    segs: list[Segment] = []
    cursor = 0
    for start, end, price in find_prices(text):
        name = clean_name(text[cursor:start])
        if _letter_count(name) >= 2:
            segs.append(part(name, cursor, start, False))
        segs.append(part(price, start, end, True))
        cursor = end
    rest = clean_name(text[cursor:])
    if _letter_count(rest) >= 2:
        segs.append(part(rest, cursor, len(text), False))
    return segs


def same_row(a: Box, b: Box) -> bool:
    """Whether two axis-aligned boxes share a text row: they overlap by half the smaller height."""
    overlap = min(a[3], b[3]) - max(a[1], b[1])
    return overlap >= 0.5 * min(a[3] - a[1], b[3] - b[1])


def row_overlap(a: Segment, b: Segment) -> float:
    """How much ``b`` overlaps ``a``'s text row, as a fraction of the thinner line (<= 0: none).

    The row follows the slope of the longer of the two, so a tilted row still lines up.
    """
    slope = a.slope if a.length >= b.length else b.slope
    (ax, ay), (bx, by) = a.center, b.center
    shifted = by - slope * (bx - ax)
    top = max(ay - a.height / 2, shifted - b.height / 2)
    bottom = min(ay + a.height / 2, shifted + b.height / 2)
    return (bottom - top) / max(1.0, min(a.height, b.height))


def share_row(a: Segment, b: Segment) -> bool:
    """Whether two segments are on one text row (overlap of at least half the thinner line)."""
    return row_overlap(a, b) >= 0.5


def same_column(a: Box, b: Box) -> bool:
    """Whether ``b`` sits under ``a``: left edges close, or widths overlapping by half."""
    overlap = min(a[2], b[2]) - max(a[0], b[0])
    near_left = abs(a[0] - b[0]) <= 0.6 * (a[3] - a[1])
    return near_left or overlap >= 0.5 * min(a[2] - a[0], b[2] - b[0])


def line_step(upper: Segment, lower: Segment) -> float:
    """How far ``lower``'s middle lies below ``upper``'s row line, in px (negative: above).
    Centre to centre, so the detector's padding, which makes the boxes of consecutive lines
    overlap on small text, does not matter."""
    (ux, uy), (lx, ly) = upper.center, lower.center
    return ly - (uy + upper.slope * (lx - ux))


def _between(price: Segment, left: Segment, right: Segment) -> bool:
    """Whether ``price`` stands on the row between ``left`` and ``right``."""
    return share_row(left, price) and left.box[2] - 2 <= price.center[0] <= right.box[0] + 2


def join_words(segs: list[Segment]) -> list[Segment]:
    """Name pieces the detector cut apart on one row ("Gummy" | "Bears") joined into one, when
    they are a word space apart, of one size, and no price stands between them."""
    prices = [s for s in segs if s.price]
    chains: list[Segment] = []
    for seg in sorted((s for s in segs if not s.price), key=lambda s: s.box[0]):
        for k, last in enumerate(chains):
            gap = seg.box[0] - last.box[2]
            height = min(last.height, seg.height)
            ratio = seg.height / max(1.0, last.height)
            if (
                -0.5 * height <= gap <= 0.8 * height
                and 0.75 <= ratio <= 1.33
                and seg.box[0] > last.box[0]
                and share_row(last, seg)
                and not any(_between(p, last, seg) for p in prices)
            ):
                box = (min(last.box[0], seg.box[0]), min(last.box[1], seg.box[1]),
                       max(last.box[2], seg.box[2]), max(last.box[3], seg.box[3]))
                chains[k] = Segment(f"{last.text} {seg.text}", box, False, last.slope,
                                    last.length + seg.length + max(0, gap),
                                    max(last.thickness, seg.thickness),
                                    min(last.score, seg.score))
                break
        else:
            chains.append(seg)
    return chains + prices


def segments(lines: list[TextBox]) -> list[Segment]:
    """Every name and price piece of the lines read, with pieces of one name joined."""
    return join_words([seg for line in lines for seg in split_line(line)])


def _under(lower: Segment, upper: Segment) -> bool:
    """Whether ``lower`` is a smaller line right under ``upper`` in its column (a description
    under a name), which a tilted row's price may touch as much as the name itself."""
    step = line_step(upper, lower)
    return (same_column(upper.box, lower.box) and 0.3 * upper.height <= step
            <= 2.0 * upper.height and lower.size < 0.85 * upper.size)


def _assign(names: list[Segment], prices: list[Segment], after: bool) -> dict[int, int]:
    """Name index -> price index: each price to the nearest name on its row, the price
    standing after the name (or before it), never to a smaller line under another name that
    the price also reaches; a name keeps the first price it gets."""
    result: dict[int, int] = {}
    for p_index, price in enumerate(prices):
        pool = []
        for i, seg in enumerate(names):
            overlap = row_overlap(seg, price)
            if overlap < 0.5:
                continue
            gap = price.box[0] - seg.box[2] if after else seg.box[0] - price.box[2]
            if gap >= -0.5 * seg.height:
                pool.append((gap / max(1.0, seg.height) + 2.0 * (1.0 - min(1.0, overlap)), i))
        if pool:
            pool = [(cost, i) for cost, i in pool
                    if not any(_under(names[i], names[j]) for _, j in pool if j != i)]
            result.setdefault(min(pool)[1], p_index)
    return result


def assign_prices(names: list[Segment], prices: list[Segment]) -> dict[int, str]:
    """Map name index -> price: each price goes to the nearest name on its row, on the side
    the row prints its prices (after the names, or before them), whichever pairs more there;
    a row where both pair equally follows the side that pairs more in the whole image."""
    after = _assign(names, prices, after=True)
    before = _assign(names, prices, after=False)
    prefer_after = len(after) >= len(before)
    rows: list[list[int]] = []
    for i in sorted(range(len(names)), key=lambda k: names[k].box[1]):
        for row in rows:
            if share_row(names[row[0]], names[i]):
                row.append(i)
                break
        else:
            rows.append([i])
    result: dict[int, str] = {}
    used: set[int] = set()
    for row in rows:
        a = {i: after[i] for i in row if i in after}
        b = {i: before[i] for i in row if i in before}
        use_after = len(a) > len(b) or (len(a) == len(b) and prefer_after)
        for i, p_index in (a if use_after else b).items():
            if p_index not in used:
                used.add(p_index)
                result[i] = prices[p_index].text
    return _lift_prices(names, result)


def _lift_prices(names: list[Segment], result: dict[int, str]) -> dict[int, str]:
    """A price that went to a description-sized line right under an unpriced, name-sized line
    (a tilted row reaches both) goes to that name: an item's price, not its description's."""
    if len(result) < 2:
        return result
    typical = statistics.median(names[i].size for i in result)
    for i in sorted(result, key=lambda k: names[k].box[1]):
        if names[i].size >= 0.85 * typical:
            continue
        above = [j for j in range(len(names)) if j not in result
                 and names[j].size <= 1.25 * typical and _under(names[i], names[j])]
        if above:
            j = min(above, key=lambda k: line_step(names[k], names[i]))
            result[j] = result.pop(i)
    return result


def orphan_prices(lines: list[TextBox]) -> int:
    """How many prices were read with no name on their row to go with."""
    segs = segments(lines)
    names = [seg for seg in segs if not seg.price]
    prices = [seg for seg in segs if seg.price]
    return len(prices) - len(assign_prices(names, prices))
