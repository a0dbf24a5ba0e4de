"""Speech recognition: faster-whisper's accuracy on real recordings, the OpenAI client against real HTTP peers, WER."""

from __future__ import annotations

import io
import json
import re
import socket
import threading
import time
import wave
from contextlib import closing, suppress
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import numpy as np
import pytest
import soxr

from mira.fake_llm import FakeOpenAI
from mira_common.config import AsrConfig, load_config
from services.cortex.backends.asr import (
    OPENAI_DEFAULT_MODEL,
    SAMPLE_RATE_HZ,
    OpenAiRecognizer,
    RecognizerError,
    WhisperRecognizer,
    build_recognizer,
    edit_distance,
    normalize_words,
    word_error_rate,
)

POCKETSPHINX_DATA = Path("/usr/share/pocketsphinx/test/data")  # Debian's pocketsphinx-testdata
TRANSCRIPTIONS = ("cards/cards.transcription", "librivox/transcription")
MAX_AGGREGATE_WER = 0.15
TRANSCRIPT_LINE = re.compile(r"^<s>\s*(?P<text>.*?)\s*</s>\s*\((?P<id>[^)]+)\)$")


def read_pcm_wav(path: Path) -> np.ndarray:
    """A PCM16 WAV as 16 kHz mono float32, resampled with soxr when recorded at another rate."""
    with wave.open(str(path)) as wav:
        assert wav.getsampwidth() == 2, f"{path}: expected 16-bit PCM"
        rate, channels = wav.getframerate(), wav.getnchannels()
        pcm = np.frombuffer(wav.readframes(wav.getnframes()), dtype="<i2")
    audio = pcm.reshape(-1, channels).mean(axis=1).astype(np.float32) / 32768.0
    return audio if rate == SAMPLE_RATE_HZ else soxr.resample(audio, rate, SAMPLE_RATE_HZ).astype(np.float32)


def recordings() -> list[tuple[Path, str]]:
    """(wav, reference) for every line of the test set's transcription files, in file order."""
    pairs = []
    for name in TRANSCRIPTIONS:
        listing = POCKETSPHINX_DATA / name
        for line in listing.read_text().splitlines():
            if match := TRANSCRIPT_LINE.match(line.strip()):
                pairs.append((listing.parent / f"{match['id']}.wav", match["text"]))
    return pairs


@pytest.fixture(scope="module")
def whisper() -> WhisperRecognizer:
    """One model load for the module: loading and decoding on two cores is the slow part."""
    return WhisperRecognizer(AsrConfig())


# --- faster-whisper -------------------------------------------------------------------------------


@pytest.mark.skipif(not POCKETSPHINX_DATA.is_dir(), reason=f"{POCKETSPHINX_DATA} is absent (pocketsphinx-testdata)")
def test_whisper_transcribes_human_recordings(whisper: WhisperRecognizer) -> None:
    pairs = recordings()
    assert len(pairs) == 10, "both transcription files should list five recordings"
    errors = words = 0
    audio_s = decode_s = 0.0
    for path, reference in pairs:
        audio = read_pcm_wav(path)
        start = time.perf_counter()
        hypothesis = whisper.transcribe(audio, final=True)
        decode_s += time.perf_counter() - start
        audio_s += audio.size / SAMPLE_RATE_HZ
        ref_words = normalize_words(reference)
        distance = edit_distance(ref_words, normalize_words(hypothesis))
        errors, words = errors + distance, words + len(ref_words)
        print(f"{path.name}: WER {distance / len(ref_words):.3f}  ref={reference!r}  hyp={hypothesis!r}")
    aggregate = errors / words
    print(f"aggregate WER {aggregate:.3f} ({errors}/{words} words); real-time factor {decode_s / audio_s:.3f}")
    assert aggregate <= MAX_AGGREGATE_WER


@pytest.mark.parametrize("samples", [0, 1, SAMPLE_RATE_HZ // 10 - 1])
def test_whisper_returns_nothing_for_too_short_audio(whisper: WhisperRecognizer, samples: int) -> None:
    assert whisper.transcribe(np.full(samples, 0.1, dtype=np.float32), final=False) == ""


def test_whisper_hears_no_words_in_silence(whisper: WhisperRecognizer) -> None:
    assert whisper.transcribe(np.zeros(SAMPLE_RATE_HZ, dtype=np.float32), final=True) == ""


def test_whisper_rejects_non_mono_audio(whisper: WhisperRecognizer) -> None:
    with pytest.raises(ValueError, match="1-D"):
        whisper.transcribe(np.zeros((2, SAMPLE_RATE_HZ), dtype=np.float32), final=True)


def test_whisper_model_errors_are_recognizer_errors(tmp_path: Path) -> None:
    with pytest.raises(RecognizerError, match="does not exist"):
        WhisperRecognizer(AsrConfig(model=str(tmp_path / "missing")))
    with pytest.raises(RecognizerError, match="cannot load the whisper model"):
        WhisperRecognizer(AsrConfig(model=str(tmp_path)))  # a directory without model.bin


def test_build_recognizer_follows_the_backend() -> None:
    assert build_recognizer(load_config(asr={"backend": "whisper"})).name == "whisper"
    assert build_recognizer(load_config(asr={"backend": "openai"})).name == "openai"


# --- OpenAI-compatible endpoint -------------------------------------------------------------------


class ScriptedEndpoint:
    """A real HTTP peer on loopback with one fixed reply, for what the shared fake cannot do (errors, stalls).

    It keeps every request's headers and body.
    """

    def __init__(self, status: int = 200, body: bytes = b'{"text": "ok"}', delay_s: float = 0.0) -> None:
        self.requests: list[tuple[dict[str, str], bytes]] = []
        endpoint = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self) -> None:
                payload = self.rfile.read(int(self.headers["Content-Length"]))
                endpoint.requests.append(({k.lower(): v for k, v in self.headers.items()}, payload))
                time.sleep(delay_s)
                self.send_response(status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(body)))
                self.end_headers()
                with suppress(ConnectionError):  # a client that timed out has hung up
                    self.wfile.write(body)

            def log_message(self, *_: object) -> None:
                """Quiet: the tests read `requests` instead."""

        self._server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self._thread = threading.Thread(target=self._server.serve_forever, daemon=True)
        self.base_url = f"http://127.0.0.1:{self._server.server_address[1]}/v1"

    def __enter__(self) -> ScriptedEndpoint:
        self._thread.start()
        return self

    def __exit__(self, *_: object) -> None:
        self._server.shutdown()
        self._server.server_close()


def form_fields(content_type: str, body: bytes) -> dict[str, bytes]:
    """The parts of a multipart/form-data body by field name."""
    boundary = content_type.split("boundary=", 1)[1].strip('"').encode()
    fields = {}
    for part in body.split(b"--" + boundary)[1:-1]:
        head, _, value = part.removeprefix(b"\r\n").partition(b"\r\n\r\n")
        name = re.search(rb'name="([^"]+)"', head)
        assert name is not None, f"form part without a name: {head!r}"
        fields[name.group(1).decode()] = value.removesuffix(b"\r\n")
    return fields


@pytest.fixture
def tone() -> np.ndarray:
    """Half a second of a 440 Hz tone: any non-trivial audio will do for the HTTP client."""
    t = np.arange(SAMPLE_RATE_HZ // 2) / SAMPLE_RATE_HZ
    return (0.5 * np.sin(2 * np.pi * 440 * t)).astype(np.float32)


def test_openai_returns_the_fakes_transcription(tone: np.ndarray) -> None:
    with (
        FakeOpenAI(transcription="  hello world \n") as fake,
        closing(OpenAiRecognizer(AsrConfig(backend="openai", url=fake.base_url))) as recognizer,
    ):
        assert recognizer.transcribe(tone, final=True) == "hello world"
    (request,) = fake.requests
    assert request["path"] == "transcriptions"
    assert request["headers"]["content-type"].startswith("multipart/form-data; boundary=")
    assert "authorization" not in request["headers"]  # no key configured, none sent
    assert request["bytes"] > 2 * tone.size  # the 16-bit samples travelled


def test_openai_sends_a_wav_and_the_form_fields(tone: np.ndarray) -> None:
    with ScriptedEndpoint(body=json.dumps({"text": " hi "}).encode()) as endpoint:
        config = AsrConfig(backend="openai", url=endpoint.base_url + "/", api_key="sk-test")
        with closing(OpenAiRecognizer(config)) as recognizer:
            assert recognizer.transcribe(tone, final=True) == "hi"
    ((headers, body),) = endpoint.requests
    assert headers["authorization"] == "Bearer sk-test"
    fields = form_fields(headers["content-type"], body)
    assert fields["model"] == OPENAI_DEFAULT_MODEL.encode()  # asr.model is still 'bundled'
    assert fields["language"] == b"en"
    assert fields["response_format"] == b"json"
    with wave.open(io.BytesIO(fields["file"])) as wav:
        assert (wav.getnchannels(), wav.getsampwidth(), wav.getframerate()) == (1, 2, SAMPLE_RATE_HZ)
        sent = np.frombuffer(wav.readframes(wav.getnframes()), dtype="<i2") / 32767.0
    np.testing.assert_allclose(sent, tone, atol=1 / 32767)


def test_openai_skips_the_request_for_too_short_audio() -> None:
    with (
        FakeOpenAI(transcription="never asked") as fake,
        closing(OpenAiRecognizer(AsrConfig(backend="openai", url=fake.base_url))) as recognizer,
    ):
        assert recognizer.transcribe(np.zeros(100, dtype=np.float32), final=False) == ""
    assert fake.requests == []


@pytest.mark.parametrize(
    ("status", "body", "delay_s", "reason"),
    [
        (500, b'{"error": {"message": "boom"}}', 0.0, "HTTP 500"),
        (200, b"{not json", 0.0, "no JSON object"),
        (200, b'{"transcript": "hello"}', 0.0, "no JSON object"),
        (200, b'{"text": 42}', 0.0, "non-string"),
        (200, b'{"text": "late"}', 1.0, "ReadTimeout"),
    ],
)
def test_openai_failures_are_recognizer_errors(
    tone: np.ndarray, status: int, body: bytes, delay_s: float, reason: str
) -> None:
    with ScriptedEndpoint(status, body, delay_s) as endpoint:
        config = AsrConfig(backend="openai", url=endpoint.base_url, timeout_s=0.2)
        with closing(OpenAiRecognizer(config)) as recognizer, pytest.raises(RecognizerError, match=reason):
            recognizer.transcribe(tone, final=True)


def test_openai_unreachable_endpoint_is_a_recognizer_error(tone: np.ndarray) -> None:
    with socket.socket() as sock:  # bound, never listening: connections are refused
        sock.bind(("127.0.0.1", 0))
        url = f"http://127.0.0.1:{sock.getsockname()[1]}/v1"
        config = AsrConfig(backend="openai", url=url, timeout_s=2.0)
        with closing(OpenAiRecognizer(config)) as recognizer, pytest.raises(RecognizerError, match="ConnectError"):
            recognizer.transcribe(tone, final=True)


# --- word error rate ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("  Hello,   World! ", ["hello", "world"]),
        ("Don’t stop—it's 'fine'.", ["don't", "stop", "it's", "fine"]),
        ("a cold-hearted man", ["a", "cold", "hearted", "man"]),
        ("10 of clubs", ["ten", "of", "clubs"]),
        ("2,504 people", ["two", "thousand", "five", "hundred", "four", "people"]),
        ("the 21st and 12th", ["the", "twenty", "first", "and", "twelfth"]),
        ("3.25 m", ["three", "point", "two", "five", "m"]),
        ("Mr. and Mrs. Dashwood", ["mister", "and", "missus", "dashwood"]),
        ("", []),
    ],
)
def test_normalize_words(text: str, words: list[str]) -> None:
    assert normalize_words(text) == words


@pytest.mark.parametrize(
    ("reference", "hypothesis", "rate"),
    [
        ("ten of clubs", "10 of Clubs.", 0.0),
        ("four queen of clubs", "for queen of clothes", 0.5),  # two substitutions
        ("he was not an ill disposed young man", "he was not an ill disposed man", 1 / 8),  # a deletion
        ("he might even have been made amiable", "he might even have been made amiable himself", 1 / 7),  # insertion
        ("five five", "", 1.0),
        ("seven", "seven of hearts seven", 3.0),  # insertions can exceed 100 %
    ],
)
def test_word_error_rate(reference: str, hypothesis: str, rate: float) -> None:
    assert word_error_rate(reference, hypothesis) == pytest.approx(rate)


def test_word_error_rate_needs_reference_words() -> None:
    with pytest.raises(ValueError, match="undefined"):
        word_error_rate(" ... ", "anything")


def test_edit_distance_counts_minimal_edits() -> None:
    assert edit_distance(["kitten"], ["sitting"]) == 1
    assert edit_distance(list("kitten"), list("sitting")) == 3
    assert edit_distance([], ["a", "b"]) == 2
