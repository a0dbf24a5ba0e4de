"""The real CORTEX service shared by several sessions: one asking a question is not held up by others' stories.

The dialogue model is the loopback OpenAI peer streaming slowly (each story ~4 s to write), so that CORTEX's
dialogue-model worker is what the sessions wait on, as with the embedded model.
"""

from __future__ import annotations

import time
from collections.abc import Iterator

import httpx
import pytest

from mira.client import CortexClient
from mira.fake_llm import FakeOpenAI, ScriptedReply
from tests.integration.conftest import Deployment, ServiceProcess

STORY = (
    "<motion:speak> Once upon a time, a small robot lived by the sea. Every morning it counted the waves, and "
    "every evening it told the gulls what it had counted. One day the sea was so calm that there was nothing "
    "to count at all, so the robot listened instead, and it heard the whole ocean breathing slowly."
)
ANSWER = "<motion:speak> Blue, like the sea. What is yours?"
STORY_TELLERS = 4
STORY_CHUNK_DELAY_S = 0.05  # ~80 six-character chunks: 4 s per story


def chunks(text: str, size: int = 6) -> list[str]:
    return [text[i : i + size] for i in range(0, len(text), size)]


@pytest.fixture
def fake() -> Iterator[FakeOpenAI]:
    rules = [
        ("story", ScriptedReply(chunks(STORY), chunk_delay_s=STORY_CHUNK_DELAY_S)),
        ("colour", ScriptedReply(chunks(ANSWER), chunk_delay_s=0.01)),
    ]
    with FakeOpenAI(rules=rules) as server:
        yield server


@pytest.fixture
def cortex(deployment: Deployment, start_service, fake: FakeOpenAI) -> ServiceProcess:
    return start_service(
        "cortex", MIRA_LLM__BACKEND="openai", MIRA_LLM__URL=fake.base_url, MIRA_LLM__MODEL="fake-model"
    )


def test_a_question_is_answered_while_other_sessions_generate_stories(
    deployment: Deployment, cortex: ServiceProcess
) -> None:
    url = f"ws://127.0.0.1:{deployment.ports['cortex']}/v1/session"
    tellers = [CortexClient(url) for _ in range(STORY_TELLERS)]
    for client in tellers:
        client.hello()
    for client in tellers:
        client.send({"type": "text_input", "text": "Tell me a story about the sea."})
    tellers[0].wait_for("tts_segment", response_id=1, timeout=20)  # the first story is being told
    asker = CortexClient(url)
    asker.hello()
    asked = time.monotonic()
    asker.send({"type": "text_input", "text": "What is your favourite colour?"})
    asker.wait_for("tts_segment", response_id=1, timeout=30)
    first_audio_s = next(t for t, frame in asker.audio if frame.response_id == 1) - asked
    # Served in arrival order, the answer waited for every story's generation (~4 s each, ~14 s left here).
    assert first_audio_s < 2.0, f"the question's first audio came {first_audio_s:.2f} s after it was asked"
    for client in tellers:  # and every story is still told
        assert client.wait_for("tts_end", response_id=1, timeout=60)["audio_ms"] > 5000
    assert httpx.get(f"{cortex.url}/stats").json()["workers"]["llm"]["switches"] > 0  # the stories took turns
    for client in [*tellers, asker]:
        client.close()
