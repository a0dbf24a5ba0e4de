"""Text-to-speech backends behind `SpeechSynthesizer`: espeak-ng (a subprocess per sentence) and Piper (ONNX).

Both yield s16le mono chunks of `TtsConfig.chunk_ms` (the last one of a sentence may be shorter) as soon as
the audio exists, and both release their work when the caller closes the iterator.
"""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Iterable, Iterator
from typing import IO

from mira_common.audio import frame_bytes
from mira_common.config import MiraConfig, TtsConfig
from mira_common.voices import SynthesizerError, load_piper_voice
from services.cortex.backends.base import SpeechSynthesizer

_READ_BYTES = 1 << 16


def _rechunk(pieces: Iterable[bytes], size: int) -> Iterator[bytes]:
    """Re-cut a stream of s16le pieces into `size`-byte chunks; the remainder (whole samples) comes last."""
    pending = bytearray()
    for piece in pieces:
        pending += piece
        usable = len(pending) - len(pending) % size
        for start in range(0, usable, size):
            yield bytes(pending[start : start + size])
        del pending[:usable]
    if len(pending) >= 2:
        yield bytes(pending[: len(pending) - len(pending) % 2])


def _read_exactly(stream: IO[bytes], count: int) -> bytes:
    data = stream.read(count)
    if len(data) != count:
        raise SynthesizerError(f"espeak-ng output ended inside its WAV header ({len(data)} of {count} bytes)")
    return data


def _read_wav_header(stream: IO[bytes]) -> int:
    """Consume a streamed RIFF/WAV header up to the PCM data and return its sample rate.

    espeak-ng streams, so the RIFF and data lengths it writes are placeholders (0x7ffff000 and the like):
    they are ignored and the PCM is read until the stream ends.
    """
    riff = _read_exactly(stream, 12)
    if riff[:4] != b"RIFF" or riff[8:12] != b"WAVE":
        raise SynthesizerError(f"espeak-ng did not write a WAV stream (starts with {riff[:12]!r})")
    rate = 0
    while True:
        head = _read_exactly(stream, 8)
        chunk_id, size = head[:4], int.from_bytes(head[4:], "little")
        if chunk_id == b"data":
            break
        body = _read_exactly(stream, size + size % 2)
        if chunk_id == b"fmt ":
            audio_format, channels = int.from_bytes(body[0:2], "little"), int.from_bytes(body[2:4], "little")
            rate, bits = int.from_bytes(body[4:8], "little"), int.from_bytes(body[14:16], "little")
            if (audio_format, channels, bits) != (1, 1, 16):
                raise SynthesizerError(
                    f"espeak-ng wrote format {audio_format}, {channels} ch, {bits} bit; want s16 mono"
                )
    if rate <= 0:
        raise SynthesizerError("espeak-ng's WAV stream has no fmt chunk before its data")
    return rate


class EspeakSynthesizer:
    """espeak-ng, one subprocess per sentence: formant synthesis, fast and small, with a robotic voice."""

    name = "espeak"

    def __init__(self, config: TtsConfig) -> None:
        binary = shutil.which("espeak-ng")
        if binary is None:
            raise SynthesizerError("espeak-ng is not installed (Debian: apt-get install espeak-ng)")
        gap = ["-g", str(config.word_gap_ms // 10)] if config.word_gap_ms else []
        self._command = [binary, "-v", config.voice, "-s", str(config.rate_wpm), *gap, "--stdout", "--"]
        self._chunk_ms = config.chunk_ms
        # A probe run checks the voice and reads the real sample rate from the header espeak writes.
        probe = subprocess.Popen([*self._command, "a"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        try:
            self.sample_rate_hz = self._header_or_error(probe)
        finally:
            self._reap(probe)

    def synthesize(self, text: str) -> Iterator[bytes]:
        text = text.replace("\0", " ").strip()
        if not text:
            return
        # argv after "--", not a shell: text that starts with "-" is spoken, never parsed as an option.
        process = subprocess.Popen([*self._command, text], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        try:
            assert process.stdout is not None
            rate = self._header_or_error(process)
            if rate != self.sample_rate_hz:
                raise SynthesizerError(f"espeak-ng switched sample rate: {rate} Hz, announced {self.sample_rate_hz}")
            stdout = process.stdout
            yield from _rechunk(iter(lambda: stdout.read1(_READ_BYTES), b""), frame_bytes(rate, self._chunk_ms))
            if process.wait() != 0:
                raise SynthesizerError(f"espeak-ng failed ({process.returncode}): {self._stderr(process)}")
        finally:
            self._reap(process)

    def _header_or_error(self, process: subprocess.Popen[bytes]) -> int:
        assert process.stdout is not None
        try:
            return _read_wav_header(process.stdout)
        except SynthesizerError as error:
            process.wait()
            raise SynthesizerError(f"{error}; espeak-ng said: {self._stderr(process) or 'nothing'}") from None

    @staticmethod
    def _stderr(process: subprocess.Popen[bytes]) -> str:
        assert process.stderr is not None
        return process.stderr.read().decode(errors="replace").strip()

    @staticmethod
    def _reap(process: subprocess.Popen[bytes]) -> None:
        """Kill (when still running) and wait, so that a closed stream leaves neither a process nor a zombie."""
        if process.poll() is None:
            process.kill()
        process.wait()
        for pipe in (process.stdout, process.stderr):
            if pipe is not None:
                pipe.close()


class PiperSynthesizer:
    """Piper (VITS through onnxruntime, one inference thread): natural speech, a sentence at a time."""

    name = "piper"

    def __init__(self, config: TtsConfig) -> None:
        self._voice = load_piper_voice(config.piper_model)
        self.sample_rate_hz: int = self._voice.config.sample_rate
        self._chunk_bytes = frame_bytes(self.sample_rate_hz, config.chunk_ms)

    def synthesize(self, text: str) -> Iterator[bytes]:
        if not text.strip():
            return
        # Piper yields one array per sentence it finds; chunks run on across those boundaries.
        pieces = (chunk.audio_int16_bytes for chunk in self._voice.synthesize(text))
        yield from _rechunk(pieces, self._chunk_bytes)


def build_synthesizer(config: MiraConfig) -> SpeechSynthesizer:
    if config.tts.backend == "piper":
        return PiperSynthesizer(config.tts)
    return EspeakSynthesizer(config.tts)
