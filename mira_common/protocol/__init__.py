"""Messages between MIRA processes: JSON over WebSocket (pydantic models) and binary audio frames.

Each link has one module, and each direction of a link one discriminated union (on `type`) with a
`TypeAdapter`. `LINKS` lists them all, for parsing by name and for JSON Schema export.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from pydantic import TypeAdapter

from mira_common.protocol import behavior, bridge, client, rosco, sim
from mira_common.protocol.base import PROTOCOL_VERSION, ProtocolError, encode, parse

LINKS: dict[str, TypeAdapter[Any]] = {
    "client_to_cortex": client.CLIENT_MESSAGE,
    "cortex_to_client": client.SERVER_MESSAGE,
    "cortex_to_rosco": rosco.TO_ROSCO,
    "rosco_to_cortex": rosco.FROM_ROSCO,
    "cortex_to_behavior": behavior.TO_BEHAVIOR,
    "behavior_to_cortex": behavior.FROM_BEHAVIOR,
    "cortex_to_bridge": bridge.TO_BRIDGE,
    "bridge_to_cortex": bridge.FROM_BRIDGE,
    "sim_to_viewer": sim.FROM_SIM,
}


def json_schemas() -> dict[str, dict[str, Any]]:
    """The JSON Schema of every link direction (each message is a `$defs` entry)."""
    schemas = {}
    for name, adapter in LINKS.items():
        schema = adapter.json_schema()
        schema["title"] = name
        schema["$comment"] = f"MIRA protocol version {PROTOCOL_VERSION}"
        schemas[name] = schema
    return schemas


def render_schema(schema: dict[str, Any]) -> str:
    return json.dumps(schema, indent=2, sort_keys=True) + "\n"


def export_schemas(out_dir: Path) -> list[Path]:
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, schema in json_schemas().items():
        path = out_dir / f"{name}.schema.json"
        path.write_text(render_schema(schema))
        written.append(path)
    return written


__all__ = ["LINKS", "PROTOCOL_VERSION", "ProtocolError", "encode", "export_schemas", "json_schemas", "parse"]
