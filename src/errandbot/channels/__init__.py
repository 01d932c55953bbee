"""Channels: how errandbot talks to the person (terminal, scripted answers; web later)."""

from errandbot.channels.base import Channel, Decision, Event, Question

__all__ = ["Channel", "Decision", "Event", "Question"]
