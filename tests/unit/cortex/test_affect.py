"""The prosodic affect heuristic on synthetic voices with known pitch, level and intonation, and on espeak."""

from __future__ import annotations

import numpy as np
import pytest

from mira_common.audio import pcm16_to_float, resample
from mira_common.config import AffectConfig, TtsConfig
from services.cortex.affect import LABELS, AffectEstimate, AffectEstimator, lexical_valence, measure
from services.cortex.backends.tts import EspeakSynthesizer

RATE = 16_000
NEUTRAL_WORDS = ("the", "red", "house", "is", "on", "the", "left", "side", "of", "the", "long", "road", "near", "a")


def voice(
    f0: float,
    *,
    seconds: float = 2.5,
    amplitude: float = 0.05,
    excursion_st: float = 1.0,
    seed: int = 0,
    syllables: bool = True,
) -> np.ndarray:
    """A harmonic 'voice': 1/k harmonics up to 4 kHz, a slow intonation contour of ±`excursion_st`,
    0.5 % cycle jitter and 5 % shimmer, cut into 200 ms syllables with 50 ms gaps."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(seconds * RATE)) / RATE
    contour = excursion_st * np.sin(2 * np.pi * 1.3 * t + rng.uniform(0, 2 * np.pi))
    jitter = 1 + 0.005 * np.repeat(rng.standard_normal(len(t) // 80 + 1), 80)[: len(t)]
    hz = f0 * 2 ** (contour / 12) * jitter
    phase = 2 * np.pi * np.cumsum(hz) / RATE
    wave = sum(np.sin(k * phase) / k for k in range(1, int(4000 / f0)))
    wave *= 1 + 0.05 * np.repeat(rng.standard_normal(len(t) // 160 + 1), 160)[: len(t)]
    if syllables:
        wave *= (t % 0.25) < 0.2
    peak_rms = np.sqrt(np.mean(wave[wave != 0] ** 2))
    return (amplitude * wave / peak_rms).astype(np.float32)


def words(count: int) -> str:
    return " ".join((NEUTRAL_WORDS * 3)[:count])


def calibrated(seed: int = 0) -> AffectEstimator:
    """An estimator that has heard this speaker talk calmly three times."""
    estimator = AffectEstimator(AffectConfig())
    for i in range(3):
        assert estimator.estimate(voice(120, seed=seed + i), words(6)) is not None
    return estimator


@pytest.mark.parametrize("f0", [150.0, 220.0])
def test_pitch_within_five_percent_on_a_clean_harmonic_tone(f0: float) -> None:
    features = measure(voice(f0, excursion_st=0.0, syllables=False), "")
    assert features is not None
    assert features.median_pitch_hz == pytest.approx(f0, rel=0.05)
    assert features.pitch_variability_st < 0.2


@pytest.mark.parametrize("f0", [70.0, 380.0])
def test_pitch_at_the_edges_of_the_search_range(f0: float) -> None:
    features = measure(voice(f0, excursion_st=0.0), "")
    assert features is not None
    assert features.median_pitch_hz == pytest.approx(f0, rel=0.05)


def test_intonation_shows_as_pitch_variability() -> None:
    flat = measure(voice(150, excursion_st=0.3), "")
    lively = measure(voice(150, excursion_st=4.0), "")
    assert flat is not None and lively is not None
    assert lively.pitch_variability_st > 4 * flat.pitch_variability_st
    assert 2.0 < lively.pitch_variability_st < 4.0  # a sine of ±4 st has a deviation of 2.8 st


def test_energy_and_speaking_rate() -> None:
    quiet = measure(voice(150, amplitude=0.01), words(5))
    loud = measure(voice(150, amplitude=0.1), words(5))
    assert quiet is not None and loud is not None
    assert quiet.energy_dbfs == pytest.approx(-40.0, abs=1.5)
    assert loud.energy_dbfs - quiet.energy_dbfs == pytest.approx(20.0, abs=1.0)
    assert loud.speaking_rate_wps == pytest.approx(5 / 2.45, rel=0.1)  # 2.5 s minus the trailing 50 ms gap
    wordless = measure(voice(150), "")
    assert wordless is not None and wordless.speaking_rate_wps is None


def test_silence_noise_and_too_little_voice_give_no_estimate() -> None:
    estimator = AffectEstimator(AffectConfig(min_voiced_ms=200.0))
    assert estimator.estimate(np.zeros(2 * RATE, dtype=np.float32), "hello") is None
    noise = 0.05 * np.random.default_rng(1).standard_normal(2 * RATE).astype(np.float32)
    assert estimator.estimate(noise, "hello") is None
    assert estimator.estimate(voice(150, seconds=0.15, syllables=False), "hi") is None
    assert estimator.estimate(voice(150, seconds=0.4, syllables=False), "hi") is not None


def test_lively_speech_has_higher_arousal_than_subdued_speech() -> None:
    lively = calibrated().estimate(voice(150, amplitude=0.2, excursion_st=4.0, seed=10), words(10))
    subdued = calibrated().estimate(voice(105, amplitude=0.025, excursion_st=0.3, seed=11), words(3))
    assert lively is not None and subdued is not None
    assert lively.arousal > 0.35 > -0.35 > subdued.arousal
    assert lively.label in {"excited", "tense"}
    assert subdued.label in {"calm", "sad"}


def test_the_speakers_own_calm_voice_is_neutral() -> None:
    estimate = calibrated().estimate(voice(120, seed=20), words(6))
    assert estimate is not None
    assert abs(estimate.arousal) < 0.2
    assert estimate.label == "neutral"


def test_a_naturally_high_voice_is_not_excited_once_calibrated() -> None:
    estimator = AffectEstimator(AffectConfig())
    for i in range(3):
        estimator.estimate(voice(260, amplitude=0.12, seed=i), words(6))
    estimate = estimator.estimate(voice(260, amplitude=0.12, seed=30), words(6))
    assert estimate is not None
    assert abs(estimate.arousal) < 0.2
    # The same voice against a low, quiet speaker's norms is aroused.
    against_low = calibrated().estimate(voice(260, amplitude=0.12, seed=30), words(6))
    assert against_low is not None and against_low.arousal > 0.35


def test_lexical_cues_move_valence() -> None:
    audio = voice(120, seed=40)
    happy = calibrated().estimate(audio, "thanks, that is great")
    cross = calibrated().estimate(audio, "no, that is wrong and annoying")
    plain = calibrated().estimate(audio, "the house is on the left")
    assert happy is not None and cross is not None and plain is not None
    assert happy.valence > plain.valence + 0.3 > cross.valence + 0.6
    assert happy.label == "pleased"
    assert cross.label == "annoyed"


def test_lexical_valence_handles_negation() -> None:
    assert lexical_valence("that is great") == pytest.approx(0.5)
    assert lexical_valence("that is not great") == pytest.approx(-0.5)
    assert lexical_valence("it isn't wrong") == pytest.approx(0.5)
    assert lexical_valence("great but wrong") == 0.0
    assert lexical_valence("the weather") == 0.0


def test_confidence_is_low_for_short_audio_and_before_calibration() -> None:
    first = AffectEstimator(AffectConfig()).estimate(voice(120, seconds=2.5), words(6))
    short = calibrated().estimate(voice(120, seconds=0.5), words(1))
    long = calibrated().estimate(voice(120, seconds=2.5), words(6))
    assert first is not None and short is not None and long is not None
    assert short.confidence < 0.5 * long.confidence
    assert first.confidence < 0.7 * long.confidence
    assert 0 < long.confidence <= 0.8


def test_confidence_drops_when_prosody_and_words_disagree() -> None:
    audio = voice(120, excursion_st=4.0, seed=50)  # lively intonation leans positive
    agree = calibrated().estimate(audio, "that is great")
    disagree = calibrated().estimate(audio, "that is wrong")
    assert agree is not None and disagree is not None
    assert disagree.confidence < agree.confidence


def test_estimate_fields_and_description() -> None:
    estimate = calibrated().estimate(voice(150, amplitude=0.2, excursion_st=4.0, seed=60), words(10))
    assert isinstance(estimate, AffectEstimate)
    assert estimate.label in LABELS
    assert -1 <= estimate.arousal <= 1 and -1 <= estimate.valence <= 1
    assert estimate.describe() == (
        f"{estimate.label} (arousal {estimate.arousal:.1f}, valence {estimate.valence:.1f}, "
        f"confidence {estimate.confidence:.1f})"
    )
    assert estimate.describe().startswith(estimate.label + " (arousal 0.")


def test_espeak_speech_has_a_plausible_pitch() -> None:
    synth = EspeakSynthesizer(TtsConfig())
    text = "Hello, it is nice to meet you. What would you like to talk about today?"
    speech = resample(pcm16_to_float(b"".join(synth.synthesize(text))), synth.sample_rate_hz, RATE)
    features = measure(speech, text)
    assert features is not None
    assert 70 < features.median_pitch_hz < 200  # espeak's en-us default voice is male, around 100 Hz
    assert 0.5 < features.pitch_variability_st < 6.0
    assert features.speaking_rate_wps is not None
    assert 1.5 < features.speaking_rate_wps < 5.0  # espeak at 170 wpm
    assert AffectEstimator(AffectConfig()).estimate(speech, text) is not None
