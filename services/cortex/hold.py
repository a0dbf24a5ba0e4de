"""Words that stop the robot's speech the moment a partial transcript holds them ("stop", "wait", "quiet").

A short command is over before the interruption gate's 450 ms of speech and would otherwise wait for
the end of the turn. Heard while the robot speaks, at the start of the utterance after any fillers,
politeness or the robot's name ("um, please stop", "okay MIRA, wait"), a stop or hold phrase stops the
speech on the first partial that has it. Nothing is decided for good here: the final transcript is
arbitrated as any other, and if it turns out not to be for the robot ("stop it, Tommy" said to a child)
the stopped response continues where it was cut, as after any false interruption.
"""

from __future__ import annotations

from mira_common.config import ArbiterConfig
from services.cortex.arbiter import phrase

LEAD_INS = {"please", "okay", "ok", "oh", "hey", "so", "well", "no", "sorry", "excuse", "me"}


class HoldPhrases:
    def __init__(self, config: ArbiterConfig) -> None:
        phrases = {phrase(p) for p in (*config.stop_phrases, *config.hold_phrases)}
        self._phrases = sorted((p.split() for p in phrases if p), key=len, reverse=True)
        self._lead_ins = LEAD_INS | {phrase(p) for p in config.fillers} | set(phrase(config.robot_name).split())

    def heard(self, transcript: str) -> str | None:
        """The stop or hold phrase `transcript` opens with (after lead-ins), or None."""
        tokens = phrase(transcript).split()
        while tokens and tokens[0] in self._lead_ins:
            tokens = tokens[1:]
        for words in self._phrases:
            if tokens[: len(words)] == words:
                return " ".join(words)
        return None
