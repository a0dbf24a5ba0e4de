"""How `mira bench room` counts (mira/bench/room.py `tally`): speech and stops placed on the microphone's clock."""

from __future__ import annotations

from mira.bench.room import Line, tally

RATE = 16_000
FRAME = 320
SENT_S = [100.0 + (k + 1) * 0.02 for k in range(3000)]  # 60 s of microphone frames, one every 20 ms


def at(seconds: float) -> int:
    return round(seconds * RATE)


def vad(t: float, mic_s: float) -> tuple[float, dict]:
    return t, {"type": "vad", "state": "speech_started", "at_ms": mic_s * 1000}


def test_a_barge_in_a_filler_and_the_robots_own_echo_are_told_apart() -> None:
    lines = [
        Line("question", "Tell me about the moon.", at(1.0), at(2.5), None),
        Line("filler", "Mhm.", at(8.0), at(8.4), 1),
        Line("barge_in", "No, wait, that is not what I asked about.", at(12.0), at(14.0), 1),
    ]
    events = [
        vad(101.2, 1.05),  # the question
        (103.6, {"type": "decision", "decision": "REPLY"}),
        (103.6, {"type": "response_start", "response_id": 1, "continuation": False}),
        vad(106.1, 6.0),  # nobody spoke at 6 s: the robot's echo ...
        (106.5, {"type": "tts_stop", "response_id": 1}),  # ... stopped it: a self-interruption
        (107.0, {"type": "decision", "decision": "INTERRUPT_AND_REPLY"}),  # ... and it answered itself
        vad(108.2, 8.05),  # the filler: heard, but it stopped nothing
        vad(112.2, 12.1),
        (112.52, {"type": "tts_stop", "response_id": 1}),  # 500 ms after the barge-in's first frame was sent
    ]
    counts = tally(lines, events, SENT_S, FRAME, RATE, margin_s=0.4, detect_within_s=2.0)
    assert counts["self_interruptions"] == 1 and counts["echo_replies"] == 1 and counts["false_speech"] == 1
    assert counts["detected"] == 1 and counts["missed"] == 0
    assert abs(counts["latency_p50_ms"] - 500.0) < 1.0
    assert counts["fillers"] == 1 and counts["filler_stops"] == 0


def test_a_barge_in_whose_reply_went_on_is_missed_and_a_stop_during_a_filler_is_counted() -> None:
    lines = [Line("filler", "Um.", at(3.0), at(3.3), 4), Line("barge_in", "Stop.", at(9.0), at(9.4), 4)]
    events = [vad(103.1, 3.0), (103.7, {"type": "tts_stop", "response_id": 4}), vad(109.1, 9.05)]
    counts = tally(lines, events, SENT_S, FRAME, RATE, margin_s=0.4, detect_within_s=2.0)
    assert counts["filler_stops"] == 1 and counts["self_interruptions"] == 0
    assert counts["detected"] == 0 and counts["missed"] == 1 and counts["latency_p50_ms"] is None
