"""Real service processes on loopback, each on free ports, for integration tests."""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import httpx
import pytest

from mira_common.config import DEV_UDP_KEY
from mira_common.control_auth import auth_headers


def free_ports(kinds: Sequence[int]) -> list[int]:
    """One free loopback port per socket kind, distinct: each stays bound until all are chosen."""
    with contextlib.ExitStack() as stack:
        sockets = [stack.enter_context(socket.socket(socket.AF_INET, kind)) for kind in kinds]
        for sock in sockets:
            sock.bind(("127.0.0.1", 0))
        return [sock.getsockname()[1] for sock in sockets]


def free_port(kind: int = socket.SOCK_STREAM) -> int:
    return free_ports([kind])[0]


def service_auth(service: str) -> dict[str, str]:
    """The handshake header a test's peer sends to `service` (the test stacks run on the development key)."""
    return auth_headers(DEV_UDP_KEY.encode(), service)


@dataclass
class Deployment:
    """Environment overrides that put every endpoint of one test's stack on its own free port."""

    env: dict[str, str]
    ports: dict[str, int]

    runs_dir: Path

    @classmethod
    def fresh(cls, runs_dir: Path) -> Deployment:
        names = ["cortex", "behavior", "rosco", "bridge", "sim"]
        udp = ["bridge_motion_udp", "bridge_state_udp", "sim_command_udp"]
        kinds = [socket.SOCK_STREAM] * len(names) + [socket.SOCK_DGRAM] * len(udp)
        ports = dict(zip(names + udp, free_ports(kinds), strict=True))
        env = {f"MIRA_SERVICES__{name.upper()}__PORT": str(port) for name, port in ports.items()}
        env["MIRA_TRACING__RUNS_DIR"] = str(runs_dir)
        return cls(env, ports, runs_dir)


class ServiceProcess:
    def __init__(self, name: str, deployment: Deployment, extra_env: dict[str, str] | None = None) -> None:
        env = dict(os.environ, PYTHONUNBUFFERED="1", **deployment.env, **(extra_env or {}))
        self.name = name
        self.url = f"http://127.0.0.1:{deployment.ports[name]}"
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "mira", name],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )

    def wait_healthy(self, timeout: float = 60.0) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                pytest.fail(f"{self.name} exited with {self.proc.returncode}:\n{self.proc.stdout.read()}")
            try:
                response = httpx.get(f"{self.url}/healthz", timeout=1.0)
                # Another process on this port (a port taken between choosing and binding) is not this service.
                if response.status_code == 200 and response.json().get("service") == self.name:
                    return
            except (httpx.HTTPError, ValueError):
                pass
            time.sleep(0.1)
        pytest.fail(f"{self.name} not healthy after {timeout} s")

    def stop(self) -> str:
        self.proc.terminate()
        try:
            out, _ = self.proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            out, _ = self.proc.communicate()
        return out


@pytest.fixture
def deployment(tmp_path: Path) -> Deployment:
    return Deployment.fresh(tmp_path / "runs")


@pytest.fixture
def start_service(deployment: Deployment) -> Iterator:
    started: list[ServiceProcess] = []

    def start(name: str, **extra_env: str) -> ServiceProcess:
        service = ServiceProcess(name, deployment, extra_env)
        started.append(service)
        service.wait_healthy()
        return service

    yield start
    for service in reversed(started):
        service.stop()
