"""`mira data synth`: a deterministic synthetic co-speech corpus — TTS speech and procedural S1 gestures.

Why: BEAT (real co-speech motion capture, what the paper trains ROSCO on) is not reachable here, so this corpus
stands in for it. Each clip is 3-20 s of speech — seeded conversational text (`models.data.text`) read by
espeak-ng (many voices, rates, pitches, word gaps) or, for ~20 % of clips when installed, Piper's bundled voice
(varied length scale) — with a little silence around it, and motion from `ProceduralGestureGenerator`: strokes
on the speech's prosodic peaks, sized by its loudness, rests in its pauses, collision-free on the S1. Clips are
`mira-motion/1` files with embedded 16 kHz audio, in `train/`, `val/` and `test/` (90/5/5 by clip index).

It is a substitute, and limited by what makes it: the motion knows only prosody (no semantics), and TTS
prosody is flatter than a person's. To train on real BEAT instead, retarget its takes with `mira data retarget`
(same clip format) and point training at those folders; this corpus is then only a smoke test and a baseline.

Deterministic: clip i depends only on (seed, i), so the same seed gives byte-identical `q` and audio. Piper's
sampling noise is switched off for that (onnxruntime's random ops cannot be seeded), which flattens its prosody.
"""

from __future__ import annotations

import mira_common  # noqa: F401  (first: it sets MuJoCo's GL backend and BLAS threads before they load)

# isort: split

import json
import shutil
import subprocess
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mira_common.audio import read_wav, resample
from mira_common.robot import load_robot
from mira_common.voices import SynthesizerError, load_piper_voice, piper_voice_files
from models.data import text
from models.data.gestures.generator import ProceduralGestureGenerator
from models.data.gestures.style import GestureStyle
from models.data.motion_file import AUDIO_RATE_HZ, MotionClip

FPS = 30.0
SPEECH_S = (3.0, 20.0)  # speech per clip (silence around it not counted)
# Pauses between sentences. Conversational speech stops to think; the long ones are where gestures rest, which
# is much of what ties motion to its own speech rather than to any speech.
LONG_PAUSE_SHARE = 0.6
LONG_PAUSE_S = (0.6, 1.6)
SHORT_PAUSE_S = (0.08, 0.45)
PIPER_SHARE = 0.2
SPLITS = ("train", "val", "test")
MIN_CLIPS = len(SPLITS)  # a corpus, however small, has a clip in every split

ESPEAK_BASES = (
    "en-us", "en-gb", "en-gb-scotland", "en-029", "en-gb-x-rp", "en-us-nyc", "en-gb-x-gbclan", "en-gb-x-gbcwmd",
)  # fmt: skip
ESPEAK_VARIANTS = ("", "+m1", "+m2", "+m3", "+m5", "+m7", "+f1", "+f2", "+f3", "+f4", "+klatt", "+klatt3")
ESPEAK_RATE_WPM = (130, 210)
ESPEAK_PITCH = (30, 70)
PIPER_LENGTH_SCALE = (0.85, 1.25)


@dataclass(frozen=True)
class Voice:
    """How one clip is spoken; fields that do not apply to the engine keep their neutral value."""

    engine: str  # "espeak" or "piper"
    voice: str
    rate_wpm: int = 0  # espeak -s
    pitch: int = 0  # espeak -p (0-99)
    word_gap: int = 0  # espeak -g, in 10 ms units
    length_scale: float = 1.0  # piper: > 1 is slower


class EspeakEngine:
    """espeak-ng through its command line, which (unlike the cortex synthesizer) takes a pitch."""

    name = "espeak"

    def __init__(self) -> None:
        binary = shutil.which("espeak-ng")
        if binary is None:
            raise SynthesizerError("espeak-ng is not installed (Debian: apt-get install espeak-ng)")
        self._binary = binary

    def speak(self, sentence: str, voice: Voice) -> np.ndarray:
        """One sentence → 16 kHz float32."""
        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / "speech.wav"
            command = [self._binary, "-v", voice.voice, "-s", str(voice.rate_wpm), "-p", str(voice.pitch)]
            command += ["-g", str(voice.word_gap), "-w", str(path), "--", sentence]
            done = subprocess.run(command, capture_output=True, check=False)
            if done.returncode != 0 or not path.is_file():
                raise SynthesizerError(f"espeak-ng failed ({done.returncode}): {done.stderr.decode(errors='replace')}")
            audio, rate = read_wav(path)
        return resample(audio, rate, AUDIO_RATE_HZ)


class PiperEngine:
    """Piper's bundled voice (VITS on onnxruntime, one thread), noise off so that it is deterministic."""

    name = "piper"

    def __init__(self, model: str = "bundled") -> None:
        self._voice = load_piper_voice(model)
        model_path, _ = piper_voice_files(model)
        self.voice_name = model_path.stem

    def speak(self, sentence: str, voice: Voice) -> np.ndarray:
        from piper.config import SynthesisConfig

        settings = SynthesisConfig(length_scale=voice.length_scale, noise_scale=0.0, noise_w_scale=0.0)
        pieces = [chunk.audio_float_array for chunk in self._voice.synthesize(sentence, settings)]
        audio = np.concatenate(pieces) if pieces else np.zeros(0, dtype=np.float32)
        return resample(audio, self._voice.config.sample_rate, AUDIO_RATE_HZ)


def available_engines(wanted: Sequence[str]) -> dict[str, Any]:
    """The wanted engines that can start here; espeak is required, piper optional."""
    engines: dict[str, Any] = {}
    for name in wanted:
        if name == "espeak":
            engines[name] = EspeakEngine()
        elif name == "piper":
            try:
                engines[name] = PiperEngine()
            except SynthesizerError as error:
                print(f"mira data synth: piper skipped ({error})", file=sys.stderr)
        else:
            raise ValueError(f"unknown TTS engine {name!r} (espeak, piper)")
    if not engines:
        raise SynthesizerError("no TTS engine available")
    return engines


def draw_voice(rng: np.random.Generator, engines: dict[str, Any]) -> Voice:
    """A speaker for one clip: piper for ~PIPER_SHARE of clips when it is available, espeak otherwise."""
    use_piper = "piper" in engines and ("espeak" not in engines or rng.random() < PIPER_SHARE)
    if use_piper:
        scale = round(float(rng.uniform(*PIPER_LENGTH_SCALE)), 3)
        return Voice(engine="piper", voice=engines["piper"].voice_name, length_scale=scale)
    base = ESPEAK_BASES[int(rng.integers(len(ESPEAK_BASES)))]
    variant = ESPEAK_VARIANTS[int(rng.integers(len(ESPEAK_VARIANTS)))]
    return Voice(
        engine="espeak",
        voice=base + variant,
        rate_wpm=int(rng.integers(ESPEAK_RATE_WPM[0], ESPEAK_RATE_WPM[1] + 1)),
        pitch=int(rng.integers(ESPEAK_PITCH[0], ESPEAK_PITCH[1] + 1)),
        word_gap=int(rng.choice([0, 0, 1, 2])),
    )


def _silence(rng: np.random.Generator, low_s: float, high_s: float) -> np.ndarray:
    return np.zeros(round(float(rng.uniform(low_s, high_s)) * AUDIO_RATE_HZ), dtype=np.float32)


def speak_clip(
    rng: np.random.Generator, engines: dict[str, Any], voice: Voice, max_speech_s: float
) -> tuple[np.ndarray, list[str], float]:
    """Sentences until the drawn speech length (≤ max_speech_s), with pauses between and silence around them.

    Each sentence gets its own gain (-6..0 dB), so loudness, and with it gesture amplitude, varies within a clip;
    the whole clip is then scaled to a peak of -9..-1 dBFS over a faint noise floor (-70..-55 dBFS), as a
    microphone would give. Returns (16 kHz audio, sentences, speech seconds).
    """
    engine = engines[voice.engine]
    target_s = float(rng.uniform(SPEECH_S[0], max(SPEECH_S[0], max_speech_s)))
    pieces = [_silence(rng, 0.4, 0.9)]
    sentences: list[str] = []
    speech_s = 0.0
    while speech_s < target_s:
        sentence = text.sentence(rng)
        audio = engine.speak(sentence, voice)
        if sentences and speech_s + len(audio) / AUDIO_RATE_HZ > SPEECH_S[1]:
            break
        gain = 10.0 ** (float(rng.uniform(-6.0, 0.0)) / 20.0)
        pieces.append((audio * gain).astype(np.float32))
        sentences.append(sentence)
        speech_s += len(audio) / AUDIO_RATE_HZ
        long_pause = rng.random() < LONG_PAUSE_SHARE
        pieces.append(_silence(rng, *LONG_PAUSE_S) if long_pause else _silence(rng, *SHORT_PAUSE_S))
    pieces.append(_silence(rng, 0.6, 1.2))
    audio = np.concatenate(pieces)
    peak = float(np.abs(audio).max())
    if peak > 0.0:
        audio *= 10.0 ** (float(rng.uniform(-9.0, -1.0)) / 20.0) / peak
    noise_rms = 10.0 ** (float(rng.uniform(-70.0, -55.0)) / 20.0)
    audio += (noise_rms * rng.standard_normal(len(audio))).astype(np.float32)
    return np.clip(audio, -1.0, 1.0).astype(np.float32), sentences, speech_s


def split_of(index: int) -> str:
    """90/5/5 by clip index: of every 20 clips, #1 goes to val and #2 to test, so 3 clips cover all splits."""
    position = index % 20
    return "val" if position == 1 else "test" if position == 2 else "train"


@dataclass(frozen=True)
class CorpusSummary:
    """What `build_corpus` wrote; `seconds_*` are wall-clock timings (not part of the corpus)."""

    out_dir: str
    seed: int
    clips: dict[str, int]
    audio_hours: dict[str, float]
    frames: dict[str, int]
    engines: dict[str, int]
    voices: int
    strokes: int
    min_clearance_m: float
    seconds_total: float
    seconds_tts: float
    seconds_motion: float
    seconds_write: float

    @property
    def total_clips(self) -> int:
        return sum(self.clips.values())

    @property
    def total_hours(self) -> float:
        return sum(self.audio_hours.values())

    def table(self) -> str:
        """The printed summary: a row per split, then engines and speed."""
        lines = [f"{'split':<6} {'clips':>6} {'hours':>8} {'frames':>9}"]
        for split in (*SPLITS, "all"):
            clips = self.total_clips if split == "all" else self.clips[split]
            hours = self.total_hours if split == "all" else self.audio_hours[split]
            frames = sum(self.frames.values()) if split == "all" else self.frames[split]
            lines.append(f"{split:<6} {clips:>6} {hours:>8.4f} {frames:>9}")
        engines = ", ".join(f"{name} {count}" for name, count in sorted(self.engines.items()))
        rate = self.total_clips / max(self.seconds_total, 1e-9)
        per_hour = self.seconds_total / max(self.total_hours, 1e-9)
        lines += [
            f"engines: {engines}; {self.voices} distinct voices; {self.strokes} strokes",
            f"min self-clearance over all frames: {self.min_clearance_m * 100:.2f} cm (checked up to 5 cm)",
            f"time: {self.seconds_total:.1f} s (tts {self.seconds_tts:.1f}, motion {self.seconds_motion:.1f}, "
            f"write {self.seconds_write:.1f}); {rate:.2f} clips/s; {per_hour:.0f} s per hour of corpus",
        ]
        return "\n".join(lines)


def build_corpus(
    out_dir: Path,
    hours: float,
    seed: int,
    engines: Sequence[str] = ("espeak", "piper"),
    shapes_from: Sequence[MotionClip] = (),
    style: GestureStyle | None = None,
) -> CorpusSummary:
    """Write clips into `out_dir`/{train,val,test} until their audio adds up to `hours` (and ≥ MIN_CLIPS clips).

    `out_dir` must be new or empty, so a corpus is never mixed with another. `shapes_from` (retargeted clips,
    e.g. BEAT) seeds the gesture library with real strokes; `style`: the gestures' liveliness (default calm).
    """
    if not hours > 0.0:
        raise ValueError(f"hours must be positive, got {hours}")
    out_dir = Path(out_dir)
    if out_dir.exists() and any(out_dir.iterdir()):
        raise FileExistsError(f"{out_dir} is not empty; write a corpus into a new folder")
    started = time.perf_counter()
    robot = load_robot()
    live = available_engines(engines)
    generator = ProceduralGestureGenerator(robot, seed=seed, shapes_from=shapes_from, style=style)
    total_s = hours * 3600.0
    max_speech_s = min(SPEECH_S[1], total_s / MIN_CLIPS)
    clips, frames = Counter[str](), Counter[str]()
    seconds = Counter[str]()
    used_engines, voices = Counter[str](), set()
    strokes, clearance, written_s = 0, np.inf, 0.0
    index = 0
    while written_s < total_s or index < MIN_CLIPS:
        rng = np.random.default_rng([seed, index])
        tick = time.perf_counter()
        voice = draw_voice(rng, live)
        audio, sentences, speech_s = speak_clip(rng, live, voice, max_speech_s)
        seconds["tts"] += time.perf_counter() - tick
        tick = time.perf_counter()
        clip_seed = int(rng.integers(2**31))
        track = generator.plan(audio, fps=FPS, seed=clip_seed)
        seconds["motion"] += time.perf_counter() - tick
        tick = time.perf_counter()
        split = split_of(index)
        meta = {
            "text": " ".join(sentences),
            **asdict(voice),
            "seed": seed,
            "index": index,
            "clip_seed": clip_seed,
            "speech_s": round(speech_s, 3),
            "strokes": len(track.beats_s),
            "candidate_peaks": track.candidate_peaks,
            "pauses": track.pauses,
            "units": track.units,
            "rolling_units": track.rolling_units,
            "shapes": dict(Counter(track.shapes)),
            "mean_amplitude": round(float(track.amplitudes.mean()), 3) if len(track.amplitudes) else 0.0,
            "min_clearance_m": round(track.min_clearance_m, 4),
            "repair_rounds": track.repair_rounds,
        }
        clip = MotionClip(q=track.q, fps=FPS, joint_names=robot.joint_names, source="synth", audio=audio, meta=meta)
        clip.save(out_dir / split / f"synth_{seed}_{index:06d}.npz")
        seconds["write"] += time.perf_counter() - tick
        clips[split] += 1
        frames[split] += len(track.q)
        used_engines[voice.engine] += 1
        voices.add((voice.engine, voice.voice))
        strokes += len(track.beats_s)
        clearance = min(clearance, track.min_clearance_m)
        written_s += len(audio) / AUDIO_RATE_HZ
        seconds[f"audio_{split}"] += len(audio) / AUDIO_RATE_HZ
        index += 1
    summary = CorpusSummary(
        out_dir=str(out_dir),
        seed=seed,
        clips={split: clips[split] for split in SPLITS},
        audio_hours={split: seconds[f"audio_{split}"] / 3600.0 for split in SPLITS},
        frames={split: frames[split] for split in SPLITS},
        engines=dict(used_engines),
        voices=len(voices),
        strokes=strokes,
        min_clearance_m=float(clearance),
        seconds_total=time.perf_counter() - started,
        seconds_tts=seconds["tts"],
        seconds_motion=seconds["motion"],
        seconds_write=seconds["write"],
    )
    corpus = {key: value for key, value in asdict(summary).items() if not key.startswith("seconds_")}
    (out_dir / "corpus.json").write_text(json.dumps(corpus, indent=2) + "\n")
    return summary
