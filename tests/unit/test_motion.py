"""The motion primitives the controller executes and the bridge checks: quintic speed bounds, the stop along a path."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from mira_common.motion.path_stop import PathStop
from mira_common.motion.quintic import JointState, Quintic

TICK = 1 / 250


def random_quintic(rng: np.random.Generator, duration: float = 1 / 30) -> Quintic:
    n = 8
    start = JointState(rng.normal(size=n), rng.normal(size=n) * 3, rng.normal(size=n) * 100)
    end = JointState(rng.normal(size=n) * 0.1, rng.normal(size=n) * 3, rng.normal(size=n) * 100)
    return Quintic.between(start, end, 2.0, 2.0 + duration)


def test_speed_bounds_never_miss_a_peak_between_ticks_and_stay_close() -> None:
    rng = np.random.default_rng(0)
    for _ in range(10):
        segment = random_quintic(rng)
        edges = np.append(np.arange(segment.t0, segment.t1, TICK), segment.t1)
        bounds = segment.speed_bounds(edges)
        fine = np.linspace(segment.t0, segment.t1, 1001)
        # The velocity quartic on the fine grid, in one product.
        s = (fine - segment.t0)[:, None] ** np.arange(5)
        speed = np.abs(s @ (segment.coeffs[1:] * np.arange(1, 6)[:, None]))
        for k, (a, b) in enumerate(itertools.pairwise(edges)):
            peak = speed[(fine >= a) & (fine <= b)].max(axis=0)
            assert np.all(bounds[k] >= peak - 1e-9)
            assert np.all(bounds[k] <= peak * 1.1 + 1e-6)  # a bound, not a guess: within 10 % over one tick


def test_positions_match_the_state() -> None:
    segment = random_quintic(np.random.default_rng(1))
    times = np.linspace(segment.t0 - 0.01, segment.t1 + 0.01, 9)  # clamped outside the segment, like state
    np.testing.assert_allclose(segment.positions(times), [segment.state(t).q for t in times], atol=1e-12)


def test_a_path_stop_starts_smoothly_stays_on_the_path_and_ends_at_rest() -> None:
    path = [random_quintic(np.random.default_rng(2), duration=0.2)]
    t0, duration = path[0].t0 + 0.03, 0.1
    stop = PathStop(path, t0, duration)
    begin, on_path = stop.state(t0), path[0].state(t0)
    np.testing.assert_allclose([begin.q, begin.v, begin.a], [on_path.q, on_path.v, on_path.a], atol=1e-12)
    end = stop.state(t0 + duration)
    np.testing.assert_allclose(end.q, path[0].state(t0 + duration / 2).q, atol=1e-12)  # half the plan time
    assert np.all(end.v == 0) and np.all(end.a == 0)
    assert stop.done(t0 + duration) and not stop.done(t0 + duration * 0.99)
    planned = np.abs([path[0].state(t).v for t in np.linspace(t0, t0 + duration / 2, 200)]).max(axis=0)
    stopping = np.abs([stop.state(t).v for t in np.linspace(t0, t0 + duration, 200)]).max(axis=0)
    assert np.all(stopping <= planned + 1e-12)
    assert stop.state(t0 + duration * 2).q == pytest.approx(end.q)  # holds the end
