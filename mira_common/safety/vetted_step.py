"""An IK step checked on the real geometry and halved while it would end too close (projection, retargeting).

mink sees collision pairs only within its detection distance, and linearised: one solve can move a hand
several cm (measured: 6 cm per step with 8 steps per frame), into a pair it never saw or past a curved
surface, or end a few mm inside the clearance although the linear bound held (measured: 18.2 mm of 20).
Each step is therefore measured with the exact distance where it ends and halved until it ends no closer
than a floor the caller chooses. Shortening costs motion (and separation speed), never safety.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

MAX_STEP_HALVINGS = 3  # a step still too close at 1/8 of its length is not taken
CONVERGED_STEP_RAD = 1e-9


def has_converged(step: np.ndarray) -> bool:
    """Whether mink's step is negligible: later solves from the same configuration would return the same."""
    return bool(np.abs(step).max() < CONVERGED_STEP_RAD)


def vetted_step(
    q: np.ndarray, step: np.ndarray, floor: float, clearance: Callable[[np.ndarray], float]
) -> tuple[np.ndarray, float] | None:
    """``q + step`` and ``clearance`` there, once that is at least ``floor``; None if it is not even at 1/8.

    ``step`` is halved in place, up to ``MAX_STEP_HALVINGS`` times, while ``clearance(q + step) < floor``.
    """
    for _ in range(MAX_STEP_HALVINGS + 1):
        candidate = q + step
        candidate_clearance = clearance(candidate)
        if candidate_clearance >= floor:
            return candidate, candidate_clearance
        step *= 0.5
    return None
