"""`mira config show`: the effective configuration, and where each value came from."""

from __future__ import annotations

import argparse
import json

from mira.cli.output import add_json_flag, emit


def cmd_config_show(args: argparse.Namespace) -> int:
    from mira_common.config import MiraConfig
    from mira_common.config.provenance import field_sources

    if args.section and args.section.split(".")[0] not in MiraConfig.model_fields:
        print(f"no section {args.section!r}; sections: {', '.join(MiraConfig.model_fields)}")
        return 2
    rows = [row for row in field_sources() if _in_section(row.path, args.section)]
    if not rows:
        print(f"no field under {args.section!r}")
        return 2
    width = max(len(row.path) for row in rows)
    lines = [f"{row.path:<{width}}  {_brief(row.value)}  [{_source(row.source, row.origin)}]" for row in rows]
    emit("\n".join(lines), {"section": args.section, "fields": {row.path: row.to_json() for row in rows}}, args.json)
    return 0


def _in_section(path: str, section: str | None) -> bool:
    return section is None or path == section or path.startswith(f"{section}.")


def _brief(value: object, limit: int = 80) -> str:
    """The value as JSON, cut to one readable line (`--json` carries it whole)."""
    text = json.dumps(value, ensure_ascii=False)
    return text if len(text) <= limit else f"{text[: limit - 1]}…"


def _source(source: str, origin: str | None) -> str:
    return source if origin is None else f"{source}: {origin}"


def register(sub: argparse._SubParsersAction) -> None:
    config = sub.add_parser("config", help="the configuration").add_subparsers(dest="config_command", required=True)
    show = config.add_parser("show", help="every effective setting and its source (default / yaml / env)")
    show.add_argument("--section", metavar="NAME", help="only this section (e.g. rosco, or bridge.safety)")
    add_json_flag(show)
    show.set_defaults(func=cmd_config_show)
