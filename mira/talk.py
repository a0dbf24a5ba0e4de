"""`mira talk`: a command-line CORTEX client — speak a WAV file (or type) to the robot, hear (save) its replies.

The WAV is streamed as live microphone audio (20 ms frames, real time) followed by silence, so VAD,
the gate and ASR behave as with a person; playback is then simulated in real time (no sound device
needed), with the playhead reports a real client sends. With `--mic` the sound card is used instead
(ALSA's `aplay` and `arecord`, 16 kHz mono) until Ctrl-C: the replies play on its speaker and its
microphone is streamed through the echo canceller (`aec.*`, `mira/duplex_audio.py`), so the robot does
not hear itself; without a sound device it says so and stops.
The conversation is printed as it happens (`mira/talk_view.py`: readable lines, or JSON lines with
`--json`); each reply's audio is written to `--save DIR/reply_<response_id>.wav`.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import time
import wave
from pathlib import Path
from typing import Any

import numpy as np

from mira.alsa_card import AlsaSoundCard
from mira.client import CortexClient
from mira.duplex_audio import DuplexAudio
from mira.talk_view import JsonLinesView, ReadableView, TalkView
from mira_common.audio import read_wav, resample
from mira_common.audio_processing import EchoCanceller
from mira_common.config import get_config


def save_replies(client: CortexClient, folder: Path) -> list[tuple[int, Path]]:
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for response_id in sorted({frame.response_id for _, frame in client.audio}):
        frames = [frame for _, frame in client.audio if frame.response_id == response_id]
        path = folder / f"reply_{response_id}.wav"
        with wave.open(str(path), "wb") as out:
            out.setnchannels(1)
            out.setsampwidth(2)
            out.setframerate(frames[0].sample_rate)
            out.writeframes(b"".join(frame.pcm for frame in frames))
        paths.append((response_id, path))
    return paths


def talk_through_sound_card(client: CortexClient, rate: int, show_new: Any) -> None:
    """Speaker and microphone, the echo cancelled, until Ctrl-C (the replies print as they come)."""
    card = AlsaSoundCard(rate)
    audio = DuplexAudio(client, card, EchoCanceller(get_config().aec, rate), rate)
    print("listening  (Ctrl-C ends)", file=sys.stderr, flush=True)  # stdout is the conversation (--json)
    try:
        while True:
            audio.step()
            show_new()
    except (KeyboardInterrupt, EOFError):
        pass
    finally:
        card.close()


def microphone_problem() -> str | None:
    if shutil.which("arecord") is None or shutil.which("aplay") is None:
        return "no `arecord`/`aplay` (Debian: alsa-utils); stream a file with --wav instead"
    if not Path("/dev/snd").exists():
        return "no sound device on this machine; stream a file with --wav instead"
    return None


def command(args: argparse.Namespace) -> int:
    config = get_config()
    if args.mic and (problem := microphone_problem()):
        print(f"mira talk --mic: {problem}")
        return 2
    endpoint = config.services.cortex
    rate = config.audio.sample_rate_hz
    url = args.url or f"ws://{endpoint.host}:{endpoint.port}/v1/session"
    client = CortexClient(url, token=args.token, speaker_rate_hz=rate if args.mic else None)
    view: TalkView = JsonLinesView() if args.json else ReadableView()
    client.hello()
    printed = 0

    def show_new() -> None:
        nonlocal printed
        events = [event for _, event in client.events]
        for event in events[printed:]:
            view.event(event)
        printed = len(events)

    if args.mic:
        talk_through_sound_card(client, rate, show_new)
    if args.wav:
        samples, rate = read_wav(Path(args.wav))
        audio = resample(samples, rate, config.audio.sample_rate_hz)
        client.stream(np.concatenate([audio, np.zeros(config.audio.sample_rate_hz, np.float32)]))
    for text in args.text or []:
        show_new()  # what came before the typed line is printed before it
        view.typed(text)
        client.send({"type": "text_input", "text": text})
    deadline = time.monotonic() + args.wait
    while time.monotonic() < deadline:
        show_new()
        starts = client.of_type("response_start")
        if starts and client.of_type("response_end", response_id=starts[-1]["response_id"]):
            break
        time.sleep(0.1)
    show_new()
    client.close()
    if args.save:
        for response_id, path in save_replies(client, Path(args.save)):
            view.saved(response_id, path)
    view.close()
    return 0
