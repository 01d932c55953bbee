"""Load exported EusLisp into the real interpreter with a recording robot interface."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

from components import require
from errandbot.skills import SkillLibrary

EUS = shutil.which("eus")


def require_eus() -> str:
    """The eus binary; a missing one skips the test (fails it under CI: ``require``)."""
    require("eus", None if EUS else "EusLisp (Debian package euslisp) is not installed")
    assert EUS is not None
    return EUS


def recorder_source(skills: SkillLibrary, receiver: str = "*ri*") -> str:
    """A robot-interface class with one recording method per skill."""
    methods = []
    for skill in skills:
        methods.append(
            f'  (:{skill.eus} (&rest args) (format t "CALL {skill.eus}")'
            ' (dolist (a args) (format t " ~S" a)) (terpri) t)'
        )
    return (
        "(lisp::install-error-handler #'(lambda (&rest args)"
        ' (format t "EUSERROR ~S~%" (cdr args)) (unix::exit 1)))\n'
        "(defclass recorder :super propertied-object :slots ())\n"
        "(defmethod recorder\n" + "\n".join(methods) + ")\n"
        f"(setq {receiver} (instance recorder))\n"
    )


def run_eus(script: str, skills: SkillLibrary, tmp: Path, receiver: str = "*ri*") -> list[str]:
    """Run ``script`` after the recorder; return the recorded CALL lines."""
    eus = require_eus()
    path = tmp / "task.l"
    path.write_text(recorder_source(skills, receiver) + script + '(format t "END~%")\n')
    proc = subprocess.run(
        [eus, str(path)], stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=30,
        env={**os.environ, "EUSDIR": "/usr/share/euslisp/"},
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = proc.stdout.splitlines()
    assert "END" in lines, proc.stdout
    return [line for line in lines if line.startswith("CALL ")]
