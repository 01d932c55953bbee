"""The skill library: the robot's registered functions, loaded from YAML.

Skills are data, not code, so that a site adds "open the elevator door" by writing a file. The
file is validated with pydantic; a bad file is refused with the file and the line of the
offending entry, found from the YAML node marks. Rejected alternative: Python classes per skill
(a decorator registry), which would make a site's skills a code change and their training phrases
invisible to the planner prompt.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from errandbot.errors import InputError

_SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
"""libyaml's safe loader where PyYAML has it (several times faster), else PyYAML's own."""

Kind = Literal["place", "object", "item", "person", "text", "count"]


class SkillFileError(InputError):
    """A skills file that does not parse or does not fit the schema; names file and line."""


class Expansion(BaseModel):
    """How an unbound variable in this parameter is filled in on site."""

    model_config = ConfigDict(extra="forbid")

    look: str = Field(description="what to look at: 'menu', 'container', or a view name")
    open: bool = Field(False, description="open the container here before looking")
    prompt: str = Field(description="vision prompt; {variable} is the variable's name")
    keys: list[str] = Field(default_factory=lambda: ["item", "price", "description"])
    present: Literal["buttons", "placement"] = "buttons"

    @field_validator("keys")
    @classmethod
    def _keys_have_item(cls, keys: list[str]) -> list[str]:
        if "item" not in keys:
            raise ValueError("keys must include 'item'")
        return keys

    def render_prompt(self, variable: str) -> str:
        """The prompt with the variable's name substituted."""
        return self.prompt.replace("{variable}", variable.replace("_", " "))


class Param(BaseModel):
    """One parameter of a skill."""

    model_config = ConfigDict(extra="forbid")

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    kind: Kind
    required: bool = True
    expand: Expansion | None = None


class Skill(BaseModel):
    """One registered robot function."""

    model_config = ConfigDict(extra="forbid")

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    verb: str
    description: str
    eus: str = Field(pattern=r"^[a-z][a-z0-9-]*$")
    robot: str = Field(pattern=r"^[a-z][a-z0-9_]*$",
                       description="the Robot method that carries it out; params in order")
    approval: Literal["none", "confirm"] = "none"
    planner: bool = Field(True, description="offered to the planner (compound skills are not)")
    params: list[Param] = Field(default_factory=list)
    phrases: list[str] = Field(min_length=1)

    @field_validator("phrases")
    @classmethod
    def _phrases_use_params(cls, phrases: list[str]) -> list[str]:
        for phrase in phrases:
            if not phrase.strip():
                raise ValueError("empty training phrase")
        return phrases

    def param(self, name: str) -> Param:
        """The parameter called ``name``."""
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(name)

    @model_validator(mode="after")
    def _slots_are_params(self) -> Skill:
        names = {p.name for p in self.params}
        for phrase in self.phrases:
            for slot in re.findall(r"\{(\w+)\}", phrase):
                if slot not in names:
                    raise ValueError(f"phrase {phrase!r} uses unknown parameter {{{slot}}}")
        return self


class _SkillFile(BaseModel):
    model_config = ConfigDict(extra="forbid")

    version: int = 1
    skills: list[Skill] = Field(min_length=1)


@dataclass
class SkillLibrary:
    """The skills a robot offers, by name, in file order."""

    skills: dict[str, Skill] = field(default_factory=dict)
    source: str = "<builtin>"

    @classmethod
    def builtin(cls) -> SkillLibrary:
        """The packaged skill library."""
        ref = resources.files("errandbot").joinpath("data/skills.yaml")
        return cls.parse(ref.read_text(encoding="utf-8"), "skills.yaml (built-in)")

    @classmethod
    def load(cls, path: str | Path) -> SkillLibrary:
        """Load and validate a skills file."""
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8")
        except OSError as exc:
            raise SkillFileError(f"{p}: cannot read skills file ({exc.strerror})") from exc
        except UnicodeDecodeError as exc:
            raise SkillFileError(f"{p}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at "
                                 f"offset {exc.start})") from None
        return cls.parse(text, str(p))

    @classmethod
    def parse(cls, text: str, source: str) -> SkillLibrary:
        """Validate YAML text; errors name ``source`` and the line."""
        try:
            data = yaml.load(text, Loader=_SafeLoader)
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            at = f":{mark.line + 1}" if mark is not None else ""
            problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
            raise SkillFileError(f"{source}{at}: YAML error: {problem}") from exc
        if not isinstance(data, dict):
            raise SkillFileError(f"{source}:1: expected a mapping with a 'skills' list")
        try:
            parsed = _SkillFile.model_validate(data)
        except ValidationError as exc:
            err = exc.errors()[0]
            loc = tuple(err["loc"])
            # The nodes (with their lines) are composed only to name the line of an error.
            line = _line_of(yaml.compose(text, Loader=_SafeLoader), loc)
            where = ".".join(str(x) for x in loc)
            raise SkillFileError(f"{source}:{line}: {where}: {err['msg']}") from exc
        lib = cls(source=source)
        for skill in parsed.skills:
            if skill.name in lib.skills:
                raise SkillFileError(f"{source}: duplicate skill {skill.name!r}")
            lib.skills[skill.name] = skill
        return lib

    def get(self, name: str) -> Skill:
        """The skill called ``name``; ``InputError`` if not registered."""
        try:
            return self.skills[name]
        except KeyError:
            raise InputError(f"unknown skill {name!r}") from None

    def __contains__(self, name: object) -> bool:
        return name in self.skills

    def __iter__(self):  # type: ignore[no-untyped-def]
        return iter(self.skills.values())

    def names(self) -> list[str]:
        """Skill names in file order."""
        return list(self.skills)


def _line_of(node: yaml.Node | None, loc: tuple[Any, ...]) -> int:
    """The 1-based line of the YAML node at ``loc``, or of its nearest existing ancestor."""
    line = 1
    current = node
    for key in loc:
        if current is None:
            break
        line = current.start_mark.line + 1
        nxt: yaml.Node | None = None
        if isinstance(current, yaml.MappingNode):
            for k, v in current.value:
                if getattr(k, "value", None) == key:
                    nxt = v
                    line = k.start_mark.line + 1
                    break
        elif isinstance(current, yaml.SequenceNode) and isinstance(key, int):
            if 0 <= key < len(current.value):
                nxt = current.value[key]
        current = nxt
    if current is not None:
        line = current.start_mark.line + 1
    return line
