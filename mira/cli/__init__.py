"""The `mira` command: `mira up`, `mira <service>`, `mira demo`, `mira talk`, `mira bench`, `mira eval`, `mira render`…

Each command group lives in its own module and registers its own sub-parsers; handlers import what they
run lazily, so `mira --help` and a single service start without loading every model.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from mira.cli import bench, config, conversation, data, dialogue, evaluate, render, stack, tools

GROUPS = (stack, conversation, bench, data, evaluate, render, dialogue, tools, config)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mira", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for group in GROUPS:
        group.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args) or 0)
