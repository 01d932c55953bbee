"""The in-package doubles for the model and the camera's vision model, with the real planner
checks, compiler and options stage around them (no model, no OCR: the fast tier)."""

from __future__ import annotations

import pytest
from PIL import Image

from errandbot.errors import PlanError
from errandbot.options import perceive
from errandbot.places import PlaceMap
from errandbot.planner.base import PlanRequest
from errandbot.planner.checker import Planner
from errandbot.planner.function import FunctionPlanner
from errandbot.skills import SkillLibrary
from errandbot.vision.scripted import ScriptedVision


def test_a_function_planner_is_checked_like_a_model() -> None:
    def model(request: PlanRequest) -> list[str]:
        if request.feedback:  # the checker's reasons come back on the retry
            return ["Go to the fridge", "Pick @drink@", "Go to the @user@", "Pass"]
        return ["Go to the fridge", "Pick @snack@"]  # invents a variable: sent back

    backend = FunctionPlanner(model)
    plan = Planner(backend, SkillLibrary.builtin(), PlaceMap.named("eng2")).plan(
        "Bring me @drink@ from the fridge")
    assert plan.attempts == 2 and [c.skill for c in plan.calls] == ["go_to", "pick", "go_to",
                                                                    "pass"]
    assert any("@snack@" in r for r in backend.calls[1].feedback)


def test_a_function_planner_that_never_mends_is_refused() -> None:
    planner = Planner(FunctionPlanner(lambda r: ["Go to the moon"]), SkillLibrary.builtin(),
                      PlaceMap.named("eng2"), max_retries=1)
    with pytest.raises(PlanError, match="after 2 attempts"):
        planner.plan("Bring me @drink@ from the fridge")


def test_scripted_vision_answers_go_through_parsing() -> None:
    vision = ScriptedVision(["1. Chili Chicken - ¥580\n2. Tuna - ¥480"])
    seen = perceive(vision, Image.new("RGB", (8, 8)), "What is on the menu?",
                    ("item", "price"))
    assert [(o.item, o.price) for o in seen.options] == [("Chili Chicken", "¥580"),
                                                         ("Tuna", "¥480")]
    # a remote answer with no reader to check it against is never offered as verified
    assert not any(o.verified for o in seen.options)
    assert vision.prompts == ["What is on the menu?"]
