"""Unread ink next to a read name: the sign that part of a label was not read.

The OCR detector sometimes reads one line of a two-line label and misses the other ("Juice"
read, "Orange" above it not) or the last word of a line ("Country" read, "Ma'am" after it
not), and a part of a name offered as the name is worse than no option: the person cannot tell
which drink "Juice" is, and the robot would look for a label that does not exist. So for every
name read, the band of one line height right above and right below it, as wide as the name,
and the band of two and a half heights right after its last line, are checked for ink that
looks like text (as many light/dark transitions along its rows as a line of text has, in short
runs, across most of its rows) that no read line covers. Such a band makes the reader look
again closer, and a name whose band stays unread after that is offered as unsure, not as
verified.

Design decision: measure the pixels around what was read, not the reading itself, since what
was missed leaves no trace in the reading. Rejected: trusting a line's recognition score, which
is high for a line read perfectly while the line above it was never detected.
"""

from __future__ import annotations

import numpy as np
from PIL import Image

from errandbot.vision.base import TextBox
from errandbot.vision.layout import Box, segments

INK_DELTA = 45
"""A pixel is ink when its grey level differs from the band's median by at least this."""
TEXT_LIKE = 0.45
"""A band holds text when its transitions per pixel reach this share of the read line's."""
MIN_TRANSITIONS = 0.04
"""... and at least this many per pixel of width (a plain edge or a gradient has almost none),
STROKE_RUN: and its ink comes in runs no longer than this share of its height (the strokes of
letters; the edge of a box or a product's colour runs on)."""
STROKE_RUN = 0.6
TEXT_ROWS = 0.35
"""... and at least this share of its rows cross two strokes or more (not leader dots)."""


def _strokes(gray: np.ndarray, box: Box) -> tuple[float, float, float]:
    """Light/dark changes per pixel of width along the rows of ``box`` (mean over rows), the
    median length of the ink runs over the box's height, and the share of rows crossing two or
    more strokes (letters fill most rows of a line; leader dots or an underline a few). The
    ink is smoothed along rows first (a pixel is ink when two of three neighbours are), so
    sensor noise at an edge does not pass for strokes."""
    x0, y0, x1, y1 = box
    patch = gray[max(0, y0):max(0, y1), max(0, x0):max(0, x1)]
    if patch.size == 0 or patch.shape[1] < 6:
        return 0.0, 0.0, 0.0
    raw = (np.abs(patch - np.median(patch)) >= INK_DELTA).astype(np.int8)
    ink = (raw[:, :-2] + raw[:, 1:-1] + raw[:, 2:]) >= 2
    edges = np.diff(ink.astype(np.int8), axis=1)
    changes = np.abs(edges).sum(axis=1)
    padded = np.diff(np.pad(ink, ((0, 0), (1, 1))).astype(np.int8), axis=1)
    starts = np.nonzero(padded == 1)[1]  # row by row, so the i-th start and end are one run
    ends = np.nonzero(padded == -1)[1]
    inside = (starts > 0) & (ends < ink.shape[1])  # a run cut by the band's edge is no stroke
    runs = (ends - starts)[inside]
    run = float(np.median(runs)) / patch.shape[0] if runs.size else 0.0
    rows = float((changes >= 4).mean())
    return float(changes.mean()) / ink.shape[1], run, rows


def _covered(band: Box, lines: list[TextBox]) -> bool:
    """Whether a read line covers a third of ``band``'s area, or lies half inside it."""
    area = max(1, (band[2] - band[0]) * (band[3] - band[1]))
    for line in lines:
        w = min(band[2], line.box[2]) - max(band[0], line.box[0])
        h = min(band[3], line.box[3]) - max(band[1], line.box[1])
        own = max(1, (line.box[2] - line.box[0]) * (line.box[3] - line.box[1]))
        if w > 0 and h > 0 and (w * h >= area / 3 or w * h >= own / 2):
            return True
    return False


GLARE = 250
"""A grey level this bright is the camera's clipping: glare, where no ink shows."""


def _washed_out(gray: np.ndarray, band: Box, line: Box) -> bool:
    """Whether a name's line fades into glare: its last half-em shows no ink, the band right
    after it is mostly clipped white, and the name's own ground is not (a can's label under a
    reflection): the rest of the name may be printed there unseen. A name that ends in ink
    before the glare, or stands on white paper, is not held back."""
    x0, y0, x1, y1 = band
    after = gray[max(0, y0):max(0, y1), max(0, x0):max(0, x1)]
    lx0, ly0, lx1, ly1 = line
    own = gray[max(0, ly0):max(0, ly1), max(0, lx0):max(0, lx1)]
    tail = own[:, -max(2, (ly1 - ly0) // 2):]  # the line's last half-em: did its ink fade?
    if after.size == 0 or own.size == 0 or tail.size == 0:
        return False
    faded = float(np.abs(tail - np.median(tail)).max()) < INK_DELTA
    return bool(faded and (after >= GLARE).mean() >= 0.5 and np.median(own) < GLARE - 15)


def _up_to_next(lines: list[TextBox], band: Box) -> Box:
    """The band after a name cut where the next line read on its row begins: that ink is the
    neighbour's (the next can's name), read already, even where the band holds only its start."""
    x0, y0, x1, y1 = band
    for line in lines:
        lx0, ly0, _, ly1 = line.box
        if x0 < lx0 < x1 and min(y1, ly1) - max(y0, ly0) >= 0.5 * (y1 - y0):
            x1 = lx0 - 2
    return x0, y0, x1, y1


def unread_bands(image: Image.Image, lines: list[TextBox]) -> list[tuple[Box, Box]]:
    """(name box, band box) for every name (a label's lines joined) with text-like ink right
    above or right below it that no read line covers."""
    gray = np.asarray(image.convert("L"), dtype=np.int16)
    height, width = gray.shape
    found: list[tuple[Box, Box]] = []
    for seg in segments(lines):
        if seg.price:
            continue
        top, bottom = seg.lines[0], seg.lines[-1]
        own = max(_strokes(gray, line.box)[0] for line in seg.lines)
        if own <= 0:
            continue
        x0, x1 = seg.box[0], seg.box[2]
        above_h = int(top.thickness)
        below_h = int(bottom.thickness)
        beside = int(2.5 * bottom.thickness)
        after = _up_to_next(lines, (min(width, bottom.box[2] + 2), bottom.box[1],
                                    min(width, bottom.box[2] + beside), bottom.box[3]))
        bands = [
            (x0, max(0, top.box[1] - above_h), x1, max(0, top.box[1] - 2)),
            (x0, min(height, bottom.box[3] + 2), x1, min(height, bottom.box[3] + below_h)),
            after,
        ]
        for band in bands:
            if band[3] - band[1] < 4 or band[2] - band[0] < 6:
                continue
            if band is after and _washed_out(gray, band, bottom.box):
                found.append((seg.box, band))  # "Orange Juic": the rest lies under the glare
                break
            ink, run, rows = _strokes(gray, band)
            if (ink >= max(MIN_TRANSITIONS, TEXT_LIKE * own) and run <= STROKE_RUN
                    and rows >= TEXT_ROWS and not _covered(band, lines)):
                found.append((seg.box, band))
                break
    return found
