"""A reply played through a simulated room comes back to the microphone: on loopback, with the real CORTEX
(VAD, gate, echo guard) and the robot's audio loop (mira/duplex_audio.py), the echo is cancelled by the
client, or by CORTEX's fallback for a raw microphone; with nobody cancelling it, CORTEX hears the robot."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator

import pytest

from mira.bench.room_channel import RoomChannel
from mira.bench.rooms import ROOMS, acoustics
from mira.client import CortexClient
from mira.duplex_audio import DuplexAudio
from mira.fake_llm import FakeOpenAI, ScriptedReply
from mira_common.audio_processing import EchoCanceller
from mira_common.config import load_config
from tests.integration.conftest import Deployment, ServiceProcess

RATE = 16_000
REPLY = (
    "<motion:speak> The moon is about three hundred eighty thousand kilometres away, and it turns once on its axis "
    "for every trip around the Earth."
)
KITCHEN = next(spec for spec in ROOMS if spec.name == "kitchen")  # the loudspeaker 0.15 m from the microphone


@pytest.fixture
def cortex(deployment: Deployment, start_service) -> Iterator[ServiceProcess]:
    reply = ScriptedReply([f"{word} " for word in REPLY.split()], chunk_delay_s=0.01)
    with FakeOpenAI(default=reply) as fake:
        yield start_service(
            "cortex",
            MIRA_ASR__BACKEND="openai",
            MIRA_ASR__URL=fake.base_url,
            MIRA_LLM__BACKEND="openai",
            MIRA_LLM__URL=fake.base_url,
            MIRA_LLM__MODEL="fake-model",
        )


def play_a_reply(deployment: Deployment, aec: str) -> CortexClient:
    """One typed question; its reply played into the kitchen until it has ended; the client's events back."""
    config = load_config()
    capabilities = ("playback_progress", *((config.aec.fallback_capability,) if aec == "cortex" else ()))
    url = f"ws://127.0.0.1:{deployment.ports['cortex']}/v1/session"
    client = CortexClient(url, capabilities=capabilities, speaker_rate_hz=RATE)
    room = RoomChannel(acoustics(KITCHEN, RATE, seed=0), config.room.mic_gain, seed=0)
    audio = DuplexAudio(client, room, EchoCanceller(config.aec, RATE) if aec == "client" else None, RATE)
    stop = threading.Event()
    loop = threading.Thread(target=audio.run, args=(stop,), daemon=True)
    client.hello()
    loop.start()
    try:
        time.sleep(1.0)  # a second of the room's noise first, as a robot's microphone would send
        client.send({"type": "text_input", "text": "Tell me about the moon."})
        response_id = client.wait_for("response_start")["response_id"]
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not (
            client.of_type("response_end", response_id=response_id) and client.playback[response_id].done
        ):
            time.sleep(0.05)
    finally:
        stop.set()
        loop.join(timeout=5)
        client.close()
    return client


@pytest.mark.parametrize("aec", ["client", "cortex"])
def test_the_cancelled_echo_is_not_heard_and_the_reply_plays_to_its_end(
    deployment: Deployment, cortex: ServiceProcess, aec: str
) -> None:
    client = play_a_reply(deployment, aec)
    [start] = client.of_type("response_start")
    assert client.playback[start["response_id"]].played_s > 4.0  # a reply long enough to have rung in the room
    assert not client.of_type("vad", state="speech_started"), "the robot heard its own reply"
    assert not client.of_type("tts_stop")


def test_an_echo_nobody_cancels_is_heard_as_speech(deployment: Deployment, cortex: ServiceProcess) -> None:
    client = play_a_reply(deployment, "off")
    assert client.of_type("vad", state="speech_started")  # what the cancelling clients are spared
