"""One thread serving a `FairQueue`: the work of every session on a model that takes one call at a time.

A job is an iterator run step by step on the thread (a generation steps once per piece it posts, a synthesis
once per chunk, a decode is one step); between two steps the queue may hand the thread to another session's job,
and the suspended one resumes where it stopped later. A job's future gets the iterator's return value or its
exception; a cancelled job ends before its next step, closed on this thread (its `finally` may touch the model),
and its future gets None.
"""

from __future__ import annotations

import itertools
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Future
from dataclasses import dataclass, field
from typing import Any

from services.cortex.fair_queue import FairPolicy, FairQueue


@dataclass(eq=False)
class Job:
    steps: Iterator[Any]
    future: Future[Any] = field(default_factory=Future)
    cancelled: bool = False

    def end(self) -> None:
        close = getattr(self.steps, "close", None)
        if close is not None:
            close()
        if not self.future.done():
            self.future.set_result(None)


class FairWorker:
    def __init__(self, name: str, policy: FairPolicy, clock: Callable[[], float] = time.monotonic) -> None:
        self.name = name
        self._clock = clock
        self._queue: FairQueue[int] = FairQueue(policy)
        self._jobs: dict[int, Job] = {}
        self._ids = itertools.count()
        self._cond = threading.Condition()
        self._closed = False
        self.switches = 0  # jobs suspended for another's turn: each may cost the model a state swap
        self._thread = threading.Thread(target=self._serve, name=f"cortex-{name}", daemon=True)
        self._thread.start()

    def submit(self, session: str, steps: Iterator[Any], lane: int | None = None, background: bool = False) -> Job:
        """Queue `steps` for `session` (`lane`: the response it serves); its future completes when they end."""
        job = Job(steps)
        job.future.set_running_or_notify_cancel()  # cancelled through `cancel`, which ends it on the thread
        with self._cond:
            if self._closed:
                raise RuntimeError(f"the {self.name} worker has shut down")
            key = next(self._ids)
            self._jobs[key] = job
            self._queue.submit(key, session, self._clock(), lane, background)
            self._cond.notify()
        return job

    def call(self, session: str, work: Callable[[], Any], lane: int | None = None, background: bool = False) -> Job:
        """`work()` as a one-step job: its future gets what it returns."""

        def once() -> Iterator[None]:
            return work()
            yield  # a generator, so that `work` runs on the thread, at the job's one step

        return self.submit(session, once(), lane, background)

    def cancel(self, job: Job) -> None:
        with self._cond:
            job.cancelled = True
            self._cond.notify()

    def playing(self, session: str, lane: int, runs_out: float) -> None:
        """The audio that response `lane` of `session` has queued plays out at `runs_out`."""
        with self._cond:
            self._queue.playing(session, lane, runs_out)
            self._cond.notify()  # a parked job's time may have come

    def forget(self, session: str) -> None:
        """The session has ended: its waiting jobs are cancelled and its share of the worker is forgotten."""
        with self._cond:
            for key in self._queue.forget(session):
                self._jobs[key].cancelled = True
            self._cond.notify()

    @property
    def waiting(self) -> int:
        with self._cond:
            return self._queue.waiting

    def shutdown(self) -> None:
        with self._cond:
            self._closed = True
            self._cond.notify()

    # --- the thread -------------------------------------------------------------------------------------

    def _serve(self) -> None:
        while True:
            with self._cond:
                key = self._next()
                if key is None:
                    break
                job = self._jobs[key]
            finished = self._run(job)
            with self._cond:
                self._queue.stop(self._clock(), finished)
                if finished:
                    del self._jobs[key]
                else:
                    self.switches += 1
        with self._cond:
            left, self._jobs = list(self._jobs.values()), {}
        for job in left:
            job.end()

    def _next(self) -> int | None:
        """The next job to run, after ending the cancelled ones (none is running now); None once shut down."""
        while not self._closed:
            for key in [key for key, job in self._jobs.items() if job.cancelled]:
                self._queue.cancel(key)
                self._jobs.pop(key).end()
            now = self._clock()
            key = self._queue.start(now)
            if key is not None:
                return key
            wake = self._queue.wake_at(now)
            self._cond.wait(None if wake is None else max(0.0, wake - now))
        return None

    def _run(self, job: Job) -> bool:
        """Steps of `job` until it ends (True) or the queue gives the thread to another job (False)."""
        while True:
            if job.cancelled:
                job.end()
                return True
            try:
                next(job.steps)
            except StopIteration as stop:
                job.future.set_result(stop.value)
                return True
            except Exception as exc:  # the job's failure goes to its caller, through the future
                job.future.set_exception(exc)
                return True
            with self._cond:
                if self._queue.preempt(self._clock()):
                    return False
