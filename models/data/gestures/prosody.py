"""Prosody of a clip, read from ROSCO's own features: speech, pauses, loudness, salience peaks and onsets.

Speech is where log energy is within `SPEECH_RANGE_DB` of the clip's loud level (and above `SILENCE_FLOOR_DBFS`);
a quieter stretch longer than `PAUSE_S` is a pause. Salience = smoothed onset strength × the loudness of the vowel
nucleus after it (the log-energy peak); its peaks at least `min_gap_s` apart are the candidate beats. The
features' window ends at its frame, so an onset shows up to one hop late: beats are placed `PEAK_LEAD_S` earlier.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import maximum_filter1d, uniform_filter1d
from scipy.signal import find_peaks

from models.data.gestures.timing import onset_clock
from models.rosco.features import LOG_ENERGY, ONSET, AudioFeatureConfig, extract_features

SPEECH_RANGE_DB = 35.0  # speech is within this many dB of the clip's loud level (95th percentile of log energy)
SILENCE_FLOOR_DBFS = -65.0  # ... and above this mean-square level
PAUSE_S = 0.25  # a quieter stretch at least this long is a pause
PEAK_LEAD_S = 0.025  # features see an onset 0-1 hop late (window ends at the frame)
ONSET_HEIGHT = 0.3  # an onset-feature peak, relative to the clip's 90th percentile in speech, that counts
ONSET_PROMINENCE = 0.2
ONSET_MIN_GAP_S = 0.12


@dataclass(frozen=True)
class Prosody:
    """Per-frame prosodic reading of a clip; frame k is `extract_features` frame k (t = k / fps)."""

    fps: float
    speech: np.ndarray  # (T,) bool: speech, with gaps shorter than a pause filled
    level: np.ndarray  # (T,) log energy (nats) averaged over ±100 ms
    loudness: np.ndarray  # (T,) [0, 1]: log energy between the speech threshold (0) and the loud level (1)
    salience: np.ndarray  # (T,) >= 0
    pauses: list[tuple[float, float]]  # (start_s, end_s) of every quiet stretch >= PAUSE_S, edges included
    peaks: np.ndarray  # frame indices of the candidate beats, in time order
    onsets: np.ndarray  # times (s) of the onsets in speech, in time order

    @property
    def frames(self) -> int:
        return len(self.speech)

    def motion_clock(self, times: np.ndarray) -> np.ndarray:
        """The motion's clock at `times` (s): see `onset_clock`."""
        return onset_clock(np.asarray(times, dtype=np.float64), self.onsets)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, end) of every run of True."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1).tolist(), np.flatnonzero(edges == -1).tolist(), strict=True))


def analyse_prosody(audio: np.ndarray, config: AudioFeatureConfig, min_gap_s: float) -> Prosody:
    """Speech, pauses, loudness and salience peaks of 16 kHz audio, from ROSCO's features."""
    features = extract_features(audio, config).astype(np.float64)
    fps = config.fps
    energy, onset = features[:, LOG_ENERGY], features[:, ONSET]
    db_to_nats = np.log(10.0) / 10.0  # log energy is ln(mean square)
    loud_level = float(np.percentile(energy, 95))
    threshold = max(loud_level - SPEECH_RANGE_DB * db_to_nats, SILENCE_FLOOR_DBFS * db_to_nats)
    raw = energy > threshold
    pause_frames = round(PAUSE_S * fps)
    speech = raw.copy()
    pauses: list[tuple[float, float]] = []
    for start, end in _runs(~raw):
        if end - start < pause_frames and start > 0 and end < len(raw):
            speech[start:end] = True  # a short gap between words is still speech
        elif end - start >= pause_frames:
            pauses.append((start / fps, end / fps))
    span = max(loud_level - threshold, 1e-6)
    loudness = np.clip((energy - threshold) / span, 0.0, 1.0) * speech
    active_onsets = onset[speech]
    scale = float(np.percentile(active_onsets, 90)) if len(active_onsets) else 0.0
    onset_rel = np.clip(onset / scale, 0.0, 3.0) if scale > 0.0 else np.zeros_like(onset)
    # The nucleus after an onset carries the stress: take the loudest of the next ~130 ms.
    ahead = maximum_filter1d(loudness, size=5, origin=-2, mode="nearest")
    salience = uniform_filter1d(onset_rel, size=3, mode="constant") * (0.3 + 0.7 * ahead) * speech
    peaks = np.zeros(0, dtype=np.int64)
    if salience.max(initial=0.0) > 0.0:
        peaks, _ = find_peaks(salience, height=0.25, distance=max(1, round(min_gap_s * fps)), prominence=0.1)
    found, _ = find_peaks(
        onset_rel * speech,
        height=ONSET_HEIGHT,
        distance=max(1, round(ONSET_MIN_GAP_S * fps)),
        prominence=ONSET_PROMINENCE,
    )
    onsets = np.maximum(found / fps - PEAK_LEAD_S, 0.0)
    level = uniform_filter1d(energy, size=7, mode="nearest")
    return Prosody(
        fps=fps,
        speech=speech,
        level=level,
        loudness=loudness,
        salience=salience,
        pauses=pauses,
        peaks=peaks,
        onsets=onsets,
    )
