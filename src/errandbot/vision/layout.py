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
from collections import Counter
from dataclasses import dataclass

from errandbot.vision.base import TextBox

NEXT_LINE = 0.6
"""A line whose middle is at least this many ems below another's is on the next line."""
BOX_PADDING = 0.45
"""The detector's box runs past the ink at both ends by about this fraction of its height."""

_PRICE = re.compile(
    r"[¥￥]\s?\d[\d,]*(?:\.\d+)?"
    r"|\$\s?\d[\d,]*(?:\.\d{1,2})?"
    r"|\b\d[\d,]*\s?(?:[Yy][Ee][Nn](?![a-z]))|(?<![\d,])\d[\d,]*\s?円"
    r"|(?<![A-Za-z])Y(?:\d{1,3}(?:,\d{3})+|\d{2,}[\d,]*)\b"
    r"|(?<![A-Za-z])V\d[\d,]{2,}\b"
)
_EDGE = " \t.·•…:;|_-–—=*~,"
_CAMEL = re.compile(r"(?<=[a-z])(?=[A-Z][a-z])")
_ZERO_AS_O = re.compile(r"(?P<start>(?<!\w)0(?=[a-z]+\b))|(?<=[A-Za-z])0(?=[a-z])")
"""A zero the OCR read for the letter O: starting a lower-case word ("0cha") or between
letters ("C0ffee"); a zero next to other digits ("C1000", "100%") is a digit."""

_SIZE_BEFORE = re.compile(
    r"(?:^|(?<=\s))(?P<size>[SMLsml]|Small|Medium|Large|Regular|Reg|Short|Tall)\s*[:.]?\s*$")
"""A size printed right before a price ("M ¥350", "Large $4.50")."""
_SIZE_WORDS = {"small": "S", "medium": "M", "large": "L", "regular": "R", "reg": "R"}
_BARE = re.compile(r"^\s*(?P<number>\d{1,3}(?:,\d{3})+|\d{2,5})\s*[-–]?\s*$")
"""A line that is only a number: a price written without a currency (a "(yen)" board)."""
_GLUED = re.compile(r"^(?P<name>.*[^\W\d_]{2})(?P<number>\d{3,5})\s*$")
"""A name with a price set so close after it that the OCR read one word ("Marinara940"): the
currency sign lost, three to five digits glued to the last letters."""
_SPACED = re.compile(r"^(?P<name>.*[^\W\d_]{2})\s+(?P<number>\d{1,3}(?:,\d{3})+|\d{3,5})\s*$")
"""A name with a bare number set a space after it ("Soba 1170"): its price on a board that
prints prices as bare numbers, and only there (``segments``); elsewhere the number may be
part of the name or a size."""
_SIZED_BARE = re.compile(
    r"\s*(?P<size>[SML]|Small|Medium|Large|Regular|Reg)\s*[:.]?\s*"
    r"(?P<number>\d{1,3}(?:,\d{3})+|\d{2,5})\s*")
"""A size and a bare number ("M330", "S 290"; several on a line: "S380 M440"): one size's
price each, on a board of bare prices."""
_CURRENCY_NOTE = re.compile(r"^\W*(?:yen|円|jpy|in yen|prices in yen|税込)\W*$", re.IGNORECASE)
"""A line saying what currency a board's bare numbers are in ("(yen)")."""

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
    parts: tuple[Segment, ...] = ()
    """The lines of a label stacked on several lines ("Orange" over "Juice"), top to bottom;
    empty for a piece of one line. Rows and steps are measured on these lines."""
    bare: bool = False
    """A price read as a bare number ("980"), without a currency sign."""
    variant: str | None = None
    """The size a price is for, printed before it ("S ¥300 M ¥350 L ¥400"), if any."""

    @property
    def lines(self) -> tuple[Segment, ...]:
        """The one-line pieces this segment is made of (itself, for a piece of one line)."""
        return self.parts or (self,)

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


def _size_of(word: str) -> str:
    """A printed size as an option's variant: "M" -> "M", "large" -> "L"."""
    size = word.capitalize()
    return _SIZE_WORDS.get(size.casefold(), size) if len(size) > 1 else size


def split_line(line: TextBox, spaced: bool = False) -> list[Segment]:
    """Cut one OCR line into name and price parts, along the line by estimated text width;
    ``spaced``: a bare number a space after the name is its price too."""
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
        before = text[cursor:start]
        size = _SIZE_BEFORE.search(before)
        if size:
            before = before[: size.start()]
        name = clean_name(before)
        if _letter_count(name) >= 2:
            segs.append(part(name, cursor, cursor + len(before), False))
        piece = part(price, start, end, True)
        piece.variant = _size_of(size.group("size")) if size else None
        segs.append(piece)
        cursor = end
    rest = text[cursor:]

    def bare_price(m: re.Match[str]) -> Segment:
        """The price piece of a bare number matched in ``rest``, in the price's own spelling."""
        piece = part(m.group("number"), cursor + m.start("number"), cursor + m.end("number"), True)
        piece.text, piece.bare = normalize_price(m.group("number")), True
        return piece

    sized = list(_SIZED_BARE.finditer(rest)) if spaced else []
    if sized and sized[0].start() == 0 and sized[-1].end() == len(rest) and all(
            a.end() == b.start() for a, b in zip(sized, sized[1:], strict=False)):
        for m in sized:
            piece = bare_price(m)
            piece.variant = _size_of(m.group("size"))
            segs.append(piece)
        return segs
    bare = _BARE.match(rest) or _GLUED.match(rest) or (_SPACED.match(rest) if spaced else None)
    if bare:
        name = clean_name(bare.group("name") or "") if "name" in bare.groupdict() else ""
        if _letter_count(name) >= 2:
            segs.append(part(name, cursor, cursor + bare.start("number"), False))
        segs.append(bare_price(bare))
        return segs
    rest = clean_name(rest)
    if _letter_count(rest) >= 2:
        segs.append(part(rest, cursor, len(text), False))
    return segs


def same_row(a: Box, b: Box) -> bool:
    """Whether two axis-aligned boxes share a text row: they overlap by half the smaller height."""
    overlap = min(a[3], b[3]) - max(a[1], b[1])
    return overlap >= 0.5 * min(a[3] - a[1], b[3] - b[1])


def row_overlap(a: Segment, b: Segment) -> float:
    """How much ``b`` overlaps ``a``'s text row, as a fraction of the thinner line (<= 0: none).

    The row follows the slope of the longer of the two, so a tilted row still lines up. A label
    of several lines overlaps a row as much as its best-placed line does.
    """
    if a.parts or b.parts:
        return max(row_overlap(x, y) for x in a.lines for y in b.lines)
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
    if upper.parts or lower.parts:
        return line_step(upper.lines[-1], lower.lines[0])
    (ux, uy), (lx, ly) = upper.center, lower.center
    return ly - (uy + upper.slope * (lx - ux))


def _between(price: Segment, left: Segment, right: Segment) -> bool:
    """Whether ``price`` stands on the row between ``left`` and ``right``."""
    return share_row(left, price) and left.box[2] - 2 <= price.center[0] <= right.box[0] + 2


TAG_BELOW = 4.0
"""A price under a name, within its width and at most this many line heights below it, is the
price tag of that name's own label (a shelf tag, the button under a can)."""


def _tagged(seg: Segment, prices: list[Segment]) -> set[int]:
    """The prices standing under ``seg``: their middle within its width, below its row, at
    most ``TAG_BELOW`` line heights down."""
    h = max(1.0, seg.height)
    return {id(p) for p in prices
            if seg.box[0] <= p.center[0] <= seg.box[2] and not share_row(seg, p)
            and NEXT_LINE * h <= line_step(seg, p) <= TAG_BELOW * h}


def _priced_apart(left: Segment, right: Segment, prices: list[Segment]) -> bool:
    """Whether two pieces on a row each have a price of their own under them: two labels side
    by side ("Wasabi Peas" | "Shrimp Chips" over their tags' prices), not one name's words."""
    under_left, under_right = _tagged(left, prices), _tagged(right, prices)
    return bool(under_left and under_right and under_left != under_right)


WORD_GAP = 0.5
"""Pieces of one name on a row stand at most this many line heights apart (box to box: a word
space, the detector's boxes padded): pieces cut apart on dev scenes stood -0.2 to 0.05
apart, neighbouring labels' names on one row 0.70 to 0.77 ("Tuna Mayo Onigiri" | "Salmon"),
which the 0.8 used before joined."""


def join_words(segs: list[Segment]) -> list[Segment]:
    """Name pieces the detector cut apart on one row ("Gummy" | "Bears") joined into one, when
    they are a word space apart (or overlap by up to a line height: the box of a price and a
    name read as one line overruns the name), of one size, no price stands between them, and
    not each over a price of its own (two neighbouring labels, ``_priced_apart``)."""
    prices = [s for s in segs if s.price]
    chains: list[Segment] = []
    for seg in sorted((s for s in segs if not s.price), key=lambda s: s.box[0]):
        for k, last in enumerate(chains):
            gap = seg.box[0] - last.box[2]
            height = min(last.height, seg.height)
            ratio = seg.height / max(1.0, last.height)
            if (
                -1.0 * height <= gap <= WORD_GAP * height
                and 0.75 <= ratio <= 1.33
                and seg.box[0] > last.box[0]
                and share_row(last, seg)
                and not any(_between(p, last, seg) for p in prices)
                and not _priced_apart(last, seg, prices)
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
    """Every name and price piece of the lines read: pieces of one name on a row joined, then
    the lines of one label stacked (``stack_labels``). Prices read as bare numbers count only
    where the picture has at least two prices and not only dollar ones (a "(yen)" board), and
    not where more prices carry a currency sign than not; a
    bare number a space after a name is its price only where no price has a currency sign and
    the board shows it prints bare prices (a line of a number alone, or a "(yen)" note)."""
    segs = _pieces(lines, spaced=False)
    prices = [seg for seg in segs if seg.price]
    signed = [seg for seg in prices if not seg.bare]
    if not signed and (prices or any(_CURRENCY_NOTE.match(line.text) for line in lines)):
        segs = _pieces(lines, spaced=True)
        prices = [seg for seg in segs if seg.price]
    bare = [seg for seg in prices if seg.bare]
    if len(prices) < 2 or (signed and all(seg.text.startswith("$") for seg in signed)) or \
            len(signed) >= 2 and len(bare) < len(signed):
        # a board prints its prices one way: a bare number among more signed prices is a
        # number read off something else (a drawing, a code), not a price
        segs = [seg for seg in segs if not seg.bare]
    return stack_labels(segs)


def _pieces(lines: list[TextBox], spaced: bool) -> list[Segment]:
    """The name and price pieces of ``lines``, pieces of one name on a row joined."""
    return _steady_slopes(join_words([seg for line in lines for seg in split_line(line, spaced)]))


LONG_LINE = 3.0
"""Lines at least this many times as long as they are high vote on a short piece's slope..."""
STEADY_LINE = 10.0
"""... and one at least this long keeps its own."""


def _weighted_median(pairs: list[tuple[float, float]]) -> float:
    """The median of (value, weight) pairs."""
    pairs = sorted(pairs)
    half = sum(w for _, w in pairs) / 2
    total = 0.0
    for value, weight in pairs:
        total += weight
        if total >= half:
            return value
    return pairs[-1][0]


def _steady_slopes(segs: list[Segment]) -> list[Segment]:
    """Short pieces ("Fish Burger", "¥620") take the slope of the longer lines nearest them (the
    median of up to seven, weighted by length squared, as a long line's slope is the surer):
    a short line's own slope is a pixel of noise over its length, and
    a row is followed across the board, far past the line's end."""
    long = [s for s in segs if s.length >= LONG_LINE * max(1.0, s.thickness)]
    if len(long) < 3:
        return segs
    for seg in segs:
        if seg.length >= STEADY_LINE * max(1.0, seg.thickness):
            continue
        near = sorted(long, key=lambda s: math.dist(s.center, seg.center))[:7]
        seg.slope = _weighted_median([(s.slope, s.length ** 2) for s in near])
    return segs


STACK_STEP = 1.5
"""The next line of one label starts at most this many line heights below the last."""
STACK_MIN = 0.4
"""... and at least this many (the detector's boxes of tightly set lines overlap: a line set
solid is about 0.57 of a box height below the one above)."""
_MINOR = frozenset({"and", "of", "with", "de", "la", "le", "au", "the", "&", "n", "or", "on"})


def _capitalised(text: str) -> bool:
    """Whether every word of ``text`` with letters starts with a capital (or is a small word
    such as "and"), as the lines of a name are set; a description is in sentence case."""
    words = [w for w in text.split() if any(ch.isalpha() for ch in w)]
    if not words:
        return False
    head = [next(ch for ch in w if ch.isalpha()) for w in words]
    return head[0].isupper() and all(
        h.isupper() or w.casefold() in _MINOR for h, w in zip(head, words, strict=True))


def _own_prices(line: Segment, names: list[Segment], prices: list[Segment]) -> list[Segment]:
    """The prices on ``line``'s row with no other name of that row between it and them."""
    x = line.center[0]
    own = []
    for p in prices:
        if not share_row(line, p):
            continue
        lo, hi = sorted((x, p.center[0]))
        if not any(n is not line and lo < n.center[0] < hi and share_row(n, p)
                   and share_row(n, line) for n in names):
            own.append(p)
    return own


def _continues(upper: Segment, lower: Segment, names: list[Segment],
               prices: list[Segment]) -> bool:
    """Whether ``lower`` is the next line of the label ``upper`` ends with: under it in its
    column, a line height or so down with no other line between, the same size, both read with
    confidence, both set as a name, and not two rows that each carry their own price nearby
    (two entries of a list; one large price beside both lines is one label's)."""
    last = upper.lines[-1]
    h = max(last.thickness, lower.thickness)
    step = line_step(last, lower)
    if not (STACK_MIN * h <= step <= STACK_STEP * h):
        return False
    if any(other is not lower and same_column(last.box, other.box)
           and same_column(other.box, lower.box) and 0 < line_step(last, other) < step
           for other in names if other not in upper.lines):
        return False  # another line between them (a description under the upper name)
    if not 0.8 <= lower.thickness / max(1.0, last.thickness) <= 1.25:
        return False
    if min(upper.score, lower.score) < STACK_SCORE:
        return False
    if not (same_column(last.box, lower.box) and _capitalised(lower.text)
            and all(_capitalised(line.text) for line in upper.lines)):
        return False
    if _badge(lower) and not _badge(last):
        return False  # a capitalised word under a name in other case: a badge ("SALT")
    if not 1 / STACK_SIZE <= lower.size / max(1.0, last.size) <= STACK_SIZE:
        return False  # a heading over the first name ("Bento Corner" over "Ebi Fry")
    above = {id(p) for line in upper.lines for p in _own_prices(line, names, prices)}
    below = {id(p) for p in _own_prices(lower, names, prices)}
    return not (above and below - above)


STACK_SCORE = 0.8
"""Lines read with less confidence than this are not stacked into a label."""
STACK_SIZE = 1.5
"""The lines of one label are set in one font size: by their widths, one is at most this many
times the other (a short word's size estimate is noisy; a heading is set clearly larger)."""


def stack_labels(segs: list[Segment]) -> list[Segment]:
    """Name lines that belong to one label joined top to bottom into one segment ("Orange" over
    "Juice" is "Orange Juice"), so that no part of a label passes for the whole name."""
    prices = [s for s in segs if s.price]
    names = [s for s in segs if not s.price]
    blocks: list[Segment] = []
    for seg in sorted(names, key=lambda s: (s.box[1], s.box[0])):
        fits = [k for k, block in enumerate(blocks) if _continues(block, seg, names, prices)]
        if len(fits) != 1:
            blocks.append(seg)
            continue
        block = blocks[fits[0]]
        box = (min(block.box[0], seg.box[0]), min(block.box[1], seg.box[1]),
               max(block.box[2], seg.box[2]), max(block.box[3], seg.box[3]))
        count = len(block.lines) + len(seg.lines)
        blocks[fits[0]] = Segment(
            f"{block.text} {seg.text}", box, False, block.lines[0].slope,
            block.length + seg.length + 0.3 * seg.thickness,
            (block.thickness * len(block.lines) + seg.thickness * len(seg.lines)) / count,
            min(block.score, seg.score), parts=block.lines + seg.lines)
    return blocks + prices


_JAPANESE = re.compile(r"[\u3040-\u30ff\u3400-\u4dbf\u4e00-\u9fff\uff66-\uff9f]")


def in_japanese(text: str) -> bool:
    """Whether ``text`` has kana or kanji: a line in the other script from an English name's."""
    return _JAPANESE.search(text) is not None


def _cased(text: str) -> bool:
    """Whether ``text`` starts with a letter that has a case (Latin; a Japanese line over its
    name in English is the name again, not a line of it)."""
    first = text[:1]
    return first.isupper() or first.islower()


UNSTACKED_SIZE = 1.43
"""A priced line and the name line over it are set in one font size when their sizes by width
are within this factor (looser than stacking needs: the sizes of a short word such as "Egg"
are noisy, and the line is only offered unsure)."""


def unstacked_parts(segs: list[Segment]) -> list[Segment]:
    """Priced name lines standing where the next line of a label would (right under an unpriced
    name line in its column, a line height or so down, in one font size by their widths
    (``UNSTACKED_SIZE``: a heading is set larger, a description smaller) that were not stacked
    with it: their lines measure clearly different in thickness (the detector read one with
    more than its own line, "Cracker ¥460" under "Sesame", or cut a box short, "Egg" over
    "Sandwich"), or the upper line, set as large as names are (a description is smaller), was
    read starting small or with little confidence (a letter misread, "oolong" over "Tea"; a
    badge such as "HOT", or a line in a script without case, is no name line). The priced
    line is then offered alone, and it may be only the end of the label ("Candy" of "Milk Candy")
    or misread ("Cracker" for "Crackers"): for offering as unsure. (A priced first line with
    an unpriced one under it is joined by the reader as a wrapped name.)"""
    names = [s for s in segs if not s.price]
    priced = assign_prices(names, [s for s in segs if s.price])
    found: list[Segment] = []
    if not names:
        return found
    typical = statistics.median(n.size for n in names)
    for i, seg in enumerate(names):
        if i not in priced or not _capitalised(seg.text):
            continue
        for j, upper in enumerate(names):
            if j in priced or upper is seg or _badge(upper) or not _cased(upper.text):
                continue
            top, bottom = upper.lines[-1], seg.lines[0]
            thin = min(top.thickness, bottom.thickness)
            ratio = bottom.thickness / max(1.0, top.thickness)
            misread = upper.size >= 0.85 * typical and (  # name-sized, not a description
                not _capitalised(upper.text) or top.score < STACK_SCORE)
            unlike = not 0.8 <= ratio <= 1.25 or misread
            if (unlike and 1 / UNSTACKED_SIZE <= seg.size / max(1.0, upper.size) <= UNSTACKED_SIZE
                    and STACK_MIN * thin <= line_step(top, bottom) <= STACK_STEP * thin
                    and same_column(top.box, bottom.box)):
                found.append(seg)
                break
    return found


def _under(lower: Segment, upper: Segment) -> bool:
    """Whether ``lower`` is a smaller line right under ``upper`` in its column (a description
    under a name), which a tilted row's price may touch as much as the name itself."""
    step = line_step(upper, lower)
    return (same_column(upper.box, lower.box) and 0.3 * upper.height <= step
            <= 2.0 * upper.height and lower.size < 0.85 * upper.size)


def _assign(names: list[Segment], prices: list[Segment], after: bool) -> dict[int, int]:
    """Name index -> price index: each price to the nearest name on its row, the price
    standing after the name (or before it) with no other price of the row between them (for a
    label of several lines, after or before the line on the price's row: a price beside
    "Bar" under "Chocolate" starts before the label's widest line ends), never
    to a smaller line under another name that the price also reaches; a name keeps the first
    price it gets."""
    result: dict[int, int] = {}
    for p_index, price in enumerate(prices):
        pool = []
        for i, seg in enumerate(names):
            overlap = row_overlap(seg, price)
            if overlap < 0.5:
                continue
            line = max(seg.lines, key=lambda part: row_overlap(part, price))
            gap = price.box[0] - line.box[2] if after else line.box[0] - price.box[2]
            lo, hi = (line.box[2], price.box[0]) if after else (price.box[2], line.box[0])
            if any(q is not price and lo <= q.center[0] <= hi and share_row(q, price)
                   for q in prices):
                continue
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
    sized = [p for p in prices if p.variant is not None]
    if sized:
        plain = [p for p in prices if p.variant is None]
        return assign_prices(names, plain) if plain else {}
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
    _prices_below(names, prices, result, used)
    return _lift_prices(names, result)


GRID_SLACK = 1.6
"""Prices under items stand about as far below each name (a grid): a pair whose step is more
than this many times the usual one, plus a line, is not a name and its tag (a word printed on
the product above a tag whose name was not read)."""
BELOW_LINES = 12.0
"""A price tag under an item stands at most this many line heights below its name."""


def is_badge(seg: Segment) -> bool:
    """A short capitalised word on a product ("HOT", "COLD", "NEW"), not a name."""
    return seg.text.isupper() and _letter_count(seg.text) <= 4


_badge = is_badge


ROW_REACH = 5.0
"""A name on a price's row keeps the price from the names above only when it stands within this
many of its line heights of the price: far along a tilted or foreshortened row, a half-line
error in the row's slope brings other tags' names level with a price."""


def _beside(seg: Segment, price: Segment) -> bool:
    """Whether ``price`` stands within ``ROW_REACH`` line heights of ``seg`` along the row."""
    gap = max(seg.box[0] - price.box[2], price.box[0] - seg.box[2])
    return gap <= ROW_REACH * max(1.0, seg.height)


def _prices_below(names: list[Segment], prices: list[Segment], result: dict[int, str],
                  used: set[int]) -> None:
    """A price with no name on its row near it (``ROW_REACH``) goes to an unpriced name above
    it, the price overlapping the name's width or starting within three line heights after it
    (a price button under a can, the price under the name on a shelf tag): the best-aligned
    pairs first (the price under the name (its middle anywhere over the name, not only right of
    the name's middle) or starting closest after it, one standing before the name only after
    those; then the shorter step), so a price under one can is not taken by its neighbour. A
    badge ("HOT") never takes one, a line set larger than names are (a heading) only as its
    row's labels do (``_large_in_row``), nothing
    already priced may stand between, and where three or more are paired, one much further
    below its name than the others is dropped (``GRID_SLACK``)."""
    if not names:
        return
    typical = statistics.median(seg.size for seg in names)
    top = min(seg.box[1] for seg in names)
    pairs: list[tuple[float, int, int]] = []
    large: list[tuple[float, int, int]] = []
    for p_index, price in enumerate(prices):
        if p_index in used or any(share_row(seg, price) and _beside(seg, price)
                                  for seg in names if not _badge(seg)):
            continue
        above = []
        for i, seg in enumerate(names):
            pad = 0.5 * seg.height
            step = line_step(seg, price)
            reach = seg.box[2] + 3 * seg.height
            if (price.box[2] >= seg.box[0] - pad and price.box[0] <= reach
                    and 0.5 * seg.height < step
                    <= BELOW_LINES * max(seg.height, price.height)):
                above.append((step, i))
        for step, i in sorted(above):
            if i in result:
                break
            seg = names[i]
            if _badge(seg):
                continue
            h = max(1.0, seg.height)
            if price.center[0] >= seg.box[0]:  # under the name, or after it on the tag
                misalign = max(0.0, price.box[0] - seg.box[2]) / h
            else:  # before the name: the next tag's price, more likely
                misalign = 2.0 + max(0.0, seg.box[0] - price.box[2]) / h
            # a heading: set larger than names are, or, alone on the top line, a little larger
            heading = seg.size > 1.15 * typical and seg.box[1] <= top and not any(
                other is not seg and share_row(other, seg) for other in names)
            if seg.size > 1.3 * typical or heading:
                if seg.box[0] <= price.center[0] <= seg.box[2]:
                    large.append((misalign + 0.1 * step / h, p_index, i))
                continue
            pairs.append((misalign + 0.1 * step / h, p_index, i))
    chosen: list[tuple[int, int]] = []
    for _, p_index, i in sorted(pairs):
        if p_index not in used and i not in result and all(p_index != q for q, _ in chosen) \
                and all(i != j for _, j in chosen):
            chosen.append((p_index, i))
    if len(chosen) >= 3:
        steps = [line_step(names[i], prices[q]) / max(1.0, names[i].height) for q, i in chosen]
        usual = statistics.median(steps)
        chosen = [pair for pair, step in zip(chosen, steps, strict=True)
                  if step <= GRID_SLACK * usual + 1.0]
    chosen += _large_in_row(names, prices, large, chosen, result)
    for p_index, i in chosen:
        result[i] = prices[p_index].text
        used.add(p_index)


ROW_STEP = 0.15
"""A label set larger than the names around it takes the price under it when that price stands
no further below it than the prices of its row stand below their labels, widened by this
share."""


def _large_in_row(names: list[Segment], prices: list[Segment],
                  large: list[tuple[float, int, int]], chosen: list[tuple[int, int]],
                  result: dict[int, str]) -> list[tuple[int, int]]:
    """(price, name) pairs for names set larger than most (a short name fitted to its label's
    width, "Cider" among "Jasmine Tea" and "Orange Juice"), which ``_prices_below`` passes over
    as headings: one takes the price centred under it when at least two other prices on that
    price's row went to names above them, and it stands about as far above its price as those
    names stand above theirs (``ROW_STEP``), or nearer (a two-line name centred on a shorter
    can). A heading stands alone above a list, and a word printed on a product stands higher
    than the product's name."""
    taken = {q for q, _ in chosen}
    named = {j for _, j in chosen} | set(result)
    added: list[tuple[int, int]] = []
    for _, p_index, i in sorted(large):
        if p_index in taken or i in named:
            continue
        row = [line_step(names[j], prices[q]) for q, j in chosen
               if j != i and share_row(prices[q], prices[p_index])]
        if len(row) < 2:
            continue
        step = line_step(names[i], prices[p_index])
        if step <= (1 + ROW_STEP) * max(row):
            added.append((p_index, i))
            taken.add(p_index)
            named.add(i)
    return added


def assign_sizes(names: list[Segment], prices: list[Segment]) -> dict[int, list[tuple[str, str]]]:
    """Name index -> [(size, price), ...] for the prices printed with a size ("S ¥300 M ¥350
    L ¥400"): the sizes of one row go together, to the nearest name before the first of them
    on its row, else to the name right above the row of sizes (sizes set under the name)."""
    sized = sorted((p for p in prices if p.variant is not None), key=lambda p: p.box[0])
    groups: list[list[Segment]] = []
    for price in sized:
        for group in groups:
            last = group[-1]
            if share_row(last, price) and price.box[0] - last.box[2] <= 4 * last.height:
                group.append(price)
                break
        else:
            groups.append([price])
    result: dict[int, list[tuple[str, str]]] = {}
    for group in groups:
        first = group[0]
        best: tuple[float, int] | None = None
        for i, seg in enumerate(names):
            gap = first.box[0] - seg.box[2]
            if share_row(seg, first) and gap >= -0.5 * seg.height:
                cost = gap / max(1.0, seg.height)
            elif (NEXT_LINE * seg.height <= line_step(seg, first) <= 2.2 * seg.height
                  and seg.box[0] - seg.height <= first.box[0]):
                cost = 100.0 + line_step(seg, first) / max(1.0, seg.height)
            else:
                continue
            if best is None or cost < best[0]:
                best = (cost, i)
        if best is None:
            continue
        sizes = result.setdefault(best[1], [])
        for price in group:
            if all(size != price.variant for size, _ in sizes):
                sizes.append((str(price.variant), price.text))
    return result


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


def orphan_prices(lines: list[TextBox]) -> list[Segment]:
    """The prices read with no name to go with (on their row, above them, or for a size)."""
    segs = segments(lines)
    names = [seg for seg in segs if not seg.price]
    prices = [seg for seg in segs if seg.price]
    bound = Counter(assign_prices(names, prices).values())
    sizes = assign_sizes(names, prices)
    sized = {id(p) for p in prices if p.variant is not None} if sizes else set()
    orphans = []
    for price in prices:
        if id(price) in sized:
            continue
        if bound[price.text] > 0:
            bound[price.text] -= 1
        else:
            orphans.append(price)
    return orphans
