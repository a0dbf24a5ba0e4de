"""The process-wide speech and language components every CORTEX session shares, and their threads.

Models are loaded once, at start. Each blocking component gets its own single worker thread: the
models are not safe to call concurrently, and on a 2-core machine parallel inference only slows
every call down. An LLM turn arbiter shares the dialogue model's thread (one llama.cpp instance).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from datetime import UTC, datetime
from typing import Any

from mira_common.config import MiraConfig
from services.cortex.affect import AffectEstimator
from services.cortex.arbiter import TurnArbiter
from services.cortex.backends import build_arbiter
from services.cortex.backends.asr import build_recognizer
from services.cortex.backends.base import (
    DialogueModel,
    SpeechRecognizer,
    SpeechSynthesizer,
    TurnDetector,
    VoiceActivityDetector,
)
from services.cortex.backends.llm import build_dialogue_model
from services.cortex.backends.tts import build_synthesizer
from services.cortex.backends.turn import build_turn_detector
from services.cortex.backends.vad import SileroVad
from services.cortex.tool_router import ToolRouter, uses_keyword_routing
from services.cortex.tools import ToolRegistry


def _pool(name: str) -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=1, thread_name_prefix=f"cortex-{name}")


@dataclass
class Components:
    config: MiraConfig
    recognizer: SpeechRecognizer
    synthesizer: SpeechSynthesizer
    model: DialogueModel
    arbiter: TurnArbiter
    tools: ToolRegistry
    router: ToolRouter | None = None  # keyword tool routing (tools.routing)
    turn_detector: TurnDetector | None = None  # the end-of-turn model (turn.detector); None: silence alone
    asr_pool: ThreadPoolExecutor = field(default_factory=lambda: _pool("asr"))
    llm_pool: ThreadPoolExecutor = field(default_factory=lambda: _pool("llm"))
    tts_pool: ThreadPoolExecutor = field(default_factory=lambda: _pool("tts"))
    tool_pool: ThreadPoolExecutor = field(default_factory=lambda: _pool("tools"))
    arbiter_pool: ThreadPoolExecutor = field(default_factory=lambda: _pool("arbiter"))
    turn_pool: ThreadPoolExecutor = field(default_factory=lambda: _pool("turn"))

    @classmethod
    def build(cls, config: MiraConfig) -> Components:
        components = cls(
            config=config,
            recognizer=build_recognizer(config),
            synthesizer=build_synthesizer(config),
            model=build_dialogue_model(config),
            arbiter=build_arbiter(config),
            tools=ToolRegistry(config.tools, lambda: datetime.now(UTC)),
            turn_detector=build_turn_detector(config),
        )
        if uses_keyword_routing(config):
            components.router = ToolRouter(config.tools, set(components.tools.tools))
        if config.arbiter.backend == "llm":
            components.arbiter_pool.shutdown()
            components.arbiter_pool = components.llm_pool
        return components

    def new_vad(self) -> VoiceActivityDetector:
        return SileroVad(self.config.audio.vad_chunk_samples)

    def new_affect(self) -> AffectEstimator:
        return AffectEstimator(self.config.affect)

    def describe(self) -> dict[str, Any]:
        return {
            "asr": self.recognizer.name,
            "tts": self.synthesizer.name,
            "llm": self.model.name,
            "arbiter": self.arbiter.backend.name,
            "tool_calls": "keyword routing" if self.router is not None else "by the model",
            "end_of_turn": self.config.turn.detector,
        }

    def shutdown(self) -> None:
        for pool in {self.asr_pool, self.llm_pool, self.tts_pool, self.tool_pool, self.arbiter_pool, self.turn_pool}:
            pool.shutdown(wait=False, cancel_futures=True)
