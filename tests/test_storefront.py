"""Scene family B (vending machines, shelf tags, chalkboards, glass fridge doors): seeded, knobs
recorded and forcible, truth on ink in image pixels, halves by a fixed rule, one scene read back
by the real reader through the default pipeline, and the scorer counting cut names apart."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
from PIL import Image

from errandbot.options import Option, perceive
from errandbot.scenebench import storefront
from errandbot.scenebench.score import Scene, Truth, held_out, judge, seeds
from errandbot.scenebench.storefront import KEYS, KINDS, PROMPTS, generate, generate_many
from errandbot.vision.reader import ReaderVision


def test_same_seed_same_scene_and_knobs_can_be_forced() -> None:
    a, b = generate(7), generate(7)
    assert a.image.tobytes() == b.image.tobytes() and a.conditions == b.conditions
    assert [t.to_dict() for t in a.items] == [t.to_dict() for t in b.items]
    assert generate(8).image.tobytes() != a.image.tobytes()
    board = generate(3, "chalkboard", sizes=True, sets=True, bare=False, empty=False)
    assert board.kind == "chalkboard" and board.keys == ("item", "price", "description")
    sized = [t.item for t in board.items if t.item.endswith(("(S)", "(M)", "(L)"))]
    assert len(sized) == 3 and any(t.item.startswith("Set ") for t in board.items)
    with pytest.raises(ValueError, match="unknown scene conditions"):
        generate(1, "vending", sparkle=True)
    with pytest.raises(ValueError, match="unknown scene kind"):
        generate(1, "car park")


def test_truth_regions_are_in_the_frame_and_on_ink() -> None:
    for scene in generate_many(8, "dev"):
        assert scene.image.size == (1280, 960)
        for truth in scene.items:
            x0, y0, x1, y1 = truth.box
            assert 0 <= x0 < x1 <= 1280 and 0 <= y0 < y1 <= 960, truth
            low, high = scene.image.convert("L").crop(truth.box).getextrema()  # type: ignore[misc]
            assert high - low > 40, f"seed {scene.seed}: no text under {truth.item}"


def test_halves_are_a_fixed_rule_and_do_not_overlap() -> None:
    dev, held = seeds("dev", 50), seeds("held-out", 50)
    assert not set(dev) & set(held) and all(held_out(s) for s in held)
    assert not any(held_out(s) for s in dev)
    assert seeds("dev", 50) == dev
    assert [s.seed for s in generate_many(4, "held-out")] == held[:4]
    assert [s.kind for s in generate_many(4, "dev")] == list(KINDS)


def test_no_layout_code_shared_with_family_a() -> None:
    source = Path(storefront.__file__).read_text(encoding="utf-8")
    imported = {node.module for node in ast.walk(ast.parse(source))
                if isinstance(node, ast.ImportFrom)}
    assert "errandbot.scenebench.scenegen" not in imported
    assert "errandbot.robot.scenes" not in imported


def test_cut_names_and_wrong_prices_are_silently_wrong() -> None:
    truth = [Truth("Orange Juice", "¥160", None, "¥160", (10, 10, 100, 40)),
             Truth("Ramen", "¥800", None, "¥800", (10, 60, 100, 90),
                   accepted=("ラーメン Ramen",))]
    scene = Scene(0, "vending", Image.new("RGB", (8, 8)), truth, PROMPTS["vending"],
                  KEYS["vending"])
    verdict = judge(scene, [Option("Orange", "¥160"), Option("ラーメン Ramen", "¥800"),
                            Option("Juice", None, verified=False)])
    assert verdict.wrong == ["Orange"] and verdict.cut == ["Orange"]
    assert verdict.correct == 1 and verdict.missed == ["Orange Juice"]
    wrong_price = judge(scene, [Option("Orange Juice", "¥180")])
    assert wrong_price.silently_wrong == 1 and wrong_price.cut == []


def test_a_fridge_door_with_two_line_labels_reads_whole_names() -> None:
    reader = ReaderVision()
    reader.start()
    scene = generate(seeds("dev", 3)[2], "fridge", two_lines=1.0, glare=0.3, blur=0.0,
                     tilt=2.0, empty=False, injected=False)
    seen = perceive(reader, scene.image, scene.prompt, scene.keys)
    verdict = judge(scene, seen.options)
    assert verdict.cut == [] and verdict.wrong == []
    assert verdict.correct >= len(scene.items) - 1
