"""`mira demo` (what `make demo` runs): the whole embedded stack and the scripted conversation, on its own ports."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import numpy as np

from tests.integration.conftest import Deployment


def test_demo_holds_the_scripted_conversation_and_writes_its_report(deployment: Deployment) -> None:
    env = dict(os.environ, PYTHONUNBUFFERED="1", **deployment.env)
    result = subprocess.run(
        [sys.executable, "-m", "mira", "demo"], env=env, capture_output=True, text=True, timeout=900
    )
    [folder] = deployment.runs_dir.glob("demo-*")
    turns = json.loads((folder / "turns.json").read_text())
    failed = {t["turn"]["name"]: [c["what"] for c in t["checks"] if not c["ok"]] for t in turns if not t["ok"]}
    assert result.returncode == 0 and not failed, f"{failed}\n{result.stdout[-4000:]}"
    names = [t["turn"]["name"] for t in turns]
    assert names[:3] == ["greeting", "open question", "objection"] and names[-1] == "stop command"
    assert "Interruption preemption" in result.stdout and "Audio–motion sync offset" in result.stdout
    for label in ("Voice-to-voice", "Voice-to-motion"):  # what a person feels, per answered turn
        [row] = [line for line in result.stdout.splitlines() if line.startswith(label)]
        assert int(re.split(r"\s{2,}", row)[2]) > 0, row
    report = (folder / "report.html").read_text()
    assert report.count("<svg") >= 3 and "scripted turns behaved as described" in report
    assert '<video controls preload="metadata" width="640" src="session.mp4">' in report
    state = np.load(folder / "sim_state.npz")
    assert len(state["t"]) > 100 and np.isfinite(state["q"]).all()
    # The replies as heard, on the state stream's clock: speech fills some of the session, not all of it.
    speaking = np.abs(state["audio"]) > 1e-3
    assert len(state["audio"]) == round((state["t"][-1] - state["t"][0]) * state["audio_rate"])
    assert 0.1 < speaking.mean() < 0.9
    assert (folder / "session.mp4").stat().st_size > 10_000
    assert any((folder / "traces").glob("*.jsonl"))
