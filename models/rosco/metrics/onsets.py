"""Audio onsets by the reference definition (librosa's `onset_detect`): the clock BC and BeatAlign score against."""

from __future__ import annotations

import librosa
import numpy as np
from threadpoolctl import threadpool_limits

from models.data.motion_file import AUDIO_RATE_HZ

# The reference code's hop: 512 samples, at its 16 kHz audio (32 ms); librosa's other defaults are kept.
ONSET_HOP = 512


def audio_onsets(audio: np.ndarray, sample_rate: int = AUDIO_RATE_HZ) -> np.ndarray:
    """Onset times (s) of `audio`: ``librosa.onset.onset_detect(y, sr, hop_length=512, units="time")``.

    The call of the BC reference code (BEAT / EMAGE / GestureLSM ``utils/metric.py``, ``alignment.load_audio``),
    with librosa's defaults: a mel spectral-flux envelope (2048-sample frames, centred, so the first frames
    see the zero padding), normalized, peak-picked. At 16 kHz the default peak-picking windows round to
    0 frames before a peak and no wait, so a sharp click gives onsets on two consecutive hops (32 ms apart);
    with BC's σ = 0.3 s that counts the click nearly twice, as in the published numbers. BLAS runs on one
    thread: with the other core busy a second BLAS thread slowed this 13×.
    """
    samples = np.asarray(audio, dtype=np.float32).ravel()
    with threadpool_limits(limits=1):
        return librosa.onset.onset_detect(y=samples, sr=sample_rate, hop_length=ONSET_HOP, units="time")
