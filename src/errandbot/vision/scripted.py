"""A vision backend that answers from a script: for tests of everything after the camera.

``ScriptedVision(answers)`` answers each ``ask`` with the next text of ``answers`` (the last one
again once they run out), as a remote vision-language model would: text only, no OCR boxes, so
the options stage verifies it against the offline reader when one is given, exactly as it does
a real remote model. Decision: text in, ``VisionAnswer`` out, through the ``Vision`` protocol;
rejected: canned ``Option`` lists, which would skip the parsing and the verification the real
backends go through.
"""

from __future__ import annotations

from collections.abc import Sequence

from PIL import Image

from errandbot.vision.base import VisionAnswer


class ScriptedVision:
    """Answers ``ask`` with ``answers`` in turn; ``prompts`` keeps what it was asked."""

    name = "scripted"

    def __init__(self, answers: Sequence[str]) -> None:
        if not answers:
            raise ValueError("ScriptedVision needs at least one answer")
        self.answers = list(answers)
        self.prompts: list[str] = []

    def start(self) -> None:
        """Nothing to load."""

    def ask(self, image: Image.Image, prompt: str) -> VisionAnswer:
        """The next scripted answer to ``prompt`` (the image is not looked at)."""
        self.prompts.append(prompt)
        text = self.answers[min(len(self.prompts), len(self.answers)) - 1]
        return VisionAnswer(text=text, boxes=[])
