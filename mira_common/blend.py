"""The minimum-jerk blend every start and settle transition uses."""

from __future__ import annotations

import numpy as np


def min_jerk(s: np.ndarray | float) -> np.ndarray:
    """Quintic 0 → 1 over s in [0, 1] (clipped), with zero velocity and acceleration at both ends."""
    s = np.clip(np.asarray(s, dtype=np.float64), 0.0, 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2)
