"""The shared service shell: /healthz reflects the service's own health check; /metrics is Prometheus text."""

from __future__ import annotations

from fastapi.testclient import TestClient
from prometheus_client import CollectorRegistry, Counter

from mira_common.service import create_app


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
