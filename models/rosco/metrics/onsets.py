"""Audio onsets: a self-contained spectral-flux detector, the clock BC and BeatAlign score motion beats against."""

from __future__ import annotations

import numpy as np
from scipy.ndimage import maximum_filter1d, uniform_filter1d

from models.data.motion_file import AUDIO_RATE_HZ

# Onset detector: 32 ms Hann frames every 10 ms; peak-picking windows as librosa's `onset_detect`.
ONSET_WINDOW_S = 0.032
ONSET_HOP_S = 0.010
ONSET_TOP_DB = 80.0
ONSET_MAX_S = 0.03
ONSET_AVG_S = 0.10
ONSET_DELTA = 0.07
ONSET_WAIT_S = 0.03


def audio_onsets(audio: np.ndarray, sample_rate: int = AUDIO_RATE_HZ) -> np.ndarray:
    """Onset times (s) of `audio`: a spectral-flux envelope with librosa-style peak picking.

    Why this method: librosa's `onset_detect` (what the BC reference code uses) does the same, and
    librosa is not a dependency. Frames (32 ms Hann, every 10 ms) lie wholly inside the signal, since
    padded edges would read as onsets; each is timed at its centre, which puts a click within one hop
    of its true time. Their log power (linear-frequency bins rather than librosa's mel bands) is
    clipped `ONSET_TOP_DB` below the loudest bin; the envelope is the mean over bins of the positive
    change from the previous frame, scaled to [0, 1]. Frame n is an onset when it is the maximum
    within ±30 ms (librosa looks only backwards), exceeds the mean within ±100 ms by 0.07, and comes
    ≥ 30 ms after the previous onset.
    """
    x = np.asarray(audio, dtype=np.float64).ravel()
    window = round(ONSET_WINDOW_S * sample_rate)
    hop = round(ONSET_HOP_S * sample_rate)
    if len(x) < window:
        return np.zeros(0)
    frames = np.lib.stride_tricks.sliding_window_view(x, window)[::hop] * np.hanning(window)
    power_db = 10.0 * np.log10(np.maximum(np.abs(np.fft.rfft(frames, axis=1)) ** 2, 1e-10))
    power_db = np.maximum(power_db, power_db.max() - ONSET_TOP_DB)
    envelope = np.concatenate([[0.0], np.maximum(np.diff(power_db, axis=0), 0.0).mean(axis=1)])
    envelope -= envelope.min()
    if envelope.max() <= 0.0:
        return np.zeros(0)
    envelope /= envelope.max()
    frame_rate = sample_rate / hop
    local_max = maximum_filter1d(envelope, 2 * round(ONSET_MAX_S * frame_rate) + 1, mode="constant")
    local_mean = uniform_filter1d(envelope, 2 * round(ONSET_AVG_S * frame_rate) + 1, mode="constant")
    candidates = np.flatnonzero((envelope == local_max) & (envelope >= local_mean + ONSET_DELTA))
    wait = round(ONSET_WAIT_S * frame_rate)
    onsets: list[int] = []
    for n in candidates.tolist():
        if not onsets or n - onsets[-1] >= wait:
            onsets.append(n)
    return (np.asarray(onsets, dtype=np.float64) * hop + window / 2) / sample_rate
