"""The `mira` command's machine-readable output and its refusals."""

from __future__ import annotations

import json

import pytest

from mira.cli import main


def test_doctor_json_is_the_last_line(capsys: pytest.CaptureFixture[str]) -> None:
    status = main(["doctor", "--json"])
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert status == (0 if summary["ok"] else 1)
    names = {check["name"] for check in summary["checks"]}
    assert {"config", "python", "robot model", "behavior library", "port sim", "udp key"} <= names
    robot = next(check for check in summary["checks"] if check["name"] == "robot model")
    assert robot["status"] == "ok" and "nq=32" in robot["detail"]


def test_up_refuses_services_that_are_not_built(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["up", "--services", "sim,teleporter"]) == 2
    assert "not built yet: teleporter" in capsys.readouterr().out


def test_eval_rosco_without_a_corpus_says_how_to_build_one(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["eval", "rosco", "--data", str(tmp_path / "none")]) == 2
    assert "mira data synth --hours H --out" in capsys.readouterr().err
