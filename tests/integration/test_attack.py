"""`mira bench attack` against a stack it starts: every probe of issue 32 fails to move the robot, freeze a
session, kill a task or lock a producer out."""

from __future__ import annotations

import pytest

from mira.bench.attack import format_report, run_bench
from mira.bench.attack_probes import EAVESDROPPING, IDLE, KILL, LIVE
from mira_common.config import load_config
from tests.integration.conftest import Deployment


async def test_every_attack_probe_passes_against_the_whole_stack(
    deployment: Deployment, monkeypatch: pytest.MonkeyPatch
) -> None:
    for name, value in deployment.env.items():  # the stack's ports, free ones
        monkeypatch.setenv(name, value)
    report = await run_bench(load_config(), running=False)
    assert [p["probe"] for p in report["probes"]] == [probe.name for probe in (*IDLE, EAVESDROPPING, *LIVE, KILL)]
    assert report["failed"] == report["skipped"] == 0, format_report(report)
