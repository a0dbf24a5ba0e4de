"""The shared service shell: /healthz reflects the service's own health check; /metrics is Prometheus text."""

from __future__ import annotations

import asyncio
import struct

import pytest
from fastapi.testclient import TestClient
from prometheus_client import CollectorRegistry, Counter

from mira_common.config import RestartConfig
from mira_common.service import Supervisor, TaskMetrics, TaskPolicy, create_app


def test_healthz_and_metrics() -> None:
    registry = CollectorRegistry()
    rejected = Counter("mira_test_rejected", "datagrams rejected", ["reason"], registry=registry)
    rejected.labels(reason="bad_tag").inc(3)
    state = {"healthy": True, "sessions": 1}
    client = TestClient(create_app("demo", registry, health=lambda: dict(state)))

    response = client.get("/healthz")
    assert response.status_code == 200
    assert response.json()["service"] == "demo" and response.json()["sessions"] == 1

    state["healthy"] = False
    assert client.get("/healthz").status_code == 503

    metrics = client.get("/metrics")
    assert metrics.status_code == 200
    assert 'mira_test_rejected_total{reason="bad_tag"} 3.0' in metrics.text


# --- supervised tasks (issue 32) --------------------------------------------------------------------

QUICK = RestartConfig(backoff_s=0.001, max_backoff_s=0.004, stable_after_s=60, max_crashes=3)


def crashes(registry: CollectorRegistry, task: str) -> float:
    return registry.get_sample_value("mira_task_crashes_total", {"task": task}) or 0.0


async def test_a_crashing_task_is_logged_counted_and_restarted(caplog: pytest.LogCaptureFixture) -> None:
    registry = CollectorRegistry()
    supervisor = Supervisor(TaskMetrics(registry), QUICK)
    runs: list[int] = []
    recovered: list[str] = []
    healthy = asyncio.Event()

    async def flaky() -> None:
        runs.append(len(runs))
        if len(runs) <= 2:
            raise struct.error("argument out of range")
        healthy.set()
        await asyncio.Event().wait()

    supervisor.spawn("flaky", flaky, TaskPolicy.RESTART, on_crash=lambda exc: recovered.append(type(exc).__name__))
    await asyncio.wait_for(healthy.wait(), 2)
    assert len(runs) == 3 and recovered == ["error", "error"]
    assert crashes(registry, "flaky") == 2
    assert registry.get_sample_value("mira_task_restarts_total", {"task": "flaky"}) == 2
    assert "task flaky crashed" in caplog.text and "argument out of range" in caplog.text
    assert supervisor.health()["healthy"] is True
    await supervisor.stop()
    assert supervisor.tasks == {}


async def test_a_task_that_keeps_crashing_turns_health_503_with_the_reason() -> None:
    registry = CollectorRegistry()
    supervisor = Supervisor(TaskMetrics(registry), QUICK)

    async def broken() -> None:
        raise OverflowError("cannot convert float infinity to integer")

    supervisor.spawn("broken", broken, TaskPolicy.RESTART)
    for _ in range(200):
        if not supervisor.health()["healthy"]:
            break
        await asyncio.sleep(0.005)
    assert crashes(registry, "broken") == QUICK.max_crashes
    client = TestClient(create_app("demo", registry, health=supervisor.health))
    response = client.get("/healthz")
    assert response.status_code == 503
    assert "OverflowError" in response.json()["failed_tasks"]["broken"]
    await supervisor.stop()


async def test_a_fatal_task_fails_health_at_its_first_crash_and_is_not_restarted() -> None:
    supervisor = Supervisor(TaskMetrics(CollectorRegistry()), QUICK)
    runs: list[int] = []

    async def control_loop() -> None:
        runs.append(1)
        raise RuntimeError("tick failed")

    supervisor.spawn("loop", control_loop, TaskPolicy.FATAL)
    await asyncio.sleep(0.05)
    assert runs == [1]
    health = supervisor.health()
    assert health["healthy"] is False and "RuntimeError: tick failed" in health["failed_tasks"]["loop"]
    await supervisor.stop()


async def test_a_task_that_returns_is_a_failure_too() -> None:
    supervisor = Supervisor(TaskMetrics(CollectorRegistry()), QUICK)

    async def done() -> None:
        return

    supervisor.spawn("done", done, TaskPolicy.FATAL)
    await asyncio.sleep(0.05)
    assert "returned" in supervisor.health()["failed_tasks"]["done"]
    await supervisor.stop()


def test_a_guarded_callback_counts_and_logs_its_exception_and_keeps_serving(caplog: pytest.LogCaptureFixture) -> None:
    registry = CollectorRegistry()
    supervisor = Supervisor(TaskMetrics(registry), QUICK)
    seen: list[bytes] = []

    def on_datagram(data: bytes) -> None:
        if data == b"bad":
            raise struct.error("argument out of range")
        seen.append(data)

    guarded = supervisor.guard("motion-udp", on_datagram)
    for data in (b"one", b"bad", b"two"):
        guarded(data)
    assert seen == [b"one", b"two"]
    assert crashes(registry, "motion-udp") == 1
    assert "motion-udp failed" in caplog.text
