"""The real-speech half of the labelled set: the pauses of BEAT's monologue takes (a person talking freely for
a minute, `../shared/data/beat_sample/*.wav`), found by CORTEX's own VAD and labelled from the take's transcript.

A pause is a silence of at least 200 ms between two speech runs, with the VAD's thresholds (`vad.*`), so it
starts where CORTEX would start counting. Its label is heuristic: whisper (the bundled tiny.en, word
timestamps) transcribes the whole take, and a pause after a word that ends a sentence (".", "?", "!") is
complete, any other incomplete. Whisper punctuates by its own judgement of the speech — a person who pauses
after a finished clause and goes on with "and …" may get either — so these labels are noisier than the
synthetic ones. Every pause of a monologue is followed by more speech: its real length is known and finite.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from itertools import pairwise
from pathlib import Path

import numpy as np

from mira.evaluation.turn.pauses import SAMPLE_RATE_HZ, Pause, samples
from mira.evaluation.turn.words import Word, WordTimer
from mira_common.audio import read_wav, resample
from mira_common.config import VadConfig
from services.cortex.backends.vad import CHUNK_SAMPLES, SileroVad

MIN_PAUSE_MS = 200.0
CONTEXT_S = 8.0  # the speech kept before a pause: all that Smart Turn hears
SENTENCE_END = (".", "?", "!")
CHUNK_MS = CHUNK_SAMPLES * 1000 / SAMPLE_RATE_HZ
CACHE_VERSION = 1


def speech_runs(probabilities: Sequence[float], vad: VadConfig) -> list[tuple[int, int]]:
    """[start, end) chunk ranges of speech: opened at `start_threshold`, closed below `end_threshold`, and
    at least `min_speech_ms` long (a shorter blip does not split a pause)."""
    runs: list[tuple[int, int]] = []
    begin: int | None = None
    for index, probability in enumerate(probabilities):
        if begin is None and probability >= vad.start_threshold:
            begin = index
        elif begin is not None and probability < vad.end_threshold:
            runs.append((begin, index))
            begin = None
    if begin is not None:
        runs.append((begin, len(probabilities)))
    return [(start, end) for start, end in runs if (end - start) * CHUNK_MS >= vad.min_speech_ms]


def vad_pauses(audio: np.ndarray, vad: VadConfig, min_pause_ms: float) -> list[tuple[int, int]]:
    """[start, end) samples of every silence between two speech runs that lasts `min_pause_ms` or more."""
    detector = SileroVad()
    chunks = len(audio) // CHUNK_SAMPLES
    probabilities = [detector.probability(audio[i * CHUNK_SAMPLES : (i + 1) * CHUNK_SAMPLES]) for i in range(chunks)]
    runs = speech_runs(probabilities, vad)
    return [
        (before_end * CHUNK_SAMPLES, after_start * CHUNK_SAMPLES)
        for (_, before_end), (after_start, _) in pairwise(runs)
        if (after_start - before_end) * CHUNK_MS >= min_pause_ms
    ]


def word_before(words: Sequence[Word], time_s: float) -> int | None:
    """The index of the last word that is mostly spoken before `time_s` (whisper's boundaries are ±0.1 s)."""
    before = [index for index, word in enumerate(words) if word.midpoint_s < time_s]
    return before[-1] if before else None


def ends_sentence(word: Word) -> bool:
    return word.text.rstrip("\"'”’)").endswith(SENTENCE_END)


class TranscriptCache:
    """Each take's word timestamps on disk, keyed by the file's name and size; whisper loads only on a miss."""

    def __init__(self, folder: Path) -> None:
        self._folder = folder
        self._timer: WordTimer | None = None

    def words(self, take: Path, audio: np.ndarray) -> list[Word]:
        path = self._folder / f"{take.stem}-{take.stat().st_size}-v{CACHE_VERSION}.json"
        if path.is_file():
            return [Word(**word) for word in json.loads(path.read_text())]
        self._timer = self._timer or WordTimer()
        words = self._timer.words(audio)
        self._folder.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps([word.as_dict() for word in words]))
        return words


def beat_pauses(
    folder: Path,
    cache: Path,
    vad: VadConfig,
    min_pause_ms: float,
    progress: Callable[[str], None] = lambda _: None,
) -> list[Pause]:
    """Every labelled pause of every take in `folder`, in take order."""
    transcripts = TranscriptCache(cache)
    pauses: list[Pause] = []
    for take in sorted(folder.glob("*.wav")):
        progress(f"BEAT {take.name}")
        audio, rate = read_wav(take)
        audio = resample(audio, rate, SAMPLE_RATE_HZ)
        words = transcripts.words(take, audio)
        for start, end in vad_pauses(audio, vad, min_pause_ms):
            index = word_before(words, start / SAMPLE_RATE_HZ)
            if index is None:
                continue  # nothing said yet: not the end of anything
            first = max(0, start - samples(CONTEXT_S * 1000))
            pauses.append(
                Pause(
                    source="beat",
                    item=f"{take.stem}@{start / SAMPLE_RATE_HZ:.2f}s",
                    complete=ends_sentence(words[index]),
                    audio=audio[first:end],
                    start=start - first,
                    length_ms=(end - start) * 1000 / SAMPLE_RATE_HZ,
                    words=" ".join(word.text for word in words[max(0, index - 3) : index + 1]),
                )
            )
    return pauses
