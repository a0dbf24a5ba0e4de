"""Fast Interruption Gate (paper section 3.2): sustained user speech during robot playback → early abort.

Pure and synchronous. Two clocks: the session's clock (`now`, seconds) for playback, and the input
audio's own clock (the `…_audio_s` arguments, seconds into the microphone audio) for the speech. Policy:

- The gate is armed only while playback is active and listening mode is off.
- Speech is the segment's voiced time on the audio clock: its voiced chunks summed, not onset to latest
  voiced chunk. The gaps a segment bridges (under `vad.min_silence_ms`) and chunks the echo guard
  attributes to the robot's playback are not voice, so a few stray echo chunks spread over a segment
  never add up to an interruption; and a stall in processing (chunks handled late, then in a burst)
  never stretches a filler into one. Speech that began before playback counts only from playback start
  (speech before the robot talks is not an interruption of it): the count is the smaller of the two.
- When that reaches `threshold_s` (450 ms), it fires once for the segment; shorter speech (a filler,
  a cough) never fires. Speech end re-arms it for the next segment.
- `lead_s` before that (beyond the paper), it says once that the threshold is near (`Approaching`): a
  controller that confirms a stop with words has the speech so far decoded then, so that its words are in
  when the gate fires instead of a decode later.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class EarlyAbort:
    sustained_s: float  # the speech counted against the threshold when the gate fired
    fired_at: float  # session clock


@dataclass(frozen=True)
class Approaching:
    sustained_s: float  # the speech counted so far, `lead_s` or less short of the threshold


GateEvent = EarlyAbort | Approaching


@dataclass
class _Segment:
    voiced_s: float
    approached: bool = False
    fired: bool = False


class InterruptionGate:
    def __init__(self, threshold_s: float, lead_s: float = 0.0) -> None:
        if threshold_s <= 0:
            raise ValueError("threshold_s must be positive")
        if not 0 <= lead_s < threshold_s:
            raise ValueError("lead_s must be at least 0 and less than threshold_s")
        self.threshold_s = threshold_s
        self.lead_s = lead_s
        self.playback_started_at: float | None = None
        self.listening = False
        self._segment: _Segment | None = None

    # --- inputs --------------------------------------------------------------------------------

    def on_playback(self, active: bool, now: float) -> GateEvent | None:
        if active and self.playback_started_at is None:
            self.playback_started_at = now
        elif not active:
            self.playback_started_at = None
        return self._check(now)

    def set_listening(self, listening: bool) -> None:
        self.listening = listening

    def on_speech_start(self, voiced_s: float, now: float) -> GateEvent | None:
        """VAD opened a segment on `voiced_s` of voiced audio."""
        if self._segment is None:
            self._segment = _Segment(voiced_s)
        return self._check(now)

    def on_speech(self, voiced_s: float, now: float) -> GateEvent | None:
        """VAD reports a voiced chunk; the segment has `voiced_s` of voiced audio so far (once per chunk)."""
        if self._segment is not None:
            self._segment.voiced_s = max(self._segment.voiced_s, voiced_s)
        return self._check(now)

    def on_speech_end(self) -> None:
        self._segment = None

    # --- the decision --------------------------------------------------------------------------

    @property
    def armed(self) -> bool:
        return self.playback_started_at is not None and not self.listening

    def _check(self, now: float) -> GateEvent | None:
        segment = self._segment
        if segment is None or segment.fired or not self.armed:
            return None
        assert self.playback_started_at is not None
        counted = min(segment.voiced_s, now - self.playback_started_at)
        if counted + 1e-9 < self.threshold_s:
            if self.lead_s and not segment.approached and counted + 1e-9 >= self.threshold_s - self.lead_s:
                segment.approached = True
                return Approaching(counted)
            return None
        segment.fired = True
        return EarlyAbort(counted, now)
