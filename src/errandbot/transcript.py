"""A transcript a person can follow, in the spirit of the paper's figures.

It prints what each stage saw and did (instruction, plan, EusLisp, the vision prompt and answer,
the options, the choice, each robot action with its result) as the run goes, rather than a
summary at the end, so a person watching a slow robot sees where it is. Rejected alternative:
logging, whose timestamps and levels bury the story for the person who sent the errand.
"""

from __future__ import annotations

import time
from typing import Any

from rich.console import Console

from errandbot.channels.base import Event, not_done_line
from errandbot.expansion import Looked
from errandbot.places import PlaceMap
from errandbot.status import RunStatus


class Transcript:
    """Prints the stages of errands to a console."""

    def __init__(self, console: Console, world: PlaceMap | None = None) -> None:
        self.console = console
        self.world = world
        self._last_progress = 0.0

    def progress(self, event: dict[str, Any]) -> None:
        """Feedback from a robot backend (a ROS action's), at most one line every 2 seconds."""
        now = time.monotonic()
        if now - self._last_progress < 2.0:
            return
        self._last_progress = now
        if "remaining_m" in event:
            line = f"driving to {event.get('to')}: {event['remaining_m']:.1f} m to go"
        else:
            line = f"{event.get('action')}: {event.get('feedback')}"
        self.console.print(f"    [dim]{line}[/]", highlight=False)

    def heading(self, text: str) -> None:
        """A section heading."""
        self.console.rule(f"[bold]{text}")

    def instruction(self, text: str, reused: dict[str, Any] | None = None) -> None:
        """The errand as the person typed it, and whether a stored task was recalled."""
        self.console.print(f"[bold]Instruction:[/] {text}")
        if reused:
            self.console.print(f"[green]Recalled from the task library:[/] {reused['reason']}")

    def plan(self, steps: list[str], attempts: int = 1) -> None:
        """The numbered plan."""
        note = f" (after {attempts} attempts)" if attempts > 1 else ""
        self.console.print(f"[bold]Plan{note}:[/]")
        for i, step in enumerate(steps, 1):
            self.console.print(f"  {i}. {step}")

    def eus(self, text: str) -> None:
        """The generated EusLisp."""
        self.console.print("[bold]EusLisp:[/]")
        for line in text.rstrip().splitlines():
            self.console.print(f"  {line}", markup=False, highlight=False)

    def look(self, looked: Looked) -> None:
        """What the robot saw and what the vision backend said about it."""
        for action in looked.actions:
            status = "ok" if action["ok"] else f"failed: {action.get('error')}"
            self.console.print(f"    robot {action['action']}: {status}")
        if looked.image_path:
            self.console.print(f"    image: {looked.image_path}", markup=False)
        self.console.print(f"    [bold]Vision prompt:[/] {looked.prompt}")
        self.console.print("    [bold]Vision answer:[/]")
        for line in looked.answer.splitlines():
            self.console.print(f"      {line}", markup=False, highlight=False)
        self.console.print("    [bold]Options:[/]")
        for o in looked.options:
            mark = "" if o.verified else f"  [red](unverified: {o.reason})[/]"
            price = f"  {o.price}" if o.price else ""
            desc = f"  — {o.description}" if o.description else ""
            self.console.print(f"      • {o.item}{price}{desc}{mark}", highlight=False)

    def event(self, event: Event) -> None:
        """A runtime event: a step starts, an action ends, a choice is made."""
        data = event.data
        if event.kind == "step":
            args = ", ".join(f"{k}={v}" for k, v in data["args"].items())
            self.console.print(f"  [bold cyan]step {data['index'] + 1}[/]: {data['skill']}({args})",
                               highlight=False)
        elif event.kind == "chosen":
            self.console.print(f"    [bold]Chosen:[/] @{data['variable']}@ = {data['item']}",
                               highlight=False)
        elif event.kind == "action":
            self.console.print(f"    robot {data['skill']}: {self._result(data)}", highlight=False)

    def _result(self, data: dict[str, Any]) -> str:
        detail = data.get("detail", {})
        if data["status"] != "done":
            return f"FAILED — {detail.get('error')}"
        if data["skill"] == "go_to" and "route" in detail:
            legs = []
            for leg in detail["route"]:
                if leg.get("kind") == "elevator":
                    legs.append(f"elevator {leg.get('floor')}→{leg.get('to_floor')}")
                else:
                    legs.append(f"walk {leg.get('start')} → {leg.get('end')}")
            return "arrived at " + str(data["args"].get("place")) + " via " + "; ".join(legs)
        summary = detail.get("message") or ", ".join(
            f"{k}={v}" for k, v in detail.items() if k not in {"replayed"}
        )
        return f"done — {summary}" if summary else "done"

    def summary(self, report: dict[str, Any]) -> None:
        """A closing line for one errand."""
        status = report["status"]
        colour = "green" if status == RunStatus.SUCCEEDED else "red"
        binds = ", ".join(f"@{k}@={v}" for k, v in report["bindings"].items())
        self.console.print(f"[bold {colour}]Result: {status}[/] {binds}", highlight=False)
        if report.get("error"):
            self.console.print(f"  error: {report['error']}", highlight=False)
        for item in report.get("not_done") or []:
            self.console.print(f"  {not_done_line(item)}", markup=False, highlight=False)
