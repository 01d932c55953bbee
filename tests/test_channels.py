"""Every channel is given what the plan does not do when it asks for approval; the terminal
shows it beside the plan, as text."""

from __future__ import annotations

import io

import pytest
from rich.console import Console

from errandbot.channels.base import not_done_line
from errandbot.channels.scripted import ScriptedChannel
from errandbot.channels.terminal import TerminalChannel
from errandbot.errors import WaitingForAnswer
from errandbot.planner.base import NotDone
from errandbot.transcript import Transcript
from errandbot.web.channel import WebChannel

WASH = NotDone("wash it", "no skill washes things")


def _terminal(approve: bool) -> tuple[TerminalChannel, io.StringIO]:
    out = io.StringIO()
    console = Console(file=out, width=200, force_terminal=False, color_system=None)
    return TerminalChannel(Transcript(console), approve=approve), out


def test_the_line_a_person_reads() -> None:
    assert not_done_line(WASH) == "Not done: 'wash it' — no skill washes things"
    assert not_done_line(WASH.to_dict()) == not_done_line(WASH)
    assert not_done_line({"text": "wait\nthere", "reason": ""}) == "Not done: 'wait there'"


def test_the_terminal_shows_what_is_not_done_beside_the_plan() -> None:
    channel, out = _terminal(approve=True)
    decision = channel.confirm("Go to the kitchen and wash it", ["Go to the kitchen"], "",
                               not_done=[WASH])
    assert decision.action == "approve"
    assert "Not done: 'wash it' — no skill washes things" in out.getvalue()


def test_the_persons_words_are_not_read_as_markup() -> None:
    channel, out = _terminal(approve=True)
    channel.confirm("x", ["Go to the kitchen"], "",
                    not_done=[NotDone("[bold red]paint[/] it", "no skill [i]paints[/i]")])
    assert "Not done: '[bold red]paint[/] it' — no skill [i]paints[/i]" in out.getvalue()


def test_a_plan_that_does_everything_shows_nothing_more() -> None:
    channel, out = _terminal(approve=True)
    channel.confirm("x", ["Go to the kitchen"], "")
    assert "Not done" not in out.getvalue()


def test_every_channel_takes_not_done() -> None:
    assert ScriptedChannel(approve=True).confirm("x", ["Pass"], "", not_done=[WASH]).action \
        == "approve"
    with pytest.raises(WaitingForAnswer):
        ScriptedChannel(approve=False).confirm("x", ["Pass"], "", not_done=[WASH])
    with pytest.raises(WaitingForAnswer):
        WebChannel("run1", lambda m: None).confirm("x", ["Pass"], "", not_done=[WASH])
