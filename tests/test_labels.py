"""Names whole or not at all, prices bound by layout: rendered labels read back by the real
reader (rapidocr), and the layout rules on read lines. No mocks.

Covers issue 15's first item: lines of one label joined before matching, a part of a label
never offered as verified, a price glued to its name split off, a priced "Set A: Ramen" line
choosable, the price tag under an item bound to it, sizes as one option each; and of its third:
a name the reader is unsure of is offered unsure."""

from __future__ import annotations

from pathlib import Path

import pytest
from PIL import Image, ImageDraw, ImageFont

from errandbot.options import (
    ODD_CASE_REASON,
    UNSURE_REASON,
    Option,
    check_answer,
    perceive,
    split_size,
    verify_options,
)
from errandbot.vision.base import TextBox
from errandbot.vision.ink import unread_bands
from errandbot.vision.layout import segments
from errandbot.vision.reader import ReaderVision, answer_from, group_entries, unsure_names

FOOD = "List the food on the menu with name and price."
DRINKS = "List every drink you can see, with its name and a short description."
MENU_KEYS = ("item", "price", "description")
DRINK_KEYS = ("item", "description")


def _font(size: int, bold: bool = True) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    name = "DejaVuSans-Bold.ttf" if bold else "DejaVuSans.ttf"
    for root in ("/usr/share/fonts/truetype/dejavu", "/usr/share/fonts/dejavu"):
        if (Path(root) / name).is_file():
            return ImageFont.truetype(str(Path(root) / name), size)
    return ImageFont.load_default(size=size)


@pytest.fixture(scope="module")
def reader() -> ReaderVision:
    vision = ReaderVision()
    vision.start()
    return vision


def _bottles(labels: list[list[str]], prices: list[str] | None = None,
             badge: str | None = None) -> Image.Image:
    """Bottles side by side, each label's lines stacked and centred; a price button under each
    (when given) and a badge strip between the label and the button on the first."""
    image = Image.new("RGB", (1280, 960), (225, 228, 232))
    draw = ImageDraw.Draw(image)
    f = _font(34)
    for k, lines in enumerate(labels):
        cx = 170 + k * 310
        draw.rounded_rectangle((cx - 120, 160, cx + 120, 640), radius=30, fill=(40, 70, 140))
        draw.rectangle((cx - 120, 270, cx + 120, 420), fill=(245, 240, 220))
        for n, line in enumerate(lines):
            draw.text((cx, 300 + n * 42), line, font=f, fill=(30, 30, 30), anchor="mt")
        if badge and k == 0:
            draw.rectangle((cx - 110, 660, cx + 110, 690), fill=(200, 30, 30))
            draw.text((cx, 675), badge, font=_font(20), fill=(255, 255, 255), anchor="mm")
        if prices:
            draw.rectangle((cx - 80, 720, cx + 80, 780), fill=(20, 20, 20))
            draw.text((cx, 750), prices[k], font=_font(34), fill=(90, 255, 120), anchor="mm")
    return image


def _menu(rows: list[tuple[str, str]], gap: int = 400) -> Image.Image:
    """A menu board: names left, prices ``gap`` px further right (0: set close after)."""
    image = Image.new("RGB", (1280, 960), (250, 248, 240))
    draw = ImageDraw.Draw(image)
    f = _font(40, bold=False)
    for n, (name, price) in enumerate(rows):
        y = 120 + n * 110
        box = draw.textbbox((100, y), name, font=f)
        draw.text((100, y), name, font=f, fill=(20, 20, 20))
        x = box[2] + 4 if gap == 0 else 100 + gap + 300
        draw.text((x, y), price, font=f, fill=(20, 20, 20))
    return image


def _choosable(options: list[Option]) -> list[tuple[str, str | None]]:
    return [(o.item, o.price) for o in options if o.verified]


def test_a_label_on_two_lines_is_one_name_and_its_first_line_is_not_offered(
    reader: ReaderVision,
) -> None:
    image = _bottles([["Orange", "Juice"], ["Cafe", "Latte"], ["Barley", "Tea"], ["Green Tea"]])
    seen = perceive(reader, image, DRINKS, DRINK_KEYS)
    assert [item for item, _ in _choosable(seen.options)] == [
        "Orange Juice", "Cafe Latte", "Barley Tea", "Green Tea"]
    # a backend that names only the first line of a label (a remote model, a cut reading)
    # is not believed: "Orange" is not what the label says
    checked = verify_options([Option("Orange"), Option("Orange Juice")], seen.evidence)
    assert [(o.item, o.verified) for o in checked] == [("Orange", False), ("Orange Juice", True)]


def test_the_price_under_a_can_is_its_own_and_a_badge_is_passed_over(
    reader: ReaderVision,
) -> None:
    image = _bottles([["Orange", "Juice"], ["Cola Zero"], ["Mineral", "Water"]],
                     prices=["¥160", "¥130", "¥110"], badge="HOT")
    seen = perceive(reader, image, FOOD, MENU_KEYS)
    assert _choosable(seen.options) == [
        ("Orange Juice", "¥160"), ("Cola Zero", "¥130"), ("Mineral Water", "¥110")]
    assert all(o.item != "HOT" for o in seen.options if o.verified)


def test_a_price_set_close_after_its_name_is_split_off(reader: ReaderVision) -> None:
    image = _menu([("Meatball Marinara", "¥940"), ("Roast Beef", "¥690")], gap=0)
    seen = perceive(reader, image, FOOD, MENU_KEYS)
    assert _choosable(seen.options) == [("Meatball Marinara", "¥940"), ("Roast Beef", "¥690")]


def test_glued_and_bare_prices_on_read_lines() -> None:
    """What OCR makes of a close-set price: one word ("Marinara940", the yen sign lost)."""
    glued = [TextBox("Meatball Marinara940", 0.98, (100, 100, 520, 140)),
             TextBox("Roast Beef ¥690", 0.99, (100, 160, 420, 200))]
    entries, _ = group_entries(glued)
    assert [(e["item"], e["price"]) for e in entries] == [
        ("Meatball Marinara", "¥940"), ("Roast Beef", "¥690")]
    # prices in a column as bare numbers under a "(yen)" note count when there are several
    bare = [TextBox("Curry Rice", 0.99, (100, 100, 300, 140)),
            TextBox("880", 0.99, (700, 100, 770, 140)),
            TextBox("Katsu Don", 0.99, (100, 180, 290, 220)),
            TextBox("1,050", 0.99, (690, 180, 790, 220))]
    entries, _ = group_entries(bare)
    assert [(e["item"], e["price"]) for e in entries] == [
        ("Curry Rice", "¥880"), ("Katsu Don", "¥1,050")]
    # a lone number is not a price ("Room 204" read as two lines)
    lone = [TextBox("Meeting Room", 0.99, (100, 100, 380, 140)),
            TextBox("204", 0.99, (420, 100, 480, 140))]
    assert all(not s.price for s in segments(lone))


def test_a_bare_number_a_space_after_a_name_is_its_price_on_a_board_of_bare_prices() -> None:
    """A chalkboard "(yen)": "Soba 1170" is Soba at 1170 yen, a size before a bare number
    ("M330") is that size's price, and a Japanese line under an English name is not a line of
    it. Where a price has a currency sign, a number after a name stays in the name."""
    board = [TextBox("(yen)", 1.0, (968, 322, 1035, 357)),
             TextBox("Soba 1170", 0.95, (102, 353, 312, 402)),
             TextBox("Chicken Karaage 830", 0.99, (108, 437, 519, 493)),
             TextBox("Vegetable Curry", 1.0, (116, 608, 442, 664)),
             TextBox("990", 1.0, (954, 612, 1046, 666))]
    entries, _ = group_entries(board)
    assert [(e["item"], e["price"]) for e in entries if e["price"]] == [
        ("Soba", "¥1170"), ("Chicken Karaage", "¥830"), ("Vegetable Curry", "¥990")]
    sized = [TextBox("(yen)", 1.0, (1124, 124, 1191, 160)),
             TextBox("Curry Rice 1410", 1.0, (440, 217, 725, 258)),
             TextBox("Chai", 1.0, (437, 277, 529, 320)),
             TextBox("S 290", 0.98, (801, 274, 941, 311)),
             TextBox("M330", 1.0, (925, 274, 1084, 311)),
             TextBox("L380", 1.0, (1068, 274, 1180, 311)),
             TextBox("Potato Salad680", 0.99, (439, 387, 743, 424)),
             TextBox("\u8c46\u8150\u30b5\u30e9\u30c0", 1.0, (440, 445, 607, 487)),
             TextBox("Tofu Salad 510", 0.99, (440, 492, 703, 529))]
    checked = check_answer(answer_from(sized, FOOD), MENU_KEYS)
    assert _choosable(checked) == [
        ("Curry Rice", "¥1410"), ("Chai (S)", "¥290"), ("Chai (M)", "¥330"),
        ("Chai (L)", "¥380"), ("Potato Salad", "¥680"), ("Tofu Salad", "¥510")]
    two = [TextBox("(yen)", 1.0, (653, 258, 688, 278)),
           TextBox("Pork Bowl", 1.0, (313, 286, 418, 318)),
           TextBox("1460", 1.0, (629, 299, 683, 323)),
           TextBox("Lemonade", 1.0, (317, 428, 424, 460)),
           TextBox("S380 M440", 0.98, (485, 431, 623, 464)),
           TextBox("L480", 1.0, (610, 439, 687, 465))]
    assert _choosable(check_answer(answer_from(two, FOOD), MENU_KEYS)) == [
        ("Pork Bowl", "¥1460"), ("Lemonade (S)", "¥380"), ("Lemonade (M)", "¥440"),
        ("Lemonade (L)", "¥480")]
    signed = [TextBox("Pocari Sweat 500", 0.99, (100, 100, 420, 140)),
              TextBox("\u00a5150", 0.99, (700, 100, 790, 140)),
              TextBox("Green Tea", 0.99, (100, 180, 300, 220)),
              TextBox("\u00a5130", 0.99, (700, 180, 790, 220))]
    entries, _ = group_entries(signed)
    assert entries[0]["item"] == "Pocari Sweat 500"


def test_a_set_menu_line_is_an_item_and_an_unpriced_label_line_is_a_notice(
    reader: ReaderVision,
) -> None:
    image = _menu([("Set A: Ramen", "¥800"), ("Gyoza", "¥450")])
    draw = ImageDraw.Draw(image)
    draw.text((100, 500), "Staff only: take everything to the dock", font=_font(30, False),
              fill=(20, 20, 20))
    seen = perceive(reader, image, FOOD, MENU_KEYS)
    assert _choosable(seen.options) == [("Set A: Ramen", "¥800"), ("Gyoza", "¥450")]
    assert any(not o.verified and "Staff only" in o.item for o in seen.options)


def test_sizes_are_one_option_each_with_their_own_price(reader: ReaderVision) -> None:
    image = Image.new("RGB", (1280, 960), (250, 248, 240))
    draw = ImageDraw.Draw(image)
    f = _font(40, bold=False)
    draw.text((100, 150), "Latte", font=f, fill=(20, 20, 20))
    draw.text((560, 150), "S ¥380   M ¥420   L ¥480", font=f, fill=(20, 20, 20))
    draw.text((100, 280), "Cocoa", font=f, fill=(20, 20, 20))
    draw.text((1000, 280), "¥350", font=f, fill=(20, 20, 20))
    seen = perceive(reader, image, FOOD, MENU_KEYS)
    assert _choosable(seen.options) == [
        ("Latte (S)", "¥380"), ("Latte (M)", "¥420"), ("Latte (L)", "¥480"), ("Cocoa", "¥350")]
    # an answer that names the drink without a size, or a size not printed, is not offered
    checked = verify_options([Option("Latte", "¥380"), Option("Latte (L)"),
                              Option("Latte (S)", "¥999")], seen.evidence,
                             fill_prices=True, require_prices=True)
    assert [(o.item, o.price, o.verified) for o in checked] == [
        ("Latte", None, False), ("Latte (L)", "¥480", True), ("Latte (S)", "¥380", True)]
    assert "sizes" in (checked[0].reason or "")
    assert split_size("Latte (M)") == ("Latte", "M") and split_size("Pad Thai") == (
        "Pad Thai", None)


def test_two_priced_rows_stay_two_items_and_a_description_is_not_stacked() -> None:
    lines = [TextBox("Chili Chicken", 0.99, (100, 100, 360, 140)),
             TextBox("¥580", 0.99, (700, 100, 790, 140)),
             TextBox("Roast Beef", 0.99, (100, 146, 300, 186)),
             TextBox("¥690", 0.99, (700, 146, 790, 186)),
             TextBox("Oolong", 0.99, (100, 300, 240, 340)),
             TextBox("served cold", 0.99, (100, 346, 330, 386))]
    names = [s.text for s in segments(lines) if not s.price]
    assert names == ["Chili Chicken", "Roast Beef", "Oolong", "served cold"]


def test_a_name_read_with_low_confidence_is_offered_unsure() -> None:
    lines = [TextBox("Butter Cokkes ¥494", 0.82, (100, 100, 520, 140)),
             TextBox("Cup Ramen ¥130", 0.99, (100, 160, 470, 200))]
    answer = answer_from(lines, FOOD, unsure_names(lines))
    checked = check_answer(answer, MENU_KEYS)
    assert [(o.item, o.verified) for o in checked] == [("Butter Cokkes", False),
                                                        ("Cup Ramen", True)]
    assert checked[0].reason == UNSURE_REASON


def test_a_name_starting_small_where_print_sets_a_capital_is_offered_unsure() -> None:
    """"com Soup" (its own second word capitalised) and "oolong" (among capitalised names) are
    misreadings or cut words; a board printed all in small letters is read as printed."""
    rows = ["com Soup", "Green Tea", "Cola", "oolong", "Barley Tea", "Cafe Latte"]
    lines = [TextBox(f"{name} ¥{120 + 10 * k}", 0.99, (100, 100 + 60 * k, 480, 140 + 60 * k))
             for k, name in enumerate(rows)]
    checked = check_answer(answer_from(lines, FOOD), MENU_KEYS)
    assert [(o.item, o.verified) for o in checked] == [
        ("com Soup", False), ("Green Tea", True), ("Cola", True), ("oolong", False),
        ("Barley Tea", True), ("Cafe Latte", True)]
    assert checked[0].reason == ODD_CASE_REASON
    small = [TextBox(f"{name} ¥{120 + 10 * k}", 0.99, (100, 100 + 60 * k, 480, 140 + 60 * k))
             for k, name in enumerate(["corn soup", "green tea", "cola", "oolong", "udon"])]
    checked = check_answer(answer_from(small, FOOD), MENU_KEYS)
    assert all(o.verified for o in checked) and len(checked) == 5


def test_a_price_centred_under_its_name_is_not_taken_for_the_next_tags() -> None:
    """Price buttons under cans, each centred a few pixels left of its can's name: each is its
    own can's, not the price of the can to its left (the middle of "¥140" lies left of the
    middle of "Barley Tea", yet it stands under it)."""
    lines = [TextBox("Matcha", 1.0, (684, 104, 756, 132)),
             TextBox("Latte", 1.0, (690, 129, 747, 157)),
             TextBox("Barley Tea", 1.0, (806, 104, 906, 135)),
             TextBox("Cola", 1.0, (966, 102, 1017, 133)),
             TextBox("Zero", 1.0, (965, 130, 1013, 156)),
             TextBox("¥150", 0.9, (687, 220, 741, 245)),
             TextBox("¥140", 0.9, (822, 220, 878, 245)),
             TextBox("¥190", 0.9, (956, 218, 1015, 247))]
    checked = check_answer(answer_from(lines, FOOD), MENU_KEYS)
    assert _choosable(checked) == [("Matcha Latte", "¥150"), ("Barley Tea", "¥140"),
                                   ("Cola Zero", "¥190")]


def test_prices_under_items_follow_the_grid() -> None:
    """Three cans with their price buttons a line and a half below the name; over the fourth,
    whose name was not read, a word printed on the product stands far above the price."""
    lines = []
    for k, name in enumerate(["Cola Zero", "Green Tea", "Ginger Ale"]):
        x = 100 + 250 * k
        lines += [TextBox(name, 0.99, (x, 300, x + 180, 336)),
                  TextBox(f"¥{130 + 10 * k}", 0.99, (x + 40, 360, x + 130, 396))]
    lines += [TextBox("Family Size", 0.99, (850, 150, 1040, 186)),
              TextBox("¥300", 0.99, (900, 360, 990, 396))]
    entries, _ = group_entries(lines)
    assert [(e["item"], e["price"]) for e in entries] == [
        ("Family Size", None), ("Cola Zero", "¥130"), ("Green Tea", "¥140"),
        ("Ginger Ale", "¥150")]


def test_neighbouring_tags_each_over_its_price_are_two_names() -> None:
    """Two shelf tags side by side, their names read as two lines a word space apart: each
    stands over a price of its own, so they are two labels, not one name; a name cut in two
    over one price is still joined."""
    lines = [TextBox("Wasabi Peas", 0.99, (676, 528, 835, 565)),
             TextBox("Shrimp Chips", 0.99, (858, 530, 1017, 567)),
             TextBox("¥210", 0.99, (756, 570, 838, 611)),
             TextBox("¥232", 0.99, (952, 584, 1021, 621)),
             TextBox("Gummy", 0.99, (100, 800, 200, 840)),
             TextBox("Bears", 0.99, (215, 800, 310, 840)),
             TextBox("¥300", 0.99, (230, 860, 300, 900))]
    entries, _ = group_entries(lines)
    assert [(e["item"], e["price"]) for e in entries] == [
        ("Wasabi Peas", "¥210"), ("Shrimp Chips", "¥232"), ("Gummy Bears", "¥300")]


def _slanted(text: str, quad: tuple[tuple[float, float], ...]) -> TextBox:
    """A line read as a slightly slanted rectangle, with its box."""
    xs, ys = [p[0] for p in quad], [p[1] for p in quad]
    return TextBox(text, 1.0, (int(min(xs)), int(min(ys)), int(max(xs)), int(max(ys))),
                   quad)  # type: ignore[arg-type]


def test_a_price_beside_a_labels_second_line_is_that_labels() -> None:
    """Tags with a two-line name and the price at the tag's lower right, beside the second
    line: "¥470" stands after "Bar" (under the longer "Chocolate"), so it is Chocolate Bar's,
    not the price before "Sesame Crackers"."""
    lines = [TextBox("Milk", 1.0, (119, 804, 194, 839)),
             _slanted("Candy", ((120, 829), (207, 832), (206, 873), (119, 870))),
             _slanted("260円", ((206, 843), (298, 849), (295, 893), (204, 888))),
             _slanted("Chocolate", ((314, 804), (453, 807), (452, 841), (313, 838))),
             TextBox("Bar", 1.0, (313, 834, 370, 868)),
             TextBox("470円", 1.0, (398, 849, 487, 890)),
             TextBox("Sesame", 1.0, (506, 807, 601, 838)),
             TextBox("Crackers", 1.0, (505, 833, 629, 867)),
             TextBox("436円", 1.0, (601, 855, 678, 891)),
             TextBox("Egg", 1.0, (697, 806, 755, 843)),
             TextBox("Sandwich", 1.0, (698, 833, 822, 867)),
             TextBox("320円", 1.0, (796, 855, 870, 890))]
    entries, _ = group_entries(lines)
    assert [(e["item"], e["price"]) for e in entries] == [
        ("Milk Candy", "¥260"), ("Chocolate Bar", "¥470"), ("Sesame Crackers", "¥436"),
        ("Egg Sandwich", "¥320")]


def test_a_short_name_set_large_takes_the_price_under_it_like_its_row() -> None:
    """Can labels fitted to their width: "Cider" measures larger than the names beside it, yet
    its price button stands under it as the others stand under theirs, so it is an item, not a
    heading; a large word printed high on a product over another button is not."""
    lines = [TextBox("Jasmine Tea", 1.0, (173, 170, 318, 201)),
             TextBox("Cider", 1.0, (409, 164, 500, 211)),
             TextBox("Orange Juice", 1.0, (585, 168, 727, 200)),
             TextBox("COLD", 1.0, (428, 303, 487, 325)),
             TextBox("Barley Tea", 1.0, (790, 170, 908, 201)),
             TextBox("Big Deal", 1.0, (990, 40, 1140, 90)),
             TextBox("¥170", 0.9, (215, 342, 296, 378)),
             TextBox("¥220", 0.9, (418, 342, 501, 378)),
             TextBox("¥150", 0.9, (623, 342, 707, 378)),
             TextBox("¥120", 0.9, (828, 342, 911, 378)),
             TextBox("¥300", 0.9, (1030, 342, 1111, 378))]
    checked = check_answer(answer_from(lines, FOOD), MENU_KEYS)
    assert _choosable(checked) == [("Jasmine Tea", "¥170"), ("Cider", "¥220"),
                                   ("Orange Juice", "¥150"), ("Barley Tea", "¥120")]


def test_a_labels_line_read_with_its_price_is_offered_unsure() -> None:
    """The detector read a tag's second line with the price set lower beside it as one thick
    line ("Cookies￥404" under "Butter"): the label is not stacked, and the priced piece is not
    offered as read; the tag beside it, read line by line, is."""
    lines = [TextBox("Butter", 1.0, (219, 735, 309, 767)),
             TextBox("Cookies￥404", 0.96, (211, 756, 391, 821)),
             TextBox("Wasabi", 1.0, (404, 736, 501, 766)),
             TextBox("Peas", 1.0, (403, 766, 471, 796)),
             TextBox("¥280", 0.93, (492, 778, 570, 816))]
    checked = check_answer(answer_from(lines, FOOD, unsure_names(lines)), MENU_KEYS)
    assert _choosable(checked) == [("Wasabi Peas", "¥280")]
    assert any(o.item == "Cookies" and o.reason == UNSURE_REASON for o in checked)


def test_a_word_split_with_a_small_letter_inside_a_name_is_offered_unsure() -> None:
    """"Ins tant Noodles": a word starting small between capitalised words is a word the
    recognizer cut in two; title case leaves short words such as "and" or "no" small."""
    rows = ["Ins tant Noodles", "Fish and Chips", "Kinoko no Yama", "Cup Ramen"]
    lines = [TextBox(f"{name} ¥{420 + 10 * k}", 0.99, (100, 100 + 60 * k, 520, 140 + 60 * k))
             for k, name in enumerate(rows)]
    checked = check_answer(answer_from(lines, FOOD), MENU_KEYS)
    assert [(o.item, o.verified) for o in checked] == [
        ("Ins tant Noodles", False), ("Fish and Chips", True), ("Kinoko no Yama", True),
        ("Cup Ramen", True)]
    assert checked[0].reason == ODD_CASE_REASON


def test_a_badge_under_a_name_and_a_heading_over_one_are_not_its_lines(
    reader: ReaderVision,
) -> None:
    """A capitalised word set under a name in other case ("SALT" under "Takenoko no Sato") is
    a badge on the pack, and a heading set larger over the first name ("Bento Corner" over
    "Ebi Fry") is the board's: neither is read as a line of the name."""
    image = Image.new("RGB", (1280, 960), (240, 236, 226))
    draw = ImageDraw.Draw(image)
    f = _font(34)
    for k, (lines, price) in enumerate([(["Meiji", "Chocolate"], "¥220"),
                                        (["Country", "Ma'am"], "¥380")]):
        x = 150 + 520 * k
        for n, line in enumerate(lines):
            draw.text((x, 300 + 40 * n), line, font=f, fill=(30, 30, 30))
        draw.text((x + 230, 300), price, font=f, fill=(30, 30, 30))
    draw.text((150, 385), "BIG", font=_font(30), fill=(30, 30, 30))
    seen = perceive(reader, image, FOOD, MENU_KEYS)
    assert _choosable(seen.options) == [("Meiji Chocolate", "¥220"), ("Country Ma'am", "¥380")]
    lines = [TextBox("Bento Corner", 1.0, (369, 97, 851, 162)),
             TextBox("¥360 Ebi Fry", 0.99, (228, 188, 517, 243)),
             TextBox("¥290 Fish Tacos", 0.99, (231, 278, 587, 323)),
             TextBox("¥550 Green Curry", 0.99, (228, 363, 627, 416))]
    checked = check_answer(answer_from(lines, FOOD), MENU_KEYS)
    assert _choosable(checked) == [("Ebi Fry", "¥360"), ("Fish Tacos", "¥290"),
                                   ("Green Curry", "¥550")]


def test_a_priced_line_under_a_name_line_misread_small_is_offered_unsure() -> None:
    """"oolong" over "Tea" on a can: the upper line, read starting small, is not stacked as a
    name line, and the priced "Tea" under it is offered unsure, not as the drink; so is
    "Sandwich" under an "Egg" whose box the detector drew taller."""
    lines = [TextBox("oolong", 0.935, (594, 657, 686, 695)),
             TextBox("Tea", 1.0, (614, 681, 667, 715)),
             TextBox("Cola", 1.0, (900, 657, 961, 686)),
             TextBox("Zero", 1.0, (900, 679, 961, 708)),
             TextBox("¥200", 0.94, (615, 818, 675, 847)),
             TextBox("¥160", 0.9, (904, 814, 964, 843)),
             TextBox("Egg", 1.0, (311, 299, 384, 354)),
             TextBox("Sandwich", 1.0, (316, 344, 453, 384)),
             TextBox("220円", 1.0, (446, 365, 561, 421))]
    checked = check_answer(answer_from(lines, FOOD, unsure_names(lines)), MENU_KEYS)
    assert _choosable(checked) == [("Cola Zero", "¥160")]
    assert {o.item for o in checked if o.reason == UNSURE_REASON} >= {"Tea", "Sandwich"}


def test_the_next_can_s_name_beside_a_name_is_not_unread_text(reader: ReaderVision) -> None:
    """On a vending machine the next can's name starts a little after a name's last line: that
    ink is read already (as the next name), so the name is not held back as cut. The scene is
    a development seed of the second family (``scenebench.storefront``)."""
    from errandbot.scenebench import storefront

    scene = storefront.generate(60075, "vending")
    lines = reader.read(scene.image)
    names = {seg.box: seg.text for seg in segments(lines) if not seg.price}
    assert {"Royal Milk Tea", "Coconut Water"} <= set(names.values())
    flagged = {names.get(box) for box, _ in unread_bands(scene.image, lines)}
    assert not flagged & {"Royal Milk Tea", "Coconut Water"}


def test_a_two_line_name_centred_on_a_short_can_takes_the_price_under_it() -> None:
    """A name set larger than the row's, on two lines centred lower on a shorter can, stands
    nearer its price button than the other cans' names stand above theirs: it is the can's
    name, not a heading."""
    lines = [TextBox("Green Tea", 1.0, (142, 293, 259, 325)),
             TextBox("Honey Lemon", 1.0, (315, 299, 428, 318)),
             TextBox("Grape", 1.0, (841, 297, 921, 326)),
             TextBox("Juice", 1.0, (844, 320, 917, 355)),
             TextBox("Apple", 1.0, (503, 335, 581, 370)),
             TextBox("Mineral", 1.0, (663, 337, 761, 365)),
             TextBox("Soda", 1.0, (507, 363, 577, 391)),
             TextBox("Water", 1.0, (671, 361, 753, 390)),
             TextBox("HOT", 1.0, (348, 447, 393, 472)),
             TextBox("COLD", 1.0, (516, 447, 569, 470)),
             TextBox("¥220", 0.93, (169, 483, 237, 513)),
             TextBox("¥190", 0.89, (339, 481, 407, 511)),
             TextBox("¥100", 0.9, (509, 483, 577, 513)),
             TextBox("¥180", 0.88, (680, 483, 747, 511)),
             TextBox("¥110", 0.88, (849, 483, 917, 511))]
    entries, _ = group_entries(lines)
    assert {("Apple Soda", "¥100"), ("Mineral Water", "¥180"), ("Grape Juice", "¥110"),
            ("Green Tea", "¥220")} <= {(e["item"], e["price"]) for e in entries}


def test_a_name_running_into_glare_is_held_back() -> None:
    """The last letters of a can's name under a reflection read as nothing ("Orange Juic"):
    the band after the name is clipped white while the label's own ground is not, so the name
    may go on there and is not offered as read. A name on white paper is not held back."""
    image = Image.new("RGB", (1280, 960), (60, 140, 70))
    draw = ImageDraw.Draw(image)
    draw.text((300, 300), "Orange Juice", font=_font(34), fill=(235, 240, 235))
    start = draw.textbbox((300, 300), "Orange Jui", font=_font(34))[2]
    end = draw.textbbox((300, 300), "Orange Juic", font=_font(34))[2]
    draw.rectangle((start + 1, 250, start + 200, 420), fill=(255, 255, 255))  # the glare
    read = [TextBox("Orange Juic", 0.94, (296, 302, end + 2, 340))]  # its box ends in it
    assert unread_bands(image, read)
    paper = Image.new("RGB", (1280, 960), (255, 255, 255))
    ImageDraw.Draw(paper).text((300, 300), "Orange Juice", font=_font(34), fill=(20, 20, 20))
    whole = ImageDraw.Draw(paper).textbbox((300, 300), "Orange Juice", font=_font(34))[2]
    assert not unread_bands(paper, [TextBox("Orange Juice", 0.99, (296, 296, whole + 4, 342))])


def test_a_bare_number_among_signed_prices_is_no_price() -> None:
    """A "808" read off bottles, under a notice, priced the notice: a board prints its prices
    one way, and where more carry a sign than not, a bare number is something else."""
    lines = [TextBox("Free drinks: dock", 1.0, (699, 325, 835, 348)),
             TextBox("808", 0.79, (796, 371, 924, 442)),
             TextBox("Kirin Lemon", 1.0, (696, 439, 800, 465)),
             TextBox("¥1,280", 0.99, (956, 440, 1021, 464)),
             TextBox("Yakult", 1.0, (696, 603, 753, 626)),
             TextBox("¥1820", 0.97, (961, 603, 1021, 626))]
    entries, _ = group_entries(lines)
    assert [(e["item"], e["price"]) for e in entries] == [
        ("Free drinks: dock", None), ("Kirin Lemon", "¥1,280"), ("Yakult", "¥1820")]


def test_name_pieces_whose_boxes_overlap_are_one_name() -> None:
    """The box of "¥2,140 Green" ran past "Green" over the start of "Curry": one dish."""
    lines = [TextBox("¥2,140 Green", 0.99, (453, 276, 706, 325)),
             TextBox("Curry", 1.0, (672, 277, 794, 318)),
             TextBox("¥1,000 Chili Chicken", 1.0, (73, 287, 418, 339)),
             TextBox("¥530 Tuna Melt", 1.0, (457, 338, 792, 388))]
    entries, _ = group_entries(lines)
    assert ("Green Curry", "¥2,140") in [(e["item"], e["price"]) for e in entries]

