"""`mira up`'s launcher with real child processes on loopback."""

from __future__ import annotations

import contextlib
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import httpx
import pytest

from tests.integration.conftest import Deployment, free_port

FAKE = Path(__file__).with_name("fake_service.py")


QUICK_RESTARTS = "RestartConfig(backoff_s=0.2, max_backoff_s=0.4, stable_after_s=30.0, max_crashes=3)"


def start_launcher(
    services: list[tuple[str, list[str]]], grace_s: float = 2.0, restart: str = QUICK_RESTARTS
) -> subprocess.Popen[str]:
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
        from mira_common.config import RestartConfig
        sys.exit(launch([{", ".join(specs)}], health_timeout_s=20, stop_grace_s={grace_s}, restart={restart}))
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


def test_a_dying_child_is_restarted_with_back_off_then_given_up_and_the_rest_stopped() -> None:
    proc = start_launcher([("steady", []), ("flaky", ["--exit-after", "1.0", "--status", "7"])])
    wait_for_line(proc, "all services up")
    out, _ = proc.communicate(timeout=20)
    assert proc.returncode == 1
    lines = out.splitlines()
    # Two quick crashes are restarted (0.2 s, then doubled), the third gives up; steady ran on throughout.
    assert "mira   | flaky exited (7); restarting in 0.2 s" in lines
    assert "mira   | flaky exited (7); restarting in 0.4 s" in lines
    assert sum(line.startswith("flaky  | fake service up") for line in lines) == 2  # after the first start
    assert "flaky exited (7) 3 times in a row" in out and "giving up, stopping the rest" in out
    assert "steady | fake service up" not in out  # never restarted
    assert out.index("giving up") < out.index("steady | fake service stopping on SIGTERM")


def test_ctrl_c_during_a_restart_back_off_stops_everything_within_the_grace() -> None:
    proc = start_launcher(
        [("steady", []), ("flaky", ["--exit-after", "1.0"])],
        restart="RestartConfig(backoff_s=30.0, max_backoff_s=30.0, max_crashes=6)",
    )
    wait_for_line(proc, "flaky exited (3); restarting in 30.0 s")
    started = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=10)
    assert proc.returncode == 0, out
    assert time.monotonic() - started < 5.0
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


def service_pid(launcher_pid: int, name: str) -> int:
    """The pid of the launcher's child running `mira NAME` (the launcher starts each in its own session)."""
    for stat in Path("/proc").glob("[0-9]*/stat"):
        with contextlib.suppress(OSError):
            ppid = int(stat.read_text().rsplit(")", 1)[1].split()[1])
            argv = (stat.parent / "cmdline").read_bytes().split(b"\0")
            if ppid == launcher_pid and argv[-3:-1] == [b"mira", name.encode()]:
                return int(stat.parent.name)
    pytest.fail(f"no `mira {name}` child of {launcher_pid}")


def test_mira_up_restarts_a_killed_service_and_the_others_keep_running(deployment: Deployment) -> None:
    import os

    env = dict(os.environ, PYTHONUNBUFFERED="1", **deployment.env)
    env.pop("MIRA_UDP__KEY", None)
    proc = subprocess.Popen(
        [sys.executable, "-m", "mira", "up", "--services", "sim,bridge"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        lines = wait_for_line(proc, "all services up", timeout=90)
        assert any("generated a per-deployment key" in line for line in lines)
        sim_url = f"http://127.0.0.1:{deployment.ports['sim']}/healthz"
        bridge_url = f"http://127.0.0.1:{deployment.ports['bridge']}/healthz"
        killed = service_pid(proc.pid, "bridge")
        os.kill(killed, signal.SIGKILL)
        deadline = time.monotonic() + 10.0
        back = False
        while time.monotonic() < deadline and not back:
            assert httpx.get(sim_url, timeout=1.0).status_code == 200  # the sim answers throughout
            with contextlib.suppress(httpx.HTTPError):
                back = httpx.get(bridge_url, timeout=1.0).status_code == 200
            time.sleep(0.1)
        assert back, "the bridge did not answer again within 10 s"
        assert service_pid(proc.pid, "bridge") != killed
        started = time.monotonic()
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=15)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, out
    assert time.monotonic() - started < 5.0
    assert "mira   | bridge exited (-9); restarting in 0.5 s" in out
