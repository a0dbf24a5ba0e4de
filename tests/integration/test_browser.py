"""The web client in a real browser: Debian's chromium, driven by Playwright, with a fake microphone fed from a WAV.

The whole stack runs (sim, bridge, behavior, ROSCO, CORTEX with real VAD, ASR and TTS); the LLM is the
loopback OpenAI-compatible fake, so that the reply is long and known. The WAV holds a question, a
pause long enough for the answer to begin, then an objection: the page must show the transcript, play
the reply, move the robot in the 3D view, and stop the reply when the user barges in.
"""

from __future__ import annotations

import wave
from collections.abc import Iterator
from pathlib import Path

import httpx
import numpy as np
import pytest

from mira.fake_llm import FakeOpenAI, ScriptedReply
from mira_common.audio import pcm16_to_float, resample
from mira_common.config import TtsConfig, load_config
from services.cortex.backends.tts import EspeakSynthesizer
from tests.integration.conftest import Deployment

USER = load_config().bench  # the simulated user, as in the benches and the demo
CHROMIUM = Path("/usr/bin/chromium")
THREE = Path(__file__).parents[2] / "services" / "cortex" / "web" / "node_modules" / "three" / "build"
ANSWER = (
    "<motion:speak> The moon is about three hundred eighty thousand kilometres away from the Earth. It turns "
    "once for every trip around us, so we always see the same side of it. Its pull raises the tides twice a day. "
    "People first walked on it in nineteen sixty nine, and they brought back rocks that are older than most of Earth."
)
RATE = 16_000

pytestmark = pytest.mark.skipif(
    not CHROMIUM.exists() or not THREE.is_dir(), reason="needs Debian's chromium and three.js (make setup)"
)


def speech(text: str) -> np.ndarray:
    synthesizer = EspeakSynthesizer(TtsConfig(voice=USER.user_voice, rate_wpm=USER.user_rate_wpm))
    return resample(pcm16_to_float(b"".join(synthesizer.synthesize(text))), synthesizer.sample_rate_hz, RATE)


def microphone_wav(path: Path) -> Path:
    """16-bit mono (the fake capture reads 16-bit or float WAVs; 24-bit comes out silent)."""

    def silence(seconds: float) -> np.ndarray:
        return np.zeros(int(seconds * RATE), dtype=np.float32)

    parts = [silence(1.0), speech("Can you tell me something about the moon?"), silence(9.0)]
    parts += [speech("No, wait, that is not what I asked."), silence(6.0)]
    samples = (np.concatenate(parts) * 0.8 * 32767).astype("<i2")
    with wave.open(str(path), "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(2)
        out.setframerate(RATE)
        out.writeframes(samples.tobytes())
    return path


@pytest.fixture
def stack(deployment: Deployment, start_service) -> Iterator[str]:
    rules = [("No, wait", ScriptedReply(["<motion:apologize> ", "Sorry. ", "What would you like to know?"]))]
    default = ScriptedReply([f"{word} " for word in ANSWER.split()], chunk_delay_s=0.02)
    with FakeOpenAI(rules=rules, default=default) as fake:
        for name in ("sim", "bridge", "behavior", "rosco"):
            start_service(name)
        start_service("cortex", MIRA_LLM__BACKEND="openai", MIRA_LLM__URL=fake.base_url, MIRA_LLM__MODEL="fake")
        yield f"http://127.0.0.1:{deployment.ports['cortex']}"


def test_a_spoken_conversation_in_the_browser(stack: str, tmp_path: Path) -> None:
    from playwright.sync_api import sync_playwright

    served_from_the_repository(stack)
    wav = microphone_wav(tmp_path / "mic.wav")
    flags = [
        "--use-fake-ui-for-media-stream",
        "--use-fake-device-for-media-stream",
        f"--use-file-for-fake-audio-capture={wav}%noloop",
        "--autoplay-policy=no-user-gesture-required",
    ]
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=str(CHROMIUM), args=flags)
        page = browser.new_page()
        page.goto(f"{stack}/?autostart=1")
        page.wait_for_function("window.mira && window.mira.sessionId && window.mira.view.updates > 10", timeout=20_000)

        def events(kind: str) -> list[dict]:
            return page.evaluate(f"window.mira.events.filter(e => e.type === '{kind}')")

        page.wait_for_function("window.mira.events.some(e => e.type === 'cue')", timeout=30_000)
        assert page.evaluate("window.mira.microphone.loudest") > 0.05, "the fake microphone is silent"
        first = events("response_start")[0]["response_id"]
        page.wait_for_function("window.mira.audioFrames > 20", timeout=15_000)
        page.evaluate("window.mira.snapshot = document.getElementById('view').toDataURL()")
        # The robot gestures while it speaks: the rendered canvas must change.
        page.wait_for_function("document.getElementById('view').toDataURL() !== window.mira.snapshot", timeout=15_000)
        page.wait_for_function(
            f"window.mira.events.some(e => e.type === 'tts_stop' && e.response_id === {first})", timeout=30_000
        )
        page.wait_for_function("window.mira.events.filter(e => e.type === 'decision').length >= 2", timeout=15_000)
        transcripts = [e["text"].lower() for e in events("transcript") if e["final"]]
        decisions = [e["decision"] for e in events("decision")]
        updates = page.evaluate("window.mira.view.updates")
        trail = page.evaluate("window.mira.events.filter(e => !['text_delta'].includes(e.type))")
        browser.close()

    # The words through chromium's capture path (its audio processing, resampled twice) vary a little:
    # "moon" came back as "wound" once in eight runs. The question itself must be recognised.
    assert any("tell me something about" in text for text in transcripts), transcripts
    brief = [{k: v for k, v in e.items() if k not in ("v", "session_id")} for e in trail]
    assert decisions[:2] == ["REPLY", "INTERRUPT_AND_REPLY"], "\n".join(map(str, brief))
    assert updates > 100  # the simulator's state stream reached the 3D view


def served_from_the_repository(stack: str) -> None:
    """three.js comes from the checkout's npm install, never a CDN; the robot model is served too."""
    page = httpx.get(f"{stack}/").text
    imports = page.split("importmap")[1].split("</script>")[0]
    assert "./vendor/three/three.module.js" in imports and "http" not in imports
    module = httpx.get(f"{stack}/vendor/three/three.module.js")
    assert module.status_code == 200 and "three.core.js" in module.text
    assert httpx.get(f"{stack}/vendor/three/three.core.js").status_code == 200
    robot = httpx.get(f"{stack}/v1/robot").json()
    assert sum(body["hinge"] is not None for body in robot["bodies"]) == len(robot["joint_names"])
