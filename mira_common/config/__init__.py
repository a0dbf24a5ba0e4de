"""Typed configuration for every MIRA service.

Values come from, lowest to highest precedence: the defaults below (the paper's values), the YAML files
in `configs/` (`default.yaml`, then `cues.yaml`), extra YAML files named in `MIRA_CONFIG`
(os.pathsep-separated), `MIRA_<SECTION>__<FIELD>` environment variables, and keyword overrides.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any, Self

import yaml
from pydantic import model_validator
from pydantic_settings import BaseSettings, PydanticBaseSettingsSource, SettingsConfigDict

from mira_common.config.audio_processing import AudioProcessingConfig
from mira_common.config.behavior import BehaviorConfig, ClipValidationConfig
from mira_common.config.bench import BenchConfig
from mira_common.config.bridge import BridgeConfig, SafetyConfig
from mira_common.config.cortex import (
    AffectConfig,
    ArbiterConfig,
    AsrConfig,
    CapabilitiesConfig,
    CortexConfig,
    DialogueConfig,
    EchoConfig,
    LlmConfig,
    ToolsConfig,
    TtsConfig,
    TurnConfig,
    VadConfig,
)
from mira_common.config.room import RoomBenchConfig
from mira_common.config.rosco import RoscoServiceConfig
from mira_common.config.sections import (
    DEV_UDP_KEY,
    AudioConfig,
    Cue,
    CueRoute,
    CuesConfig,
    Endpoint,
    InterruptionConfig,
    LauncherConfig,
    MotionConfig,
    RestartConfig,
    RhpcConfig,
    RobotEndpoints,
    ServicesConfig,
    TracingConfig,
    UdpConfig,
)
from mira_common.config.sim import SimConfig
from mira_common.paths import configs_dir

BASE_CONFIG_FILES = ("default.yaml", "cues.yaml", "persona.yaml", "tools.yaml")


class YamlFilesSource(PydanticBaseSettingsSource):
    """Settings from a list of YAML files, deep-merged in order (later files win)."""

    def __init__(self, settings_cls: type[BaseSettings], files: Iterable[Path]) -> None:
        super().__init__(settings_cls)
        self._data: dict[str, Any] = {}
        for path in files:
            self._data = deep_merge(self._data, read_yaml(path))

    def get_field_value(self, field: Any, field_name: str) -> tuple[Any, str, bool]:
        return self._data.get(field_name), field_name, False

    def __call__(self) -> dict[str, Any]:
        return dict(self._data)


class MiraConfig(BaseSettings):
    """The whole deployment's configuration; every service reads its own section."""

    model_config = SettingsConfigDict(env_prefix="MIRA_", env_nested_delimiter="__", extra="forbid", frozen=True)

    audio: AudioConfig = AudioConfig()
    aec: AudioProcessingConfig = AudioProcessingConfig()
    motion: MotionConfig = MotionConfig()
    rhpc: RhpcConfig = RhpcConfig()
    interruption: InterruptionConfig = InterruptionConfig()
    cues: CuesConfig = CuesConfig()
    services: ServicesConfig = ServicesConfig()
    udp: UdpConfig = UdpConfig()
    tracing: TracingConfig = TracingConfig()
    supervision: RestartConfig = RestartConfig()
    launcher: LauncherConfig = LauncherConfig()
    sim: SimConfig = SimConfig()
    bridge: BridgeConfig = BridgeConfig()
    behavior: BehaviorConfig = BehaviorConfig()
    arbiter: ArbiterConfig = ArbiterConfig()
    dialogue: DialogueConfig = DialogueConfig()
    tools: ToolsConfig = ToolsConfig()
    cortex: CortexConfig = CortexConfig()
    vad: VadConfig = VadConfig()
    turn: TurnConfig = TurnConfig()
    echo: EchoConfig = EchoConfig()
    asr: AsrConfig = AsrConfig()
    tts: TtsConfig = TtsConfig()
    llm: LlmConfig = LlmConfig()
    affect: AffectConfig = AffectConfig()
    rosco: RoscoServiceConfig = RoscoServiceConfig()
    bench: BenchConfig = BenchConfig()
    room: RoomBenchConfig = RoomBenchConfig()

    @property
    def t_motion_ms(self) -> float:
        """T_motion: the motion one RHPC step commits (paper 3.4), the budget ROSCO's T_gen is measured against."""
        return 1000.0 * self.rhpc.commit_frames / self.motion.source_rate_hz

    @property
    def first_window_audio_frames(self) -> int:
        """Motion frames of audio a response's first RHPC step waits for (`rosco.first_window_audio_s`)."""
        return max(1, round(self.rosco.first_window_audio_s * self.motion.source_rate_hz))

    def for_robot(self, name: str) -> Self:
        """The configuration robot `name`'s bridge and sim run with (`ServicesConfig.for_robot`)."""
        return self.model_copy(update={"services": self.services.for_robot(name)})

    @model_validator(mode="after")
    def _no_dev_key_off_loopback(self) -> Self:
        exposed = [name for name, ep in self.services.all_endpoints().items() if not ep.is_loopback]
        if exposed and self.udp.key.get_secret_value() == DEV_UDP_KEY:
            raise ValueError(
                f"services {exposed} bind beyond loopback but udp.key is the development key; "
                "set MIRA_UDP__KEY to a deployment secret"
            )
        if not self.services.cortex.is_loopback and not self.cortex.auth_token.get_secret_value():
            raise ValueError("services.cortex binds beyond loopback: set MIRA_CORTEX__AUTH_TOKEN for client hellos")
        return self

    @classmethod
    def settings_customise_sources(
        cls,
        settings_cls: type[BaseSettings],
        init_settings: PydanticBaseSettingsSource,
        env_settings: PydanticBaseSettingsSource,
        dotenv_settings: PydanticBaseSettingsSource,
        file_secret_settings: PydanticBaseSettingsSource,
    ) -> tuple[PydanticBaseSettingsSource, ...]:
        return init_settings, env_settings, YamlFilesSource(settings_cls, config_files())


def read_yaml(path: Path) -> dict[str, Any]:
    """One configuration file's settings (an empty file is none)."""
    loaded = yaml.safe_load(path.read_text()) or {}
    if not isinstance(loaded, dict):
        raise ValueError(f"{path}: top level must be a mapping, got {type(loaded).__name__}")
    return loaded


def deep_merge(base: Mapping[str, Any], overlay: Mapping[str, Any]) -> dict[str, Any]:
    merged = dict(base)
    for key, value in overlay.items():
        if isinstance(value, Mapping) and isinstance(merged.get(key), Mapping):
            merged[key] = deep_merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def config_files() -> list[Path]:
    """The YAML files that make up the configuration, in precedence order."""
    files = [configs_dir() / name for name in BASE_CONFIG_FILES]
    files = [path for path in files if path.exists()]
    extra = os.environ.get("MIRA_CONFIG", "")
    for entry in filter(None, extra.split(os.pathsep)):
        path = Path(entry)
        if not path.exists():
            raise FileNotFoundError(f"MIRA_CONFIG names {path}, which does not exist")
        files.append(path)
    return files


def load_config(**overrides: Any) -> MiraConfig:
    """Load the configuration afresh (YAML files + environment + `overrides`)."""
    return MiraConfig(**overrides)


@lru_cache(maxsize=1)
def get_config() -> MiraConfig:
    """The process-wide configuration, loaded once."""
    return load_config()


__all__ = [
    "DEV_UDP_KEY",
    "AffectConfig",
    "ArbiterConfig",
    "AsrConfig",
    "AudioConfig",
    "AudioProcessingConfig",
    "BehaviorConfig",
    "BenchConfig",
    "BridgeConfig",
    "CapabilitiesConfig",
    "ClipValidationConfig",
    "CortexConfig",
    "Cue",
    "CueRoute",
    "CuesConfig",
    "DialogueConfig",
    "EchoConfig",
    "Endpoint",
    "InterruptionConfig",
    "LauncherConfig",
    "LlmConfig",
    "MiraConfig",
    "MotionConfig",
    "RestartConfig",
    "RhpcConfig",
    "RobotEndpoints",
    "RoomBenchConfig",
    "RoscoServiceConfig",
    "SafetyConfig",
    "ServicesConfig",
    "SimConfig",
    "ToolsConfig",
    "TracingConfig",
    "TtsConfig",
    "TurnConfig",
    "UdpConfig",
    "VadConfig",
    "get_config",
    "load_config",
]
