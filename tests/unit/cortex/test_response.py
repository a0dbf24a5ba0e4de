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


def split(r: Response, played_s: float, generation_done: bool = True) -> tuple[str, str]:
    saved = r.resumption(played_s, "word", generation_done)
    return saved.heard, saved.remainder


def test_split_at_the_playhead() -> None:
    r = response(("One two three four.", 2.0, True), ("Five six seven eight.", 2.0, True), ("Nine ten.", 0.0, False))
    assert split(r, 0.0) == ("", "One two three four. Five six seven eight. Nine ten.")
    assert split(r, 1.0) == ("One two", "three four. Five six seven eight. Nine ten.")
    assert split(r, 2.0) == ("One two three four.", "Five six seven eight. Nine ten.")
    assert split(r, 3.5) == ("One two three four. Five six seven", "eight. Nine ten.")
    assert split(r, 9.0) == ("One two three four. Five six seven eight.", "Nine ten.")


def test_what_played_in_a_window_of_the_audio_is_the_words_under_it() -> None:
    # What the arbiter's echo rule compares a transcript with: the last seconds played, by the playhead.
    r = response(("One two three four.", 2.0, True), ("Five six seven eight.", 2.0, True), ("Nine ten.", 0.0, False))
    assert r.played_text(0.0, 1.0) == "One two three"  # "three" starts at 0.95 s
    assert r.played_text(1.4, 3.3) == "four. Five six seven"  # "eight." starts at 3.43 s
    assert r.played_text(-5.0, 0.0) == "One"


def test_a_segment_still_synthesizing_is_never_counted_as_fully_heard() -> None:
    r = response(("One two three four.", 1.0, False))
    assert split(r, 5.0) == ("One two three four.", "")  # every word of its audio so far has played
    assert split(r, 0.5) == ("One two", "three four.")


def test_a_segment_still_synthesizing_is_timed_at_the_speech_rate_of_the_finished_ones() -> None:
    # 19 characters took 2 s: the second segment's 20 will take 2.1 s, though only 1 s of it has arrived so far.
    r = response(("Ones twos threes 4.", 2.0, True), ("Five six seven eight", 1.0, False))
    assert split(r, 2.9) == ("Ones twos threes 4. Five six", "seven eight")


def test_the_remainder_keeps_text_past_the_last_sentence_but_not_a_word_still_being_written() -> None:
    r = response(("One two three four.", 2.0, True))
    r.splitter.feed("Five six sev")
    assert split(r, 1.0, generation_done=False) == ("One two", "three four. Five six")
    r.splitter.feed("en ")
    assert split(r, 1.0, generation_done=False) == ("One two", "three four. Five six seven")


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
