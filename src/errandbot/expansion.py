"""On-site expansion of one variable: look, ask the vision backend, format, verify, ask.

The expander only produces a ``Question`` whose options were read from the image and verified
against the reader's evidence; binding the person's answer is the runtime's job. Options that
cannot be verified stay in the list marked as such, so the transcript shows what the vision
backend claimed, but they cannot be chosen. Rejected alternative: dropping them silently, which
hides exactly the failure (invented dishes) the paper reports.

A look runs ``errandbot.options.perceive``, the pipeline ``benchmarks/perceive.py`` measures: a
backend without OCR evidence (a remote model) is verified against the offline reader. With an
images folder, the look keeps the camera frame (PNG), the exact bytes the backend received (the
resized JPEG of the ``openai`` backend; for the reader, which reads the frame in process, the
frame itself) and the frame with the options outlined, and names them in ``Looked.files()``.
"""

from __future__ import annotations

import hashlib
import io
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from PIL import Image, UnidentifiedImageError

from errandbot.channels.base import Question
from errandbot.options import Option, format_prompt, outline, perceive
from errandbot.robot.base import Robot
from errandbot.skills import Expansion
from errandbot.vision.base import Vision

_SUFFIX = {"image/jpeg": "jpg", "image/png": "png", "image/webp": "webp"}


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
    sent: dict[str, Any] | None = None
    """What the backend received: ``path``, ``type``, ``bytes``, ``sha256``, ``size``."""
    outlined_path: str | None = None
    backend: str | None = None
    seconds: float | None = None

    def files(self) -> dict[str, Any]:
        """The look's image files and what the backend was sent, for the run's record."""
        return {"image_sent": self.sent, "image_outlined": self.outlined_path,
                "backend": self.backend, "seconds": self.seconds}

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
    """Collects the options for a variable on site with a robot and a vision backend.

    ``reader`` verifies a backend that returns no text boxes; by default the offline reader,
    whose OCR engine loads only when such a backend is first verified.
    """

    def __init__(self, robot: Robot, vision: Vision, images_dir: Path | None = None,
                 reader: Vision | None = None) -> None:
        self.robot = robot
        self.vision = vision
        self.images_dir = images_dir
        if reader is None:
            from errandbot.vision.reader import ReaderVision  # numpy and the OCR: when run

            reader = ReaderVision()
        self.reader: Vision = reader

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
            self.images_dir.mkdir(parents=True, exist_ok=True, mode=0o700)
            path = self.images_dir / f"{tag}-{variable}.png"
            image.save(path)
            os.chmod(path, 0o600)  # what the camera saw, for the owner only
            image_path = str(path)
        actions.append({"action": "capture", "ok": True, "detail": {"view": spec.look,
                        "size": list(image.size), "image": image_path}})
        prompt = spec.render_prompt(variable)
        seen = perceive(self.vision, image, prompt, spec.keys, reader=self.reader)
        looked = Looked(
            variable=variable,
            prompt=prompt,
            answer=seen.answer.text,
            format_prompt=format_prompt(prompt, seen.answer.text, spec.keys),
            options=seen.options,
            image_path=image_path,
            actions=actions,
            backend=str(getattr(self.vision, "name", type(self.vision).__name__)),
            seconds=round(seen.seconds, 3),
        )
        if self.images_dir is not None and image_path is not None:
            if seen.answer.image_sent is not None:
                mime = seen.answer.image_type or "application/octet-stream"
                data = seen.answer.image_sent
                sent = self.images_dir / f"{tag}-{variable}-sent.{_SUFFIX.get(mime, 'bin')}"
                sent.write_bytes(data)
                os.chmod(sent, 0o600)
                sent_path = str(sent)
            else:
                mime, sent_path = "image/png", image_path
                data = Path(image_path).read_bytes()
            looked.sent = {"path": sent_path, "type": mime, "bytes": len(data),
                           "sha256": hashlib.sha256(data).hexdigest(),
                           "size": _image_size(data, image.size)}
            drawn = self.images_dir / f"{tag}-{variable}-options.png"
            outline(image, seen.options).save(drawn)
            os.chmod(drawn, 0o600)
            looked.outlined_path = str(drawn)
        return looked


def _image_size(data: bytes, default: tuple[int, int]) -> list[int]:
    """Width and height of the encoded image ``data`` (``default`` if it cannot be read)."""
    try:
        with Image.open(io.BytesIO(data)) as encoded:
            return list(encoded.size)
    except (OSError, UnidentifiedImageError):
        return list(default)
