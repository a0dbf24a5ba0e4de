"""How every `bench`/`eval` command reports: a table for people, then, with `--json`, one JSON object last."""

from __future__ import annotations

import argparse
import json
from typing import Any


def add_json_flag(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object as the last line")


def emit(table: str, report: Any, as_json: bool) -> None:
    """Print ``table``; with ``as_json`` also ``report`` as one JSON line, always last, so scripts read ``tail -1``."""
    if table:
        print(table)
    if as_json:
        print(json.dumps(report, ensure_ascii=False))
