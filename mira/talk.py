"""`mira talk`: a command-line CORTEX client — speak a WAV file (or type) to the robot, hear (save) its replies.

The WAV is streamed as live microphone audio (20 ms frames, real time) followed by silence, so VAD,
the gate and ASR behave as with a person. With `--mic` the sound card's microphone is streamed
instead (ALSA's `arecord`, 16 kHz mono) until Ctrl-C; without a sound device it says so and stops.
Events are printed as they arrive; each reply's audio is
written to `--save DIR/reply_<response_id>.wav`. Playback is simulated in real time (no sound device needed), with
the playhead reports a real client sends.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import time
import wave
from pathlib import Path
from typing import Any

import numpy as np

from mira.client import CortexClient
from mira_common.audio import read_wav, resample
from mira_common.config import get_config
from mira_common.protocol.audio_frame import AudioFrame


def describe(event: dict[str, Any]) -> str | None:
    kind = event["type"]
    response_id = event.get("response_id")
    if kind == "transcript" and event["final"]:
        return f"heard      «{event['text']}»"
    if kind == "decision":
        rule = f", rule {event['rule']}" if event.get("rule") else ""
        return f"decided    {event['decision']} ({event['basis']}{rule}) {event.get('reason', '')}"
    if kind == "response_start":
        return f"response   r{response_id} starts" + (" (continuation)" if event.get("continuation") else "")
    if kind == "cue":
        return f"cue        r{response_id} {event['cue']} → {event['route']}" + (
            " (fallback)" if event["fallback"] else ""
        )
    if kind == "tool_call" and event.get("result") is not None:
        return f"tool       r{response_id} {event['name']}({event['arguments']}) → {event['result']}"
    if kind == "tts_stop":
        return f"stopped    r{response_id} audio (barge-in)"
    if kind == "response_end":
        return f"response   r{response_id} {event['status']} {event.get('reason', '')}".rstrip()
    if kind == "error":
        return f"error      {event['code']}: {event['message']}"
    return None


def save_replies(client: CortexClient, folder: Path) -> list[Path]:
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
        paths.append(path)
    return paths


def stream_microphone(client: CortexClient, rate: int, show_new: Any) -> None:
    """Live microphone audio in the client's frames until Ctrl-C (the replies print as they come)."""
    frame_bytes = 2 * round(client.frame_s * rate)
    command = ["arecord", "-q", "-t", "raw", "-f", "S16_LE", "-c", "1", "-r", str(rate)]
    with subprocess.Popen(command, stdout=subprocess.PIPE) as recorder:
        assert recorder.stdout is not None
        print("listening  (Ctrl-C ends)", flush=True)
        try:
            for seq in iter(int, 1):
                pcm = recorder.stdout.read(frame_bytes)
                if len(pcm) < frame_bytes:
                    break
                client.send_bytes(AudioFrame(0, seq, rate, pcm).encode())
                show_new()
        except KeyboardInterrupt:
            pass
        finally:
            recorder.terminate()


def microphone_problem() -> str | None:
    if shutil.which("arecord") is None:
        return "no `arecord` (Debian: alsa-utils); stream a file with --wav instead"
    if not Path("/dev/snd").exists():
        return "no sound device on this machine; stream a file with --wav instead"
    return None


def command(args: argparse.Namespace) -> int:
    config = get_config()
    if args.mic and (problem := microphone_problem()):
        print(f"mira talk --mic: {problem}")
        return 2
    endpoint = config.services.cortex
    client = CortexClient(args.url or f"ws://{endpoint.host}:{endpoint.port}/v1/session", token=args.token)
    session = client.hello()
    print(f"session    {session['session_id']}")
    printed = 0

    def show_new() -> None:
        nonlocal printed
        events = [event for _, event in client.events]
        for event in events[printed:]:
            line = describe(event)
            if line:
                print(line, flush=True)
        printed = len(events)

    if args.mic:
        stream_microphone(client, config.audio.sample_rate_hz, show_new)
    if args.wav:
        samples, rate = read_wav(Path(args.wav))
        audio = resample(samples, rate, config.audio.sample_rate_hz)
        client.stream(np.concatenate([audio, np.zeros(config.audio.sample_rate_hz, np.float32)]))
    for text in args.text or []:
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
        for path in save_replies(client, Path(args.save)):
            print(f"saved      {path}")
    return 0
