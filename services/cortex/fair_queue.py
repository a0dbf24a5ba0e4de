"""Which session's work a shared single-worker model (dialogue model, TTS, ASR) runs next: a sans-I/O policy.

CORTEX has one worker per model for all its sessions (components.py). Served in arrival order, six sessions'
story generations pushed a seventh session's first audio from 0.35 s to 15.6 s (issue 32). This policy orders
the work by what a listener would hear:

- Work is *due* when a listener waits on it: all work of a response that has no audio yet (its generation up
  to the first sentence, that sentence's synthesis, the decode that ends a turn), and then, once the audio it
  has queued is within `refill_s` of running out, a response's next piece. Due work goes before work that only
  runs ahead of playback, a sliced job that is not due yields to due work at its next step, and a response that
  has no audio yet goes before one whose audio is running low: its listener already waits in silence.
- Among equally urgent work, the session that has used this worker least recently goes first (its use decays
  with `half_life_s`; equal use, in whole quanta: the earlier due first). A running job counts its running time
  in its session's use and gives way at the end of a `quantum_s` to a session that has used the worker less:
  long enough for a response's first phrase, so that the first of several listeners waiting at once is
  served to its first words rather than all of them sharing the worker by slices.
- Work not yet due runs earliest-due first while nothing is due, so the worker never idles while work waits;
  but work `park_s` or more ahead of its playback waits (parked) until its listener has heard more: a story's
  generation, 15× faster than speech, need not run far ahead of it.
- Background work (a prompt prefill: speculation) runs only when no other work is eligible.

Times are seconds on the caller's clock; jobs are any hashable keys.
"""

from __future__ import annotations

import math
from collections.abc import Hashable
from dataclasses import dataclass, field
from typing import Generic, TypeVar

K = TypeVar("K", bound=Hashable)
# How urgent a job is, most first: due work of a response not heard yet; due work of a playing response; work
# ahead of playback; background work.
SILENT, RUNNING_LOW, AHEAD, BACKGROUND = range(4)


@dataclass(frozen=True)
class FairPolicy:
    quantum_s: float  # a job runs at least this long before one ranked ahead of it takes the worker
    refill_s: float  # a playing response's next work is due this long before its audio runs out
    park_s: float | None  # work this far ahead of its playback waits; None: never parked
    half_life_s: float  # a session's use of the worker halves in this long

    def __post_init__(self) -> None:
        if self.quantum_s < 0 or self.refill_s < 0 or self.half_life_s <= 0:
            raise ValueError("quantum_s and refill_s must be ≥ 0 and half_life_s > 0")
        if self.park_s is not None and self.park_s <= self.refill_s:
            raise ValueError("park_s must exceed refill_s: parked work would already be due")


@dataclass
class _Job(Generic[K]):
    key: K
    session: str
    lane: int | None  # the response the job serves; None: no playback of its own (ASR, the arbiter)
    submitted: float
    order: int
    background: bool
    use: float = 0.0  # the session's use when the job was (re)queued: its rank among due work


@dataclass
class _Use:
    """A session's decayed time on the worker."""

    seconds: float = 0.0
    at: float = 0.0

    def value(self, now: float, half_life_s: float) -> float:
        return self.seconds * math.exp2(-(now - self.at) / half_life_s)


@dataclass
class FairQueue(Generic[K]):
    """The queued jobs of one worker, at most one of them running."""

    policy: FairPolicy
    _waiting: dict[K, _Job[K]] = field(default_factory=dict)
    _running: _Job[K] | None = None
    _slice_start: float = 0.0
    _use: dict[str, _Use] = field(default_factory=dict)
    _runs_out: dict[str, tuple[int, float]] = field(default_factory=dict)  # session → (lane, audio runs out at)
    _order: int = 0

    # --- what the caller reports ----------------------------------------------------------------------

    def submit(self, key: K, session: str, now: float, lane: int | None = None, background: bool = False) -> None:
        if key in self._waiting or (self._running is not None and self._running.key == key):
            raise ValueError(f"job {key!r} is already queued")
        self._order += 1
        job = _Job(key, session, lane, now, self._order, background)
        job.use = self._session_use(session, now)
        self._waiting[key] = job

    def playing(self, session: str, lane: int, runs_out: float) -> None:
        """The audio response `lane` of `session` has queued plays out at `runs_out`."""
        self._runs_out[session] = (lane, runs_out)

    def cancel(self, key: K) -> bool:
        """Drop a waiting job; False if it is not waiting (it runs, or has ended)."""
        return self._waiting.pop(key, None) is not None

    def forget(self, session: str) -> list[K]:
        """The session has ended: its state goes, and so do its waiting jobs (returned, for the caller to end)."""
        self._use.pop(session, None)
        self._runs_out.pop(session, None)
        dropped = [key for key, job in self._waiting.items() if job.session == session]
        for key in dropped:
            del self._waiting[key]
        return dropped

    # --- the worker -------------------------------------------------------------------------------------

    def start(self, now: float) -> K | None:
        """The job to run now, if any is eligible; it is running until `stop`."""
        if self._running is not None:
            raise RuntimeError(f"job {self._running.key!r} is still running")
        best = self._best(now)
        if best is None:
            return None
        del self._waiting[best.key]
        self._running, self._slice_start = best, now
        return best.key

    def preempt(self, now: float) -> bool:
        """Whether the running job should give up the worker now (between two of its steps)."""
        job = self._running
        if job is None:
            return False
        if self._parked(job, now):
            return True
        best = self._best(now)
        if best is None:
            return False
        ran = now - self._slice_start
        urgency, best_urgency = self._rank(job, now, ran)[0], self._rank(best, now)[0]
        if best_urgency != urgency:
            return best_urgency < urgency  # more urgent work takes over at once
        return ran >= self.policy.quantum_s and self._rank(best, now) < self._rank(job, now, ran)

    def stop(self, now: float, finished: bool) -> None:
        """The running job's slice ended at `now`; unless `finished`, it waits for its next slice."""
        job = self._running
        if job is None:
            raise RuntimeError("no job is running")
        self._running = None
        use = self._use.setdefault(job.session, _Use())
        use.seconds, use.at = use.value(now, self.policy.half_life_s) + (now - self._slice_start), now
        if not finished:
            job.use = use.seconds
            self._waiting[job.key] = job

    def wake_at(self, now: float) -> float | None:
        """When the next parked job becomes eligible, while nothing is eligible now (the worker sleeps till then)."""
        parked = [self._unparks(job) for job in self._waiting.values() if self._parked(job, now)]
        return min(parked) if parked else None

    @property
    def waiting(self) -> int:
        return len(self._waiting)

    # --- ranking ----------------------------------------------------------------------------------------

    def _best(self, now: float) -> _Job[K] | None:
        eligible = [job for job in self._waiting.values() if not self._parked(job, now)]
        return min(eligible, key=lambda job: self._rank(job, now), default=None)

    def _rank(self, job: _Job[K], now: float, running_s: float = 0.0) -> tuple[float, ...]:
        """Lowest first. `running_s`: how long the job has been running, counted in its session's use."""
        due = self._due_at(job)
        if job.background:
            return (BACKGROUND, job.order)
        if due > now:
            return (AHEAD, due, job.order)
        # A listener who has heard nothing of the response yet waits in silence: before one whose audio plays on.
        urgency = SILENT if self._playing(job) is None else RUNNING_LOW
        return (urgency, self._quanta(job.use + running_s), due, job.order)

    def _quanta(self, use_s: float) -> float:
        """Use in whole quanta: sessions less than a quantum apart are equal (a decayed use never reaches 0)."""
        return math.floor(use_s / self.policy.quantum_s) if self.policy.quantum_s > 0 else use_s

    def _due_at(self, job: _Job[K]) -> float:
        runs_out = self._playing(job)
        return job.submitted if runs_out is None else max(job.submitted, runs_out - self.policy.refill_s)

    def _parked(self, job: _Job[K], now: float) -> bool:
        return now < self._unparks(job)

    def _unparks(self, job: _Job[K]) -> float:
        runs_out = self._playing(job)
        if runs_out is None or self.policy.park_s is None or job.background:
            return -math.inf
        return runs_out - self.policy.park_s

    def _playing(self, job: _Job[K]) -> float | None:
        lane, runs_out = self._runs_out.get(job.session, (None, 0.0))
        return runs_out if lane is not None and lane == job.lane else None

    def _session_use(self, session: str, now: float) -> float:
        use = self._use.get(session)
        return use.value(now, self.policy.half_life_s) if use is not None else 0.0
