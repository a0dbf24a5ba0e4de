"""`mira config show`: every effective setting with its source (default, yaml with the file, env with the variable)."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import pytest

from mira.cli import main
from mira_common.config import get_config


@pytest.fixture(autouse=True)
def _clean_env(monkeypatch: pytest.MonkeyPatch) -> None:
    for name in list(os.environ):
        if name.startswith("MIRA_"):
            monkeypatch.delenv(name)
    get_config.cache_clear()


@pytest.fixture
def site(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A deployment's extra YAML file, named in MIRA_CONFIG."""
    path = tmp_path / "site.yaml"
    path.write_text("rosco: {guidance: 1.5}\nservices: {cortex: {port: 9100}}\n")
    monkeypatch.setenv("MIRA_CONFIG", str(path))
    return path


def show(capsys: pytest.CaptureFixture[str], *args: str) -> dict[str, Any]:
    assert main(["config", "show", "--json", *args]) == 0
    return json.loads(capsys.readouterr().out.strip().splitlines()[-1])["fields"]


def test_an_untouched_field_is_its_code_default(capsys: pytest.CaptureFixture[str]) -> None:
    fields = show(capsys)
    assert fields["rosco.sample_steps"] == {"value": 3, "source": "default", "origin": None}
    assert fields["interruption.threshold_ms"] == {"value": 450.0, "source": "default", "origin": None}
    assert fields["services.cortex.port"] == {"value": 8700, "source": "yaml", "origin": "configs/default.yaml"}


def test_a_field_set_in_an_extra_yaml_names_the_file(capsys: pytest.CaptureFixture[str], site: Path) -> None:
    fields = show(capsys)
    assert fields["rosco.guidance"] == {"value": 1.5, "source": "yaml", "origin": str(site)}
    assert fields["services.cortex.port"] == {"value": 9100, "source": "yaml", "origin": str(site)}
    assert fields["services.cortex.host"]["origin"] == "configs/default.yaml"  # the rest of the section
    assert fields["rosco.sample_steps"]["source"] == "default"


def test_a_field_set_in_the_environment_names_the_variable(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, site: Path
) -> None:
    monkeypatch.setenv("MIRA_ROSCO__GUIDANCE", "2.5")  # over the YAML (site.yaml sets 1.5)
    monkeypatch.setenv("MIRA_BRIDGE__SAFETY__IK_ITERATIONS", "6")  # a nested section
    monkeypatch.setenv("MIRA_UDP__KEY", "a-deployment-secret")
    fields = show(capsys)
    assert fields["rosco.guidance"] == {"value": 2.5, "source": "env", "origin": "MIRA_ROSCO__GUIDANCE"}
    assert fields["bridge.safety.ik_iterations"] == {
        "value": 6,
        "source": "env",
        "origin": "MIRA_BRIDGE__SAFETY__IK_ITERATIONS",
    }
    assert fields["udp.key"] == {"value": "**********", "source": "env", "origin": "MIRA_UDP__KEY"}  # not shown


def test_it_shows_the_configuration_the_services_load(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("MIRA_BEHAVIOR__TICK_S", "0.004")
    nested: dict[str, Any] = {}
    for path, field in show(capsys).items():
        *sections, name = path.split(".")
        node = nested
        for section in sections:
            node = node.setdefault(section, {})
        node[name] = field["value"]
    assert nested == get_config().model_dump(mode="json")  # `mira <service>` runs with get_config()
    assert nested["behavior"]["tick_s"] == 0.004


def test_one_section_one_line_per_field(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["config", "show", "--section", "bridge.safety"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == len(get_config().bridge.safety.model_dump())
    assert all(line.startswith("bridge.safety.") for line in lines)
    assert any(line.startswith("bridge.safety.solver ") and line.endswith("[default]") for line in lines)
    assert main(["config", "show", "--section", "teleporter"]) == 2
    assert "no section 'teleporter'" in capsys.readouterr().out
