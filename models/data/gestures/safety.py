"""Safety: every frame is checked, and faulty strokes are repaired until the whole trajectory passes.

Checks: inside the joint limits by `LIMIT_MARGIN_RAD` (no nearer than home where home is nearer), joint speeds
below `VELOCITY_FRACTION` × robot.yaml limits, self-clearance >= `MIN_CLEARANCE_M` (`SelfCollisionChecker`).
A stroke whose frames fail shrinks, then changes shape, then is dropped; the result always passes (home, the
last resort, does).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from mira_common.collision import SelfCollisionChecker
from mira_common.robot import RobotDescription
from models.data.gestures.strokes import MIN_AMPLITUDE, Stroke, Unit

MIN_CLEARANCE_M = 0.025
LIMIT_MARGIN_RAD = 0.05
VELOCITY_FRACTION = 0.45  # below the 0.5 x robot.yaml limit the bridge admits
MAX_REPAIR_ROUNDS = 16
SHRINK = 0.7


class SafetyBounds:
    """One robot's safety bounds (margined joint limits, speed bound, self-collision checker) and the checks
    against them."""

    def __init__(self, robot: RobotDescription) -> None:
        self.checker = SelfCollisionChecker(robot.load_model(), robot)
        home = robot.home
        margin_lo, margin_hi = robot.lower + LIMIT_MARGIN_RAD, robot.upper - LIMIT_MARGIN_RAD
        self.lower = np.minimum(margin_lo, home)
        self.upper = np.maximum(margin_hi, home)
        self.max_speed = VELOCITY_FRACTION * robot.velocity_limit

    def frame_faults(
        self, q: np.ndarray, frames: np.ndarray, clearance: np.ndarray, fps: float, cap: float
    ) -> np.ndarray:
        """Update `clearance` at `frames`; return the frames that break a limit, the speed bound or clearance."""
        for k in frames.tolist():
            clearance[k] = self.checker.min_clearance(q[k], distmax=cap)[0]
        bad = clearance < MIN_CLEARANCE_M
        bad |= np.any((q < self.lower - 1e-9) | (q > self.upper + 1e-9), axis=1)
        if len(q) > 1:
            fast = np.any(np.abs(np.diff(q, axis=0)) * fps > self.max_speed, axis=1)
            bad[1:] |= fast
            bad[:-1] |= fast
        return np.flatnonzero(bad)

    def pose_is_safe(self, pose: np.ndarray) -> bool:
        """Inside the margins and clear of self-collision."""
        if np.any((pose < self.lower) | (pose > self.upper)):
            return False
        return not self.checker.min_clearance(pose, distmax=MIN_CLEARANCE_M)[0] < MIN_CLEARANCE_M


def repair_until_safe(
    units: list[Unit],
    render: Callable[[list[Unit], float], np.ndarray],
    clock: np.ndarray,
    bounds: SafetyBounds,
    fps: float,
    cap: float,
) -> tuple[np.ndarray, int, float]:
    """Render (`render(units, calm)`, at `clock`: each frame's motion-clock time; `calm` scales the torso, head and
    drift), then shrink / reshape / drop the strokes over faulty frames until every frame is safe; `units` is
    edited in place."""
    calm = 1.0
    q = render(units, calm)
    clearance = np.full(len(q), np.inf)
    faults = bounds.frame_faults(q, np.arange(len(q)), clearance, fps, cap)
    rounds = 0
    while len(faults):
        rounds += 1
        if rounds > MAX_REPAIR_ROUNDS:
            raise RuntimeError(f"gesture repair left {len(faults)} unsafe frames")  # home itself is unsafe
        fault_s = clock[faults]
        touched = False
        for unit in units:
            for stroke in list(unit.strokes):
                lo, hi = stroke.window
                if np.any((fault_s >= lo - 0.05) & (fault_s <= hi + 0.05)):
                    touched = True
                    _weaken(unit, stroke)
        units[:] = [unit for unit in units if unit.strokes]
        if not touched:
            calm *= 0.5  # the fault lies outside every stroke: it is the torso, the head or the arms' drift
        if rounds == MAX_REPAIR_ROUNDS:
            units.clear()  # last resort: home, with no sway
            calm = 0.0
        new_q = render(units, calm)
        changed = np.flatnonzero(np.any(new_q != q, axis=1))
        q = new_q
        faults = bounds.frame_faults(q, changed, clearance, fps, cap)
    return q, rounds, float(clearance.min(initial=cap))


def _weaken(unit: Unit, stroke: Stroke) -> None:
    """Shrink a faulty stroke; below the minimum amplitude try its next shape; without one, drop it."""
    stroke.amplitude *= SHRINK
    if stroke.amplitude >= MIN_AMPLITUDE * SHRINK:
        return
    if stroke.alternatives:
        stroke.shape = stroke.alternatives.pop(0)
        stroke.amplitude = 0.6
        return
    unit.strokes.remove(stroke)
