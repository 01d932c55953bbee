"""What every vision backend returns: the answer text, the OCR evidence, the structured reading.

Design decision: a backend answers with a ``VisionAnswer`` that carries, beside the text a
vision-language model would give, the text boxes it read and its own structured entries, so that
the options stage can verify each option against the pixels and need not re-parse prose when the
backend already knows the structure. Rejected: ``ask() -> str`` alone, which throws away the
evidence that verification needs and forces a lossy round trip through free text.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

from PIL import Image

Point = tuple[float, float]

NOTHING_READ = "I cannot read any items in this image."
"""The answer of a backend that read nothing it could list (the options stage offers nothing)."""


@dataclass(frozen=True)
class TextBox:
    """One line of text read from an image: ``text``, OCR ``score``, ``box`` (x0, y0, x1, y1).

    ``quad`` is the line's rotated rectangle (top-left, top-right, bottom-right, bottom-left)
    when the reader knows it, so that a tilted line keeps its slope; None means axis-aligned.
    """

    text: str
    score: float
    box: tuple[int, int, int, int]
    quad: tuple[Point, Point, Point, Point] | None = None


@dataclass
class VisionAnswer:
    """A vision backend's answer to one prompt about one image.

    ``text`` is the answer as a vision-language model would phrase it ("1. Chili Chicken - ¥580");
    ``boxes`` is the OCR evidence (empty for a remote model); ``entries`` is the backend's
    structured reading, dicts with ``item``, ``price`` and ``description`` (values may be None).
    ``image_sent`` is the encoded image a remote backend sent (kept with the run), with its
    ``image_type`` ("image/jpeg"); None for a backend that reads the pixels in process.
    """

    text: str
    boxes: list[TextBox]
    entries: list[dict[str, str | None]] = field(default_factory=list)
    image_sent: bytes | None = None
    image_type: str | None = None
    unsure: list[tuple[int, int, int, int]] = field(default_factory=list)
    """Regions of names read next to text that was not read (a label's other line): an option
    there may be part of a name, and is offered as unsure, not as verified."""


class Vision(Protocol):
    """A vision backend: image + prompt -> answer (the role of the vision-language model)."""

    def start(self) -> None:
        """Load models or open connections; never done in the constructor."""

    def ask(self, image: Image.Image, prompt: str) -> VisionAnswer:
        """Answer ``prompt`` about ``image``."""
