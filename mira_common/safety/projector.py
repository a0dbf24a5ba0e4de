"""Safety projection: the last check every accepted 30 Hz frame passes before it reaches the controller.

Policy, from the last safe frame ``q_safe``:

1. a non-finite frame is held (``q_safe`` is sent again);
2. the frame is clamped into the joint limits shrunk by ``joint_limit_margin_rad``;
3. it passes as is if every joint moves at most ``velocity_scale × velocity_limit × dt`` from ``q_safe``,
   no self-collision pair is closer than ``min_clearance_m`` (exact ``mj_geomDistance``) and the straight
   path from ``q_safe`` touches nothing. Passing only frames that keep the clearance, not merely those
   that do not touch, means a passed frame honours it and the projection always starts from a frame
   that satisfies what it enforces; what this adds to the projection are frames between contact and
   the clearance;
4. otherwise mink projects it: a posture task towards the clamped frame under the joint limits, the
   velocity limits and collision avoidance, solved ``ik_iterations`` times over ``dt / n`` each, so the
   summed step stays within the velocity budget by construction (limits: ``mira_common.safety.limits``).
   Each step is checked against the real geometry and halved while it would end inside the clearance
   (``mira_common.safety.vetted_step``; the floor: see ``_solve``);
5. of mink's iterates, made exact on limits and budget, the furthest with no self-contact (MuJoCo
   contacts at distance <= 0) and a contact-free straight path from ``q_safe`` is sent; with none, the
   frame is held;
6. given an ``executable`` test (the bridge's: the path the controller will execute to the frame, at its
   own rate, ``mira_common.safety.executed_path``), a frame passes or an iterate is sent only if it passes it
   too (a frame that fails it is projected, reason "executed_path"); if even the nearest reachable iterate
   fails it, its step is halved until it passes, and held if not even 1/8 of it does.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum

import mink
import numpy as np

from mira_common.collision import SelfCollisionChecker
from mira_common.config.bridge import SafetyConfig
from mira_common.robot import RobotDescription
from mira_common.safety.limits import LimitStack
from mira_common.safety.vetted_step import MAX_STEP_HALVINGS, has_converged, vetted_step

# Path samples per radian of summed joint motion: <= 5 cm between samples at a 1 m lever, under the
# 7-18 cm thickness of the arm capsules and the head (measured: 4 samples already find 50 of 56 such paths).
_SWEEP_STEP_RAD = 0.05


class Outcome(StrEnum):
    PASSED = "passed"
    CLAMPED = "clamped"  # moved into the joint limits, otherwise as commanded
    PROJECTED = "projected"  # replaced by the nearest safe frame mink found
    HELD = "held"  # the last safe frame is sent again


@dataclass(frozen=True)
class ProjectionResult:
    q: np.ndarray  # float64 (nq,): within the joint limits, collision-free, within budget of the last safe frame
    outcome: Outcome
    # "" when passed; clamped: "joint_limits"; projected: "self_collision" (closer than the clearance; wins
    # over the others), "velocity", "swept_collision" (straight path through a contact), "executed_path" (the
    # executable test failed); held: "non_finite", "solver_failed", "blocked" (no step keeps the clearance),
    # "still_colliding" (no iterate is reachable), "executed_path" (not even 1/8 of a step passes the test).
    reason: str
    elapsed_s: float


class SafetyProjector:
    """Projects commanded frames onto safe ones; synchronous, single-threaded, reuses its MuJoCo buffers.

    Starts from the robot's home pose; ``reset`` it to the measured pose before a stream.
    """

    def __init__(self, robot: RobotDescription, config: SafetyConfig, dt: float) -> None:
        if dt <= 0.0:
            raise ValueError(f"dt must be > 0, got {dt}")
        self._robot = robot
        self._solver = config.solver
        model = robot.load_model()  # nq == nv (checked there): every joint is 1-dof, so integrating is adding
        margin = config.joint_limit_margin_rad
        self._lower = robot.lower + margin
        self._upper = robot.upper - margin
        if np.any(self._lower > self._upper):
            raise ValueError(f"joint_limit_margin_rad {margin} leaves some joint no range")
        self._dt = dt
        self._budget = config.velocity_scale * robot.velocity_limit * dt
        self._min_clearance = config.min_clearance_m
        self._checker = SelfCollisionChecker(model, robot)

        self._iterations = config.ik_iterations
        self._dt_iter = dt / config.ik_iterations
        self._configuration = mink.Configuration(model)
        self._posture = mink.PostureTask(model, cost=1.0)
        self._tasks: list[mink.Task] = [self._posture]
        # The QP's linearised distances lose up to `ik_step_clearance_loss_m` in a step: it aims that much wider.
        clearance = config.min_clearance_m + config.ik_step_clearance_loss_m
        self._stack = LimitStack.build(model, robot, config, self._dt_iter, clearance, margin)
        self._q_safe = robot.home.copy()
        self.reset(robot.home)

    @property
    def last_safe(self) -> np.ndarray:
        return self._q_safe.copy()

    @property
    def dt(self) -> float:
        """The source frame period the velocity budget is computed for."""
        return self._dt

    def validate_pose(self, q: np.ndarray) -> np.ndarray | None:
        """``q`` clamped into the shrunk joint limits if it is finite and keeps the clearance, else None.

        For targets reached by a timed transition rather than within one frame, so without velocity budget.
        """
        q = np.asarray(q, dtype=np.float64)
        if q.shape != self._q_safe.shape:
            raise ValueError(f"expected shape {self._q_safe.shape}, got {q.shape}")
        if not np.isfinite(q).all():
            return None
        q = np.clip(q, self._lower, self._upper)
        return q if self._clearance(q) >= self._min_clearance else None

    def transition_is_safe(self, start: np.ndarray, target: np.ndarray) -> bool:
        """Whether the straight joint-space path from ``start`` to ``target`` (ends included) is contact-free."""
        return not self._checker.check(start) and not self._checker.check(target) and self._path_is_free(start, target)

    def reset(self, q_safe: np.ndarray) -> None:
        """Restart from ``q_safe`` (e.g. the measured pose when a session opens); it must be safe itself."""
        q = np.asarray(q_safe, dtype=np.float64)
        if q.shape != self._q_safe.shape or not np.isfinite(q).all():
            raise ValueError(f"reset pose must be finite with shape {self._q_safe.shape}")
        if np.any(q < self._robot.lower) or np.any(q > self._robot.upper):
            raise ValueError("reset pose is outside the joint limits")
        # A measured pose may sit on a limit; the QP's configuration limit needs it inside the margin.
        q = np.clip(q, self._lower, self._upper)
        contacts = self._checker.check(q)
        if contacts:
            raise ValueError(f"reset pose is in self-collision: {contacts[0].geom1} / {contacts[0].geom2}")
        self._q_safe[:] = q

    def project(self, q_target: np.ndarray, executable: Callable[[np.ndarray], bool] | None = None) -> ProjectionResult:
        """The frame to send for ``q_target`` (one that ``executable`` passes, if given): the new last safe frame."""
        start = time.perf_counter()
        target = np.asarray(q_target, dtype=np.float64)
        if target.shape != self._q_safe.shape:
            raise ValueError(f"expected shape {self._q_safe.shape}, got {target.shape}")
        if not np.isfinite(target).all():
            return self._hold("non_finite", start)
        q = np.clip(target, self._lower, self._upper)
        within_budget = bool(np.all(np.abs(q - self._q_safe) <= self._budget))
        too_close = self._clearance(q) < self._min_clearance
        if within_budget and not too_close and self._path_is_free(self._q_safe, q):
            if executable is None or executable(q):
                if np.array_equal(q, target):
                    return self._accept(q, Outcome.PASSED, "", start)
                return self._accept(q, Outcome.CLAMPED, "joint_limits", start)
            reason = "executed_path"  # the controller's path to it would not keep what the frame does
        else:
            reason = "self_collision" if too_close else "velocity" if not within_budget else "swept_collision"
        try:
            iterates = self._solve(q, self._stack.limits)
        except Exception:
            try:
                iterates = self._solve(q, self._stack.fallback)
            except Exception:  # whatever fails in the QP stack, the controller gets the last safe frame
                return self._hold("solver_failed", start)
        if not iterates:
            return self._hold("blocked", start)  # even 1/8 of mink's first step would break the clearance
        # QP tolerances may overshoot a bound by ~1e-9: make limits and budget exact, then check that frame.
        lo = np.maximum(self._lower, self._q_safe - self._budget)
        hi = np.minimum(self._upper, self._q_safe + self._budget)
        # The furthest iterate the controller can reach on a straight path (and, given the test, on the path
        # it will execute): mink's iterates may bend around an obstacle that the chord to the last one cuts.
        nearest = None
        for candidate in reversed(iterates):
            np.clip(candidate, lo, hi, out=candidate)
            if self._checker.check(candidate) or not self._path_is_free(self._q_safe, candidate):
                continue
            if executable is None or executable(candidate):
                return self._accept(candidate, Outcome.PROJECTED, reason, start)
            nearest = candidate
        if executable is None or nearest is None:
            return self._hold("still_colliding", start)
        return self._shortened(nearest, executable, start)

    def _solve(self, goal: np.ndarray, limits: list[mink.Limit]) -> list[np.ndarray]:
        """mink's iterates from the last safe frame towards ``goal``, each step vetted on the real geometry.

        The QP sees only pairs within ``collision_detection_m``, linearised; one step of dt / n can move a
        hand several cm (measured: 6 cm per step with 8 steps), into a pair it never saw or past a curved
        surface. A step is accepted if it ends without penetration and no closer than ``min_clearance_m``
        (or, from inside that, no closer than it started); otherwise it is halved. Shortening costs motion
        (and separation speed), never safety: that is decided on the real geometry.
        """
        configuration = self._configuration
        q = self._q_safe.copy()
        configuration.update(q)
        self._posture.set_target(goal)
        clearance = self._clearance(q)
        iterates = []
        for _ in range(self._iterations):
            step = mink.solve_ik(configuration, self._tasks, self._dt_iter, self._solver, limits=limits)
            step *= self._dt_iter
            if not np.isfinite(step).all():
                raise mink.NoSolutionFound(self._solver)
            if has_converged(step):
                if not iterates:
                    iterates.append(q)  # the last safe frame is already the nearest one to the goal
                break  # later solves from this configuration would return the same step
            floor = min(clearance, self._min_clearance)
            vetted = vetted_step(q, step, floor, self._clearance)
            if vetted is None:
                break  # even 1/8 of this step would end below the floor
            q, clearance = vetted
            iterates.append(q)
            configuration.update(q)
        return iterates

    def _path_is_free(self, q0: np.ndarray, q1: np.ndarray) -> bool:
        """Whether the straight path from ``q0`` to ``q1`` keeps the clearance, ends excluded.

        Two safe ends are not enough: in one frame a whole-body jump can carry a forearm through the other
        (measured: 56 of 1800 frames of an adversarial replay did, all projections sliding around an
        obstacle). The controller's path between frames is close to this chord. Its samples keep
        ``min_clearance_m`` (or, from a start inside it, the start's clearance), as the controller's executed
        path must: sampled for contact alone, a hand grazing through the other between two samples (0.1 mm deep,
        both ends 12–15 mm apart) passed.
        """
        delta = q1 - q0
        samples = math.ceil(np.abs(delta).sum() / _SWEEP_STEP_RAD)
        if samples < 2:
            return True
        floor = min(self._min_clearance, self._clearance(q0))
        return all(self._clearance(q0 + delta * (k / samples)) >= floor for k in range(1, samples))

    def _clearance(self, q: np.ndarray) -> float:
        """Smallest pair distance at ``q``, saturated at ``min_clearance_m``."""
        # Exact distances: contact margins miss box-box near-contacts (fingers 4 mm apart passed a 10 mm margin).
        return self._checker.min_clearance(q, distmax=self._min_clearance)[0]

    def _shortened(self, q: np.ndarray, executable: Callable[[np.ndarray], bool], start: float) -> ProjectionResult:
        """``q``'s step halved until ``executable`` passes it, or held if not even 1/8 of it does.

        Points of a checked step (within the limits, the budget and on a contact-free chord): how far along it
        the controller may go is left to the path it will execute, checked by ``executable``.
        """
        step = q - self._q_safe
        for _ in range(MAX_STEP_HALVINGS):
            step *= 0.5
            if executable(self._q_safe + step):
                return self._accept(self._q_safe + step, Outcome.PROJECTED, "executed_path", start)
        return self._hold("executed_path", start)

    def _accept(self, q: np.ndarray, outcome: Outcome, reason: str, start: float) -> ProjectionResult:
        self._q_safe[:] = q
        return ProjectionResult(q.copy(), outcome, reason, time.perf_counter() - start)

    def _hold(self, reason: str, start: float) -> ProjectionResult:
        return ProjectionResult(self._q_safe.copy(), Outcome.HELD, reason, time.perf_counter() - start)
