"""FID-G: a clip's geometry features and the Fréchet distance between the feature sets of two clip sets."""

from __future__ import annotations

import math

import numpy as np

# FID-G: pairs are truncated to their common duration and resampled to ROSCO's 30 fps.
FID_RATE_HZ = 30.0


def resampled(positions: np.ndarray, fps: float, span_s: float) -> np.ndarray:
    """Positions over [0, span_s] at `FID_RATE_HZ`, linearly interpolated between frames."""
    times = np.arange(math.floor(span_s * FID_RATE_HZ + 1e-9) + 1) / FID_RATE_HZ
    index = np.minimum(times * fps, len(positions) - 1)
    lower = np.floor(index).astype(int)
    upper = np.minimum(lower + 1, len(positions) - 1)
    weight = (index - lower)[:, None, None]
    return (1.0 - weight) * positions[lower] + weight * positions[upper]


def clip_statistics(positions: np.ndarray) -> np.ndarray:
    """FID-G geometry feature of one clip: mean, std, p5 and p95 over time of every root-local coordinate."""
    flat = np.asarray(positions, dtype=np.float64).reshape(len(positions), -1)
    p5, p95 = np.percentile(flat, [5.0, 95.0], axis=0)
    return np.concatenate([flat.mean(axis=0), flat.std(axis=0), p5, p95])


def _covariance(features: np.ndarray) -> np.ndarray:
    # One clip has no spread to estimate: its covariance is taken as zero.
    if len(features) < 2:
        return np.zeros((features.shape[1], features.shape[1]))
    return np.cov(features, rowvar=False)


def _psd_sqrt(matrix: np.ndarray) -> np.ndarray:
    values, vectors = np.linalg.eigh(matrix)
    return (vectors * np.sqrt(np.clip(values, 0.0, None))) @ vectors.T


def frechet_distance(features_a: np.ndarray, features_b: np.ndarray) -> float:
    """Fréchet distance ‖μa − μb‖² + Tr(Σa + Σb − 2(ΣaΣb)^½) between two feature sets (N × D each).

    With fewer clips than feature dimensions (the usual case: D = 4 · 3 · bodies) both covariances are
    singular and `scipy.linalg.sqrtm(Σa Σb)` returns complex noise. Instead the trace term uses the
    identity Tr((ΣaΣb)^½) = Tr((Σa^½ Σb Σa^½)^½): a symmetric PSD matrix, whose eigenvalues are real
    and are clipped at 0 against rounding. No εI is added, so identical sets give 0 up to rounding;
    the result is clipped at 0 for the same reason.
    """
    a = np.atleast_2d(np.asarray(features_a, dtype=np.float64))
    b = np.atleast_2d(np.asarray(features_b, dtype=np.float64))
    if a.shape[1] != b.shape[1] or len(a) == 0 or len(b) == 0:
        raise ValueError(f"feature sets must be non-empty with equal width, got {a.shape} and {b.shape}")
    cov_a, cov_b = _covariance(a), _covariance(b)
    root_a = _psd_sqrt(cov_a)
    cross = np.sqrt(np.clip(np.linalg.eigvalsh(root_a @ cov_b @ root_a), 0.0, None)).sum()
    mean_term = float(np.sum((a.mean(axis=0) - b.mean(axis=0)) ** 2))
    return max(0.0, mean_term + float(np.trace(cov_a) + np.trace(cov_b)) - 2.0 * float(cross))
