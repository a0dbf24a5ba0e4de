"""The real CORTEX service on loopback, with fake ASR and LLM peers speaking the OpenAI HTTP protocols.

Speech goes in as microphone audio (espeak-ng's voice, 16 kHz, 20 ms frames in real time) through the
real silero VAD, listener and controller; TTS is the real espeak backend. ROSCO, the behavior library
and the bridge are not running here: CORTEX must say so and go on speaking.
"""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import numpy as np
import pytest
import websockets.sync.client
from websockets.exceptions import ConnectionClosed

from mira.client import CortexClient
from mira.fake_llm import FakeOpenAI, ScriptedReply
from mira_common.audio import pcm16_to_float, resample
from mira_common.config import TtsConfig, load_config
from mira_common.protocol.audio_frame import AudioFrame
from mira_common.tracing import EventName, read_events
from services.cortex.backends.tts import EspeakSynthesizer
from tests.integration.conftest import Deployment, ServiceProcess

USER = load_config().bench  # the simulated user, as in the benches and the demo
PROPOSAL = (
    "<motion:speak> Our proposal is to move the team meeting to Thursday afternoon. We would split the agenda "
    "into two parts. The first part covers the budget for the spring. The second part covers hiring, and we "
    "would close with questions from everyone."
)

CONTINUATION = (
    "<motion:speak> As I was saying, the second part covers hiring. We want two new engineers by April, and "
    "we will share the job descriptions with the whole team next week."
)


def chunks(text: str, size: int = 6) -> list[str]:
    return [text[i : i + size] for i in range(0, len(text), size)]


def user_voice(text: str) -> np.ndarray:
    """`text` spoken by a voice unlike the robot's, at 16 kHz, with silence after it to end the utterance."""
    synthesizer = EspeakSynthesizer(TtsConfig(voice=USER.user_voice, rate_wpm=USER.user_rate_wpm))
    pcm = b"".join(synthesizer.synthesize(text))
    speech = resample(pcm16_to_float(pcm), synthesizer.sample_rate_hz, 16_000)
    return np.concatenate([speech, np.zeros(16_000 * 6 // 10, dtype=np.float32)])


@pytest.fixture
def fake() -> Iterator[FakeOpenAI]:
    rules = [
        ("You were interrupted", ScriptedReply(chunks(CONTINUATION))),
        ("No, that will not work", ScriptedReply(chunks("<motion:apologize> Sorry. What would work better?"))),
        ("present the plan", ScriptedReply(chunks(PROPOSAL), chunk_delay_s=0.01)),
    ]
    with FakeOpenAI(rules=rules) as server:
        yield server


@pytest.fixture
def cortex(deployment: Deployment, start_service, fake: FakeOpenAI) -> ServiceProcess:
    return start_service(
        "cortex",
        MIRA_ASR__BACKEND="openai",
        MIRA_ASR__URL=fake.base_url,
        MIRA_LLM__BACKEND="openai",
        MIRA_LLM__URL=fake.base_url,
        MIRA_LLM__MODEL="fake-model",
        MIRA_CORTEX__LINK_RETRY_S="0.2",
    )


def connect(deployment: Deployment, **options) -> CortexClient:
    return CortexClient(f"ws://127.0.0.1:{deployment.ports['cortex']}/v1/session", **options)


def say(client: CortexClient, fake: FakeOpenAI, text: str, transcript: str | None = None) -> None:
    fake.transcription = transcript or text
    client.stream(user_voice(text))


def test_turn_barge_ins_filler_and_bystander(deployment: Deployment, cortex: ServiceProcess, fake: FakeOpenAI) -> None:
    client = connect(deployment)
    session = client.hello()
    assert session["output_audio"]["sample_rate_hz"] == 22_050

    # A normal turn: speech → VAD → ASR final → REPLY → response 1 streams text, cue and audio.
    say(client, fake, "Can you present the plan for next week?")
    assert client.wait_for("decision")["decision"] == "REPLY"
    assert client.wait_for("cue", response_id=1)["cue"] == "speak"
    client.wait_for("tts_end", response_id=1, timeout=30)
    assert client.playback[1].received_s > 8  # the whole proposal is synthesized ahead of playback
    assert "<" not in "".join(e["text"] for e in client.of_type("text_delta", response_id=1))

    # A bystander, 2 s into playback: the gate stops response 1, the arbiter ignores it, response 2 continues it.
    say(client, fake, "Just sent the location to them")
    stop_t = client.when("tts_stop", response_id=1)
    assert client.wait_for("response_end", response_id=1)["status"] == "aborted"
    decision = client.wait_for("decision", utterance_id=2)
    assert (decision["decision"], decision["basis"]) == ("IGNORE", "model")
    assert client.when("decision", utterance_id=2) > stop_t  # physical preemption came first
    assert client.wait_for("response_start", response_id=2)["continuation"] is True

    # "Um" over response 2: too short for the gate, a filler to the arbiter; response 2 plays on.
    client.wait_for("tts_end", response_id=2)
    say(client, fake, "um")
    filler = client.wait_for("decision", utterance_id=3)
    assert (filler["decision"], filler["rule"]) == ("IGNORE", "filler")
    assert client.of_type("tts_stop", response_id=2) == []

    # An objection: early abort again, then INTERRUPT_AND_REPLY with a fresh response 3.
    say(client, fake, "No, that will not work")
    objection = client.wait_for("decision", utterance_id=4)
    assert objection["decision"] == "INTERRUPT_AND_REPLY"
    assert client.when("tts_stop", response_id=2) < client.when("decision", utterance_id=4)
    start = client.wait_for("response_start", response_id=3)
    assert start["continuation"] is False
    assert client.wait_for("cue", response_id=3)["cue"] == "apologize"
    assert client.wait_for("response_end", response_id=3, timeout=30)["status"] == "completed"

    # Nothing of an aborted response reached the client after its stop.
    assert all(t <= stop_t + 0.05 for t, frame in client.audio if frame.response_id == 1)
    # The missing downstream services were reported, and speech went on without them.
    codes = {e["code"] for e in client.of_type("error")}
    assert {"rosco_unavailable", "bridge_unavailable"} <= codes
    client.close()

    events = read_events(Path(deployment.runs_dir) / "traces" / session["session_id"])
    names = {event.name for event in events}
    paper = {EventName.SPEECH_STARTED, EventName.SPEECH_END, EventName.USER_TURN, EventName.LLM_FIRST_TOKEN,
             EventName.TTS_FIRST_AUDIO, EventName.EARLY_BARGE_IN_ABORT, EventName.ABORT_CMD_SENT}  # fmt: skip
    assert paper <= names, paper - names


def test_bad_input_gets_errors_and_never_ends_the_service(deployment: Deployment, cortex: ServiceProcess) -> None:
    client = connect(deployment)
    client.send_bytes(AudioFrame(0, 0, 16_000, bytes(640)).encode())  # audio before hello
    client.send("{not json")
    client._reader.start()
    client.wait_for("error", code="hello_required")
    client.wait_for("error", code="malformed_json")
    client.send({"type": "hello", "client": "pytest", "capabilities": []})
    session = client.wait_for("session")
    client.session_id = session["session_id"]

    client.send("{not json")
    client.send({"type": "text_input"})  # missing field
    client.send({"type": "no_such_message"})
    client.send_bytes(AudioFrame(0, 1, 8_000, bytes(320)).encode())  # not the declared 16 kHz
    client.send_bytes(b"garbage!" * 10)
    client.send_bytes(AudioFrame(0, 2, 16_000, bytes(2 * 16_000)).encode())  # a 1 s frame: too long
    client.send_bytes(bytes(200_000))  # too large
    client.send({"type": "playback_progress", "session_id": "0" * 32, "response_id": 1, "played_ms": 5})
    for code in ("malformed_json", "invalid_message", "bad_audio_format", "bad_audio_bad_magic", "frame_too_long",
                 "too_large", "wrong_session"):  # fmt: skip
        client.wait_for("error", code=code)

    client.send({"type": "text_input", "text": "hello there"})  # the session still works
    client.wait_for("response_start", response_id=1)
    client.close()
    assert httpx.get(f"{cortex.url}/healthz").status_code == 200


def test_a_playhead_out_of_range_is_refused_and_the_session_goes_on(
    deployment: Deployment, cortex: ServiceProcess
) -> None:
    """Probe (issue 32): `played_ms` 1e999 parsed as +inf and an OverflowError ended the client's session; 1e13 became
    an audio clock beyond int64 that reached ROSCO."""
    client = connect(deployment)
    session = client.hello()["session_id"]
    client.send({"type": "text_input", "text": "Can you present the plan for next week?"})
    deadline = time.monotonic() + 30
    while not [f for _, f in client.audio if f.response_id == 1] and time.monotonic() < deadline:
        time.sleep(0.01)  # the response is speaking: its playhead reports reach the controller
    report = '{"type": "playback_progress", "session_id": "%s", "response_id": 1, "played_ms": %s}'
    for played_ms in ("1e999", "1e13", "-1e999"):
        client.send(report % (session, played_ms))
    client.send(report % (session, "3000000"))  # in range, but far beyond the audio sent so far
    deadline = time.monotonic() + 10
    while len(client.of_type("error", code="invalid_message")) < 3 and time.monotonic() < deadline:
        time.sleep(0.01)
    assert all("played_ms" in e["message"] for e in client.of_type("error", code="invalid_message"))
    assert len(client.of_type("error", code="invalid_message")) == 3
    client.wait_for("error", code="implausible_playback")
    client.wait_for("tts_end", response_id=1)  # the response goes on
    client.send({"type": "text_input", "text": "hello there"})  # and so does the session: a turn is judged
    client.wait_for("decision", utterance_id=2)
    client.close()
    assert httpx.get(f"{cortex.url}/healthz").status_code == 200


def test_a_wrong_token_is_refused(deployment: Deployment, start_service, fake: FakeOpenAI) -> None:
    start_service("cortex", MIRA_CORTEX__AUTH_TOKEN="s3cret", MIRA_LLM__BACKEND="openai", MIRA_LLM__URL=fake.base_url)
    wrong = connect(deployment, token="guess")
    wrong.send({"type": "hello", "token": "guess"})
    wrong._reader.start()
    wrong.wait_for("error", code="bad_token")
    assert wrong.of_type("session") == []
    wrong.close()
    right = connect(deployment, token="s3cret")
    assert right.hello()["session_id"]
    right.close()


def test_a_connection_is_closed_after_too_many_bad_tokens(
    deployment: Deployment, start_service, fake: FakeOpenAI
) -> None:
    """Probe (issue 32): a client could guess the hello token without limit on one connection."""
    cortex = start_service(
        "cortex", MIRA_CORTEX__AUTH_TOKEN="s3cret", MIRA_LLM__BACKEND="openai", MIRA_LLM__URL=fake.base_url
    )
    url = f"ws://127.0.0.1:{deployment.ports['cortex']}/v1/session"
    with websockets.sync.client.connect(url) as ws:
        codes = []
        with pytest.raises(websockets.ConnectionClosed) as closed:
            for guess in range(10):
                ws.send(json.dumps({"type": "hello", "token": f"guess-{guess}"}))
                codes.append(json.loads(ws.recv(timeout=5))["code"])
        assert closed.value.rcvd is not None and closed.value.rcvd.code == 1008
        assert codes == ["bad_token"] * 3  # the default `cortex.max_bad_tokens`
    assert httpx.get(f"{cortex.url}/stats").json()["service"]["closed_bad_tokens"] == 1
    right = connect(deployment, token="s3cret")  # a new connection with the right token is served
    assert right.hello()["session_id"]
    sessions = httpx.get(f"{cortex.url}/stats").json()["sessions"]
    assert isinstance(sessions, list) and len(sessions) == 1  # counters, without the session ids
    right.close()


def test_audio_frames_carry_the_response_id_and_sequence(deployment: Deployment, cortex: ServiceProcess) -> None:
    client = connect(deployment)
    client.hello()
    client.send({"type": "text_input", "text": "hello"})
    client.wait_for("tts_end", response_id=1)
    frames = [frame for _, frame in client.audio if frame.response_id == 1]
    assert [frame.seq for frame in frames] == list(range(len(frames)))
    assert all(frame.sample_rate == 22_050 for frame in frames)
    total_ms = client.wait_for("tts_end", response_id=1)["audio_ms"]
    assert sum(frame.duration_s for frame in frames) * 1000 == pytest.approx(total_ms, abs=1)
    assert np.abs(np.frombuffer(b"".join(f.pcm for f in frames), "<i2")).max() > 1000  # speech, not silence
    client.close()


def test_the_embedded_stack_answers_a_spoken_turn(deployment: Deployment, start_service) -> None:
    """Defaults: silero, faster-whisper tiny.en, llama.cpp SmolLM2 with the cue grammar, espeak — all offline."""
    cortex = start_service("cortex")
    assert httpx.get(f"{cortex.url}/healthz").json()["llm"] == "llama_cpp"
    client = connect(deployment)
    client.hello()
    client.stream(user_voice("Hello, who are you?"))
    transcript = client.wait_for("transcript", final=True, timeout=30)
    assert "who are you" in transcript["text"].lower()
    assert client.wait_for("decision", timeout=30)["decision"] == "REPLY"
    cue = client.wait_for("cue", response_id=1, timeout=60)
    assert cue["fallback"] is False  # the grammar makes the model start with a valid cue
    assert client.wait_for("response_end", response_id=1, timeout=90)["status"] == "completed"
    assert "".join(e["text"] for e in client.of_type("text_delta", response_id=1)).strip()
    assert client.playback[1].received_s > 0.5
    client.close()


def test_mira_talk_speaks_a_wav_and_saves_the_reply(
    deployment: Deployment, cortex: ServiceProcess, fake: FakeOpenAI, tmp_path: Path, capsys
) -> None:
    import wave

    from mira.cli import main
    from mira_common.audio import float_to_pcm16

    fake.transcription = "Can you present the plan for next week?"
    speech = tmp_path / "question.wav"
    with wave.open(str(speech), "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(2)
        out.setframerate(16_000)
        out.writeframes(float_to_pcm16(user_voice("Can you present the plan for next week?")))
    url = f"ws://127.0.0.1:{deployment.ports['cortex']}/v1/session"
    assert main(["talk", "--wav", str(speech), "--url", url, "--save", str(tmp_path / "out"), "--wait", "60"]) == 0
    printed = capsys.readouterr().out
    assert "you        Can you present the plan for next week?\n" in printed
    assert "decided    REPLY" in printed
    assert "robot      [speak] Our proposal is to move the team meeting to Thursday afternoon." in printed
    with wave.open(str(tmp_path / "out" / "reply_1.wav")) as reply:
        assert reply.getnframes() / reply.getframerate() > 8  # the whole proposal


def test_links_come_up_when_a_downstream_service_starts_later(
    deployment: Deployment, cortex: ServiceProcess, start_service
) -> None:
    client = connect(deployment)
    client.hello()
    client.wait_for("error", code="behavior_unavailable")

    def behavior_link_up() -> bool:
        sessions = httpx.get(f"{cortex.url}/stats").json()["sessions"]
        return all(s["links"]["behavior"]["up"] for s in sessions) and bool(sessions)

    assert not behavior_link_up()
    start_service("behavior")
    deadline = time.monotonic() + 10
    while not behavior_link_up() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert behavior_link_up()
    client.close()


def test_sessions_beyond_the_cap_are_busy_and_a_silent_connection_times_out(
    deployment: Deployment, start_service, fake: FakeOpenAI
) -> None:
    cortex = start_service(
        "cortex",
        MIRA_LLM__BACKEND="openai",
        MIRA_LLM__URL=fake.base_url,
        MIRA_CORTEX__MAX_SESSIONS="1",
        MIRA_CORTEX__HELLO_TIMEOUT_S="1",
    )
    url = f"ws://127.0.0.1:{deployment.ports['cortex']}/v1/session"

    def refused(ws: websockets.sync.client.ClientConnection) -> tuple[str, int | None]:
        """The error code of the refusal, and the close code that followed it."""
        error = json.loads(ws.recv(timeout=5))
        with pytest.raises(ConnectionClosed):
            ws.recv(timeout=5)
        return error["code"], ws.close_code

    first = connect(deployment)
    assert first.hello()["session_id"]
    with websockets.sync.client.connect(url) as second:
        second.send(json.dumps({"type": "hello", "client": "second"}))
        assert refused(second) == ("busy", 1013)
    with websockets.sync.client.connect(url) as silent:
        started = time.monotonic()
        assert refused(silent) == ("hello_timeout", 1008)
        assert 0.8 < time.monotonic() - started < 4.0
    counters = httpx.get(f"{cortex.url}/stats").json()["service"]
    assert counters["refused_busy"] == 1 and counters["refused_hello_timeout"] == 1
    first.close()
    deadline = time.monotonic() + 5.0  # the cap frees once the first session has closed
    while httpx.get(f"{cortex.url}/healthz").json().get("sessions") and time.monotonic() < deadline:
        time.sleep(0.1)
    again = connect(deployment)
    assert again.hello()["session_id"]
    again.close()
