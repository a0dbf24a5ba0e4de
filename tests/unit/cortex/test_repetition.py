"""The loop guard: a degenerate repetition in the model's streamed text is cut to its first copy."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from services.cortex.repetition import RepetitionGuard


def guarded(chunks: list[str], repeats: int = 3) -> tuple[str, bool]:
    guard = RepetitionGuard(repeats, 8)
    out = "".join(guard.feed(chunk) for chunk in chunks) + guard.finish()
    return out, guard.looped


def in_pieces(text: str, size: int) -> list[str]:
    return [text[i : i + size] for i in range(0, len(text), size)]


@pytest.mark.parametrize(
    ("text", "kept"),
    [
        ("It is 5-5-5-5-5-5-5-5 degrees.", "It is 5"),
        ("The high is 4 4 4 4 4 4", "The high is 4"),
        ("I am a robot. I am a robot. I am a robot. I am a robot.", "I am a robot."),
        ("Yes, yes, yes, yes!", "Yes"),
    ],
)
@pytest.mark.parametrize("size", [1, 2, 7, 1000])
def test_a_loop_is_cut_to_its_first_copy_however_it_is_chunked(text: str, kept: str, size: int) -> None:
    assert guarded(in_pieces(text, size)) == (kept, True)


@pytest.mark.parametrize(
    "text",
    [
        "It is very, very cold today.",
        "Today in Berlin it is usually cloudy, between minus 1 and 4 degrees.",
        "The date is 2026-12-23, and it is 12:12.",
        "Bye bye! See you soon, see you.",
    ],
)
def test_ordinary_text_passes_unchanged(text: str) -> None:
    assert guarded(in_pieces(text, 3)) == (text, False)


def test_nothing_of_a_loop_is_released_before_it_is_cut() -> None:
    guard = RepetitionGuard(3, 8)
    released = [guard.feed(piece) for piece in ["It is 5", "-5", "-", "5", "-5-5"]]
    assert "".join(released) == "It is 5" and guard.looped
    assert guard.feed(" and more") == "" and guard.finish() == ""


def test_a_held_copy_is_released_when_the_run_breaks() -> None:
    guard = RepetitionGuard(3, 8)
    assert guard.feed("so so ") == "so"  # the second "so" may start a loop
    assert guard.feed("good. ") == " so good"  # it did not
    assert guard.finish() == ". "


@settings(max_examples=60, deadline=None)
@given(st.lists(st.sampled_from(["the", "cat", "sat", "on", "a", "mat", "5", "-", ", ", ". "]), max_size=40), st.data())
def test_released_text_is_always_a_prefix_of_the_input(pieces: list[str], data: st.DataObject) -> None:
    text = " ".join(pieces)
    cuts = sorted(data.draw(st.lists(st.integers(0, len(text)), max_size=6)))
    chunks = [text[a:b] for a, b in zip([0, *cuts], [*cuts, len(text)], strict=True)]
    out, looped = guarded(chunks)
    assert text.startswith(out)
    assert looped or out == text
