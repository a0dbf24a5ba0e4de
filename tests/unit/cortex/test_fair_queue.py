"""The fair scheduling policy on a virtual clock: who gets a shared single-worker model, and when."""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest

from services.cortex.fair_queue import FairPolicy, FairQueue

POLICY = FairPolicy(quantum_s=0.1, refill_s=2.0, park_s=8.0, half_life_s=10.0)
TOKEN_S = 0.025  # one step of a generation: a token on the embedded model


@dataclass
class Work:
    session: str
    at: float  # submitted
    steps: int
    lane: int | None = None
    background: bool = False
    started: float | None = None
    finished: float | None = None
    left: int = field(init=False)

    def __post_init__(self) -> None:
        self.left = self.steps


def serve(queue: FairQueue[str], work: dict[str, Work], until: float = 600.0) -> None:
    """Run `work` on one worker, step by step, as FairWorker does: submitted at their times, each step TOKEN_S."""
    now, pending = 0.0, sorted(work, key=lambda key: work[key].at)

    def arrive() -> None:
        while pending and work[pending[0]].at <= now:
            key = pending.pop(0)
            queue.submit(key, work[key].session, work[key].at, work[key].lane, work[key].background)

    while now < until and (pending or any(w.finished is None for w in work.values())):
        arrive()
        key = queue.start(now)
        if key is None:
            wake = [t for t in (queue.wake_at(now), work[pending[0]].at if pending else None) if t is not None]
            assert wake, "work is waiting but nothing will wake the worker"
            now = max(now, min(wake))
            continue
        job = work[key]
        job.started = now if job.started is None else job.started
        while job.left:
            now += TOKEN_S
            job.left -= 1
            arrive()
            if job.left and queue.preempt(now):
                break
        if not job.left:
            job.finished = now
        queue.stop(now, finished=not job.left)


def test_a_new_session_waits_at_most_a_quantum_behind_six_long_generations() -> None:
    """Issue 32: six story generations queued ahead pushed a seventh session's first audio from 0.35 s to 15.6 s;
    served in arrival order, this probe would start after 120 s of their work."""
    work = {f"story{i}": Work(f"s{i}", at=0.01 * i, steps=800) for i in range(6)}  # 20 s each, none with audio yet
    work["probe"] = Work("probe", at=10.0, steps=12)  # up to its first sentence
    serve(FairQueue(POLICY), work)
    probe = work["probe"]
    assert probe.started is not None and probe.finished is not None
    assert probe.started - probe.at <= POLICY.quantum_s + TOKEN_S
    assert probe.finished - probe.at <= POLICY.quantum_s + TOKEN_S + 12 * TOKEN_S  # not interrupted once it runs
    assert all(w.finished is not None for w in work.values())  # and the stories still finish


def test_sessions_that_used_the_worker_less_recently_go_first() -> None:
    queue: FairQueue[str] = FairQueue(POLICY)
    queue.submit("heavy", "a", 0.0)
    assert queue.start(0.0) == "heavy"
    queue.stop(5.0, finished=True)  # session a used the worker for 5 s
    queue.submit("a", "a", 5.0)
    queue.submit("b", "b", 5.1)  # later, but b has had nothing
    assert queue.start(5.1) == "b"
    queue.stop(5.2, finished=True)
    assert queue.start(5.2) == "a"
    queue.stop(5.3, finished=True)
    # Use decays: minutes later, a's 5 s count for nothing and arrival order decides again.
    queue.submit("a-later", "a", 300.0)
    queue.submit("c", "c", 300.1)
    assert queue.start(300.1) == "a-later"


def test_equally_entitled_sessions_share_the_worker_by_quanta() -> None:
    queue: FairQueue[str] = FairQueue(POLICY)
    queue.submit("a", "a", 0.0)
    queue.submit("b", "b", 0.0)
    assert queue.start(0.0) == "a"  # the earlier (the same use: none)
    assert not queue.preempt(0.05)  # within its quantum
    assert queue.preempt(0.1)  # a quantum of use: b, with none, goes first now
    queue.stop(0.1, finished=False)
    assert queue.start(0.1) == "b"


def test_work_ahead_of_playback_gives_way_to_due_work_at_its_next_step() -> None:
    queue: FairQueue[str] = FairQueue(POLICY)
    queue.playing("teller", lane=1, runs_out=5.0)  # 5 s of story queued: not due until 3 s, not parked
    queue.submit("story", "teller", 0.0, lane=1)
    assert queue.start(0.0) == "story"
    assert not queue.preempt(0.025)
    queue.submit("probe", "asker", 0.025, lane=7)  # a response with no audio yet: due
    assert queue.preempt(0.05)  # before its quantum is up
    queue.stop(0.05, finished=False)
    assert queue.start(0.05) == "probe"


def test_a_playing_responses_next_work_is_due_refill_s_before_its_audio_runs_out() -> None:
    queue: FairQueue[str] = FairQueue(POLICY)
    queue.playing("teller", lane=1, runs_out=10.0)
    queue.playing("heavy", lane=1, runs_out=0.5)
    queue.submit("next sentence", "teller", 0.0, lane=1)
    queue.submit("other", "heavy", 0.0, lane=1)
    assert queue.start(0.0) == "other"  # due now (its audio runs out in 0.5 s); the teller's is due at 8 s
    queue.stop(9.0, finished=False)  # session heavy used 9 s of it; the teller's is due since 8 s
    assert queue.start(9.0) == "next sentence"


def test_a_response_not_heard_yet_goes_before_one_whose_audio_runs_low() -> None:
    queue: FairQueue[str] = FairQueue(POLICY)
    queue.submit("earlier", "asker", 0.0)
    assert queue.start(0.0) == "earlier"
    queue.stop(3.0, finished=True)  # the asker has used the worker far more
    queue.playing("teller", lane=1, runs_out=3.5)
    queue.submit("running low", "teller", 3.0, lane=1)
    queue.submit("first words", "asker", 3.0, lane=2)
    assert queue.start(3.0) == "first words"


def test_work_far_ahead_of_playback_is_parked_until_the_listener_catches_up() -> None:
    queue: FairQueue[str] = FairQueue(POLICY)
    queue.playing("teller", lane=1, runs_out=30.0)
    queue.submit("story", "teller", 0.0, lane=1)
    assert queue.start(0.0) is None  # 30 s of audio ahead: it waits, the worker is idle for anyone else
    assert queue.wake_at(0.0) == 30.0 - POLICY.park_s
    assert queue.start(22.0) == "story"
    assert queue.preempt(22.1) is False
    queue.playing("teller", lane=1, runs_out=40.0)  # it wrote 10 s more
    assert queue.preempt(22.2)  # parked again: it yields at once


def test_a_new_response_of_a_playing_session_is_not_held_by_the_old_ones_audio() -> None:
    queue: FairQueue[str] = FairQueue(POLICY)
    queue.playing("teller", lane=1, runs_out=30.0)
    queue.submit("reply to a barge-in", "teller", 0.0, lane=2)
    assert queue.start(0.0) == "reply to a barge-in"


def test_background_work_runs_only_when_nothing_else_is_eligible() -> None:
    queue: FairQueue[str] = FairQueue(POLICY)
    queue.submit("prefill", "a", 0.0, background=True)
    queue.playing("teller", lane=1, runs_out=30.0)
    queue.submit("parked story", "teller", 0.0, lane=1)
    queue.submit("decode", "b", 0.1)
    assert queue.start(0.1) == "decode"
    queue.stop(0.2, finished=True)
    assert queue.start(0.2) == "prefill"  # the story is parked: the worker would idle otherwise
    queue.stop(0.3, finished=True)
    queue.submit("prefill 2", "a", 0.3, background=True)
    queue.submit("ahead", "c", 0.3, lane=1)
    queue.playing("c", lane=1, runs_out=5.0)  # not due, but not background either
    assert queue.start(0.3) == "ahead"


def test_a_forgotten_session_leaves_nothing_behind() -> None:
    queue: FairQueue[str] = FairQueue(POLICY)
    queue.playing("gone", lane=1, runs_out=30.0)
    queue.submit("x", "gone", 0.0, lane=1)
    queue.submit("y", "gone", 0.0, background=True)
    queue.submit("z", "stays", 0.0)
    assert sorted(queue.forget("gone")) == ["x", "y"]
    assert queue.waiting == 1
    assert queue.start(0.0) == "z"
    queue.stop(1.0, finished=True)
    assert queue.forget("stays") == [] and not queue._use and not queue._runs_out


def test_misuse_is_refused() -> None:
    queue: FairQueue[str] = FairQueue(POLICY)
    queue.submit("a", "s", 0.0)
    with pytest.raises(ValueError, match="already queued"):
        queue.submit("a", "s", 0.0)
    queue.start(0.0)
    with pytest.raises(RuntimeError, match="still running"):
        queue.start(0.0)
    with pytest.raises(ValueError, match="park_s"):
        FairPolicy(quantum_s=0.1, refill_s=2.0, park_s=2.0, half_life_s=10.0)
