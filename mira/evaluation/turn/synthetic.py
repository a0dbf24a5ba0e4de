"""The synthetic half of the labelled set: each sentence spoken whole (complete) and cut between two words
(incomplete), by Piper's bundled voice and by espeak-ng, over a faint microphone noise floor.

A complete utterance is followed by silence that lasts: the speaker has finished. An incomplete one is a
speaker who stops to think mid-sentence and goes on after a hesitation of 200–1000 ms (spread evenly over the
set, so that some are shorter than the silence rule's 320 ms and none reach `turn.max_silence_ms`). The
synthesized audio is cached under runs/ (deterministic, so the cache only saves time).
"""

from __future__ import annotations

import hashlib
import json
import zlib
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from mira.evaluation.turn.pauses import Pause, samples
from mira.evaluation.turn.sentences import Sentence
from mira.evaluation.turn.speakers import EspeakSpeaker, PiperSpeaker, Spoken

ENGINES = ("piper", "espeak")
PIPER_LENGTH_SCALES = (1.0, 0.9, 1.15)  # > 1 is slower
ESPEAK_VOICES = (("en-us", 165, 50), ("en+m3", 150, 40), ("en-us+f2", 175, 60), ("en-gb-scotland", 160, 45))
HESITATION_MS = (200.0, 1000.0)
GOLDEN = 0.6180339887  # a golden-ratio sequence spreads hesitations evenly however many items there are
NOISE_DBFS = -60.0  # a quiet room through a microphone: digital silence never reaches a listener
END_DBFS = -50.0  # a complete utterance ends at its last 10 ms louder than this
FADE_MS = 10.0  # a cut fades out, not with a click
CACHE_VERSION = 2


@dataclass(frozen=True)
class Voice:
    engine: str
    name: str
    length_scale: float = 1.0  # piper
    rate_wpm: int = 0  # espeak
    pitch: int = 0  # espeak

    @classmethod
    def of(cls, engine: str, index: int) -> Voice:
        """The voice that speaks sentence `index`: the engine's voices in turn."""
        if engine == "piper":
            return cls("piper", "bundled", length_scale=PIPER_LENGTH_SCALES[index % len(PIPER_LENGTH_SCALES)])
        if engine == "espeak":
            name, rate, pitch = ESPEAK_VOICES[index % len(ESPEAK_VOICES)]
            return cls("espeak", name, rate_wpm=rate, pitch=pitch)
        raise ValueError(f"unknown TTS engine {engine!r} ({', '.join(ENGINES)})")

    def label(self) -> str:
        if self.engine == "piper":
            return f"piper x{self.length_scale:g}"
        return f"espeak {self.name} {self.rate_wpm} wpm"


class SpeechCache:
    """Spoken sentences on disk, keyed by voice and text; the engines start only on a miss."""

    def __init__(self, folder: Path) -> None:
        self._folder = folder
        self._speakers: dict[str, PiperSpeaker | EspeakSpeaker] = {}

    def _speaker(self, engine: str) -> PiperSpeaker | EspeakSpeaker:
        if engine not in self._speakers:
            self._speakers[engine] = PiperSpeaker() if engine == "piper" else EspeakSpeaker()
        return self._speakers[engine]

    def _synthesize(self, text: str, voice: Voice) -> Spoken:
        speaker = self._speaker(voice.engine)
        if isinstance(speaker, PiperSpeaker):
            return speaker.speak(text, voice.length_scale)
        return speaker.speak(text, voice.name, voice.rate_wpm, voice.pitch)

    def speak(self, text: str, voice: Voice) -> Spoken:
        key = json.dumps([CACHE_VERSION, asdict(voice), text], sort_keys=True)
        path = self._folder / f"{hashlib.sha1(key.encode()).hexdigest()[:16]}.npz"
        if path.is_file():
            with np.load(path) as stored:
                cuts = dict(zip(stored["words"].tolist(), stored["cuts_s"].tolist(), strict=True))
                return Spoken(stored["audio"], cuts)
        spoken = self._synthesize(text, voice)
        self._folder.mkdir(parents=True, exist_ok=True)
        words = np.array(sorted(spoken.cuts_s), dtype=np.int64)
        cuts = np.array([spoken.cuts_s[w] for w in words.tolist()], dtype=np.float64)
        np.savez(path.with_suffix(".tmp.npz"), audio=spoken.audio, words=words, cuts_s=cuts)
        path.with_suffix(".tmp.npz").replace(path)  # a run stopped half-way leaves no half-written entry
        return spoken


def _speech_end(audio: np.ndarray) -> int:
    frame = samples(10)
    frames = audio[: len(audio) // frame * frame].reshape(-1, frame)
    loud = np.flatnonzero(np.sqrt(np.mean(frames**2, axis=1)) > 10 ** (END_DBFS / 20))
    return int(loud[-1] + 1) * frame if loud.size else len(audio)


def _cut(audio: np.ndarray, at_s: float) -> np.ndarray:
    end = samples(at_s * 1000)
    speech = audio[:end].copy()
    fade = min(samples(FADE_MS), len(speech))
    speech[len(speech) - fade :] *= np.linspace(1.0, 0.0, fade, dtype=np.float32)
    return speech


def _pause(
    source: str, item: str, complete: bool, speech: np.ndarray, length_ms: float, silence_ms: float, words: str
) -> Pause:
    """The speech, then `silence_ms` of the noise floor alone: a listener never hears further into the pause."""
    audio = np.concatenate([speech, np.zeros(samples(silence_ms), dtype=np.float32)])
    rng = np.random.default_rng(zlib.crc32(item.encode()))
    audio += (10 ** (NOISE_DBFS / 20) * rng.standard_normal(len(audio))).astype(np.float32)
    return Pause(source, item, complete, audio, len(speech), length_ms, words)


def hesitation_ms(index: int) -> float:
    low, high = HESITATION_MS
    return low + (high - low) * ((0.5 + index * GOLDEN) % 1.0)


def synthetic_pauses(
    sentences: Sequence[Sentence],
    engines: Sequence[str],
    cache: Path,
    silence_ms: float,
    progress: Callable[[str], None] = lambda _: None,
) -> tuple[list[Pause], list[str]]:
    """Two pauses per sentence and engine (complete, incomplete), each with `silence_ms` of audio after the
    speech, and a note for each cut that was not offered."""
    speech = SpeechCache(cache)
    pauses: list[Pause] = []
    skipped: list[str] = []
    for engine in engines:
        for index, sentence in enumerate(sentences):
            voice = Voice.of(engine, index)
            item = f"{engine}-{index:02d}"
            progress(f"{item} ({voice.label()}): {sentence.text}")
            spoken = speech.speak(sentence.text, voice)
            words = sentence.words
            whole = spoken.audio[: _speech_end(spoken.audio)]
            pauses.append(_pause(engine, item, True, whole, float("inf"), silence_ms, " ".join(words[-4:])))
            at = spoken.cuts_s.get(sentence.cut_after)
            if at is None:
                skipped.append(f"{item}: {voice.label()} gives {words[sentence.cut_after]!r} no boundary of its own")
                continue
            cut = _cut(spoken.audio, at)
            kept = " ".join(words[: sentence.cut_after][-4:])
            pauses.append(_pause(engine, f"{item}-cut", False, cut, hesitation_ms(index), silence_ms, kept))
    return pauses, skipped
