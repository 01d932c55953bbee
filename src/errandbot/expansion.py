"""On-site expansion of one variable: look, ask the vision backend, format, verify, ask.

The expander only produces a ``Question`` whose options were read from the image and verified
against the reader's evidence; binding the person's answer is the runtime's job. Options that
cannot be verified stay in the list marked as such, so the transcript shows what the vision
backend claimed, but they cannot be chosen. Rejected alternative: dropping them silently, which
hides exactly the failure (invented dishes) the paper reports.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from errandbot.channels.base import Question
from errandbot.options import Option, format_options, format_prompt, verify_options
from errandbot.robot.base import Robot
from errandbot.skills import Expansion
from errandbot.vision.base import Vision


@dataclass
class Looked:
    """What one expansion saw: the prompt, the vision answer, the options, the image."""

    variable: str
    prompt: str
    answer: str
    format_prompt: str
    options: list[Option]
    image_path: str | None = None
    actions: list[dict[str, Any]] = field(default_factory=list)

    def question(self) -> Question:
        """The question to put to the person."""
        return Question(
            variable=self.variable,
            prompt=f"Which {self.variable.replace('_', ' ')}?",
            options=self.options,
            image_path=self.image_path,
        )

    def choosable(self) -> list[Option]:
        """The options a person may pick: those backed by the image."""
        return [o for o in self.options if o.verified]


class Expander:
    """Collects the options for a variable on site with a robot and a vision backend."""

    def __init__(self, robot: Robot, vision: Vision, images_dir: Path | None = None) -> None:
        self.robot = robot
        self.vision = vision
        self.images_dir = images_dir

    def look(self, variable: str, spec: Expansion, tag: str = "view") -> Looked:
        """Look (opening a container first if the skill says so) and read the options."""
        actions: list[dict[str, Any]] = []
        if spec.open:
            result = self.robot.open(None, key=f"{tag}-open")
            actions.append({"action": "open", "ok": result.ok, "detail": result.detail,
                            "error": result.error})
        image = self.robot.capture(spec.look)
        image_path = None
        if self.images_dir is not None:
            self.images_dir.mkdir(parents=True, exist_ok=True)
            path = self.images_dir / f"{tag}-{variable}.png"
            image.save(path)
            image_path = str(path)
        actions.append({"action": "capture", "ok": True, "detail": {"view": spec.look,
                        "size": list(image.size), "image": image_path}})
        prompt = spec.render_prompt(variable)
        answer = self.vision.ask(image, prompt)
        options = verify_options(format_options(answer, spec.keys), answer.boxes)
        return Looked(
            variable=variable,
            prompt=prompt,
            answer=answer.text,
            format_prompt=format_prompt(prompt, answer.text, spec.keys),
            options=options,
            image_path=image_path,
            actions=actions,
        )
