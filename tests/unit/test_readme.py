"""The README stays a page for users, and every `mira` command it shows is a real command line."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

from mira.cli import build_parser

README = Path(__file__).parents[2] / "README.md"
MAX_LINES = 250


def shown_commands() -> list[str]:
    """`mira …` lines of the README's shell blocks, without comments and leading VAR=value assignments."""
    commands, in_block = [], False
    for line in README.read_text().splitlines():
        if line.startswith("```"):
            in_block = line.strip() in ("```bash", "```sh")
            continue
        if in_block:
            words = shlex.split(line, comments=True)
            while words and re.fullmatch(r"[A-Z_][A-Z0-9_]*=.*", words[0]):
                words.pop(0)
            if words and words[0] == "mira":
                commands.append(shlex.join(words[1:]))
    return commands


def test_the_readme_is_at_most_a_page_for_users() -> None:
    assert len(README.read_text().splitlines()) <= MAX_LINES


def test_every_mira_command_in_the_readme_parses() -> None:
    commands = shown_commands()
    assert len(commands) >= 15  # the README shows its commands; an empty list would pass vacuously
    parser = build_parser()
    for command in commands:
        parser.parse_args(shlex.split(command))  # SystemExit (a failed test) on an unknown command or flag
