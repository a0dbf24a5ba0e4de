"""CORTEX's speech and language backends behind the interfaces of `base.py`, chosen by configuration.

The dialogue model (`llm.py`) is the embedded llama.cpp model or any OpenAI-compatible endpoint. The turn
arbiter's embedded default is the addressivity classifier (`arbiter_learned.py`); `arbiter.backend: lexical`
is the earlier keyword classifier (`LexicalClassifier`), and `llm` asks the configured dialogue model
(`arbiter_llm.py`), all behind the same `ArbiterBackend` interface.
"""

from __future__ import annotations

from mira_common.config import MiraConfig
from services.cortex.arbiter import ArbiterBackend, LexicalClassifier, TurnArbiter
from services.cortex.backends.arbiter_learned import LearnedArbiter
from services.cortex.backends.arbiter_llm import LlmArbiter
from services.cortex.backends.llm import build_dialogue_model


def build_arbiter(config: MiraConfig) -> TurnArbiter:
    backend: ArbiterBackend
    if config.arbiter.backend == "learned":
        backend = LearnedArbiter.from_config(config.arbiter)
    elif config.arbiter.backend == "llm":
        backend = LlmArbiter(build_dialogue_model(config), config.arbiter)
    else:
        backend = LexicalClassifier(config.arbiter.robot_name)
    return TurnArbiter(config.arbiter, backend)
