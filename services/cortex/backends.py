"""Which arbiter backend CORTEX uses. The embedded default needs no model; LLM backends come with the
CORTEX service (issue 6) behind the same `ArbiterBackend` interface."""

from __future__ import annotations

from mira_common.config import MiraConfig
from services.cortex.arbiter import LexicalClassifier, TurnArbiter


def build_arbiter(config: MiraConfig) -> TurnArbiter:
    return TurnArbiter(config.arbiter, LexicalClassifier(config.arbiter.robot_name))
