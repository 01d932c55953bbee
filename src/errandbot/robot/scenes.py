"""Rendered camera images of the simulated world: a shop's menu board, a fridge, a blank wall.

The simulated robot's ``capture()`` returns these pictures so that the vision backend does real
work (OCR on pixels) instead of reading the world's data directly. Design decision: draw simple
scenes with real TrueType text and mild photographic noise, deterministic for a seed. Rejected:
shipping photographs, because they cannot show the world's own items and prices, and a test of the
vision stage needs images whose true content is known exactly.
"""

from __future__ import annotations

import random
from collections.abc import Mapping, Sequence
from functools import lru_cache
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFilter, ImageFont

Font = ImageFont.FreeTypeFont | ImageFont.ImageFont
Item = Mapping[str, str | None]
Color = tuple[int, int, int]

WIDTH, HEIGHT = 1280, 960

_FONT_DIRS = (
    "/usr/share/fonts/truetype/dejavu",
    "/usr/share/fonts/dejavu",
    "/usr/share/fonts/TTF",
    "/usr/local/share/fonts",
    "/Library/Fonts",
    "C:/Windows/Fonts",
)
_FONT_FILES = {
    "regular": ("DejaVuSans.ttf", "Arial.ttf", "arial.ttf", "LiberationSans-Regular.ttf"),
    "bold": ("DejaVuSans-Bold.ttf", "Arial Bold.ttf", "arialbd.ttf", "LiberationSans-Bold.ttf"),
}


@lru_cache(maxsize=64)
def _font(size: int, weight: str = "regular") -> Font:
    """A TrueType font of ``size`` px: DejaVu when installed, else Pillow's bundled default font."""
    for directory in _FONT_DIRS:
        for name in _FONT_FILES[weight]:
            path = Path(directory) / name
            if path.is_file():
                return ImageFont.truetype(str(path), size)
    return ImageFont.load_default(size=size)


def _text_width(font: Font, text: str) -> float:
    """Rendered width of ``text`` in px."""
    return float(font.getlength(text))


def _wrap(text: str, font: Font, width: float, max_lines: int = 2) -> list[str]:
    """Split ``text`` at spaces greedily into lines of ``width``; the rest joins the last line."""
    lines: list[str] = []
    for word in text.split():
        if lines and _text_width(font, f"{lines[-1]} {word}") <= width:
            lines[-1] = f"{lines[-1]} {word}"
        else:
            lines.append(word)
    if len(lines) > max_lines:
        lines = lines[: max_lines - 1] + [" ".join(lines[max_lines - 1 :])]
    return lines


def _fit_font(lines: Sequence[str], size: int, width: float, weight: str, floor: int) -> Font:
    """The largest font not above ``size`` (and not below ``floor``) that fits every line."""
    font = _font(size, weight)
    while size > floor and any(_text_width(font, line) > width for line in lines):
        size -= 1
        font = _font(size, weight)
    return font


def _photo(image: Image.Image, rng: random.Random) -> Image.Image:
    """Make a clean drawing look a little like a camera frame: slight blur, vignette and noise."""
    blurred = image.filter(ImageFilter.GaussianBlur(radius=0.6 + rng.random() * 0.3))
    pixels = np.asarray(blurred).astype(np.float32)
    h, w = pixels.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w]
    dist = ((xx - w / 2) / (w / 2)) ** 2 + ((yy - h / 2) / (h / 2)) ** 2
    vignette = 1.0 - 0.18 * dist
    pixels *= vignette[..., None]
    noise = np.random.default_rng(rng.randrange(2**32)).normal(0.0, 4.0, pixels.shape)
    pixels = np.clip(pixels + noise, 0, 255).astype(np.uint8)
    return Image.fromarray(pixels, "RGB")


def _jitter(color: Color, rng: random.Random, amount: int = 12) -> Color:
    """``color`` moved by a small random amount per channel."""
    r, g, b = (max(0, min(255, c + rng.randint(-amount, amount))) for c in color)
    return (r, g, b)


def _room(rng: random.Random, floor_at: int) -> tuple[Image.Image, ImageDraw.ImageDraw]:
    """A wall above ``floor_at`` and a floor below it, the backdrop of every scene."""
    image = Image.new("RGB", (WIDTH, HEIGHT), _jitter((214, 208, 196), rng))
    draw = ImageDraw.Draw(image)
    floor = _jitter((150, 128, 104), rng)
    draw.rectangle((0, floor_at, WIDTH, HEIGHT), fill=floor)
    draw.rectangle((0, floor_at - 14, WIDTH, floor_at), fill=_jitter((236, 234, 228), rng, 6))
    for x in range(-200, WIDTH, 160):
        draw.line((x, HEIGHT, x + 260, floor_at), fill=_jitter((136, 114, 92), rng, 6), width=2)
    return image, draw


def _text(item: Item, key: str) -> str:
    """The item's ``key`` as a string ('' when missing or None)."""
    value = item.get(key)
    return "" if value is None else str(value)


def render_menu(title: str, items: Sequence[Item], *, seed: int = 0) -> Image.Image:
    """A shop's menu board as the robot's camera sees it: title, then one row per dish.

    Each row has the dish name on the left, its price on the right of the same row, and an
    optional smaller description under the name.
    """
    rng = random.Random(seed)
    image, draw = _room(rng, floor_at=880)
    dx, dy = rng.randint(-20, 20), rng.randint(-12, 12)
    x0, y0, x1, y1 = 150 + dx, 50 + dy, 1130 + dx, 860 + dy
    draw.rectangle((x0 - 18, y0 - 18, x1 + 18, y1 + 18), fill=_jitter((96, 64, 38), rng))
    board = _jitter((248, 243, 228), rng, 6)
    draw.rectangle((x0, y0, x1, y1), fill=board)
    ink: Color = _jitter((34, 30, 28), rng, 8)
    accent: Color = _jitter((160, 40, 30), rng, 10)

    title_font = _fit_font([title], 76, x1 - x0 - 80, "bold", 28)
    tw = _text_width(title_font, title)
    draw.text(((x0 + x1 - tw) / 2, y0 + 24), title, font=title_font, fill=accent)
    top = y0 + 24 + 76 + 40
    draw.line((x0 + 40, top - 18, x1 - 40, top - 18), fill=accent, width=3)

    rows = max(1, len(items))
    has_desc = any(_text(it, "description") for it in items)
    per_row = (y1 - 30 - top) / rows
    name_size = int(max(22, min(44, per_row * (0.42 if has_desc else 0.55))))
    desc_size = int(max(15, name_size * 0.55))
    price_font = _font(name_size, "bold")
    left, right = x0 + 50, x1 - 50
    for index, item in enumerate(items):
        y = top + index * per_row + rng.randint(-2, 2)
        price = _text(item, "price")
        price_w = _text_width(price_font, price) if price else 0.0
        name_room = right - left - price_w - 60
        name = _text(item, "item")
        name_font = _fit_font([name], name_size, name_room, "bold", 14)
        draw.text((left, y), name, font=name_font, fill=ink)
        if price:
            draw.text((right - price_w, y), price, font=price_font, fill=ink)
            dots_from = left + _text_width(name_font, name) + 24
            dots_to = right - price_w - 24
            for dot_x in range(int(dots_from), int(dots_to), 18):
                mid = y + name_size * 0.75
                draw.ellipse((dot_x, mid, dot_x + 3, mid + 3), fill=(170, 160, 150))
        description = _text(item, "description")
        if description:
            desc_font = _fit_font([description], desc_size, name_room, "regular", 12)
            draw.text(
                (left + 4, y + name_size * 1.3), description, font=desc_font, fill=(92, 86, 80)
            )
    return _photo(image, rng)


def _drink(
    draw: ImageDraw.ImageDraw, cx: float, base: float, rng: random.Random, scale: float
) -> None:
    """Draw one can or bottle standing on a shelf at ``base`` centred on ``cx``."""
    body = _jitter(rng.choice([(40, 110, 60), (200, 160, 40), (30, 70, 150), (170, 40, 40)]), rng)
    if rng.random() < 0.5:
        w, h = 46 * scale, 84 * scale
        draw.rounded_rectangle((cx - w / 2, base - h, cx + w / 2, base), radius=8, fill=body)
        lid = (cx - w / 2 + 4, base - h - 6 * scale, cx + w / 2 - 4, base - h + 2)
        draw.rectangle(lid, fill="#bbb")
        draw.rectangle((cx - w / 2, base - h * 0.62, cx + w / 2, base - h * 0.38), fill="#eee")
    else:
        w, h, neck = 40 * scale, 110 * scale, 9 * scale
        draw.rounded_rectangle((cx - w / 2, base - h * 0.7, cx + w / 2, base), radius=10, fill=body)
        shoulder = [
            (cx - w / 2 + 2, base - h * 0.7 + 4),
            (cx - neck, base - h + 14 * scale),
            (cx + neck, base - h + 14 * scale),
            (cx + w / 2 - 2, base - h * 0.7 + 4),
        ]
        draw.polygon(shoulder, fill=body)
        cap = (cx - neck, base - h, cx + neck, base - h + 14 * scale)
        draw.rectangle(cap, fill=_jitter((230, 230, 230), rng))
        draw.rectangle((cx - w / 2, base - h * 0.5, cx + w / 2, base - h * 0.25), fill="#f4f4f4")


_NAME_PX, _PRICE_PX, _DESC_PX, _PAD = 22, 22, 15, 10


def _label_plan(item: Item, width: float) -> tuple[Font, list[str], float]:
    """How a label of ``width`` shows the name: its font, its lines, and the label's height."""
    name = _text(item, "item")
    price = _text(item, "price")
    price_w = _text_width(_font(_PRICE_PX, "bold"), price) + 16 if price else 0.0
    room = width - 2 * _PAD - price_w
    font = _font(_NAME_PX, "bold")
    lines = [name] if _text_width(font, name) <= room else _wrap(name, font, room)
    font = _fit_font(lines, _NAME_PX, room, "bold", 14)
    size = font.size if isinstance(font, ImageFont.FreeTypeFont) else _NAME_PX
    height = 16 + len(lines) * size * 1.2 + (_DESC_PX + 8 if _text(item, "description") else 0)
    return font, lines, height


def _label(draw: ImageDraw.ImageDraw, item: Item, x0: float, y0: float, width: float) -> None:
    """A white shelf label under a drink: name (wrapping to two lines), price, description."""
    font, lines, height = _label_plan(item, width)
    draw.rectangle((x0, y0, x0 + width, y0 + height), fill=(252, 252, 250), outline=(150, 150, 150))
    size = font.size if isinstance(font, ImageFont.FreeTypeFont) else _NAME_PX
    y = y0 + 8
    for line in lines:
        draw.text((x0 + _PAD, y), line, font=font, fill=(20, 20, 20))
        y += size * 1.2
    price = _text(item, "price")
    if price:
        price_font = _font(_PRICE_PX, "bold")
        price_x = x0 + width - _PAD - _text_width(price_font, price)
        draw.text((price_x, y0 + 8), price, font=price_font, fill=(190, 20, 20))
    description = _text(item, "description")
    if description:
        desc_font = _fit_font([description], _DESC_PX, width - 2 * _PAD, "regular", 11)
        draw.text((x0 + _PAD + 2, y + 4), description, font=desc_font, fill=(90, 90, 90))


def _columns(items: Sequence[Item], inner_width: float) -> int:
    """Two labels per shelf when names stay legible at half width; otherwise one."""
    if len(items) <= 3:
        return 1
    half = inner_width / 2 - 20
    legible = all(
        getattr(_label_plan(item, half)[0], "size", _NAME_PX) >= _NAME_PX - 4 for item in items
    )
    return 2 if legible or len(items) > 6 else 1


def render_fridge(items: Sequence[Item], *, open: bool = True, seed: int = 0) -> Image.Image:
    """A fridge in a room, about 45% of the frame wide; open: drinks on shelves with labels.

    Each drink has a label card under it with its name (wrapped into two lines when long), its
    price on the right when given, and an optional small description. Closed: the door only.
    """
    rng = random.Random(seed)
    image, draw = _room(rng, floor_at=820)
    fw = 580
    fx0 = 330 + rng.randint(-30, 30)
    fy0, fy1 = 40 + rng.randint(-8, 8), 900
    fx1 = fx0 + fw
    shell = _jitter((232, 234, 236), rng, 6)
    draw.rounded_rectangle((fx0, fy0, fx1, fy1), radius=14, fill=shell, outline=(120, 120, 125))
    if not open:
        draw.line((fx0 + 6, fy0 + 300, fx1 - 6, fy0 + 300), fill=(150, 150, 155), width=3)
        draw.rounded_rectangle((fx1 - 50, fy0 + 120, fx1 - 34, fy0 + 260), radius=6, fill="#999")
        draw.rounded_rectangle((fx1 - 50, fy0 + 340, fx1 - 34, fy0 + 520), radius=6, fill="#999")
        return _photo(image, rng)

    door_w = 150
    draw.polygon(
        [(fx1, fy0), (fx1 + door_w, fy0 + 40), (fx1 + door_w, fy1 - 30), (fx1, fy1)],
        fill=_jitter((210, 212, 216), rng, 6),
        outline=(120, 120, 125),
    )
    ix0, iy0, ix1, iy1 = fx0 + 18, fy0 + 18, fx1 - 18, fy1 - 18
    draw.rectangle((ix0, iy0, ix1, iy1), fill=_jitter((244, 247, 250), rng, 4))
    columns = _columns(items, ix1 - ix0)
    shelves = max(1, -(-len(items) // columns))
    shelf_h = (iy1 - iy0) / shelves
    col_w = (ix1 - ix0) / columns
    label_h = max((_label_plan(item, col_w - 20)[2] for item in items), default=0.0)
    scale = max(0.35, min(1.0, (shelf_h - label_h - 24) / 112))
    per_label = max(2, min(5, int(col_w / (80 * scale))))
    for index, item in enumerate(items):
        shelf, column = divmod(index, columns)
        glass = iy0 + (shelf + 1) * shelf_h - label_h - 14
        draw.rectangle((ix0, glass, ix1, glass + 6), fill=(200, 210, 220))
        cx = ix0 + col_w * (column + 0.5) + rng.randint(-6, 6)
        for slot in range(per_label):
            offset = (slot - (per_label - 1) / 2) * 68 * scale
            _drink(draw, cx + offset, glass, rng, scale)
        _label(draw, item, ix0 + col_w * column + 10, glass + 10, col_w - 20)
    return _photo(image, rng)


def render_blank(label: str | None = None, *, seed: int = 0) -> Image.Image:
    """A wall and floor with nothing to read, or only ``label`` on a small sign."""
    rng = random.Random(seed)
    image, draw = _room(rng, floor_at=700)
    if label:
        font = _fit_font([label], 40, 700, "bold", 18)
        width = _text_width(font, label)
        x = (WIDTH - width) / 2 + rng.randint(-20, 20)
        draw.rectangle((x - 24, 240, x + width + 24, 320), fill=(40, 60, 90))
        draw.text((x, 256), label, font=font, fill=(245, 245, 245))
    return _photo(image, rng)
