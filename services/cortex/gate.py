"""Fast Interruption Gate (paper section 3.2): sustained user speech during robot playback → early abort.

Pure and synchronous; times are seconds on the session's clock. Policy:

- The gate is armed only while playback is active and listening mode is off.
- It measures the ongoing speech segment from VAD speech start, or from playback start when the user
  was already speaking (speech before the robot talks is not an interruption of it).
- When that reaches `threshold_s` (450 ms), it fires once for the segment; shorter speech (a filler,
  a cough) never fires. Speech end re-arms it for the next segment.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class EarlyAbort:
    speech_started_at: float  # the segment's VAD start
    fired_at: float

    @property
    def sustained_s(self) -> float:
        return self.fired_at - self.speech_started_at


class InterruptionGate:
    def __init__(self, threshold_s: float) -> None:
        if threshold_s <= 0:
            raise ValueError("threshold_s must be positive")
        self.threshold_s = threshold_s
        self.speech_started_at: float | None = None
        self.playback_started_at: float | None = None
        self.listening = False
        self._fired = False

    # --- inputs --------------------------------------------------------------------------------

    def on_playback(self, active: bool, now: float) -> EarlyAbort | None:
        if active and self.playback_started_at is None:
            self.playback_started_at = now
        elif not active:
            self.playback_started_at = None
        return self._check(now)

    def set_listening(self, listening: bool) -> None:
        self.listening = listening

    def on_speech_start(self, now: float) -> EarlyAbort | None:
        if self.speech_started_at is None:
            self.speech_started_at = now
            self._fired = False
        return self._check(now)

    def on_speech(self, now: float) -> EarlyAbort | None:
        """VAD reports speech continuing (once per audio chunk)."""
        return self._check(now)

    def on_speech_end(self, now: float) -> None:
        self.speech_started_at = None
        self._fired = False

    # --- the decision --------------------------------------------------------------------------

    @property
    def armed(self) -> bool:
        return self.playback_started_at is not None and not self.listening

    def _check(self, now: float) -> EarlyAbort | None:
        if self._fired or self.speech_started_at is None or not self.armed:
            return None
        assert self.playback_started_at is not None
        counted_from = max(self.speech_started_at, self.playback_started_at)
        if now - counted_from + 1e-9 < self.threshold_s:
            return None
        self._fired = True
        return EarlyAbort(self.speech_started_at, now)
