"""Dialogue-model backends against real peers: the scripted OpenAI-compatible server, and llama.cpp itself."""

from __future__ import annotations

import importlib
import re
import socket
import time
from collections.abc import Iterator
from contextlib import closing, contextmanager
from dataclasses import replace

import pytest

from mira.fake_llm import FakeOpenAI, ScriptedReply

# mira_common first: it sets the one-thread OpenMP environment before llama.cpp is loaded.
from mira_common.config import LlmConfig, load_config
from mira_common.protocol.client import Decision
from services.cortex.arbiter import Turn, TurnArbiter, TurnContext
from services.cortex.backends import build_arbiter
from services.cortex.backends.arbiter_llm import LABELS, LlmArbiter, parse_label, query
from services.cortex.backends.base import LlmPiece, TextPiece, ToolCallPiece
from services.cortex.backends.llm import (
    DialogueModelError,
    LlamaCppModel,
    OpenAiChatModel,
    plain_messages,
    reply_grammar,
)
from services.cortex.cues import parse_reply
from services.cortex.dialogue import ChatMessage, DialogueHistory, GenerationRequest, PromptBuilder, ToolCallRequest

CONFIG = load_config()
CUES = CONFIG.cues.names()
TIME_TOOL = {
    "type": "function",
    "function": {"name": "get_time", "description": "The time now", "parameters": {"type": "object"}},
}


def openai_config(base_url: str, **extra: object) -> LlmConfig:
    return load_config(llm={"backend": "openai", "url": base_url, "model": "fake-model", **extra}).llm


@contextmanager
def openai_model(base_url: str, **extra: object) -> Iterator[OpenAiChatModel]:
    with closing(OpenAiChatModel(openai_config(base_url, **extra))) as model:
        yield model


def turn(text: str, tools: tuple[dict[str, object], ...] = ()) -> GenerationRequest:
    """The real prompt of a first turn: persona, task and cue instruction, then the user's words."""
    history = DialogueHistory(CONFIG.dialogue.history_turns)
    history.add(ChatMessage("user", text))
    return PromptBuilder(CONFIG.dialogue, CUES).build(history, tools)


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


# --- OpenAiChatModel ---------------------------------------------------------------------------


def test_streamed_text_arrives_in_order_as_separate_pieces_then_the_tool_calls() -> None:
    chunks = ["<motion:speak> ", "It is ", "ten o'clock."]
    reply = ScriptedReply(chunks, tool_calls=[("get_time", {"timezone": "UTC"})], chunk_delay_s=0.15)
    arrivals: list[tuple[float, LlmPiece]] = []
    with FakeOpenAI(default=reply) as fake, openai_model(fake.base_url) as model:
        for piece in model.stream(turn("What time is it?", (TIME_TOOL,))):
            arrivals.append((time.perf_counter(), piece))
    pieces = [piece for _, piece in arrivals]
    assert pieces == [*(TextPiece(text) for text in chunks), ToolCallPiece("call_0", "get_time", {"timezone": "UTC"})]
    assert arrivals[2][0] - arrivals[0][0] >= 0.25  # as the server sent them, not buffered to the end


def test_tool_calls_are_assembled_from_their_fragments_by_index() -> None:
    calls = [("get_time", {"timezone": "Europe/Berlin"}), ("set_timer", {"seconds": 90, "label": "tea"})]
    with FakeOpenAI(default=ScriptedReply([], tool_calls=calls)) as fake, openai_model(fake.base_url) as model:
        pieces = list(model.stream(turn("Time, and a tea timer")))
    assert pieces == [ToolCallPiece(f"call_{i}", name, arguments) for i, (name, arguments) in enumerate(calls)]


def test_the_request_carries_model_messages_tools_and_stream_and_no_key_unless_set() -> None:
    request = turn("What time is it?", (TIME_TOOL,))
    with FakeOpenAI() as fake:
        with openai_model(fake.base_url) as model:
            list(model.stream(request))
        with openai_model(fake.base_url, api_key="sk-test") as model:
            list(model.stream(turn("Hi")))
    plain, keyed = fake.requests
    body = plain["body"]
    assert body["model"] == "fake-model"
    assert body["stream"] is True
    assert body["messages"] == [message.to_openai() for message in request.messages]
    assert body["tools"] == [TIME_TOOL]
    assert (body["temperature"], body["max_tokens"]) == (CONFIG.llm.temperature, CONFIG.llm.max_tokens)
    assert "authorization" not in plain["headers"]
    assert "tools" not in keyed["body"]
    assert keyed["headers"]["authorization"] == "Bearer sk-test"


def test_http_failure_is_a_dialogue_model_error_with_status_and_message() -> None:
    with FakeOpenAI(default=ScriptedReply(status=500)) as fake, openai_model(fake.base_url) as model:
        with pytest.raises(DialogueModelError, match="HTTP 500: scripted failure"):
            list(model.stream(turn("Hi")))
        with pytest.raises(DialogueModelError, match="HTTP 500: scripted failure"):
            model.complete(turn("Hi"), 8)


def test_a_malformed_event_is_a_dialogue_model_error_after_the_good_pieces() -> None:
    reply = ScriptedReply(["<motion:speak> ", "Hello"], broken=True)
    with FakeOpenAI(default=reply) as fake, openai_model(fake.base_url) as model:
        stream = model.stream(turn("Hi"))
        assert [next(stream), next(stream)] == [TextPiece("<motion:speak> "), TextPiece("Hello")]
        with pytest.raises(DialogueModelError, match="malformed event"):
            next(stream)


def test_an_unreachable_server_is_a_dialogue_model_error() -> None:
    with openai_model(f"http://127.0.0.1:{free_port()}/v1", timeout_s=2) as model:
        with pytest.raises(DialogueModelError, match="ConnectError"):
            list(model.stream(turn("Hi")))
        with pytest.raises(DialogueModelError, match="ConnectError"):
            model.complete(turn("Hi"), 8)


def test_a_server_slower_than_the_timeout_is_a_dialogue_model_error() -> None:
    with (
        FakeOpenAI(default=ScriptedReply(["late"], chunk_delay_s=2.0)) as fake,
        openai_model(fake.base_url, timeout_s=0.5) as model,
        pytest.raises(DialogueModelError, match="ReadTimeout"),
    ):
        list(model.stream(turn("Hi")))


def test_closing_the_stream_after_the_first_piece_stops_it_at_once() -> None:
    reply = ScriptedReply(["<motion:speak> ", *["word "] * 20], chunk_delay_s=0.5)
    again = [("again", ScriptedReply(["<motion:speak> ", "Fine."]))]
    with FakeOpenAI(default=reply, rules=again) as fake, openai_model(fake.base_url) as model:
        stream = model.stream(turn("Talk for a while"))
        assert next(stream) == TextPiece("<motion:speak> ")
        start = time.perf_counter()
        stream.close()  # the HTTP response is closed, not drained (that would take 10 s)
        assert time.perf_counter() - start < 0.4
        assert list(model.stream(turn("Say it again"))) == [TextPiece("<motion:speak> "), TextPiece("Fine.")]


def test_complete_returns_the_text_of_a_plain_greedy_request() -> None:
    with FakeOpenAI(default=ScriptedReply(["REPLY"])) as fake, openai_model(fake.base_url) as model:
        assert model.complete(turn("Hi"), 8) == "REPLY"
    body = fake.requests[0]["body"]
    assert (body["stream"], body["max_tokens"], body["temperature"]) == (False, 8, 0.0)


# --- LlmArbiter ----------------------------------------------------------------------------------

PLAYING = TurnContext(
    transcript="no, I meant the weather tomorrow",
    playback_active=True,
    robot_utterance="Today it will be sunny in Berlin.",
    history=(Turn("user", "What's the weather?"), Turn("assistant", "Today it will be sunny in Berlin.")),
    affect="tense",
)


def test_the_llm_arbiter_asks_with_the_whole_case_and_takes_the_models_label() -> None:
    rules = [("weather tomorrow", ScriptedReply(["INTERRUPT_AND_REPLY"]))]
    with FakeOpenAI(rules=rules, default=ScriptedReply(["IGNORE"])) as fake, openai_model(fake.base_url) as model:
        arbiter = LlmArbiter(model, CONFIG.arbiter)
        decided = arbiter.classify(PLAYING, Decision.INTERRUPT_AND_REPLY)
    assert decided == (Decision.INTERRUPT_AND_REPLY, "llm: INTERRUPT_AND_REPLY")
    system, user = fake.requests[0]["body"]["messages"]
    assert "IGNORE" in system["content"] and "MIRA" in system["content"]
    prompt = user["content"]
    for part in (PLAYING.transcript, PLAYING.robot_utterance, "What's the weather?", "tense", "INTERRUPT_AND_REPLY"):
        assert part in prompt
    assert prompt == query(PLAYING, Decision.INTERRUPT_AND_REPLY)


def test_an_llm_arbiter_configured_by_name_decides_through_the_turn_arbiter() -> None:
    with FakeOpenAI(default=ScriptedReply(["Label: IGNORE"])) as fake:
        config = load_config(arbiter={"backend": "llm"}, llm={"backend": "openai", "url": fake.base_url})
        arbiter = build_arbiter(config)
        assert isinstance(arbiter.backend, LlmArbiter)
        result = arbiter.decide(PLAYING)
    assert (result.decision, result.basis, result.reason) == (Decision.IGNORE, "model", "llm: IGNORE")


@pytest.mark.parametrize(("playing", "safe"), [(True, Decision.IGNORE), (False, Decision.REPLY)])
def test_a_garbage_answer_becomes_the_turn_arbiters_safe_fallback(playing: bool, safe: Decision) -> None:
    reply = ScriptedReply(["I am not sure what you mean."])
    with FakeOpenAI(default=reply) as fake, openai_model(fake.base_url) as model:
        backend = LlmArbiter(model, CONFIG.arbiter)
        result = TurnArbiter(CONFIG.arbiter, backend).decide(TurnContext("what about tomorrow then", playing))
    assert (result.decision, result.basis) == (safe, "fallback")
    assert "no decision label" in result.reason


def test_the_first_label_in_an_answer_counts() -> None:
    assert parse_label("INTERRUPT_AND_REPLY") is Decision.INTERRUPT_AND_REPLY
    assert parse_label("I would interrupt and reply.") is Decision.INTERRUPT_AND_REPLY
    assert parse_label("Reply, not IGNORE") is Decision.REPLY
    with pytest.raises(ValueError, match="no decision label"):
        parse_label("REPLYING")


# --- what the embedded model is given ------------------------------------------------------------


def test_tool_messages_are_flattened_and_notes_left_out_for_the_embedded_model() -> None:
    call = ToolCallRequest("call_7", "get_time", {"timezone": "UTC"})
    request = GenerationRequest(
        (
            ChatMessage("system", "Be brief."),
            ChatMessage("user", "What time is it?", affect="calm"),
            ChatMessage("assistant", tool_calls=(call,)),
            ChatMessage("tool", '{"time": "10:00"}', tool_call_id="call_7"),
        ),
        tools=(TIME_TOOL,),
    )
    assert plain_messages(request) == [
        {"role": "system", "content": "Be brief."},
        {"role": "user", "content": "What time is it?"},
        {"role": "system", "content": 'Tool get_time returned {"time": "10:00"}'},
    ]


def test_a_tool_result_the_robot_has_spoken_leaves_the_embedded_models_prompt() -> None:
    """The spoken answer states the result; the JSON line between request and answer buried the request."""
    call = ToolCallRequest("call_7", "get_weather", {"city": "Beijing"})
    request = GenerationRequest(
        (
            ChatMessage("user", "What's the weather in Beijing?"),
            ChatMessage("assistant", tool_calls=(call,)),
            ChatMessage("tool", '{"city": "Beijing", "high_c": 3}', tool_call_id="call_7"),
            ChatMessage("assistant", "Today in Beijing it is sunny.", interrupted=True),
            ChatMessage("user", "What did I just ask you?"),
        ),
    )
    assert plain_messages(request) == [
        {"role": "user", "content": "What's the weather in Beijing?"},
        {"role": "assistant", "content": "Today in Beijing it is sunny."},
        {"role": "user", "content": "What did I just ask you?"},
    ]


def test_the_cue_grammar_lists_the_vocabulary_and_forces_only_what_they_share() -> None:
    grammar = reply_grammar(["speak", "wave"])
    assert grammar.forced == "<motion:"
    assert grammar.rules.startswith('root ::= cue "> " text')
    assert 'cue ::= "speak" | "wave"' in grammar.rules


def test_a_reply_held_to_one_cue_has_its_whole_tag_forced_and_writes_the_space_with_its_first_word() -> None:
    grammar = reply_grammar(["speak"])
    assert grammar.forced == "<motion:speak>"
    assert grammar.rules.startswith('root ::= " " text')


def test_an_opening_starts_the_line_as_its_own_words() -> None:
    one = reply_grammar(["speak"], "Once upon a time")
    assert one.forced == "<motion:speak> Once upon a time"
    assert one.rules.startswith('root ::= ","? " " text')
    several = reply_grammar(["speak", "wave"], "Once upon a time")
    assert several.rules.startswith('root ::= cue "> " "Once upon a time" ","? " " text')


def test_a_continuations_reply_so_far_is_forced_after_its_cue() -> None:
    grammar = reply_grammar(["speak"], prefix="She could change her")
    assert grammar.forced == "<motion:speak> She could change her"
    assert grammar.rules.startswith("root ::= rest")


# --- the embedded llama.cpp model ------------------------------------------------------------


@pytest.fixture(scope="module")
def llama() -> LlamaCppModel:
    try:
        importlib.import_module("llama_cpp")
    except ImportError as exc:
        pytest.skip(f"llama_cpp cannot be imported ({exc}); the Makefile builds llama-cpp-python")
    config = load_config(llm={"backend": "llama_cpp", "model": "bundled", "grammar": True}).llm
    start = time.perf_counter()
    model = LlamaCppModel(config, CUES)
    elapsed = time.perf_counter() - start
    print(f"\nllama.cpp: {model.path.name} loaded in {elapsed:.2f} s (n_threads={config.n_threads})")
    return model


def timed_stream(model: LlamaCppModel, request: GenerationRequest) -> list[str]:
    """The reply's text pieces, with time to first token and decode speed printed."""
    start = time.perf_counter()
    texts: list[str] = []
    first = 0.0
    for piece in model.stream(request):
        assert isinstance(piece, TextPiece)  # the embedded model never calls tools
        first = first or time.perf_counter() - start
        texts.append(piece.text)
    decoding = time.perf_counter() - start - first
    rate = (len(texts) - 1) / decoding if decoding > 0 else float("nan")
    print(f"ttft {first * 1e3:.0f} ms, {len(texts)} tokens, {rate:.1f} tokens/s: {''.join(texts)!r}")
    return texts


def test_the_embedded_model_answers_a_turn_with_a_valid_cue(llama: LlamaCppModel) -> None:
    texts = timed_stream(llama, turn("Hello, who are you?", (TIME_TOOL,)))
    decision, spoken = parse_reply(texts, CUES, "speak", "idle")
    assert decision.fallback is False, decision.reason
    assert decision.cue in CUES
    assert spoken.strip()


@pytest.mark.parametrize("said", ["What's the weather like today?", "Tell me a joke.", "I feel a bit sad."])
def test_the_grammar_holds_every_reply_to_cue_then_one_line(llama: LlamaCppModel, said: str) -> None:
    reply = "".join(timed_stream(llama, turn(said)))
    assert re.fullmatch(rf"<motion:({'|'.join(CUES)})> [^<\n]+\n?", reply), reply


@pytest.mark.parametrize("asked", ["Tell me a story about a robot who learns to dance.", "Tell me a bedtime story."])
def test_a_story_request_held_to_its_opening_gets_a_story(llama: LlamaCppModel, asked: str) -> None:
    request = replace(turn(asked), opening=CONFIG.dialogue.story_opening)
    decision, spoken = parse_reply(timed_stream(llama, request), CUES, "speak", "idle")
    assert decision.fallback is False
    assert re.match(r"Once upon a time[, ] ?\w", spoken), spoken
    assert len(spoken.split()) >= 20, spoken


def test_a_continuation_writes_the_reply_so_far_again_and_streams_only_what_follows(llama: LlamaCppModel) -> None:
    so_far = "Once upon a time, in the land of Eldrador, there was a dragon named Eira. She could change her"
    history = DialogueHistory(CONFIG.dialogue.history_turns)
    history.add(ChatMessage("user", "Can you tell me a story about a dragon?"))
    history.add(ChatMessage("assistant", "Once upon a time, in the", interrupted=True, cue="speak"))
    request = PromptBuilder(CONFIG.dialogue, CUES).build(history, (), continuation=True, cues=("speak",), prefix=so_far)
    rest = "".join(timed_stream(llama, request))
    assert "<motion:" not in rest and not rest.lstrip().startswith("Once upon a time"), rest
    assert "Once upon a time" not in rest, rest  # it goes on with the story, not over again


def test_a_history_with_a_tool_round_is_answered_as_text(llama: LlamaCppModel) -> None:
    call = ToolCallRequest("call_0", "get_time", {"timezone": "UTC"})
    history = DialogueHistory(CONFIG.dialogue.history_turns)
    for message in (
        ChatMessage("user", "What time is it?"),
        ChatMessage("assistant", tool_calls=(call,)),
        ChatMessage("tool", '{"time": "10:00", "timezone": "UTC"}', tool_call_id="call_0"),
    ):
        history.add(message)
    request = PromptBuilder(CONFIG.dialogue, CUES).build(history, (TIME_TOOL,))
    decision, spoken = parse_reply(timed_stream(llama, request), CUES, "speak", "idle")
    assert decision.fallback is False and spoken.strip()


def test_closing_the_embedded_stream_frees_the_model(llama: LlamaCppModel) -> None:
    stream = llama.stream(turn("Tell me a long story about the sea."))
    assert isinstance(next(stream), TextPiece)
    stream.close()
    assert llama.complete(turn("Say hi."), 4)  # not blocked behind the abandoned generation


def test_the_llm_arbiter_on_the_embedded_model_answers_one_of_the_three(llama: LlamaCppModel) -> None:
    arbiter = LlmArbiter(llama, CONFIG.arbiter)
    idle = TurnContext("what should I cook tonight", playback_active=False)
    for context, preliminary in [(PLAYING, Decision.INTERRUPT_AND_REPLY), (idle, Decision.REPLY)]:
        start = time.perf_counter()
        decision, reason = arbiter.classify(context, preliminary)
        print(f"arbiter: {decision.value} in {(time.perf_counter() - start) * 1e3:.0f} ms for {context.transcript!r}")
        assert decision in LABELS
        assert reason == f"llm: {decision.value}"


def test_an_llm_arbiter_configured_by_name_runs_on_its_own_embedded_model(llama: LlamaCppModel) -> None:
    arbiter = build_arbiter(load_config(arbiter={"backend": "llm"}, llm={"backend": "llama_cpp", "model": "bundled"}))
    assert isinstance(arbiter.backend, LlmArbiter)
    assert isinstance(arbiter.backend.model, LlamaCppModel) and arbiter.backend.model.llama is not llama.llama
    context = TurnContext("can you say that again", playback_active=True, robot_utterance="It is ten.")
    assert arbiter.backend.classify(context, Decision.INTERRUPT_AND_REPLY)[0] in LABELS


def evaluations_before_first_piece(model: LlamaCppModel, request: GenerationRequest) -> tuple[list[int], str]:
    """The sizes of llama.cpp's evaluations before the reply's first piece (a spy on its eval), and that piece:
    the prompt's (a batch; a prompt wholly in the cache has its last token evaluated again), then any tokens
    decoded one by one."""
    evaluated: list[int] = []
    original = model.llama.eval
    model.llama.eval = lambda tokens: (evaluated.append(len(tokens)), original(tokens))[1]  # type: ignore[method-assign]
    try:
        pieces = model.stream(request)
        first = next(pieces)
        pieces.close()
    finally:
        model.llama.eval = original  # type: ignore[method-assign]
    assert isinstance(first, TextPiece)
    return evaluated, first.text


def evaluated_before_first_piece(model: LlamaCppModel, request: GenerationRequest) -> int:
    """How many prompt tokens llama.cpp evaluates before the reply's first piece."""
    return sum(evaluations_before_first_piece(model, request)[0])


def test_a_reply_held_to_one_cue_decodes_nothing_before_its_first_word(llama: LlamaCppModel) -> None:
    request = replace(turn("What is the capital of France?"), cues=("speak",))
    evaluations, first = evaluations_before_first_piece(llama, request)
    # The tag was written into the prompt: one batch with it, not five decodes of one token before the first word.
    assert re.match(r"<motion:speak> \S", first), first
    assert len(evaluations) == 1 and evaluations[0] > 5, evaluations


def conversation(*turns: str) -> DialogueHistory:
    history = DialogueHistory(CONFIG.dialogue.history_turns)
    for index, text in enumerate(turns):
        history.add(ChatMessage("user" if index % 2 == 0 else "assistant", text))
    return history


def test_a_prefill_leaves_a_turn_only_its_own_words_to_evaluate(llama: LlamaCppModel) -> None:
    prompts = PromptBuilder(CONFIG.dialogue, CUES)
    history = conversation("Hello!", "<motion:wave> Hello there! I am MIRA, and I love talking about space.")
    llama.prefill(prompts.build(history, ()))  # while the person speaks: the conversation so far
    history.add(ChatMessage("user", "Tell me about Mars."))
    prefilled_history = evaluated_before_first_piece(llama, prompts.build(history, ()))
    # The same turn after a prefill of the turn itself (the pause's transcript was the final one): nothing left.
    llama.prefill(prompts.build(conversation("Something else entirely, to clear the cache."), ()))
    llama.prefill(prompts.build(history, ()))
    prefilled_turn = evaluated_before_first_piece(llama, prompts.build(history, ()))
    # Another conversation in between: this one's state is kept (backends/kv_switch.py) and started from again.
    llama.prefill(prompts.build(conversation("Something else entirely, to clear the cache."), ()))
    kept = evaluated_before_first_piece(llama, prompts.build(history, ()))
    unkept = LlamaCppModel(load_config(llm={"backend": "llama_cpp", "model": "bundled", "kept_kv_mb": 0}).llm, CUES)
    unkept.prefill(prompts.build(conversation("Something else entirely, to clear the cache."), ()))
    cold = evaluated_before_first_piece(unkept, prompts.build(history, ()))
    print(f"evaluated before the first token: unprefilled {cold}, after a history prefill {prefilled_history}, "
          f"after a turn prefill {prefilled_turn}, kept while another conversation ran {kept}")  # fmt: skip
    assert prefilled_turn <= 1 < prefilled_history <= 20 < cold
    assert kept <= 1
