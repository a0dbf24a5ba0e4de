"""The incremental cue parser: chunking never matters, and cue markup never reaches TTS."""

from __future__ import annotations

import io
import itertools
import json

import pytest
from hypothesis import given
from hypothesis import strategies as st

from mira.cli import main
from mira_common.config import load_config
from services.cortex.cues import CueDecision, CueParser, TextChunk, parse_reply

CUES = load_config().cues
VOCABULARY = CUES.names()


def parse(chunks: list[str]) -> tuple[CueDecision, str]:
    return parse_reply(chunks, VOCABULARY, CUES.fallback_nonempty, CUES.fallback_empty)


@st.composite
def chunked(draw: st.DrawFn, text: str) -> list[str]:
    """`text` split at random points (empty chunks included)."""
    cuts = sorted(draw(st.lists(st.integers(0, len(text)), max_size=12)))
    bounds = [0, *cuts, len(text)]
    return [text[a:b] for a, b in itertools.pairwise(bounds)]


plain_text = st.text(st.characters(blacklist_characters="<>", blacklist_categories=("Cs",)), max_size=60)
# Replies a language model might really produce, markup-like fragments included.
noisy_text = st.lists(
    st.one_of(
        plain_text,
        st.sampled_from(["<", ">", "<mo", "<motion:", "<motion:wave>", "<motion:wave", "<3", ";", " ", "<b>"]),
        st.sampled_from(VOCABULARY).map(lambda cue: f"<motion:{cue}>"),
    ),
    max_size=8,
).map("".join)


@given(st.sampled_from(VOCABULARY), plain_text, st.sampled_from(["", " ", ";", "; ", "\n"]), st.data())
def test_a_valid_cue_is_found_however_the_reply_is_chunked(cue: str, text: str, sep: str, data: st.DataObject) -> None:
    reply = f"<motion:{cue}>{sep}{text}"
    decision, spoken = parse(data.draw(chunked(reply)))
    assert decision == CueDecision(cue, False)
    expected = text.lstrip() if sep.strip() in ("", ";") else text
    if ";" not in sep and expected.startswith(";"):
        expected = expected[1:].lstrip()  # the text's own ';' is the one separator the tag may have
    assert spoken == expected


@given(noisy_text, st.data())
def test_chunking_never_changes_the_result_and_markup_never_reaches_tts(reply: str, data: st.DataObject) -> None:
    whole = parse([reply])
    split = parse(data.draw(chunked(reply)))
    assert split == whole
    decision, spoken = whole
    assert "<motion:" not in spoken
    assert decision.cue in VOCABULARY
    if decision.fallback:  # the paper's rule: speak for a non-empty reply, idle for an empty one
        assert decision.cue == (CUES.fallback_nonempty if spoken.strip() else CUES.fallback_empty)


@pytest.mark.parametrize(
    ("chunks", "cue", "fallback", "text"),
    [
        (["<mo", "tion:wa", "ve> Hi there"], "wave", False, "Hi there"),
        (["<motion:greeting>;", " Hello!"], "greeting", False, "Hello!"),
        (["Sure, ", "it is sunny."], "speak", True, "Sure, it is sunny."),
        (["<motion:moonwalk> ok"], "speak", True, "ok"),
        (["<motion:moonwalk>"], "idle", True, ""),
        (["<motoin:wave> hey"], "speak", True, "hey"),
        (["   ", ""], "idle", True, ""),
        (["<3 you"], "speak", True, "<3 you"),
        (["Hi <motion:nod> there <mo"], "speak", True, "Hi  there "),
    ],
)
def test_examples(chunks: list[str], cue: str, fallback: bool, text: str) -> None:
    decision, spoken = parse(chunks)
    assert (decision.cue, decision.fallback, spoken) == (cue, fallback, text)


def test_text_streams_before_the_reply_ends() -> None:
    parser = CueParser(VOCABULARY, "speak", "idle")
    assert parser.feed("<motion:") == []
    events = parser.feed("wave> Hello, ")
    assert events == [CueDecision("wave", False), TextChunk("Hello, ")]
    assert parser.feed("world") == [TextChunk("world")]


def test_parse_cue_cli(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    lines = [{"chunks": ["<mo", "tion:wave> Hi"]}, {"chunks": ["no cue here"]}, {"nonsense": 1}]
    monkeypatch.setattr("sys.stdin", io.StringIO("\n".join(json.dumps(line) for line in lines) + "\n"))
    assert main(["parse-cue"]) == 1  # one bad line
    out = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert out[0] == {"cue": "wave", "text": "Hi", "fallback": False}
    assert out[1] == {"cue": "speak", "text": "no cue here", "fallback": True}
    assert "error" in out[2]


@pytest.mark.parametrize(
    "chunks",
    [
        ["<motion:speak> is called Mars."],  # the grammar makes the embedded model write its cue again
        ["<mo", "tion:sp", "eak>", " is", " called Mars."],
        ["is called Mars."],  # a model without the grammar may write none
        ["  ", "\n", "is called", " Mars."],
    ],
)
def test_a_resumed_parser_keeps_the_cue_and_sets_the_continuation_off_by_one_space(chunks: list[str]) -> None:
    parser = CueParser(VOCABULARY, CUES.fallback_nonempty, CUES.fallback_empty)
    parser.resume(CueDecision("speak", False))
    events = [event for chunk in chunks for event in parser.feed(chunk)] + parser.finish()
    assert all(isinstance(event, TextChunk) for event in events)  # no second cue decision
    assert "".join(event.text for event in events) == " is called Mars."
