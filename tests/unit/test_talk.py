"""`mira talk --mic` without a sound device says why and stops, instead of hanging or crashing."""

from __future__ import annotations

import pytest

from mira.cli import main
from mira.talk import microphone_problem


def test_the_microphone_without_a_sound_device(capsys: pytest.CaptureFixture[str]) -> None:
    problem = microphone_problem()
    if problem is None:
        pytest.skip("this machine has a microphone")
    assert main(["talk", "--mic"]) == 2
    assert "--wav" in capsys.readouterr().out
