"""The fitted-window whisper decode: as accurate as the 30 s window on real speech, faster, and never a loop."""

from __future__ import annotations

import statistics
import time

import numpy as np
import pytest

from mira_common.config import AsrConfig
from services.cortex.backends.asr import WhisperRecognizer, edit_distance, normalize_words
from services.cortex.backends.whisper_fit import SECONDS_PER_TIMESTAMP, FittedWindowDecoder
from tests.backends.test_asr import POCKETSPHINX_DATA, read_pcm_wav, recordings


@pytest.fixture(scope="module")
def recognizers() -> tuple[WhisperRecognizer, WhisperRecognizer]:
    return WhisperRecognizer(AsrConfig(window="fitted")), WhisperRecognizer(AsrConfig(window="full"))


@pytest.fixture(scope="module")
def decoder(recognizers: tuple[WhisperRecognizer, WhisperRecognizer]) -> FittedWindowDecoder:
    fitted, _ = recognizers
    assert fitted._fitted is not None
    return fitted._fitted


@pytest.mark.skipif(not POCKETSPHINX_DATA.is_dir(), reason=f"{POCKETSPHINX_DATA} is absent (pocketsphinx-testdata)")
def test_fitted_window_hears_what_the_full_window_hears_in_less_time(
    recognizers: tuple[WhisperRecognizer, WhisperRecognizer],
) -> None:
    fitted, full = recognizers
    differing = words = 0
    fitted_s: list[float] = []
    full_s: list[float] = []
    for path, _ in recordings():
        audio = read_pcm_wav(path)
        start = time.perf_counter()
        fast = fitted.transcribe(audio, final=True)
        fitted_s.append(time.perf_counter() - start)
        start = time.perf_counter()
        slow = full.transcribe(audio, final=True)
        full_s.append(time.perf_counter() - start)
        reference = normalize_words(slow)
        differing += edit_distance(reference, normalize_words(fast))
        words += len(reference)
    print(f"fitted vs full: {differing}/{words} words differ; median {statistics.median(fitted_s) * 1e3:.0f} ms "
          f"vs {statistics.median(full_s) * 1e3:.0f} ms")  # fmt: skip
    assert differing / words <= 0.1
    assert statistics.median(fitted_s) < statistics.median(full_s)


def test_segments_after_the_audio_are_dropped(decoder: FittedWindowDecoder) -> None:
    tokenizer = decoder._tokenizer
    words = tokenizer.encode(" hello there")
    first = tokenizer.timestamp_begin

    def at(seconds: float) -> int:
        return first + round(seconds / SECONDS_PER_TIMESTAMP)

    spoken = [at(0.0), *words, at(1.2)]
    assert decoder._spoken(spoken, audio_s=1.5) == words
    # The model repeats the words in the silent tail: that segment starts after the audio and goes.
    assert decoder._spoken([*spoken, at(1.6), *words, at(2.4), tokenizer.eot], audio_s=1.5) == words


def test_a_segment_never_closed_is_a_loop_and_not_trusted(decoder: FittedWindowDecoder) -> None:
    tokenizer = decoder._tokenizer
    five = tokenizer.encode(" five")
    assert decoder._spoken([tokenizer.timestamp_begin, *(five * 20)], audio_s=1.0) == []


def test_too_long_for_the_fitted_window_is_refused(decoder: FittedWindowDecoder) -> None:
    with pytest.raises(ValueError, match="longer than the fitted window"):
        decoder.transcribe(np.zeros(round((decoder.max_audio_s + 1) * 16_000), dtype=np.float32))
