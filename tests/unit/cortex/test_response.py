"""A response's saved context: what was heard up to the playhead, and what was still planned."""

from __future__ import annotations

from mira_common.config import load_config
from services.cortex.cues import CueParser
from services.cortex.dialogue import ChatMessage, DialogueHistory, GenerationRequest
from services.cortex.response import Response, Segment
from services.cortex.sentences import SentenceSplitter


def response(*segments: tuple[str, float, bool]) -> Response:
    cues = load_config().cues
    r = Response(1, CueParser(cues.names(), "speak", "idle"), SentenceSplitter(100), GenerationRequest(()))
    r.segments = [Segment(i, text, audio_s, done) for i, (text, audio_s, done) in enumerate(segments)]
    return r


def test_split_at_the_playhead() -> None:
    r = response(("One two three four.", 2.0, True), ("Five six seven eight.", 2.0, True), ("Nine ten.", 0.0, False))
    assert r.split_at_playhead(0.0) == ("", "One two three four. Five six seven eight. Nine ten.")
    assert r.split_at_playhead(1.0) == ("One two", "three four. Five six seven eight. Nine ten.")
    assert r.split_at_playhead(2.0) == ("One two three four.", "Five six seven eight. Nine ten.")
    assert r.split_at_playhead(3.5) == ("One two three four. Five six seven", "eight. Nine ten.")
    assert r.split_at_playhead(9.0) == ("One two three four. Five six seven eight.", "Nine ten.")


def test_a_segment_still_synthesizing_is_never_counted_as_fully_heard() -> None:
    r = response(("One two three four.", 1.0, False))
    assert r.split_at_playhead(5.0) == ("One two three four.", "")  # every word of its audio so far has played
    assert r.split_at_playhead(0.5) == ("One two", "three four.")


def test_history_keeps_the_last_user_turns_whole() -> None:
    history = DialogueHistory(max_turns=2)
    for turn in range(4):
        history.add(ChatMessage("user", f"question {turn}"))
        history.add(ChatMessage("assistant", f"answer {turn}"))
    assert [m.content for m in history.messages] == ["question 2", "answer 2", "question 3", "answer 3"]
    assert [t.text for t in history.recent_turns(3)] == ["answer 2", "question 3", "answer 3"]


def test_the_system_prompt_stays_the_same_across_turns_so_a_local_prompt_cache_holds() -> None:
    from services.cortex.dialogue import PromptBuilder

    config = load_config()
    builder, history = PromptBuilder(config.dialogue, config.cues.names()), DialogueHistory(max_turns=5)
    history.add(ChatMessage("user", "Hello", affect="calm"))
    first = builder.build(history, ())
    history.add(ChatMessage("assistant", "Hi there.", cue="wave"))
    history.add(ChatMessage("user", "What time is it?", affect="excited"))
    second = builder.build(history, ())
    rendered = [m.to_openai()["content"] for m in second.messages]
    assert rendered[0] == first.messages[0].to_openai()["content"]  # the same system prompt
    assert rendered[1:] == ["Hello [voice: calm]", "<motion:wave> Hi there.", "What time is it? [voice: excited]"]
