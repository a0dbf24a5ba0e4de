"""The gesture library: joint-space shapes for one arm or both, authored in left-arm joint angles and mirrored.

A shape is a stroke's geometry at amplitude 1 (preparation → strike pose, with optional arc, loop and sweep);
the planner scales it toward home by the beat's amplitude, so a shrinking gesture converges on home.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

ARM_MIRROR = np.array([-1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0])  # right arm = left arm with joints 1, 3, 5, 7 negated
LATERAL = np.array([0.0, -0.15, -0.22, 0.0, 0.0, 0.0, 0.0])  # left arm: hand out to the side


@dataclass(frozen=True)
class GestureShape:
    """One gesture's joint-space geometry, per arm (row 0 left, row 1 right), in each arm's own joint angles.

    `prep` and `strike` are absolute arm poses at amplitude 1 (the stroke runs prep → strike and ends on the
    beat); `arc` bows the stroke (× sin πs), `loop_u`/`loop_w` make it trace a loop (× 1 - cos 2πs, sin 2πs),
    `sweep` is the lateral drift through the beat. Only the arms in `arms` move.
    """

    name: str
    arms: tuple[bool, bool]
    prep: np.ndarray
    strike: np.ndarray
    arc: np.ndarray
    loop_u: np.ndarray
    loop_w: np.ndarray
    sweep: np.ndarray
    head_yaw: float = 0.0  # turn toward the gesture (left positive) at amplitude 1
    stroke_scale: float = 1.0  # loops take longer than a straight stroke
    weight: float = 1.0  # how often a unit picks it, relative to the other shapes for the same arms


def _left_shape(
    name: str,
    prep: Sequence[float],
    strike: Sequence[float],
    both: bool,
    arc: Sequence[float] = (0.0,) * 7,
    loop_u: Sequence[float] = (0.0,) * 7,
    loop_w: Sequence[float] = (0.0,) * 7,
    sweep: Sequence[float] = (0.0,) * 7,
    head_yaw: float = 0.0,
    stroke_scale: float = 1.0,
    weight: float = 1.0,
) -> GestureShape:
    """A shape authored in left-arm joint angles; `both` mirrors it onto the right arm too."""

    def rows(left: Sequence[float]) -> np.ndarray:
        row = np.asarray(left, dtype=np.float64)
        return np.stack([row, row * ARM_MIRROR])

    return GestureShape(
        name=name,
        arms=(True, both),
        prep=rows(prep),
        strike=rows(strike),
        arc=rows(arc),
        loop_u=rows(loop_u),
        loop_w=rows(loop_w),
        sweep=rows(sweep),
        head_yaw=head_yaw,
        stroke_scale=stroke_scale,
        weight=weight,
    )


def mirrored(shape: GestureShape) -> GestureShape:
    """The same gesture on the other arm(s): rows swapped and joints 1, 3, 5, 7 negated."""

    def swap(rows: np.ndarray) -> np.ndarray:
        return rows[::-1] * ARM_MIRROR

    return replace(
        shape,
        name=shape.name + "~",
        arms=shape.arms[::-1],
        prep=swap(shape.prep),
        strike=swap(shape.strike),
        arc=swap(shape.arc),
        loop_u=swap(shape.loop_u),
        loop_w=swap(shape.loop_w),
        sweep=swap(shape.sweep),
        head_yaw=-shape.head_yaw,
    )


def parametric_shapes() -> list[GestureShape]:
    """The built-in library, each unimanual shape on either arm (left-arm joint angles; home is
    [-0.1, 0.2, -1.45, 0.6, 0, 0.2, 0]: j1 shoulder pitch (- = forward/up), j2 abduction (- = out), j3 upper-arm
    rotation (- = hand out), j4 elbow flexion, j5 forearm roll (+ = palm up), j6 wrist pitch, j7 wrist yaw)."""
    lateral = LATERAL.tolist()  # sweep: hand out to the side
    vertical = [-0.12, 0.0, 0.0, 0.22, 0.0, 0.0, 0.0]  # sweep: hand up and forward
    baton_prep, baton_strike = [-0.35, 0.05, -1.42, 1.5, 0.3, 0.3, 0.0], [-0.25, 0.05, -1.45, 1.0, 0.3, -0.15, 0.0]
    loop_centre = [-0.35, -0.05, -1.45, 1.15, 0.5, 0.1, 0.0]
    authored = [
        # baton: hand up with the wrist cocked, then down with a flick
        _left_shape("beat", baton_prep, baton_strike, both=False, sweep=lateral, weight=3.0),
        _left_shape("beat_both", baton_prep, baton_strike, both=True, sweep=lateral, weight=3.0),
        # open palm (supinated) sweeping out from the midline in an arc
        _left_shape("open_palm_arc", [-0.3, 0.12, -1.3, 1.3, 1.0, 0.0, 0.0], [-0.45, -0.3, -1.6, 1.05, 1.1, -0.1, 0.0],
                    both=False, arc=[-0.12, 0.0, 0.0, 0.15, 0.0, 0.0, 0.0], sweep=vertical, head_yaw=0.1, weight=2.0),
        # both hands from the centre out to the sides
        _left_shape("spread", [-0.3, 0.08, -1.3, 1.35, 0.6, 0.0, 0.0], [-0.35, -0.3, -1.55, 1.15, 1.0, -0.1, 0.0],
                    both=True, arc=[-0.08, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0], sweep=vertical, weight=2.0),
        # point forward, forearm extending
        _left_shape("point", [-0.3, 0.1, -1.45, 1.45, 0.0, 0.0, 0.0], [-0.85, -0.1, -1.4, 0.6, 0.0, 0.0, 0.0],
                    both=False, sweep=lateral, head_yaw=0.2),
        # iconic loop: the hand circles once and lands where it started, on the beat
        _left_shape("circle", loop_centre, loop_centre, both=False, loop_u=[-0.1, 0.0, 0.0, 0.15, 0.0, 0.0, 0.0],
                    loop_w=[0.0, -0.12, -0.15, 0.0, 0.0, 0.0, 0.0], sweep=lateral, stroke_scale=1.6),
        _left_shape("circle_both", loop_centre, loop_centre, both=True, loop_u=[-0.1, 0.0, 0.0, 0.15, 0.0, 0.0, 0.0],
                    loop_w=[0.0, -0.1, -0.12, 0.0, 0.0, 0.0, 0.0], sweep=lateral, stroke_scale=1.6),
        # shrug-ish: forearms open outward, palms up
        _left_shape("shrug", [-0.15, 0.1, -1.45, 1.0, 0.3, 0.1, 0.0], [-0.3, -0.45, -1.45, 1.45, 0.8, 0.0, 0.0],
                    both=True, sweep=vertical),
        # hand raised high, palm out
        _left_shape("hand_raise", [-0.4, 0.0, -1.45, 1.3, 0.2, 0.1, 0.0], [-1.1, -0.25, -1.45, 1.5, 0.6, 0.0, 0.0],
                    both=False, sweep=lateral, head_yaw=0.1, weight=0.6),
        # offering: the forearm extends forward, palm up
        _left_shape("offer", [-0.25, 0.1, -1.35, 1.35, 0.9, 0.1, 0.0], [-0.6, 0.0, -1.45, 0.75, 1.3, -0.15, 0.0],
                    both=False, arc=[-0.05, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0], sweep=lateral, weight=1.5),
    ]  # fmt: skip
    shapes: list[GestureShape] = []
    for shape in authored:
        shapes.append(shape)
        if not shape.arms[1]:
            shapes.append(mirrored(shape))
    return shapes
