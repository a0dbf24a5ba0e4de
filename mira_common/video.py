"""MP4 files from RGB frames and mono speech: H.264 + AAC through Debian's ``ffmpeg``, playable in a browser.

Frames go to ffmpeg's standard input as raw RGB, one at a time, so a long video is never held in memory;
the audio goes through a temporary WAV. The audio is cut or padded with silence to the video's length, and
a clip without speech gets silence, so every file has exactly one video and one audio stream of one length.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
import wave
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from mira_common.audio import float_to_pcm16


class VideoError(RuntimeError):
    """ffmpeg is missing or failed; the message says which and how to fix it."""


def ffmpeg_binary() -> str:
    path = shutil.which("ffmpeg")
    if path is None:
        raise VideoError("ffmpeg not found: install Debian's ffmpeg (scripts/install_debian_packages.sh)")
    return path


def fit_audio(audio: np.ndarray | None, sample_rate: int, duration_s: float) -> np.ndarray:
    """Mono float audio cut or zero-padded to `duration_s` (silence when there is none)."""
    samples = round(duration_s * sample_rate)
    fitted = np.zeros(samples, dtype=np.float32)
    if audio is not None:
        audio = np.asarray(audio, dtype=np.float32).ravel()[:samples]
        fitted[: len(audio)] = audio
    return fitted


def encode_mp4(
    frames: Iterable[np.ndarray],
    frame_count: int,
    fps: float,
    out_path: Path,
    audio: np.ndarray | None,
    sample_rate: int,
) -> Path:
    """Write `frame_count` (h, w, 3) uint8 frames at `fps` and the audio (fitted to them) as an MP4.

    H.264 in yuv420p (what browsers decode; needs even sides) and AAC, with the index up front
    (``+faststart``) so an HTML ``<video>`` starts before the file has loaded. One encoder thread: on a
    two-core machine a second one would take the core the services or the renderer are using.
    """
    out_path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as folder:
        wav_path = Path(folder) / "audio.wav"
        with wave.open(str(wav_path), "wb") as wav:
            wav.setnchannels(1)
            wav.setsampwidth(2)
            wav.setframerate(sample_rate)
            wav.writeframes(float_to_pcm16(fit_audio(audio, sample_rate, frame_count / fps)))
        process: subprocess.Popen[bytes] | None = None
        written = 0
        for frame in frames:
            if process is None:
                height, width = frame.shape[:2]
                if height % 2 or width % 2:
                    raise ValueError(f"H.264 in yuv420p needs even frame sides, got {width}×{height}")
                process = subprocess.Popen(
                    [
                        ffmpeg_binary(), "-y", "-loglevel", "error", "-threads", "1",
                        "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{width}x{height}", "-r", f"{fps:g}", "-i", "-",
                        "-i", str(wav_path),
                        "-map", "0:v", "-map", "1:a", "-c:v", "libx264", "-preset", "veryfast", "-crf", "23",
                        "-pix_fmt", "yuv420p", "-c:a", "aac", "-b:a", "96k", "-movflags", "+faststart",
                        str(out_path),
                    ],
                    stdin=subprocess.PIPE,
                    stderr=subprocess.PIPE,
                )  # fmt: skip
            assert process.stdin is not None
            process.stdin.write(np.ascontiguousarray(frame, dtype=np.uint8).tobytes())
            written += 1
        if process is None or written != frame_count:
            if process is not None:
                process.kill()
            raise ValueError(f"expected {frame_count} frames, got {written}")
        _, errors = process.communicate()
        if process.returncode != 0:
            raise VideoError(f"ffmpeg failed ({process.returncode}): {errors.decode(errors='replace').strip()}")
    return out_path
