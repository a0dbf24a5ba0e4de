"""Generations of several conversations taking turns on the one embedded llama.cpp model (backends/kv_switch.py)."""

from __future__ import annotations

import importlib
from collections.abc import Iterator

import pytest

# mira_common first: it sets the one-thread OpenMP environment before llama.cpp is loaded.
from mira_common.config import load_config
from services.cortex.backends.base import LlmPiece, TextPiece
from services.cortex.backends.llm import LlamaCppModel
from services.cortex.dialogue import ChatMessage, DialogueHistory, GenerationRequest, PromptBuilder

CONFIG = load_config()
CUES = CONFIG.cues.names()
PROMPTS = PromptBuilder(CONFIG.dialogue, CUES)


def model(kept_kv_mb: float) -> LlamaCppModel:
    try:
        importlib.import_module("llama_cpp")
    except ImportError as exc:
        pytest.skip(f"llama_cpp cannot be imported ({exc}); the Makefile builds llama-cpp-python")
    greedy = {"backend": "llama_cpp", "model": "bundled", "temperature": 0.0, "max_tokens": 24}
    return LlamaCppModel(load_config(llm={**greedy, "kept_kv_mb": kept_kv_mb}).llm, CUES)


def request(*turns: str) -> GenerationRequest:
    history = DialogueHistory(CONFIG.dialogue.history_turns)
    for index, text in enumerate(turns):
        history.add(ChatMessage("user" if index % 2 == 0 else "assistant", text))
    return PROMPTS.build(history, ())


def text(pieces: Iterator[LlmPiece]) -> str:
    return "".join(piece.text for piece in pieces if isinstance(piece, TextPiece))


def test_generations_taking_turns_decode_exactly_as_they_would_alone() -> None:
    llama = model(kept_kv_mb=0)  # nothing kept: every prompt is evaluated as it would be alone
    story, question = request("Tell me a story about a dragon."), request("What do you like to do for fun?")
    alone = {"story": text(llama.stream(story)), "question": text(llama.stream(question))}
    streams = {"story": llama.stream(story), "question": llama.stream(question)}
    together = {"story": "", "question": ""}
    while streams:
        for name, stream in list(streams.items()):  # one piece each, as the fair scheduler may hand the model over
            piece = next(stream, None)
            if piece is None:
                del streams[name]
            else:
                assert isinstance(piece, TextPiece)
                together[name] += piece.text
            if name == "story" and piece is not None:
                llama.prefill(request("Something else entirely."))  # a third session's prefill in between
    assert together == alone
    counters = llama._kv.counters
    assert counters["saved"] >= 10 and counters["restored"] >= 10 and counters["replayed"] == 0, counters


def test_a_conversation_starts_from_its_own_state_after_another_has_used_the_model() -> None:
    llama = model(kept_kv_mb=64)
    mine = request("Hello!", "<motion:wave> Hello there! I am MIRA.", "Tell me about Mars.")
    llama.prefill(mine)  # while the person speaks
    text(llama.stream(request("What is your favourite colour?")))  # another session's turn
    evaluated: list[int] = []
    original = llama.llama.eval
    llama.llama.eval = lambda tokens: (evaluated.append(len(tokens)), original(tokens))[1]  # type: ignore[method-assign]
    try:
        pieces = llama.stream(mine)
        next(pieces)
        pieces.close()
    finally:
        llama.llama.eval = original  # type: ignore[method-assign]
    assert sum(evaluated[:-1]) <= 1  # its prompt was all there: only the sampled token is evaluated
    assert llama._kv.counters["recalled"] >= 1


def test_kept_conversations_stay_within_their_budget() -> None:
    budget_mb = 12.0  # two or three conversations of this length
    llama = model(kept_kv_mb=budget_mb)
    for topic in ("the sea", "mountains", "old trains", "music", "fresh bread", "the stars"):
        llama.prefill(request(f"Let us talk about {topic} for a while: what is it, and why do people like it?"))
    assert llama._kv.counters["kept"] >= 3
    assert 0 < llama._kv.kept_bytes <= budget_mb * 2**20
