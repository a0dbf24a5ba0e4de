"""BEAT dataset builder: every take of a BEAT directory retargeted to the S1, cut into training windows.

BEAT keeps one folder per speaker with ``<take>.bvh``, ``<take>.wav`` and, for most takes,
``<take>.TextGrid`` (word alignment). Each take becomes ``OUT/<speaker>/<take>.npz`` (``mira-motion/1``,
its words in ``meta["words"]`` when a TextGrid exists); takes already there are skipped, so an
interrupted build resumes. Then ``OUT/windows.npz`` indexes the training windows (paper section 5.1):

* a window is a prefix of ``C = 10`` frames and a target of ``K = 100``: frames ``start - C`` to
  ``start + K`` of one clip, with ``0 <= start <= T - K`` every ``stride`` frames (default ``K``: each
  frame is a target once). Frames before the clip's start repeat its first frame, as the paper pads;
* its audio is ``round((C + K) × 16000 / fps)`` samples from ``round((start - C) × 16000 / fps)``
  (the same length for every window; samples outside the clip's audio are silence).

``windows.npz`` holds ``format`` (``mira-windows/1``); ``clips`` (paths relative to OUT) and
``clip_has_audio``, one per clip; ``clip``, ``start``, ``audio_start`` and ``audio_samples``, one per
window; ``prefix``, ``target``, ``fps`` and ``audio_rate``. :func:`cut_window` turns a row into arrays.

Run: ``python -m models.data.beat BEAT_DIR OUT_DIR``.
"""

from __future__ import annotations

import argparse
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mira_common.robot import load_robot
from models.data.motion_file import AUDIO_RATE_HZ, MotionClip
from models.data.retarget.retargeter import Retargeter, RetargetSettings
from models.data.retarget.take import retarget_take

WINDOWS_FORMAT = "mira-windows/1"
PREFIX_FRAMES = 10
TARGET_FRAMES = 100

_INTERVAL = re.compile(r'xmin\s*=\s*([-\d.eE+]+)\s*xmax\s*=\s*([-\d.eE+]+)\s*text\s*=\s*"((?:[^"]|"")*)"')


def read_textgrid(path: Path) -> list[tuple[float, float, str]]:
    """The non-empty intervals ``(start_s, end_s, word)`` of a Praat TextGrid's word tier (long text format).

    The tier named ``words`` when there is one (Montreal Forced Aligner also writes ``phones``), else the
    first interval tier.
    """
    text = path.read_text(encoding="utf-8-sig", errors="replace")
    tiers = re.split(r"item\s*\[\d+\]\s*:", text)[1:]
    if not tiers:
        raise ValueError(f"{path}: no tiers")
    chosen = next((t for t in tiers if re.search(r'name\s*=\s*"words"', t)), tiers[0])
    # The tier's own xmin/xmax precede "intervals: size = N"; only what follows are intervals.
    body = chosen.split("intervals:", 1)[-1]
    return [
        (float(a), float(b), word.replace('""', '"').strip()) for a, b, word in _INTERVAL.findall(body) if word.strip()
    ]


@dataclass(frozen=True)
class TakeFiles:
    """One take's files; ``name`` is its path below the dataset root without suffix (``2_scott/2_scott_0_1_1``)."""

    name: str
    bvh: Path
    wav: Path | None
    textgrid: Path | None


def find_takes(root: Path) -> list[TakeFiles]:
    """Every ``.bvh`` under ``root`` (sorted), with the WAV and TextGrid of the same stem when present."""
    takes = []
    for bvh in sorted(root.rglob("*.bvh")):
        wav, textgrid = bvh.with_suffix(".wav"), bvh.with_suffix(".TextGrid")
        takes.append(
            TakeFiles(
                name=bvh.relative_to(root).with_suffix("").as_posix(),
                bvh=bvh,
                wav=wav if wav.is_file() else None,
                textgrid=textgrid if textgrid.is_file() else None,
            )
        )
    return takes


def window_starts(n_frames: int, target: int = TARGET_FRAMES, stride: int | None = None) -> np.ndarray:
    """First target frame of every window that fits a clip of ``n_frames``."""
    if target < 1:
        raise ValueError(f"target must be >= 1, got {target}")
    return np.arange(0, n_frames - target + 1, stride or target, dtype=np.int64)


def audio_span(start: int, fps: float, prefix: int = PREFIX_FRAMES, target: int = TARGET_FRAMES) -> tuple[int, int]:
    """``(first sample, sample count)`` at 16 kHz of the window whose target starts at frame ``start``."""
    per_frame = AUDIO_RATE_HZ / fps
    return round((start - prefix) * per_frame), round((prefix + target) * per_frame)


def cut_window(
    clip: MotionClip, start: int, prefix: int = PREFIX_FRAMES, target: int = TARGET_FRAMES
) -> tuple[np.ndarray, np.ndarray]:
    """Joint frames ``(prefix + target, nq)`` and aligned 16 kHz audio of one window (see the module doc).

    A clip without audio gives silence; ``clip_has_audio`` in the index lets training leave those out.
    """
    if not 0 <= start <= len(clip.q) - target:
        raise ValueError(f"window at {start} does not fit a clip of {len(clip.q)} frames")
    frames = np.clip(np.arange(start - prefix, start + target), 0, None)
    first, count = audio_span(start, clip.fps, prefix, target)
    source = clip.load_audio() if clip.audio is not None or clip.audio_path is not None else np.zeros(0, np.float32)
    audio = np.zeros(count, dtype=np.float32)
    lo, hi = max(first, 0), min(first + count, len(source))
    if hi > lo:
        audio[lo - first : hi - first] = source[lo:hi]
    return clip.q[frames], audio


def build_dataset(
    root: Path,
    out: Path,
    retargeter: Retargeter,
    prefix: int = PREFIX_FRAMES,
    target: int = TARGET_FRAMES,
    stride: int | None = None,
) -> Path:
    """Retarget every take under ``root`` not yet in ``out``, then write and return ``out/windows.npz``.

    A take that fails (unknown skeleton, malformed file) is reported on stderr and left out.
    """
    clips: list[str] = []
    has_audio: list[bool] = []
    rows: list[tuple[int, int]] = []
    fps: float | None = None
    for take in find_takes(root):
        path = out / f"{take.name}.npz"
        if not path.exists():
            try:
                made = retarget_take(retargeter, take.bvh, take.wav)
            except (ValueError, KeyError) as error:
                print(f"skipped {take.name}: {error}", file=sys.stderr)
                continue
            if take.textgrid is not None:
                made.clip.meta["words"] = [list(w) for w in read_textgrid(take.textgrid)]
            made.clip.save(path)
            print(f"{take.name}: {len(made.clip.q)} frames, {made.result.colliding_frames} colliding")
        clip = MotionClip.load(path)
        if fps is not None and clip.fps != fps:
            raise ValueError(f"{path}: {clip.fps} fps, the other clips have {fps}")
        fps = clip.fps
        clips.append(path.relative_to(out).as_posix())
        has_audio.append(clip.audio is not None or clip.audio_path is not None)
        rows.extend((len(clips) - 1, int(s)) for s in window_starts(len(clip.q), target, stride))
    if fps is None:
        raise FileNotFoundError(f"no usable .bvh take under {root}")
    index = np.array(rows, dtype=np.int64).reshape(-1, 2)
    spans = np.array([audio_span(int(s), fps, prefix, target) for s in index[:, 1]], dtype=np.int64).reshape(-1, 2)
    windows = out / "windows.npz"
    np.savez(
        windows,
        format=np.array(WINDOWS_FORMAT),
        clips=np.array(clips),
        clip_has_audio=np.array(has_audio),
        clip=index[:, 0],
        start=index[:, 1],
        audio_start=spans[:, 0],
        audio_samples=spans[:, 1],
        prefix=np.array(prefix),
        target=np.array(target),
        fps=np.array(fps),
        audio_rate=np.array(AUDIO_RATE_HZ),
    )
    return windows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m models.data.beat", description=__doc__.split("\n")[0])
    parser.add_argument("root", type=Path, help="BEAT directory (speaker folders of .bvh/.wav/.TextGrid)")
    parser.add_argument("out", type=Path, help="output folder for clips and windows.npz")
    parser.add_argument("--stride", type=int, help=f"frames between windows (default {TARGET_FRAMES})")
    args = parser.parse_args(argv)
    retargeter = Retargeter(load_robot(), RetargetSettings.from_config())
    windows = build_dataset(args.root, args.out, retargeter, stride=args.stride)
    with np.load(windows) as index:
        print(f"{windows}: {len(index['start'])} windows from {len(index['clips'])} clips")
    return 0


if __name__ == "__main__":
    sys.exit(main())
