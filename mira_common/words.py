"""Transcripts and the robot's text as lower-case words: what the arbiter's rules and its classifier compare."""

from __future__ import annotations

import re

WORD = re.compile(r"[a-z0-9']+")


def words(text: str) -> list[str]:
    return WORD.findall(text.lower().replace("-", " "))


def phrase(text: str) -> str:
    return " ".join(words(text))
