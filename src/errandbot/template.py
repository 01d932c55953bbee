"""Template variables: ``@name@`` in an instruction marks what the robot fills in on site.

A variable name is letters, digits, ``_`` and ``-``. An ``@`` that does not open a valid variable
(as in an e-mail address, ``tanaka@jsk.imi``) is plain text, because people type addresses into
errands; only an ``@`` followed by a name and then the end of the text (``buy @drink``) is an
error, since that is a variable someone forgot to close. Rejected alternative: a stricter grammar
that treats every ``@`` as markup, which would turn ordinary text into errors.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from errandbot.errors import InputError

USER = "user"
"""The reserved variable for the place of the person who asked."""

_NAME = r"[A-Za-z0-9_-]+"
_VAR = re.compile(rf"@({_NAME})@")
VARIABLE_PATTERN = rf"@{_NAME}@"
"""A variable with its ``@`` signs, as a regular expression other patterns are built from; the
web page receives it from the server (``/api/meta``), so there is one definition."""
VARIABLE = re.compile(VARIABLE_PATTERN)
USER_VARIABLE = f"@{USER}@"
"""How the person who asked is written in a step ("Go to the @user@")."""
_WORD_CHAR = re.compile(r"[A-Za-z0-9_.]")


class TemplateError(InputError):
    """An instruction with a malformed variable; the message names the column (1-based)."""

    def __init__(self, text: str, column: int, reason: str) -> None:
        super().__init__(f"column {column}: {reason} in {text!r}")
        self.column = column


@dataclass(frozen=True)
class Template:
    """A text with ``@name@`` variables, parsed once."""

    text: str
    variables: tuple[str, ...]

    @classmethod
    def parse(cls, text: str) -> Template:
        """Parse ``text``; raise ``TemplateError`` on an unclosed variable."""
        names: list[str] = []
        i = 0
        while i < len(text):
            if text[i] != "@":
                i += 1
                continue
            match = _VAR.match(text, i)
            if match:
                if match.group(1) not in names:
                    names.append(match.group(1))
                i = match.end()
                continue
            tail = re.match(rf"@({_NAME})", text[i:])
            prev = text[i - 1] if i > 0 else " "
            if tail and not _WORD_CHAR.match(prev):
                rest = text[i + tail.end():]
                if rest.strip(" .,!?;:") == "" or rest[:1] in " ,.!?;:":
                    raise TemplateError(text, i + 1, f"unclosed variable '@{tail.group(1)}'")
            i += 1
        return cls(text=text, variables=tuple(names))

    def render(self, bindings: dict[str, str]) -> str:
        """Replace bound variables by their values; unbound ones stay as ``@name@``."""
        return _VAR.sub(lambda m: bindings.get(m.group(1), m.group(0)), self.text)


def variables_in(text: str) -> list[str]:
    """The variable names in ``text`` in order of first appearance (no validation)."""
    seen: list[str] = []
    for name in _VAR.findall(text):
        if name not in seen:
            seen.append(name)
    return seen


def is_variable(value: str) -> bool:
    """Whether ``value`` is exactly one ``@name@`` variable."""
    return _VAR.fullmatch(value) is not None


def var_name(value: str) -> str:
    """The name inside ``@name@``."""
    match = _VAR.fullmatch(value)
    if not match:
        raise ValueError(f"not a variable: {value!r}")
    return match.group(1)


MAX_INSTRUCTION = 500
"""The longest instruction accepted, in characters (a spoken errand is a sentence or three)."""
MAX_VARIABLES = 8
"""The most ``@variables@`` one instruction may leave to be filled in on site."""


def _one_line(text: str) -> str:
    """A message typed on several lines (a list from a phone) as one line: each line break a
    clause break ("; ", or a space after the line's own stop), bullets ("- ", "* ", "• ")
    dropped, tabs as spaces. Other control characters are left for the check to refuse."""
    text = text.replace("\t", " ")
    lines = [re.sub(r"^\s*(?:[-*\u2022]+\s+)", "", line).strip()
             for line in re.split(r"\r\n|\r|\n", text)]
    out = ""
    for line in (line for line in lines if line):
        if out:
            out += " " if out[-1] in ".!?;:," else "; "
        out += line
    return out


def checked_instruction(text: str) -> str:
    """``text`` on one line (``_one_line``) and stripped, once it is an instruction anyone may
    send: not empty, at most ``MAX_INSTRUCTION`` characters, printable (no terminal escape
    sequences), at most ``MAX_VARIABLES`` variables, each well formed. One check for the
    command line, the web server and the task library; anything else is an ``InputError``
    naming what is wrong."""
    text = _one_line(text).strip()
    if not text:
        raise InputError("empty instruction: type what the robot should do")
    if len(text) > MAX_INSTRUCTION:
        raise InputError(f"the instruction is {len(text)} characters long; "
                         f"at most {MAX_INSTRUCTION} are accepted")
    if not text.isprintable():
        raise InputError("the instruction contains control characters")
    glued = re.search(rf"{VARIABLE_PATTERN}@{_NAME}@", text)
    if glued is not None:
        raise InputError(f"{glued.group(0)!r}: two variables with nothing between them")
    template = Template.parse(text)
    if len(template.variables) > MAX_VARIABLES:
        raise InputError(f"the instruction has {len(template.variables)} variables; at most "
                         f"{MAX_VARIABLES} can be filled in on site")
    return text
