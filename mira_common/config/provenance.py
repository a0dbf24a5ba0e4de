"""Where each effective setting comes from: its code default, a YAML file, an environment variable, an override.

The same layers as `load_config` (see `MiraConfig.settings_customise_sources`), highest precedence first:
keyword overrides, `MIRA_<SECTION>__<FIELD>` variables, the YAML files (the last one named wins), defaults.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel
from pydantic_settings import EnvSettingsSource

from mira_common.config import MiraConfig, config_files, load_config, read_yaml
from mira_common.paths import repo_root

Source = Literal["default", "yaml", "env", "override"]


@dataclass(frozen=True)
class FieldSource:
    path: str  # dotted, e.g. "rosco.guidance"
    value: Any  # as JSON would carry it; secrets masked
    source: Source
    origin: str | None = None  # the YAML file (relative to the checkout when in it) or the variable that set it

    def to_json(self) -> dict[str, Any]:
        return {"value": self.value, "source": self.source, "origin": self.origin}


def field_sources(**overrides: Any) -> list[FieldSource]:
    """Every field of the effective configuration (`load_config(**overrides)`) with its value and source."""
    config = load_config(**overrides)
    env = EnvSettingsSource(MiraConfig)()
    files = [(_shown(path), read_yaml(path)) for path in reversed(config_files())]
    rows = []
    for path, value in _leaves(config, config.model_dump(mode="json"), ()):
        if _sets(overrides, path):
            rows.append(FieldSource(".".join(path), value, "override"))
        elif _sets(env, path):
            rows.append(FieldSource(".".join(path), value, "env", _env_name(path)))
        else:
            origin = next((file for file, data in files if _sets(data, path)), None)
            rows.append(FieldSource(".".join(path), value, "default" if origin is None else "yaml", origin))
    return rows


def _leaves(
    model: BaseModel, dumped: Mapping[str, Any], prefix: tuple[str, ...]
) -> Iterator[tuple[tuple[str, ...], Any]]:
    """(path, JSON value) of every field that is not itself a section, in declaration order."""
    for name in type(model).model_fields:
        value = getattr(model, name)
        if isinstance(value, BaseModel):
            yield from _leaves(value, dumped[name], (*prefix, name))
        else:
            yield (*prefix, name), dumped[name]


def _sets(layer: Any, path: tuple[str, ...]) -> bool:
    """Whether one layer's raw settings set the field at `path` (itself, or a whole section above it)."""
    for key in path:
        if not isinstance(layer, Mapping):
            return True  # a whole section given as one value (an override model, say)
        if key not in layer:
            return False
        layer = layer[key]
    return True


def _shown(file: Path) -> str:
    resolved, root = file.resolve(), repo_root()
    return str(resolved.relative_to(root)) if resolved.is_relative_to(root) else str(file)


def _env_name(path: tuple[str, ...]) -> str | None:
    """The variable that set `path`: `MIRA_ROSCO__GUIDANCE`, or `MIRA_ROSCO` holding the section as JSON."""
    prefix, delimiter = MiraConfig.model_config["env_prefix"], MiraConfig.model_config["env_nested_delimiter"]
    present = {name.upper(): name for name in os.environ}  # matched case-insensitively, as pydantic-settings does
    for depth in range(len(path), 0, -1):
        name = present.get((prefix + delimiter.join(path[:depth])).upper())
        if name is not None:
            return name
    return None
