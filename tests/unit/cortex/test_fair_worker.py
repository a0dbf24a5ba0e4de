"""The fair worker's thread: jobs run step by step, suspend and resume, fail and end where their callers see it."""

from __future__ import annotations

import threading
import time
from collections.abc import Generator, Iterator

import pytest

from services.cortex.fair_queue import FairPolicy
from services.cortex.fair_worker import FairWorker

POLICY = FairPolicy(quantum_s=0.01, refill_s=1.0, park_s=2.0, half_life_s=10.0)
STEP_S = 0.002
TIMEOUT_S = 10.0


@pytest.fixture
def worker() -> Iterator[FairWorker]:
    worker = FairWorker("test", POLICY)
    yield worker
    worker.shutdown()


def steps(log: list[str], name: str, count: int) -> Generator[None, None, str]:
    for index in range(count):
        time.sleep(STEP_S)
        log.append(f"{name}{index}")
        yield
    return name


def test_a_short_job_overtakes_a_long_one_which_then_resumes_where_it_stopped(worker: FairWorker) -> None:
    log: list[str] = []
    long = worker.submit("storyteller", steps(log, "L", 200))
    while len(log) < 20:  # the long job has run a while: its session has used the worker
        time.sleep(STEP_S)
    submitted_at = len(log)
    short = worker.submit("asker", steps(log, "S", 3))
    assert short.future.result(TIMEOUT_S) == "S"
    assert long.future.result(TIMEOUT_S) == "L"
    assert log.index("S2") < log.index("L199")  # served long before the story ended
    assert log.index("S0") - submitted_at <= POLICY.quantum_s / STEP_S + 5  # within about a quantum
    assert [entry for entry in log if entry[0] == "L"] == [f"L{i}" for i in range(200)]  # resumed in order
    assert worker.switches >= 1


def test_a_cancelled_job_is_closed_on_the_worker_thread_and_its_future_gets_none(worker: FairWorker) -> None:
    log: list[str] = []
    closed: list[str] = []
    blocker = threading.Event()

    def story() -> Iterator[None]:
        try:
            yield from steps(log, "L", 1000)
        finally:
            closed.append(threading.current_thread().name)

    suspended = worker.submit("storyteller", story())
    while len(log) < 20:
        time.sleep(STEP_S)
    first = worker.call("asker", lambda: blocker.wait(TIMEOUT_S))  # takes the worker from the story
    time.sleep(POLICY.quantum_s * 5)
    worker.cancel(suspended)
    ran = len(log)
    blocker.set()
    assert first.future.result(TIMEOUT_S) is True
    assert suspended.future.result(TIMEOUT_S) is None
    assert closed == ["cortex-test"]  # its `finally` (where a model stream releases its work) ran on the worker
    assert len(log) == ran < 1000


def test_a_failing_job_reports_to_its_caller_and_the_worker_goes_on(worker: FairWorker) -> None:
    def failing() -> None:
        raise RuntimeError("model crashed")

    with pytest.raises(RuntimeError, match="model crashed"):
        worker.call("a", failing).future.result(TIMEOUT_S)
    assert worker.call("a", lambda: 42).future.result(TIMEOUT_S) == 42


def test_a_parked_job_waits_until_its_listener_has_heard_enough(worker: FairWorker) -> None:
    now = time.monotonic()
    worker.playing("teller", lane=1, runs_out=now + POLICY.park_s + 0.2)
    parked = worker.call("teller", time.monotonic, lane=1)
    other = worker.call("asker", time.monotonic)
    assert other.future.result(TIMEOUT_S) < now + 0.1  # the worker is not held by the parked job
    assert parked.future.result(TIMEOUT_S) >= now + 0.2


def test_a_forgotten_sessions_queued_jobs_end_without_running(worker: FairWorker) -> None:
    ran: list[str] = []
    blocker = threading.Event()
    first = worker.call("a", lambda: blocker.wait(TIMEOUT_S))
    queued = worker.call("gone", lambda: ran.append("gone"))
    worker.forget("gone")
    blocker.set()
    assert first.future.result(TIMEOUT_S) is True
    assert queued.future.result(TIMEOUT_S) is None
    assert ran == []


def test_after_shutdown_nothing_more_is_taken() -> None:
    worker = FairWorker("test", POLICY)
    worker.shutdown()
    with pytest.raises(RuntimeError, match="shut down"):
        worker.call("a", lambda: None)
