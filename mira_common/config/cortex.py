"""CORTEX's tunables: the turn arbiter's word lists and names (services/cortex)."""

from __future__ import annotations

from pydantic import Field

from mira_common.config.sections import Section


class ArbiterConfig(Section):
    """Deterministic rules of the Deliberative Turn Arbiter (paper section 3.2); lower-case phrases."""

    robot_name: str = Field("MIRA", min_length=1)
    wake_words: tuple[str, ...] = ("mira", "hey mira", "ok mira")
    fillers: tuple[str, ...] = (
        "um", "uh", "umm", "uhm", "hmm", "hm", "er", "erm", "ah", "eh", "mm", "mhm", "oh", "ooh", "uhh",
    )  # fmt: skip
    laughter: tuple[str, ...] = ("haha", "hahaha", "ha ha", "hehe", "lol", "heh")
    backchannels: tuple[str, ...] = (
        "uh-huh", "uh huh", "mm-hmm", "mm hmm", "yeah", "yes", "yep", "okay", "ok", "right", "sure", "i see",
        "got it", "cool", "nice", "wow", "really", "alright", "all right",
    )  # fmt: skip
    stop_phrases: tuple[str, ...] = (
        "stop", "stop talking", "please stop", "please stop talking", "be quiet", "quiet", "shut up",
        "that's enough", "enough", "cancel", "never mind", "nevermind", "stop it",
    )  # fmt: skip
    echo_overlap: float = Field(0.8, gt=0, le=1, description="share of words also in the robot's utterance")
    echo_min_words: int = Field(2, ge=1)
    backend_timeout_ms: float = Field(3000.0, gt=0, description="model/classifier query budget")
