"""CORTEX's speech and language backends behind the interfaces of `base.py`, chosen by configuration.

The dialogue model (`llm.py`) is the embedded llama.cpp model or any OpenAI-compatible endpoint. The turn
arbiter's embedded default needs no model (`LexicalClassifier`); with `arbiter.backend: llm` it asks the
configured dialogue model instead (`arbiter_llm.py`), behind the same `ArbiterBackend` interface.
"""

from __future__ import annotations

from mira_common.config import MiraConfig
from services.cortex.arbiter import ArbiterBackend, LexicalClassifier, TurnArbiter
from services.cortex.backends.arbiter_llm import LlmArbiter
from services.cortex.backends.llm import build_dialogue_model


def build_arbiter(config: MiraConfig) -> TurnArbiter:
    backend: ArbiterBackend
    if config.arbiter.backend == "llm":
        backend = LlmArbiter(build_dialogue_model(config), config.arbiter)
    else:
        backend = LexicalClassifier(config.arbiter.robot_name)
    return TurnArbiter(config.arbiter, backend)
