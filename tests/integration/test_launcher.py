"""`mira up`'s launcher with real child processes on loopback."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from tests.integration.conftest import Deployment, free_port

FAKE = Path(__file__).with_name("fake_service.py")


def start_launcher(services: list[tuple[str, list[str]]], grace_s: float = 2.0) -> subprocess.Popen[str]:
    """Run a launcher over fake services in its own process, as `mira up` would."""
    specs = []
    for name, extra in services:
        port = free_port()
        argv = [sys.executable, str(FAKE), "--port", str(port), *extra]
        specs.append(f"ServiceProcess({name!r}, {tuple(argv)!r}, 'http://127.0.0.1:{port}/healthz')")
    script = textwrap.dedent(
        f"""
        import sys
        from mira.launcher import ServiceProcess, launch
        sys.exit(launch([{", ".join(specs)}], health_timeout_s=20, stop_grace_s={grace_s}))
        """
    )
    return subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def wait_for_line(proc: subprocess.Popen[str], needle: str, timeout: float = 30.0) -> list[str]:
    lines: list[str] = []
    deadline = time.monotonic() + timeout
    assert proc.stdout is not None
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line.rstrip())
        if needle in line:
            return lines
    pytest.fail(f"never saw {needle!r}; output so far:\n" + "\n".join(lines))


def test_starts_all_prefixes_logs_and_stops_on_ctrl_c() -> None:
    proc = start_launcher([("alpha", []), ("beta", [])])
    lines = wait_for_line(proc, "all services up")
    assert any(line.startswith("alpha | fake service up") for line in lines)
    assert any(line.startswith("beta  | fake service up") for line in lines)
    started = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=10)
    assert proc.returncode == 0, out
    assert time.monotonic() - started < 5.0
    assert "alpha | fake service stopping on SIGTERM" in out
    assert "beta  | fake service stopping on SIGTERM" in out


def test_a_dying_child_is_reported_and_the_rest_are_stopped() -> None:
    proc = start_launcher([("steady", []), ("flaky", ["--exit-after", "1.5", "--status", "7"])])
    wait_for_line(proc, "all services up")
    out, _ = proc.communicate(timeout=15)
    assert proc.returncode == 1
    assert "flaky exited unexpectedly with status 7" in out
    assert "steady | fake service stopping on SIGTERM" in out


def test_a_child_ignoring_sigterm_is_killed_within_the_grace() -> None:
    proc = start_launcher([("stubborn", ["--ignore-sigterm"])], grace_s=1.0)
    wait_for_line(proc, "all services up")
    started = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    out, _ = proc.communicate(timeout=10)
    assert proc.returncode == 0
    assert "stubborn did not stop within 1 s; killing it" in out
    assert time.monotonic() - started < 5.0


def test_a_child_that_dies_during_start_up_fails_the_launch() -> None:
    proc = start_launcher([("broken", ["--crash-on-start", "--status", "2"]), ("never", [])])
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 1
    assert "broken exited with status 2 during start-up" in out
    assert "never |" not in out  # later services are not started


def test_mira_up_starts_and_stops_the_built_stack(deployment: Deployment) -> None:
    import os

    env = dict(os.environ, PYTHONUNBUFFERED="1", **deployment.env)
    proc = subprocess.Popen(
        [sys.executable, "-m", "mira", "up", "--services", "sim,bridge"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    lines = wait_for_line(proc, "all services up", timeout=90)
    assert any(f"bridge ready at http://127.0.0.1:{deployment.ports['bridge']}" in line for line in lines)
    started = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=15)
    assert proc.returncode == 0, out
    assert time.monotonic() - started < 5.0
