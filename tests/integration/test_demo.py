"""`mira demo` (what `make demo` runs) end to end on its own ports."""

from __future__ import annotations

import json
import os
import subprocess
import sys

from tests.integration.conftest import Deployment


def test_demo_runs_and_reports_a_safe_barge_in(deployment: Deployment) -> None:
    env = dict(os.environ, PYTHONUNBUFFERED="1", **deployment.env)
    result = subprocess.run(
        [sys.executable, "-m", "mira_common.cli", "demo"], env=env, capture_output=True, text=True, timeout=180
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    [report_path] = deployment.runs_dir.glob("demo-*/robot_side.json")
    report = json.loads(report_path.read_text())
    assert report["greeting"].endswith("(completed)")
    assert report["frames_reaching_controller_after_abort"] == 0
    assert report["bridge"]["stale_rejected"] == report["frames_after_abort"]
    assert report["abort_to_halted_ms"] is not None and report["abort_to_halted_ms"] < 1000
    assert report["sim"]["self_contacts"] == 0
    assert "robot-side rehearsal" in result.stdout
