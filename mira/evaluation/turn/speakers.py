"""Synthesized speech with the boundary before every word, so that a sentence can be cut exactly between words.

Whisper's word timestamps are too coarse for that (on Piper's audio its tiny model put "the | weather" 250 ms
late, inside "weather"), so each engine reports its own timing: Piper's duration predictor (the voice's `Ceil`
tensor, exposed as a second graph output: piper's own alignment patch, done here without the `onnx` package)
and espeak-ng's word events (its C library through ctypes; the command line has no timing output).
Both are deterministic: Piper's sampling noise is off, espeak is rule-based.

Both phonemize through espeak, which runs some short words into their neighbour ("in the" → "ɪnðə", "I am" →
"aɪɐm"): such a word has no boundary of its own, and a cut before it is not offered.
"""

from __future__ import annotations

import ctypes
import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from mira_common.audio import resample
from mira_common.voices import SynthesizerError, piper_voice_files

SAMPLE_RATE_HZ = 16_000
# Phonemes that are not part of a word: piper's BOS/EOS/PAD, the word gap, and punctuation.
NON_WORD_PHONEMES = frozenset('^$_ ,.;:!?¡¿—…"«»“”()')
WORD_GAPS = frozenset(" ^$")  # a word begins at the first word phoneme after one of these
PIPER_ALIGNMENT_TENSOR = b"/Ceil_output_0"  # the bundled voice's per-phoneme sample counts (÷ hop length)


@dataclass(frozen=True)
class Spoken:
    audio: np.ndarray  # 16 kHz float32
    # text word → where the audio may be cut before it (the end of the word before), for words with a boundary
    cuts_s: dict[int, float]


def _varint(value: int) -> bytes:
    out = bytearray()
    while True:
        byte, value = value & 0x7F, value >> 7
        if not value:
            return bytes(out + bytes([byte]))
        out.append(byte | 0x80)


def _field(number: int, payload: bytes) -> bytes:
    """A length-delimited protobuf field."""
    return _varint(number << 3 | 2) + _varint(len(payload)) + payload


def with_graph_output(model: bytes, tensor: bytes) -> bytes:
    """The ONNX model with `tensor` as an extra graph output. A second `graph` field (ModelProto 7) holding one
    `output` (GraphProto 12) is merged into the first by every protobuf parser, appending the output."""
    return model + _field(7, _field(12, _field(1, tensor)))


class PiperSpeaker:
    """The bundled Piper voice at a length scale, with word boundaries from its phoneme durations."""

    engine = "piper"

    def __init__(self, model: str = "bundled") -> None:
        import onnxruntime
        from piper.config import PiperConfig
        from piper.voice import PiperVoice

        model_path, config_path = piper_voice_files(model)
        if not model_path.is_file() or not config_path.is_file():
            raise SynthesizerError(f"piper voice {model_path} (or its .json) does not exist")
        options = onnxruntime.SessionOptions()
        options.intra_op_num_threads = 1
        options.inter_op_num_threads = 1
        session = onnxruntime.InferenceSession(
            with_graph_output(model_path.read_bytes(), PIPER_ALIGNMENT_TENSOR),
            sess_options=options,
            providers=["CPUExecutionProvider"],
        )
        self._voice = PiperVoice(session=session, config=PiperConfig.from_dict(json.loads(config_path.read_text())))
        self.voice_name = model_path.stem

    def _phoneme_words(self, text: str) -> int:
        return sum(len("".join(sentence).split()) for sentence in self._voice.phonemize(text))

    def _text_words(self, text: str, phoneme_words: int) -> dict[int, int]:
        """text word → the phoneme word it begins: phonemizing ever longer prefixes, a word that adds a phoneme
        word begins one; a word run into its neighbour adds none. Empty unless the prefixes add up to the
        `phoneme_words` spoken."""
        words = text.split()
        counts = [0] + [self._phoneme_words(" ".join(words[: k + 1])) for k in range(len(words))]
        if counts[-1] != phoneme_words:
            return {}
        return {k: counts[k] for k in range(len(words)) if counts[k + 1] == counts[k] + 1}

    def speak(self, text: str, length_scale: float) -> Spoken:
        from piper.config import SynthesisConfig

        settings = SynthesisConfig(length_scale=length_scale, noise_scale=0.0, noise_w_scale=0.0)
        rate = self._voice.config.sample_rate
        pieces: list[np.ndarray] = []
        boundaries: list[float] = []  # before each phoneme word: where the previous one ended
        offset = 0
        for chunk in self._voice.synthesize(text, settings, include_alignments=True):
            if chunk.phoneme_alignments is None:
                raise SynthesizerError(f"piper gave no phoneme alignment for {text!r}")
            at = word_end = offset
            after_gap = True
            for alignment in chunk.phoneme_alignments:
                if alignment.phoneme in WORD_GAPS:
                    after_gap = True
                elif alignment.phoneme not in NON_WORD_PHONEMES:
                    if after_gap:
                        boundaries.append(float(word_end / rate))
                        after_gap = False
                    word_end = at + alignment.num_samples
                at += alignment.num_samples
            pieces.append(chunk.audio_float_array)
            offset += len(chunk.audio_float_array)
        audio = np.concatenate(pieces) if pieces else np.zeros(0, dtype=np.float32)
        cuts = {word: boundaries[index] for word, index in self._text_words(text, len(boundaries)).items()}
        return Spoken(resample(audio, rate, SAMPLE_RATE_HZ), cuts)


class _EspeakId(ctypes.Union):
    _fields_ = [("number", ctypes.c_int), ("name", ctypes.c_char_p), ("string", ctypes.c_char * 8)]


class _EspeakEvent(ctypes.Structure):
    """`espeak_EVENT` of speak_lib.h."""

    _fields_ = [
        ("type", ctypes.c_int),
        ("unique_identifier", ctypes.c_uint),
        ("text_position", ctypes.c_int),
        ("length", ctypes.c_int),
        ("audio_position", ctypes.c_int),  # ms
        ("sample", ctypes.c_int),
        ("user_data", ctypes.c_void_p),
        ("id", _EspeakId),
    ]


_CALLBACK = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(ctypes.c_short), ctypes.c_int, ctypes.POINTER(_EspeakEvent))
_SYNCHRONOUS = 2  # AUDIO_OUTPUT_SYNCHRONOUS: the callback runs inside espeak_Synth
_EVENT_END, _EVENT_WORD = 0, 1
_RATE, _PITCH = 1, 3  # espeak_PARAMETER
_POS_CHARACTER, _CHARS_UTF8 = 1, 1


class EspeakSpeaker:
    """espeak-ng's C library (the Debian package's libespeak-ng): a word event at each word's onset, which is
    also where the word before ends (espeak leaves no gap between the words of a clause)."""

    engine = "espeak"

    def __init__(self) -> None:
        try:
            self._lib = ctypes.CDLL("libespeak-ng.so.1")
        except OSError as error:
            raise SynthesizerError(
                f"libespeak-ng is not installed (Debian: apt-get install espeak-ng): {error}"
            ) from None
        self._rate = self._lib.espeak_Initialize(_SYNCHRONOUS, 0, None, 0)
        if self._rate <= 0:
            raise SynthesizerError("espeak-ng failed to initialise")
        self._lib.espeak_Synth.argtypes = [
            ctypes.c_char_p, ctypes.c_size_t, ctypes.c_uint, ctypes.c_int, ctypes.c_uint, ctypes.c_uint,
            ctypes.c_void_p, ctypes.c_void_p,
        ]  # fmt: skip
        self._pcm: list[np.ndarray] = []
        self._words: dict[int, int] = {}  # character position (1-based) → onset ms, of the synthesis in progress
        self._synth_id = ctypes.c_uint(0)
        self._callback = _CALLBACK(self._receive)  # kept: espeak holds only the C pointer
        self._lib.espeak_SetSynthCallback(self._callback)

    def _receive(self, wav: Any, count: int, events: Any) -> int:  # (short *, int, espeak_EVENT *)
        if wav and count > 0:
            self._pcm.append(np.ctypeslib.as_array(wav, shape=(count,)).copy())
        index = 0
        while events[index].type != _EVENT_END:
            event = events[index]
            if event.type == _EVENT_WORD and event.unique_identifier == self._synth_id.value:
                self._words[event.text_position] = event.audio_position
            index += 1
        return 0

    def speak(self, text: str, voice: str, rate_wpm: int, pitch: int) -> Spoken:
        if self._lib.espeak_SetVoiceByName(voice.encode()) != 0:
            raise SynthesizerError(f"espeak-ng has no voice {voice!r}")
        self._lib.espeak_SetParameter(_RATE, rate_wpm, 0)
        self._lib.espeak_SetParameter(_PITCH, pitch, 0)
        self._pcm, self._words = [], {}
        data = text.encode()
        status = self._lib.espeak_Synth(
            data, len(data) + 1, 0, _POS_CHARACTER, 0, _CHARS_UTF8, ctypes.byref(self._synth_id), None
        )
        if status != 0:
            raise SynthesizerError(f"espeak-ng failed on {text!r}")
        self._lib.espeak_Synchronize()
        pcm = np.concatenate(self._pcm) if self._pcm else np.zeros(0, dtype=np.int16)
        audio = resample(pcm.astype(np.float32) / 32768.0, self._rate, SAMPLE_RATE_HZ)
        cuts, position = {}, 1
        for index, word in enumerate(text.split()):
            position = text.index(word, position - 1) + 1
            if position in self._words:
                cuts[index] = self._words[position] / 1000
            position += len(word)
        return Spoken(audio, cuts)
