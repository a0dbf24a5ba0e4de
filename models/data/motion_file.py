"""The one motion file format of MIRA (`mira-motion/1`): robot joint trajectories with their speech.

A clip is a NumPy `.npz` holding `q` (T × nq float32 radians, in `robot.yaml` joint order), `fps`,
`joint_names`, `format`, `source`, a JSON `meta`, and its audio: either embedded (`audio`, 16 kHz float32
mono) or named (`audio_path`, a WAV relative to the clip's folder). Retargeted BEAT takes, the synthetic
corpus, ROSCO's predictions and `mira eval motion` all read and write this; a folder of clips is a dataset.
Frame k of a clip plays at k / fps seconds of its audio.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mira_common.audio import read_wav, resample

FORMAT = "mira-motion/1"
AUDIO_RATE_HZ = 16_000


@dataclass
class MotionClip:
    q: np.ndarray
    fps: float
    joint_names: tuple[str, ...]
    source: str = ""
    audio: np.ndarray | None = None
    audio_path: str | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.q = np.asarray(self.q, dtype=np.float32)
        if self.q.ndim != 2 or self.q.shape[1] != len(self.joint_names):
            raise ValueError(f"q must be T × {len(self.joint_names)}, got {self.q.shape}")
        if not self.fps > 0:
            raise ValueError(f"fps must be positive, got {self.fps}")

    @property
    def duration_s(self) -> float:
        return len(self.q) / self.fps

    def save(self, path: Path) -> Path:
        path = path.with_suffix(".npz")
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays: dict[str, Any] = {
            "format": np.array(FORMAT),
            "q": self.q,
            "fps": np.array(self.fps),
            "joint_names": np.array(self.joint_names),
            "source": np.array(self.source),
            "meta": np.array(json.dumps(self.meta)),
        }
        if self.audio is not None:
            arrays["audio"] = np.asarray(self.audio, dtype=np.float32)
        if self.audio_path is not None:
            arrays["audio_path"] = np.array(self.audio_path)
        np.savez_compressed(path, **arrays)
        return path

    @classmethod
    def load(cls, path: Path) -> MotionClip:
        with np.load(path, allow_pickle=False) as data:
            if str(data["format"]) != FORMAT:
                raise ValueError(f"{path}: format {data['format']}, expected {FORMAT}")
            clip = cls(
                q=data["q"],
                fps=float(data["fps"]),
                joint_names=tuple(str(name) for name in data["joint_names"]),
                source=str(data["source"]),
                audio=data.get("audio"),
                audio_path=str(data["audio_path"]) if "audio_path" in data else None,
                meta=json.loads(str(data["meta"])),
            )
        clip.meta.setdefault("path", str(path))
        return clip

    def load_audio(self) -> np.ndarray:
        """The clip's speech at 16 kHz, embedded or read from the named WAV."""
        if self.audio is not None:
            return self.audio
        if self.audio_path is None:
            raise ValueError(f"clip {self.source!r} carries no audio")
        base = Path(self.meta.get("path", ".")).parent
        samples, rate = read_wav(base / self.audio_path)
        return resample(samples, rate, AUDIO_RATE_HZ)


def load_clips(path: Path) -> list[MotionClip]:
    """One clip file, or every clip in a folder (sorted, recursively)."""
    files = sorted(path.rglob("*.npz")) if path.is_dir() else [path]
    if not files:
        raise FileNotFoundError(f"no {FORMAT} clips under {path}")
    return [MotionClip.load(file) for file in files]
