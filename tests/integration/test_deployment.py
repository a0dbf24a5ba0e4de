"""docker-compose.yml describes the same deployment as `mira up`: the built services, same ports."""

from __future__ import annotations

import os
import shutil
import subprocess

import pytest
import yaml

from mira.launcher import available_services
from mira_common.config import load_config
from mira_common.paths import repo_root


def compose() -> dict:
    return yaml.safe_load((repo_root() / "docker-compose.yml").read_text())


def test_compose_lists_every_built_service_with_its_command_and_health_port() -> None:
    services = compose()["services"]
    assert list(services) == available_services()
    endpoints = load_config().services.endpoints()
    for name, service in services.items():
        assert service["command"] == [name]
        assert service["network_mode"] == "host"
        assert f"127.0.0.1:{endpoints[name].port}/healthz" in " ".join(service["healthcheck"]["test"])


@pytest.mark.skipif(shutil.which("docker-compose") is None, reason="docker-compose is not installed")
def test_docker_compose_validates_the_file_and_refuses_to_start_without_a_udp_key() -> None:
    def config(**env: str) -> subprocess.CompletedProcess[str]:
        environ = {k: v for k, v in os.environ.items() if k != "MIRA_UDP__KEY"} | env
        argv = ["docker-compose", "-f", str(repo_root() / "docker-compose.yml"), "config", "-q"]
        return subprocess.run(argv, capture_output=True, text=True, check=False, env=environ)

    result = config(MIRA_UDP__KEY="a-deployment-secret")
    assert result.returncode == 0, result.stderr
    refused = config()  # no default: a default in the file would be a public key
    assert refused.returncode != 0 and "MIRA_UDP__KEY" in refused.stderr


def test_the_image_carries_what_the_web_client_serves() -> None:
    dockerfile = (repo_root() / "Dockerfile").read_text()
    assert "npm ci" in dockerfile and "services/cortex/web/node_modules" in dockerfile  # three.js, no CDN
    assert "**/node_modules" in (repo_root() / ".dockerignore").read_text()  # never the host's copy
