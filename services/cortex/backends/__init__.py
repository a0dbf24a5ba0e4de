"""CORTEX's speech and language backends behind the interfaces of `base.py`, chosen by configuration.

The turn arbiter's embedded default needs no model (`LexicalClassifier`); model backends plug in
behind the same `ArbiterBackend` interface.
"""

from __future__ import annotations

from mira_common.config import MiraConfig
from services.cortex.arbiter import LexicalClassifier, TurnArbiter


def build_arbiter(config: MiraConfig) -> TurnArbiter:
    return TurnArbiter(config.arbiter, LexicalClassifier(config.arbiter.robot_name))
