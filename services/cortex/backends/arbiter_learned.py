"""The turn arbiter's embedded default backend: the addressivity classifier (models/addressivity).

It says how likely what was heard is meant for the robot; meant for it, it is answered — at once, stopping the
robot's speech, when the robot is speaking. The classifier was trained on a corpus of the cases the rules leave
open (reactions to what the robot says, side talk named and unnamed, phone calls, a TV, corrections, changes of
subject, questions) and reports its accuracy on wordings it never saw (`mira eval arbiter`).
"""

from __future__ import annotations

from mira_common.config import ArbiterConfig
from mira_common.paths import repo_root
from mira_common.protocol.client import Decision
from models.addressivity.features import Heard
from models.addressivity.modeling import AddressivityModel
from services.cortex.arbiter import TurnContext


class LearnedArbiter:
    """An `ArbiterBackend` that asks the addressivity classifier."""

    name = "learned"

    def __init__(self, model: AddressivityModel, threshold_silent: float, threshold_speaking: float) -> None:
        self.model = model
        self.thresholds = {False: threshold_silent, True: threshold_speaking}
        model.probability(Heard("hello there", False, "", ()))  # the featurizer's first call is ~10 ms

    @classmethod
    def from_config(cls, config: ArbiterConfig) -> LearnedArbiter:
        model = AddressivityModel.load(repo_root() / config.learned_model)
        return cls(model, config.learned_threshold_silent, config.learned_threshold_speaking)

    def classify(self, context: TurnContext, preliminary: Decision) -> tuple[Decision, str]:
        history = tuple((turn.role, turn.text) for turn in context.history)
        heard = Heard(context.transcript, context.playback_active, context.robot_utterance, history)
        p = self.model.probability(heard)
        if p < self.thresholds[context.playback_active]:
            return Decision.IGNORE, f"not meant for the robot (p = {p:.2f})"
        return preliminary, f"meant for the robot (p = {p:.2f})"
