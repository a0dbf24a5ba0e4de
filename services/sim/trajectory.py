"""The controller's stop from a state off any plan (after a step-limited tick); on a plan it stops along it
(``mira_common.motion.path_stop``)."""

from __future__ import annotations

import numpy as np

from mira_common.motion.quintic import JointState, Quintic


def stopping_segment(start: JointState, t0: float, duration: float, lower: np.ndarray, upper: np.ndarray) -> Quintic:
    """Decelerate to rest within `duration`, coasting about half the distance a constant stop would take."""
    target = np.clip(start.q + start.v * duration / 2, lower, upper)
    return Quintic.between(start, JointState.at_rest(target), t0, t0 + duration)
