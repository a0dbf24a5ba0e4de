"""The ASR scheduler on the input-audio clock: which decode runs next and what each result becomes."""

from __future__ import annotations

import numpy as np
import pytest

from services.cortex.listener import Transcribe
from services.cortex.transcription import (
    Count,
    EmitFinal,
    EmitPartial,
    PauseTranscript,
    ReportFailure,
    StartDecode,
    TranscriptionCommand,
    TranscriptionScheduler,
)


def request(utterance_id: int, voiced_until_s: float, final: bool = False) -> Transcribe:
    """A request for utterance `utterance_id`, voiced until `voiced_until_s` seconds of input audio."""
    return Transcribe(utterance_id, np.zeros(round(voiced_until_s * 16_000), np.float32), final, voiced_until_s)


def queued(scheduler: TranscriptionScheduler, *requests: Transcribe) -> TranscriptionScheduler:
    for item in requests:
        scheduler.requested(item)
    return scheduler


def alone(scheduler: TranscriptionScheduler, item: Transcribe, text: str) -> list[TranscriptionCommand]:
    """`item` reaches an idle decoder, is decoded at once and reads `text`: what that emits."""
    assert queued(scheduler, item).turn() == [StartDecode(item)]
    return scheduler.decoded(item, text)


def test_a_request_waits_for_the_decoders_turn_and_one_decode_runs_at_a_time() -> None:
    scheduler = TranscriptionScheduler()
    first, second = request(1, 0.5), request(1, 1.0)
    scheduler.requested(first)
    assert scheduler.turn() == [StartDecode(first)]
    scheduler.requested(second)
    assert scheduler.turn() == []  # the decoder is busy: the request waits
    assert scheduler.decoded(first, "hello") == [EmitPartial(1, "hello"), StartDecode(second)]
    assert scheduler.decoded(second, "hello there") == [EmitPartial(1, "hello there")]
    assert scheduler.turn() == []


def test_while_the_decoder_keeps_up_every_partial_is_decoded_in_order() -> None:
    scheduler = TranscriptionScheduler()
    emitted = []
    for step in range(1, 5):  # each 0.5 s partial decoded before the next arrives
        emitted += alone(scheduler, request(1, step * 0.5), f"words {step}")
    assert emitted == [EmitPartial(1, f"words {step}") for step in range(1, 5)]


def test_a_stale_partial_is_skipped_and_counted() -> None:
    scheduler = TranscriptionScheduler()
    running, stale, newest = request(1, 0.5), request(1, 1.0), request(1, 1.5)
    scheduler.requested(running)
    assert scheduler.turn() == [StartDecode(running)]
    queued(scheduler, stale, newest)  # two partials arrived during a slow decode: only the newest runs
    assert scheduler.decoded(running, "one") == [EmitPartial(1, "one"), Count("asr_stale_partial"), StartDecode(newest)]


def test_requests_that_arrive_together_are_judged_together() -> None:
    # A partial and the final queued before the decoder's turn: the partial is stale at once.
    scheduler = queued(TranscriptionScheduler(), request(1, 1.0), final := request(1, 1.2, final=True))
    assert scheduler.turn() == [Count("asr_stale_partial"), StartDecode(final)]


def test_another_utterances_request_does_not_make_a_partial_stale() -> None:
    scheduler = queued(TranscriptionScheduler(), first := request(1, 1.0), other := request(2, 0.3))
    assert scheduler.turn() == [StartDecode(first)]
    assert scheduler.decoded(first, "one") == [EmitPartial(1, "one"), StartDecode(other)]


def test_the_pause_decode_is_reused_for_the_final_when_nothing_was_voiced_since() -> None:
    scheduler = TranscriptionScheduler()
    assert alone(scheduler, request(1, 1.6), "turn on the lights") == [EmitPartial(1, "turn on the lights")]
    final = request(1, 1.6, final=True)  # 320 ms of silence later: more audio, but no more voice
    assert queued(scheduler, final).turn() == [Count("asr_final_from_pause"), EmitFinal(final, "turn on the lights")]


def test_a_silent_pause_decode_is_reused_as_an_empty_final() -> None:
    scheduler = TranscriptionScheduler()
    assert alone(scheduler, request(1, 0.4), "") == []  # a partial without words is not emitted
    final = request(1, 0.4, final=True)
    assert queued(scheduler, final).turn() == [Count("asr_final_from_pause"), EmitFinal(final, "")]


def test_a_final_is_decoded_when_the_voice_went_on_after_the_pause() -> None:
    scheduler = TranscriptionScheduler()
    alone(scheduler, request(1, 1.0), "turn on")
    final = request(1, 1.8, final=True)
    assert alone(scheduler, final, "turn on the lights") == [EmitFinal(final, "turn on the lights")]


def test_a_segment_that_ends_during_the_pause_decode_reuses_it() -> None:
    scheduler = TranscriptionScheduler()
    pause, final = request(1, 1.6), request(1, 1.6, final=True)
    scheduler.requested(pause)
    assert scheduler.turn() == [StartDecode(pause)]
    scheduler.requested(final)  # the segment closed while the pause's decode was still running
    assert scheduler.turn() == []
    assert scheduler.decoded(pause, "good night") == [
        EmitPartial(1, "good night"),
        Count("asr_final_from_pause"),
        EmitFinal(final, "good night"),
    ]


def test_a_segment_that_ends_during_an_earlier_decode_skips_the_pause_and_decodes_the_final() -> None:
    scheduler = TranscriptionScheduler()
    early, pause, final = request(1, 0.5), request(1, 1.6), request(1, 1.6, final=True)
    scheduler.requested(early)
    scheduler.turn()
    queued(scheduler, pause, final)
    assert scheduler.decoded(early, "good") == [EmitPartial(1, "good"), Count("asr_stale_partial"), StartDecode(final)]
    assert scheduler.decoded(final, "good night") == [EmitFinal(final, "good night")]


def test_only_the_utterances_own_last_decode_is_reused() -> None:
    scheduler = TranscriptionScheduler()
    alone(scheduler, request(1, 2.0), "first")
    other_final = request(2, 2.0, final=True)  # another utterance at the same audio position
    assert queued(scheduler, other_final).turn() == [StartDecode(other_final)]


def test_the_reused_decode_is_the_latest_one() -> None:
    scheduler = TranscriptionScheduler()
    alone(scheduler, request(1, 1.0), "paused")
    alone(scheduler, request(1, 1.5), "resumed")
    final = request(1, 1.0, final=True)  # matches the older decode only: decoded afresh
    assert queued(scheduler, final).turn() == [StartDecode(final)]


def test_after_the_final_the_utterance_is_forgotten() -> None:
    scheduler = TranscriptionScheduler()
    alone(scheduler, request(1, 1.0), "yes")
    final = request(1, 1.0, final=True)
    assert queued(scheduler, final).turn() == [Count("asr_final_from_pause"), EmitFinal(final, "yes")]
    again = request(1, 1.0, final=True)  # nothing of utterance 1 is remembered to reuse
    assert queued(scheduler, again).turn() == [StartDecode(again)]


def test_a_failed_partial_is_reported_and_not_remembered() -> None:
    scheduler = TranscriptionScheduler()
    pause, final = request(1, 1.0), request(1, 1.0, final=True)
    scheduler.requested(pause)
    scheduler.turn()
    scheduler.requested(final)
    assert scheduler.failed(pause, "RuntimeError: boom") == [ReportFailure("RuntimeError: boom"), StartDecode(final)]


def test_a_failed_final_still_ends_the_utterance_with_no_words() -> None:
    scheduler = TranscriptionScheduler()
    final, next_one = request(1, 1.0, final=True), request(2, 0.5)
    scheduler.requested(final)
    scheduler.turn()
    scheduler.requested(next_one)
    assert scheduler.failed(final, "OSError: gone") == [
        ReportFailure("OSError: gone"),
        EmitFinal(final, ""),
        StartDecode(next_one),
    ]


def test_a_result_for_a_decode_that_is_not_running_is_refused() -> None:
    scheduler = TranscriptionScheduler()
    running = request(1, 0.5)
    scheduler.requested(running)
    scheduler.turn()
    with pytest.raises(ValueError, match="utterance 2"):
        scheduler.decoded(request(2, 0.5), "what")
    with pytest.raises(ValueError):
        scheduler.failed(request(1, 0.5), "a copy is not the running request")
    assert scheduler.decoded(running, "ok") == [EmitPartial(1, "ok")]
    with pytest.raises(ValueError):
        scheduler.decoded(running, "twice")


# --- the pause's transcript for the end-of-turn rule ---------------------------------------------------------


def test_the_pause_transcript_is_given_at_once_when_its_decode_is_done() -> None:
    scheduler = TranscriptionScheduler()
    alone(scheduler, request(1, 1.6), "Tell me about Mars.")
    assert scheduler.judge(1, 1.6) == [PauseTranscript(1, 1.6, "Tell me about Mars.")]


def test_the_pause_transcript_is_given_when_its_decode_ends() -> None:
    scheduler = TranscriptionScheduler()
    pause = request(1, 1.6)
    assert queued(scheduler, pause).turn() == [StartDecode(pause)]
    assert scheduler.judge(1, 1.6) == []  # asked while the pause's decode runs
    assert scheduler.decoded(pause, "Tell me about") == [
        EmitPartial(1, "Tell me about"),
        PauseTranscript(1, 1.6, "Tell me about"),
    ]


def test_a_pause_the_person_spoke_on_from_is_never_answered() -> None:
    scheduler = TranscriptionScheduler()
    alone(scheduler, request(1, 1.0), "Tell me")
    assert scheduler.judge(1, 1.6) == []  # no decode voiced as far as this pause yet
    later = request(1, 2.4)  # the voice went on: the pause's own decode was skipped as stale
    assert PauseTranscript not in {type(c) for c in alone(scheduler, later, "Tell me about Mars")}
    final = request(1, 2.4, final=True)
    queued(scheduler, final).turn()
    assert scheduler.judge(1, 2.4) == []  # the utterance is over: nothing is awaited any more
