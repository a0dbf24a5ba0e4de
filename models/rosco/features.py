"""ROSCO's per-frame audio descriptor (paper section 5.1): 80 log-mel + 4 prosodic features at 30 fps.

Layout of the 84 dims (index constants below describe the default ``n_mels = 80``)::

    0..79  log-mel        ln(max(mel power, log_floor)), Slaney mel scale + Slaney area normalisation
                          (librosa's defaults), periodic Hann window, power spectrum |rfft|²
    80     log energy     ln(max(mean of x² over the raw window, log_floor))
    81     Δ log energy   log energy of frame k minus that of frame k-1 (0 for frame 0)
    82     onset          Σ over mel bands of max(0, log-mel_k - log-mel_{k-1}) (0 for frame 0)
    83     ZCR            sign changes between adjacent window samples / (win_length - 1)

Alignment: frame k stands for time t_k = k / fps and describes the ``win_length`` samples *ending* at t_k,
i.e. samples [e_k - win_length, e_k) with e_k = round(k · sample_rate / fps) computed from k in exact rational
arithmetic (half up) — never by accumulating hops, so 16000 / 30 = 533.33… never drifts. Samples before the
audio start are zeros. Nothing after t_k is used, so a streaming extractor can emit frame k as soon as e_k
samples have arrived; a clip of N samples has every frame with e_k <= N (frame 0 at e_0 = 0 always exists).

Why these choices: n_fft = win_length = 1024 (64 ms) gives 15.6 Hz bins, so every one of the 80 Slaney filters
(≈ 74 Hz wide at the bottom) spans several bins, and the window spans ~1.9 hops, so every sample is seen by one
or two frames and none falls between windows. The price of a tapered causal window is that the newest samples are
weighted least: a click in the last ~1.5 ms before t_k (in silence; ~8 ms over -60 dBFS noise) peaks in the onset
of frame k + 1 instead of k. Log energy, Δ log energy and ZCR use the raw window and see every sample at once.
ZCR counts a sign change where (x >= 0) differs between neighbours, so silence has ZCR 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property

import numpy as np

N_MELS = 80
PROSODY_DIM = 4
FEATURE_DIM = N_MELS + PROSODY_DIM
LOG_MEL = slice(0, N_MELS)
LOG_ENERGY = N_MELS
DELTA_LOG_ENERGY = N_MELS + 1
ONSET = N_MELS + 2
ZCR = N_MELS + 3

_BLOCK_FRAMES = 1024  # frames computed per batch: bounds memory on long clips (1024 × 1024 float64 = 8 MiB)


@dataclass(frozen=True)
class AudioFeatureConfig:
    """Feature extraction parameters; the defaults are the paper's (16 kHz in, 30 fps out, 80 mels)."""

    sample_rate_hz: int = 16_000
    fps: float = 30.0
    n_mels: int = N_MELS
    n_fft: int = 1024
    win_length: int = 1024  # samples (64 ms at 16 kHz); zero-padded to n_fft when shorter
    fmin_hz: float = 0.0
    fmax_hz: float = 8000.0
    log_floor: float = 1e-10  # -100 dB: floor of mel power and of mean-square energy before the log

    def __post_init__(self) -> None:
        if self.sample_rate_hz <= 0 or self.fps <= 0 or self.n_mels <= 0:
            raise ValueError("sample_rate_hz, fps and n_mels must be positive")
        if not 2 <= self.win_length <= self.n_fft:
            raise ValueError(f"win_length must be in [2, n_fft={self.n_fft}], got {self.win_length}")
        if self.win_length < self.sample_rate_hz / self.fps:
            raise ValueError("win_length shorter than a hop would leave samples that no frame sees")
        if not 0.0 <= self.fmin_hz < self.fmax_hz <= self.sample_rate_hz / 2:
            raise ValueError("need 0 <= fmin_hz < fmax_hz <= sample_rate_hz / 2")
        if self.log_floor <= 0:
            raise ValueError("log_floor must be positive")

    @property
    def feature_dim(self) -> int:
        return self.n_mels + PROSODY_DIM

    @cached_property
    def _samples_per_frame(self) -> Fraction:
        # str() keeps a decimal fps such as 29.97 exact (2997/100) instead of its binary expansion.
        return Fraction(self.sample_rate_hz) / Fraction(str(self.fps))

    def window_end_samples(self, frames: np.ndarray | int) -> np.ndarray:
        """e_k = round(k · sample_rate / fps), half up, in exact integer arithmetic (int64)."""
        ratio = self._samples_per_frame
        k = np.asarray(frames, dtype=np.int64)
        return (2 * k * ratio.numerator + ratio.denominator) // (2 * ratio.denominator)

    def frame_count(self, n_samples: int) -> int:
        """Number of frames k with e_k <= n_samples (the frames whose window has fully arrived)."""
        if n_samples < 0:
            raise ValueError("n_samples must be >= 0")
        ratio = self._samples_per_frame
        # e_k <= N  ⇔  2kp + q < 2q(N + 1)  ⇔  k <= (2qN + q - 1) // 2p, with ratio = p / q.
        return (2 * ratio.denominator * n_samples + ratio.denominator - 1) // (2 * ratio.numerator) + 1


def _hz_to_mel(hz: np.ndarray) -> np.ndarray:
    """Slaney mel scale: linear below 1 kHz (3 mels per 200 Hz), logarithmic above."""
    hz = np.asarray(hz, dtype=np.float64)
    linear = hz / (200.0 / 3.0)
    log_part = 15.0 + np.log(np.maximum(hz, 1e-12) / 1000.0) / (np.log(6.4) / 27.0)
    return np.where(hz >= 1000.0, log_part, linear)


def _mel_to_hz(mel: np.ndarray) -> np.ndarray:
    mel = np.asarray(mel, dtype=np.float64)
    linear = mel * (200.0 / 3.0)
    log_part = 1000.0 * np.exp((np.log(6.4) / 27.0) * (mel - 15.0))
    return np.where(mel >= 15.0, log_part, linear)


def mel_filterbank(config: AudioFeatureConfig) -> np.ndarray:
    """(n_mels, n_fft // 2 + 1) triangular filters, Slaney scale and area normalisation (= librosa's default)."""
    fft_hz = np.fft.rfftfreq(config.n_fft, 1.0 / config.sample_rate_hz)
    edges_hz = _mel_to_hz(
        np.linspace(_hz_to_mel(config.fmin_hz), _hz_to_mel(config.fmax_hz), config.n_mels + 2, dtype=np.float64)
    )
    lower, center, upper = edges_hz[:-2, None], edges_hz[1:-1, None], edges_hz[2:, None]
    rising = (fft_hz - lower) / (center - lower)
    falling = (upper - fft_hz) / (upper - center)
    triangles = np.maximum(0.0, np.minimum(rising, falling))
    return triangles * (2.0 / (upper - lower))  # each filter has unit area in Hz


class _FrameFeatures:
    """Features of a batch of consecutive windows; carries frame k-1's log-mel and log energy across batches."""

    def __init__(self, config: AudioFeatureConfig) -> None:
        self._config = config
        n = np.arange(config.win_length, dtype=np.float64)
        self._hann = 0.5 - 0.5 * np.cos(2.0 * np.pi * n / config.win_length)  # periodic Hann
        self._mel_basis_t = np.ascontiguousarray(mel_filterbank(config).T)
        self._prev_log_mel: np.ndarray | None = None
        self._prev_log_energy = 0.0

    def __call__(self, windows: np.ndarray) -> np.ndarray:
        """windows: (n, win_length) float32, consecutive frames → (n, feature_dim) float32."""
        cfg = self._config
        x = windows.astype(np.float64)
        power = np.abs(np.fft.rfft(x * self._hann, n=cfg.n_fft, axis=1)) ** 2
        log_mel = np.log(np.maximum(power @ self._mel_basis_t, cfg.log_floor))
        log_energy = np.log(np.maximum(np.mean(x * x, axis=1), cfg.log_floor))
        zcr = np.count_nonzero(np.diff(x >= 0.0, axis=1), axis=1) / (cfg.win_length - 1)

        first = self._prev_log_mel is None
        prev_log_mel = np.concatenate([log_mel[:1] if first else self._prev_log_mel[None], log_mel[:-1]])
        prev_log_energy = np.concatenate([log_energy[:1] if first else [self._prev_log_energy], log_energy[:-1]])
        self._prev_log_mel, self._prev_log_energy = log_mel[-1], float(log_energy[-1])

        out = np.empty((len(x), cfg.feature_dim), dtype=np.float32)
        out[:, : cfg.n_mels] = log_mel
        out[:, cfg.n_mels] = log_energy
        out[:, cfg.n_mels + 1] = log_energy - prev_log_energy
        out[:, cfg.n_mels + 2] = np.maximum(0.0, log_mel - prev_log_mel).sum(axis=1)
        out[:, cfg.n_mels + 3] = zcr
        return out


def _as_mono(audio: np.ndarray) -> np.ndarray:
    audio = np.asarray(audio, dtype=np.float32)
    if audio.ndim != 1:
        raise ValueError(f"expected mono 1-D audio, got shape {audio.shape}")
    return audio


def extract_features(audio: np.ndarray, config: AudioFeatureConfig | None = None) -> np.ndarray:
    """Offline: the whole clip at once → (config.frame_count(len(audio)), feature_dim) float32."""
    config = config or AudioFeatureConfig()
    audio = _as_mono(audio)
    win = config.win_length
    padded = np.concatenate([np.zeros(win, dtype=np.float32), audio])  # padded[i + win] = audio[i]
    n_frames = config.frame_count(len(audio))
    core = _FrameFeatures(config)
    offsets = np.arange(win)
    blocks: list[np.ndarray] = []
    for start in range(0, n_frames, _BLOCK_FRAMES):
        ends = config.window_end_samples(np.arange(start, min(start + _BLOCK_FRAMES, n_frames)))
        blocks.append(core(padded[ends[:, None] + offsets]))  # audio[e - win : e] = padded[e : e + win]
    return np.concatenate(blocks)


def silence_features(config: AudioFeatureConfig | None = None) -> np.ndarray:
    """Features of one frame of digital silence: what a frame hears after its audio has ended."""
    config = config or AudioFeatureConfig()
    return extract_features(np.zeros(config.sample_rate_hz, np.float32), config)[-1]


class StreamingFeatureExtractor:
    """Causal, incremental version of `extract_features`: same frames, emitted as soon as their audio arrives."""

    def __init__(self, config: AudioFeatureConfig | None = None) -> None:
        self.config = config or AudioFeatureConfig()
        self._core = _FrameFeatures(self.config)
        # Invariant: _buffer holds samples [e_next - win_length, n_received), e_next = next frame's window end.
        self._buffer = np.zeros(self.config.win_length, dtype=np.float32)
        self._buffer_start = -self.config.win_length
        self._n_received = 0
        self._frames_emitted = 0

    @property
    def frames_emitted(self) -> int:
        return self._frames_emitted

    def push(self, samples: np.ndarray) -> np.ndarray:
        """Append 16 kHz samples; return (new_frames, feature_dim) for every frame whose window end has arrived."""
        samples = _as_mono(samples)
        cfg = self.config
        self._buffer = np.concatenate([self._buffer, samples])
        self._n_received += len(samples)
        available = cfg.frame_count(self._n_received)
        if available == self._frames_emitted:
            return np.empty((0, cfg.feature_dim), dtype=np.float32)
        offsets = np.arange(cfg.win_length) - cfg.win_length - self._buffer_start
        blocks: list[np.ndarray] = []
        for start in range(self._frames_emitted, available, _BLOCK_FRAMES):
            ends = cfg.window_end_samples(np.arange(start, min(start + _BLOCK_FRAMES, available)))
            blocks.append(self._core(self._buffer[ends[:, None] + offsets]))
        self._frames_emitted = available
        keep_from = int(cfg.window_end_samples(available)) - cfg.win_length
        self._buffer = self._buffer[keep_from - self._buffer_start :]
        self._buffer_start = keep_from
        return np.concatenate(blocks)
