"""A prosodic vocal-affect estimate for the dialogue prompt: a heuristic, not an emotion recognizer.

What it measures is solid signal processing: the pitch of the voiced frames (YIN on 40 ms frames, 60–400 Hz),
their pitch variability in semitones, their RMS level in dBFS, and the speaking rate (transcript words per
second of speech). What it infers from those is a rule of thumb from the speech-prosody literature: louder,
higher, more varied and faster speech than the speaker's own norm means higher arousal. Everything is
compared against running per-session norms (one estimator per session), so a naturally high or loud voice
is not read as excited once a few utterances have been heard; until then, level cues count less and
confidence stays low.

Valence (pleasant vs unpleasant) is barely recoverable from prosody, so it gets two small documented
contributions: lively intonation leans positive and monotone leans negative (at most ±0.3), and a tiny
lexical cue list in the transcript (`POSITIVE_WORDS`, `NEGATIVE_WORDS`, a cue flipped by a directly
preceding "not"/"never"/"…n't") contributes at most ±0.7. When the cues disagree, or the audio is short,
confidence drops; it never exceeds `MAX_CONFIDENCE`.

Labels, by arousal (high ≥ 0.35, low ≤ -0.35) and valence (positive ≥ 0.3, negative ≤ -0.3; for high
arousal, positive already from 0.1):

| arousal \\ valence | negative | neither | positive |
|---|---|---|---|
| high | upset | tense | excited |
| mid | annoyed | neutral | pleased |
| low | sad | calm | calm |
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from mira_common.config import AffectConfig

SAMPLE_RATE_HZ = 16_000
FRAME_MS = 40.0
HOP_MS = 10.0
MIN_PITCH_HZ = 60.0
MAX_PITCH_HZ = 400.0
LABELS = ("excited", "tense", "upset", "pleased", "neutral", "annoyed", "calm", "sad")
MAX_CONFIDENCE = 0.8

POSITIVE_WORDS = frozenset({
    "thanks", "thank", "great", "good", "nice", "love", "awesome", "wonderful", "perfect", "cool", "yay",
    "amazing", "happy", "glad", "fantastic", "excellent", "brilliant", "fun", "beautiful", "lovely",
})  # fmt: skip
NEGATIVE_WORDS = frozenset({
    "no", "wrong", "annoying", "annoyed", "bad", "hate", "terrible", "awful", "stupid", "angry", "sad", "upset",
    "useless", "horrible", "worst", "ugh", "sorry", "tired", "boring", "broken",
})  # fmt: skip
_NEGATORS = frozenset({"not", "never"})
_WORD = re.compile(r"[a-z0-9]+(?:'[a-z]+)?")

_FRAME = round(SAMPLE_RATE_HZ * FRAME_MS / 1000)
_HOP = round(SAMPLE_RATE_HZ * HOP_MS / 1000)
_MIN_LAG = int(SAMPLE_RATE_HZ / MAX_PITCH_HZ)
_MAX_LAG = int(np.ceil(SAMPLE_RATE_HZ / MIN_PITCH_HZ))
_WINDOW = _FRAME - _MAX_LAG  # YIN's integration window: every lag compares this many samples
_FFT = 1 << int(np.ceil(np.log2(_FRAME + _WINDOW)))
_YIN_THRESHOLD = 0.15  # first dip below this is the period (avoids octave-low errors)
_APERIODICITY = 0.35  # a frame whose best dip stays above this is not voiced
_SILENCE_DBFS = -55.0
_DYNAMIC_RANGE_DB = 30.0  # frames this far below the utterance's loud frames are pauses or breath

# (weight in arousal, unit of one "deviation"): energy in dB, pitch level and variability in semitones,
# rate as a log ratio. Level cues (energy depends on the microphone too) are gated by calibration.
_ENERGY = (0.4, 6.0)
_PITCH = (0.3, 3.0)
_VARIABILITY = (0.3, 1.5)
_RATE = (0.2, float(np.log(1.3)))
_CALIBRATION_UTTERANCES = 2.0  # level cues count n/(n+2) after n utterances of this session
_MIN_ALPHA = 0.1  # the norms become an exponential average over about the last 10 utterances


@dataclass(frozen=True)
class AffectEstimate:
    """One utterance's affect and the measurements behind it, so a prompt or a trace can show its evidence.

    arousal and valence lie in [-1, 1]; confidence in [0, MAX_CONFIDENCE]; energy is the voiced frames'
    RMS in dB relative to 1.0; the speaking rate is None without transcript words.
    """

    arousal: float
    valence: float
    label: str
    confidence: float
    median_pitch_hz: float
    pitch_variability_st: float
    energy_dbfs: float
    speaking_rate_wps: float | None

    def describe(self) -> str:
        """A short phrase for the dialogue prompt."""
        return (
            f"{self.label} (arousal {self.arousal:.1f}, valence {self.valence:.1f}, confidence {self.confidence:.1f})"
        )


@dataclass(frozen=True)
class ProsodicFeatures:
    """What `measure` hears in one utterance, before any comparison with the speaker's norms."""

    median_pitch_hz: float
    pitch_variability_st: float
    energy_dbfs: float
    speaking_rate_wps: float | None
    voiced_s: float


class _RunningNorm:
    """A speaker's norm for one feature: the mean so far, then an exponential average that follows drift.

    `prior_weight` pseudo-utterances of `prior` (a population norm) come first; with 0 the first
    utterance sets the norm.
    """

    def __init__(self, prior: float, prior_weight: float) -> None:
        self.value = prior
        self._weight = prior_weight

    def update(self, x: float) -> None:
        self._weight += 1.0
        self.value += max(1.0 / self._weight, _MIN_ALPHA) * (x - self.value)


def _semitones(hz: np.ndarray | float) -> np.ndarray:
    return 12.0 * np.log2(np.asarray(hz, dtype=np.float64) / 100.0)


def _cmndf(frames: np.ndarray) -> np.ndarray:
    """YIN's cumulative mean normalized difference d'(τ), τ = 0…_MAX_LAG, for each row of `frames`."""
    head = np.fft.rfft(frames[:, :_WINDOW], _FFT)
    whole = np.fft.rfft(frames, _FFT)
    correlation = np.fft.irfft(np.conj(head) * whole, _FFT)[:, : _MAX_LAG + 1]
    squares = np.concatenate([np.zeros((len(frames), 1)), np.cumsum(frames**2, axis=1)], axis=1)
    lags = np.arange(_MAX_LAG + 1)
    energy_at_lag = squares[:, lags + _WINDOW] - squares[:, lags]
    difference = np.maximum(squares[:, [_WINDOW]] + energy_at_lag - 2.0 * correlation, 0.0)
    cumulative = np.cumsum(difference[:, 1:], axis=1)
    normalized = np.ones_like(difference)
    normalized[:, 1:] = difference[:, 1:] * lags[1:] / np.maximum(cumulative, 1e-12)
    return normalized


def _period(curve: np.ndarray) -> tuple[float, float]:
    """(period in samples with parabolic refinement, its d') from one d' curve; the first dip wins."""
    below = np.flatnonzero(curve[_MIN_LAG : _MAX_LAG + 1] < _YIN_THRESHOLD)
    if below.size:
        lag = _MIN_LAG + int(below[0])
        while lag < _MAX_LAG and curve[lag + 1] < curve[lag]:
            lag += 1
    else:
        lag = _MIN_LAG + int(np.argmin(curve[_MIN_LAG : _MAX_LAG + 1]))
    if _MIN_LAG < lag < _MAX_LAG:
        left, mid, right = curve[lag - 1 : lag + 2]
        bend = left - 2.0 * mid + right
        if bend > 0:
            return lag + 0.5 * (left - right) / bend, float(mid)
    return float(lag), float(curve[lag])


def measure(audio: np.ndarray, transcript: str) -> ProsodicFeatures | None:
    """Pitch, variability, level and rate of one utterance (16 kHz float32); None when nothing is voiced."""
    audio = np.asarray(audio, dtype=np.float64)
    if len(audio) < _FRAME:
        return None
    frames = np.lib.stride_tricks.sliding_window_view(audio, _FRAME)[::_HOP]
    frames = frames - frames.mean(axis=1, keepdims=True)
    power = np.mean(frames**2, axis=1)
    level_db = 10.0 * np.log10(np.maximum(power, 1e-12))
    active = level_db > max(_SILENCE_DBFS, float(np.percentile(level_db, 95)) - _DYNAMIC_RANGE_DB)
    if not active.any():
        return None
    candidates = np.flatnonzero(active)
    curves = _cmndf(frames[candidates])
    periods = [_period(curve) for curve in curves]
    voiced = np.array([dip < _APERIODICITY for _, dip in periods])
    if not voiced.any():
        return None
    voiced_frames = candidates[voiced]
    pitch = SAMPLE_RATE_HZ / np.array([lag for (lag, _), ok in zip(periods, voiced, strict=True) if ok])
    semitones = _semitones(pitch)
    median_st = float(np.median(semitones))
    # Octave slips would dominate a plain deviation; keep the frames within an octave of the median.
    semitones = semitones[np.abs(semitones - median_st) <= 12.0]
    words = len(_WORD.findall(transcript.lower()))
    span_s = (candidates[-1] - candidates[0]) * HOP_MS / 1000.0 + FRAME_MS / 1000.0
    return ProsodicFeatures(
        median_pitch_hz=float(100.0 * 2.0 ** (median_st / 12.0)),
        pitch_variability_st=float(np.std(semitones)),
        energy_dbfs=float(10.0 * np.log10(max(float(np.mean(power[voiced_frames])), 1e-12))),
        speaking_rate_wps=float(words / span_s) if words else None,
        voiced_s=len(voiced_frames) * HOP_MS / 1000.0,
    )


def lexical_valence(transcript: str) -> float:
    """(positive − negative cue words) / (their count + 1), a cue flipped by a directly preceding negator."""
    words = _WORD.findall(transcript.lower())
    score, cues = 0, 0
    for i, word in enumerate(words):
        sign = (word in POSITIVE_WORDS) - (word in NEGATIVE_WORDS)
        if not sign:
            continue
        if i > 0 and (words[i - 1] in _NEGATORS or words[i - 1].endswith("n't")):
            sign = -sign
        score, cues = score + sign, cues + 1
    return score / (cues + 1)


def _label(arousal: float, valence: float) -> str:
    if arousal >= 0.35:
        return "excited" if valence >= 0.1 else "upset" if valence <= -0.3 else "tense"
    if arousal <= -0.35:
        return "sad" if valence <= -0.3 else "calm"
    return "pleased" if valence >= 0.3 else "annoyed" if valence <= -0.3 else "neutral"


class AffectEstimator:
    """Arousal and valence of each utterance against this session's running norms (one instance per session)."""

    def __init__(self, config: AffectConfig) -> None:
        self._min_voiced_s = config.min_voiced_ms / 1000.0
        self._utterances = 0
        # Pitch and level have no useful population norm (voices and microphones differ): the first
        # utterance sets them. Variability and rate start from typical conversational values.
        self._pitch = _RunningNorm(0.0, 0.0)
        self._energy = _RunningNorm(0.0, 0.0)
        self._variability = _RunningNorm(2.0, 2.0)
        self._rate = _RunningNorm(float(np.log(2.5)), 2.0)

    def estimate(self, audio: np.ndarray, transcript: str) -> AffectEstimate | None:
        """The utterance's affect (16 kHz float32 mono), then the norms learn from it; None if too little voice."""
        features = measure(audio, transcript)
        if features is None or features.voiced_s < self._min_voiced_s:
            return None
        calibration = self._utterances / (self._utterances + _CALIBRATION_UTTERANCES)
        pitch_st = float(_semitones(features.median_pitch_hz))
        rate = None if features.speaking_rate_wps is None else float(np.log(features.speaking_rate_wps))
        cues = [
            calibration * _ENERGY[0] * np.clip((features.energy_dbfs - self._energy.value) / _ENERGY[1], -3, 3),
            calibration * _PITCH[0] * np.clip((pitch_st - self._pitch.value) / _PITCH[1], -3, 3),
            _VARIABILITY[0]
            * np.clip((features.pitch_variability_st - self._variability.value) / _VARIABILITY[1], -3, 3),
            0.0 if rate is None else _RATE[0] * np.clip((rate - self._rate.value) / _RATE[1], -3, 3),
        ]
        drive = float(np.sum(cues))
        spread = float(np.sum(np.abs(cues)))
        agreement = abs(drive) / spread if spread > 0.1 else 1.0
        arousal = float(np.tanh(drive))

        prosodic = 0.3 * float(np.tanh(cues[2] / _VARIABILITY[0]))
        lexical = 0.7 * lexical_valence(transcript)
        valence = float(np.clip(prosodic + lexical, -1.0, 1.0))
        valence_agreement = 0.7 if prosodic * lexical < -0.01 else 1.0

        confidence = (
            MAX_CONFIDENCE
            * min(1.0, features.voiced_s / 2.0)
            * (0.4 + 0.6 * self._utterances / (self._utterances + 3.0))
            * (0.5 + 0.5 * agreement)
            * valence_agreement
        )
        self._learn(features, pitch_st, rate)
        return AffectEstimate(
            arousal=arousal,
            valence=valence,
            label=_label(arousal, valence),
            confidence=float(confidence),
            median_pitch_hz=features.median_pitch_hz,
            pitch_variability_st=features.pitch_variability_st,
            energy_dbfs=features.energy_dbfs,
            speaking_rate_wps=features.speaking_rate_wps,
        )

    def _learn(self, features: ProsodicFeatures, pitch_st: float, rate: float | None) -> None:
        self._utterances += 1
        self._pitch.update(pitch_st)
        self._energy.update(features.energy_dbfs)
        self._variability.update(features.pitch_variability_st)
        if rate is not None:
            self._rate.update(rate)
