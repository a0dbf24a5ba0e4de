"""Configuration: the paper's constants by default, YAML + environment layering, validation."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import ValidationError

from mira_common.config import MiraConfig, load_config


@pytest.fixture(autouse=True)
def _clean_env(monkeypatch: pytest.MonkeyPatch) -> None:
    import os

    for name in list(os.environ):
        if name.startswith("MIRA_"):
            monkeypatch.delenv(name)


def test_paper_constants_are_the_code_defaults_and_what_runs() -> None:
    for config in (MiraConfig.model_construct(), load_config()):
        assert config.motion.source_rate_hz == 30
        assert config.motion.control_rate_hz == 250
        assert (config.rhpc.window_frames, config.rhpc.commit_frames, config.rhpc.prefix_frames) == (
            50,
            15,
            10,
        )
        assert config.interruption.threshold_ms == 450
        assert config.audio.sample_rate_hz == 16_000
    paper_cues = {"speak", "greeting", "wave", "listen", "confused", "apologize", "idle"}
    assert paper_cues <= set(load_config().cues.names())
    assert load_config().cues.route("speak") == "rosco"
    assert load_config().cues.route("wave") == "behavior"


def test_every_service_binds_loopback_by_default() -> None:
    endpoints = load_config().services.endpoints()
    assert {"cortex", "behavior", "rosco", "bridge", "sim"} <= set(endpoints)
    assert all(endpoint.host == "127.0.0.1" for endpoint in endpoints.values())
    ports = [endpoint.port for endpoint in endpoints.values()]
    assert len(set(ports)) == len(ports), "two endpoints share a port"


def test_environment_overrides_one_field(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MIRA_INTERRUPTION__THRESHOLD_MS", "300")
    monkeypatch.setenv("MIRA_SERVICES__CORTEX__PORT", "9100")
    config = load_config()
    assert config.interruption.threshold_ms == 300
    assert config.services.cortex.port == 9100
    assert config.services.cortex.host == "127.0.0.1"  # the rest of the section still comes from YAML


def test_extra_yaml_files_deep_merge(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    first, second = tmp_path / "a.yaml", tmp_path / "b.yaml"
    first.write_text("rhpc: {commit_frames: 12}\n")
    second.write_text("rhpc: {window_frames: 40}\n")
    monkeypatch.setenv("MIRA_CONFIG", f"{first}:{second}")
    rhpc = load_config().rhpc
    assert (rhpc.window_frames, rhpc.commit_frames, rhpc.prefix_frames) == (40, 12, 10)


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"rhpc": {"window_frames": 10, "commit_frames": 15}}, "commit_frames must not exceed"),
        ({"interruption": {"threshold_ms": -1}}, "greater than 0"),
        ({"motion": {"control_rate_hz": 10}}, "control_rate_hz must be >="),
        ({"rhpc": {"windw_frames": 50}}, "Extra inputs are not permitted"),
        ({"cues": {"fallback_empty": "dance"}}, "not in the vocabulary"),
        ({"udp": {"key": "short"}}, "at least 8 characters"),
        ({"cortex": {"scheduling": {"park_s": 1.0, "refill_s": 2.0}}}, "park_s must exceed refill_s"),
    ],
)
def test_invalid_values_are_refused_with_a_reason(overrides: dict, message: str) -> None:
    with pytest.raises(ValidationError, match=message):
        load_config(**overrides)


def test_dev_key_refused_beyond_loopback(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MIRA_SERVICES__CORTEX__HOST", "0.0.0.0")
    with pytest.raises(ValidationError, match="development key"):
        load_config()
    monkeypatch.setenv("MIRA_UDP__KEY", "a-real-deployment-secret")
    with pytest.raises(ValidationError, match="MIRA_CORTEX__AUTH_TOKEN"):
        load_config()  # a client endpoint beyond loopback needs a token too
    monkeypatch.setenv("MIRA_CORTEX__AUTH_TOKEN", "a-client-token")
    assert load_config().services.cortex.host == "0.0.0.0"


def test_missing_extra_config_file_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MIRA_CONFIG", "/nonexistent/mira.yaml")
    with pytest.raises(FileNotFoundError, match="MIRA_CONFIG names"):
        load_config()
