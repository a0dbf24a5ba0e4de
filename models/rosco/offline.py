"""`mira rosco stream --wav W --out DIR`: the server's RHPC loop on a WAV file, without real-time pacing.

The audio goes through the same streaming feature extractor and the same horizon as in the server, in
20 ms pieces, so the committed frames are the server's for that audio and seed. Two clips are written
in the `mira-motion/1` format `mira eval motion` reads: `raw/<name>.npz` (what ROSCO commits) and
`projected/<name>.npz` (after the bridge's safety projection, i.e. what the controller would get).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import torch

from mira_common.audio import read_wav, resample
from mira_common.config import MiraConfig, get_config
from mira_common.robot import load_robot
from models.data.motion_file import MotionClip
from models.rosco.features import StreamingFeatureExtractor
from models.rosco.inference import RoscoModel
from services.bridge.safety import SafetyProjector


def stream_wav(config: MiraConfig, model: RoscoModel, audio: np.ndarray, seed: int) -> np.ndarray:
    """Committed joint positions [T, nq] for 16 kHz `audio`, fed as the server receives it."""
    horizon = model.horizon(config.rhpc, seed, config.rosco.settle_frames)
    features = StreamingFeatureExtractor()
    piece = config.audio.sample_rate_hz // 50
    commits = []
    for start in range(0, len(audio), piece):
        horizon.push_features(features.push(audio[start : start + piece]))
        while horizon.ready():
            commits.append(horizon.step())
    horizon.end_audio()
    while horizon.ready():
        commits.append(horizon.step())
    return np.concatenate([commit.q for commit in commits])


def project(config: MiraConfig, q: np.ndarray) -> np.ndarray:
    robot = load_robot()
    projector = SafetyProjector(robot, config.bridge.safety, 1.0 / config.motion.source_rate_hz)
    projector.reset(robot.home)
    return np.stack([projector.project(frame).q for frame in q])


def command(args: argparse.Namespace) -> int:
    config = get_config()
    torch.set_num_threads(config.rosco.threads)
    model = RoscoModel.from_config(config.rosco, Path(args.checkpoint) if args.checkpoint else None)
    samples, rate = read_wav(Path(args.wav))
    audio = resample(samples, rate, config.audio.sample_rate_hz)
    started = time.perf_counter()
    q = stream_wav(config, model, audio, args.seed)
    elapsed = time.perf_counter() - started
    names = load_robot().joint_names
    name = Path(args.wav).stem
    out = Path(args.out)
    meta = {"checkpoint": str(model.folder), "seed": args.seed, "wav": str(args.wav)}
    fps = config.motion.source_rate_hz
    MotionClip(q, fps, names, f"rosco:{name}", audio=audio, meta=meta).save(out / "raw" / name)
    MotionClip(project(config, q), fps, names, f"rosco+bridge:{name}", audio=audio, meta=meta).save(
        out / "projected" / name
    )
    duration = len(audio) / config.audio.sample_rate_hz
    print(f"{name}: {len(q)} frames for {duration:.1f} s of audio in {elapsed:.1f} s (RTF {elapsed / duration:.3f})")
    print(f"wrote {out / 'raw' / name}.npz and {out / 'projected' / name}.npz")
    return 0
