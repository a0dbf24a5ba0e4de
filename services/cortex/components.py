"""The process-wide speech and language components every CORTEX session shares, and their threads.

Models are loaded once, at start. Each blocking component gets its own single worker thread: the
models are not safe to call concurrently, and on a 2-core machine parallel inference only slows
every call down. The dialogue model, TTS and ASR, where sessions wait on each other, are served by a
`FairWorker` (the session whose listener waits goes first, services/cortex/fair_queue.py); tools, the
turn detector and the lexical arbiter are short calls on plain single-thread pools. An LLM turn arbiter
shares the dialogue model's worker.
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
from services.cortex.fair_queue import FairPolicy
from services.cortex.fair_worker import FairWorker
from services.cortex.tool_router import ToolRouter, uses_keyword_routing
from services.cortex.tools import ToolRegistry


def _pool(name: str) -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=1, thread_name_prefix=f"cortex-{name}")


def _worker(name: str, config: MiraConfig, parks: bool) -> FairWorker:
    """`parks`: work far ahead of its playback waits (the dialogue model's: a synthesis is too short to matter)."""
    scheduling = config.cortex.scheduling
    policy = FairPolicy(
        quantum_s=scheduling.quantum_ms / 1000,
        refill_s=scheduling.refill_s,
        park_s=scheduling.park_s if parks else None,
        half_life_s=scheduling.half_life_s,
    )
    return FairWorker(name, policy)


@dataclass
class Components:
    config: MiraConfig
    recognizer: SpeechRecognizer
    synthesizer: SpeechSynthesizer
    model: DialogueModel
    arbiter: TurnArbiter
    tools: ToolRegistry
    asr: FairWorker
    llm: FairWorker
    tts: FairWorker
    router: ToolRouter | None = None  # keyword tool routing (tools.routing)
    turn_detector: TurnDetector | None = None  # the end-of-turn model (turn.detector); None: silence alone
    tool_pool: ThreadPoolExecutor = field(default_factory=lambda: _pool("tools"))
    arbiter_pool: ThreadPoolExecutor | None = field(default_factory=lambda: _pool("arbiter"))  # None: on `llm`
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
            asr=_worker("asr", config, parks=False),
            llm=_worker("llm", config, parks=True),
            tts=_worker("tts", config, parks=False),
        )
        if uses_keyword_routing(config):
            components.router = ToolRouter(config.tools, set(components.tools.tools))
        if config.arbiter.backend == "llm" and components.arbiter_pool is not None:
            components.arbiter_pool.shutdown()
            components.arbiter_pool = None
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

    def workers(self) -> dict[str, dict[str, int]]:
        """Each fair worker's queued jobs and how often it handed a job's model over to another (for /stats)."""
        return {w.name: {"waiting": w.waiting, "switches": w.switches} for w in (self.asr, self.llm, self.tts)}

    def forget(self, session_id: str) -> None:
        """A session has ended: the fair workers drop its queued work and its share."""
        for worker in (self.asr, self.llm, self.tts):
            worker.forget(session_id)

    def shutdown(self) -> None:
        for worker in (self.asr, self.llm, self.tts):
            worker.shutdown()
        for pool in {self.tool_pool, self.arbiter_pool, self.turn_pool} - {None}:
            pool.shutdown(wait=False, cancel_futures=True)
