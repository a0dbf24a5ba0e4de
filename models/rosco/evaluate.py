"""`mira eval rosco`: the paper's Table 2 — BC, BeatAlign, FID-G, collision rate — for GT, ROSCO and baselines.

Every method goes through the same metric code (models/rosco/metrics/) on the same audio:

- Ground truth: the held-out clips' own motion (FID-G is measured against it).
- ROSCO: the server's RHPC loop (`mira rosco stream`'s code) on each clip's audio.
- GT, shuffled audio: the clips' own motion scored against other speech — can the metrics tell matched
  audio from mismatched on this data at all? (On the synthetic corpus BC cannot: see the model card.)
- ROSCO, shuffled audio: motion generated from another clip's speech (a lone clip: its own, rotated by
  half), scored against this clip's — does the motion follow the audio, or only look like gesture?
- ROSCO without rollout training: a second checkpoint trained with `loss.rollout: 0`, when given.
- Procedural generator: the synthetic corpus's own rule-based gestures on the clip's audio.
- Random clip retrieval: the motion of a random training clip, cut or held to length.

Below each table: the paired margins — per clip, matched minus shuffled audio, for GT and for ROSCO —
as mean ± standard error and the number of clips where matched scores higher: a margin is clear when
it stands well outside its error on most clips.

With `--beat CLIP` the same rows are computed on a retargeted BEAT take (GT = its retargeted motion).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from mira_common.config import MiraConfig, get_config
from mira_common.robot import load_robot
from models.data.gestures.generator import ProceduralGestureGenerator
from models.data.motion_file import MotionClip
from models.rosco.inference import RoscoModel
from models.rosco.metrics.evaluation import audio_margins, evaluate_clips, shuffled_audio, with_shuffled_audio
from models.rosco.metrics.table import MetricsRow, PairedMargin, format_rows
from models.rosco.offline import stream_wav


def _fit(q: np.ndarray, frames: int) -> np.ndarray:
    """Cut or hold-last to `frames` frames."""
    if len(q) >= frames:
        return q[:frames]
    return np.concatenate([q, np.repeat(q[-1:], frames - len(q), axis=0)])


def _like(clip: MotionClip, q: np.ndarray, source: str) -> MotionClip:
    audio = clip.load_audio()
    return MotionClip(_fit(q, len(clip.q)), clip.fps, clip.joint_names, source, audio=audio)


def methods(
    clips: list[MotionClip],
    retrieval_pool: list[MotionClip],
    model: RoscoModel,
    ablation: RoscoModel | None,
    seed: int,
) -> dict[str, list[MotionClip]]:
    config = get_config()
    robot = load_robot()
    procedural = ProceduralGestureGenerator(robot, seed)
    rng = np.random.default_rng(seed)
    audios = [clip.load_audio() for clip in clips]
    partners = [shuffled_audio(audios, i) for i in range(len(audios))]
    rosco = [stream_wav(config, model, audio, seed) for audio in audios]
    rows: dict[str, list[MotionClip]] = {
        "Ground Truth (GT)": clips,
        # The metric check: can BC / BeatAlign tell GT's own audio from another's on this data at all?
        "GT, shuffled audio": with_shuffled_audio(clips),
        "ROSCO": [_like(c, q, "rosco") for c, q in zip(clips, rosco, strict=True)],
        "ROSCO, shuffled audio": [
            _like(c, stream_wav(config, model, partner, seed), "rosco-shuffled")
            for c, partner in zip(clips, partners, strict=True)
        ],
    }
    pairs = list(zip(clips, audios, strict=True))
    if ablation is not None:
        rows["ROSCO w/o rollout"] = [
            _like(c, stream_wav(config, ablation, a, seed), "rosco-no-rollout") for c, a in pairs
        ]
    rows["Procedural generator"] = [_like(c, procedural.generate(a), "procedural") for c, a in pairs]
    rows["Random clip retrieval"] = [
        _like(c, retrieval_pool[int(rng.integers(len(retrieval_pool)))].q, "retrieval") for c in clips
    ]
    return rows


def table(rows: dict[str, list[MotionClip]], commit_frames: int) -> list[MetricsRow]:
    gt = rows["Ground Truth (GT)"]
    result = [evaluate_clips(gt, None, commit_frames, method="Ground Truth (GT)").prediction]
    for name, clips in rows.items():
        if name != "Ground Truth (GT)":
            result.append(evaluate_clips(clips, gt, commit_frames, method=name).prediction)
    return result


SHUFFLE_PAIRS = {"GT": ("Ground Truth (GT)", "GT, shuffled audio"), "ROSCO": ("ROSCO", "ROSCO, shuffled audio")}


def paired_margins(rows: list[MetricsRow]) -> dict[str, dict[str, PairedMargin]]:
    """Matched minus shuffled audio, per clip, for BC and BeatAlign."""
    by_method = {row.method: row for row in rows}
    return {
        name: audio_margins(by_method[matched], by_method[shuffled])
        for name, (matched, shuffled) in SHUFFLE_PAIRS.items()
    }


def format_margins(margins: dict[str, dict[str, PairedMargin]]) -> str:
    return "\n".join(
        f"{name} matched − shuffled audio: BC {pair['bc'].format()}; BeatAlign {pair['beat_align'].format()}"
        for name, pair in margins.items()
    )


def long_rollout(model: RoscoModel, clips: list[MotionClip], minutes: float, seed: int) -> dict[str, Any]:
    """Speech of the held-out clips, looped to `minutes`, through the streaming loop: NaN-free, and still moving?"""
    config = get_config()
    rate = config.audio.sample_rate_hz
    audio = np.concatenate([clip.load_audio() for clip in clips])
    audio = np.tile(audio, int(np.ceil(minutes * 60 * rate / len(audio))))[: int(minutes * 60 * rate)]
    started = time.perf_counter()
    q = stream_wav(config, model, audio, seed)
    elapsed = time.perf_counter() - started
    arms = np.concatenate([load_robot().groups["left_arm"], load_robot().groups["right_arm"]])
    per_minute = int(60 * config.motion.source_rate_hz)
    speeds = np.abs(np.diff(q[:, arms], axis=0)).mean(axis=1) * config.motion.source_rate_hz
    minute_speed = [round(float(speeds[i : i + per_minute].mean()), 4) for i in range(0, len(speeds), per_minute)]
    return {
        "minutes": minutes,
        "frames": len(q),
        "nan_frames": int(np.isnan(q).any(axis=1).sum()),
        "arm_speed_rad_s_per_minute": minute_speed,  # collapse to a static pose would show as a fall to ~0
        "rtf": round(elapsed / (len(audio) / rate), 3),
    }


def evaluate_checkpoint(
    config: MiraConfig,
    model: RoscoModel,
    ablation: RoscoModel | None,
    held_out: dict[str, list[MotionClip]],
    pool: list[MotionClip],
    seed: int,
    long_minutes: float | None = None,
) -> tuple[dict[str, Any], str]:
    """Table 2 and the paired margins for each named set of held-out clips; the report and its text.

    ``pool`` is the training clips random retrieval draws from; ``long_minutes`` also streams that much
    speech (the first set's audio, looped) to check for NaN frames and collapse.
    """
    started = time.perf_counter()
    report: dict[str, Any] = {"checkpoint": str(model.folder), **model.settings.as_dict(), "sets": {}, "margins": {}}
    text = []
    for name, clips in held_out.items():
        rows = table(methods(clips, pool, model, ablation, seed), config.rhpc.commit_frames)
        margins = paired_margins(rows)
        report["sets"][name] = [row.as_dict() for row in rows]
        report["margins"][name] = {
            who: {metric: m.as_dict() for metric, m in pair.items()} for who, pair in margins.items()
        }
        minutes = sum(len(c.q) for c in clips) / 30 / 60
        text.append(f"{name} ({len(clips)} clips, {minutes:.1f} min)\n{format_rows(rows)}\n{format_margins(margins)}")
    if long_minutes:
        report["long_rollout"] = long_rollout(model, next(iter(held_out.values())), long_minutes, seed)
        text.append(f"long rollout: {json.dumps(report['long_rollout'])}")
    report["elapsed_s"] = round(time.perf_counter() - started, 1)
    return report, "\n\n".join(text)


# Hand-written notes (how a fine-tune was made, what was tried) live below this line, kept across rewrites.
CARD_NOTES = "<!-- notes: `mira eval rosco --card` rewrites the card above this line and keeps what follows -->"


def write_card(checkpoint: Path, tables: str, report: dict[str, Any]) -> None:
    """MODEL_CARD.md: what the model is, what it was trained on, for how long, and how it scores."""
    config = json.loads((checkpoint / "config.json").read_text())
    log = (checkpoint / "train_log.csv").read_text().splitlines() if (checkpoint / "train_log.csv").exists() else []
    last = dict(zip(log[0].split(","), log[-1].split(","), strict=True)) if len(log) > 1 else {}
    distilled = report.get("guidance_mode") == "distilled"  # a card written before the mode existed: passes
    passes = "one distilled pass per step" if distilled else "guidance from the model's passes"
    card = f"""# ROSCO-DiT checkpoint `{checkpoint.name}`

- Model: d_model {config["d_model"]}, {config["n_blocks"]} Prefix-DiT blocks, FFN {config["ffn_dim"]},
  {config["n_heads"]} heads, dropout {config["dropout"]}; prefix C = {config["prefix_frames"]}, target K =
  {config["target_frames"]}; DDPM {config["diffusion"]["train_steps"]} steps ({config["diffusion"]["beta_schedule"]}),
  audio lookahead {config.get("audio_lookahead_frames", 0)} frames; sampled with DDIM {report["sample_steps"]} steps,
  audio guidance {report["guidance"]}, timing guidance {report["timing_guidance"]} (audio
  {report["timing_shift_frames"]} frames late, on {", ".join(report["timing_components"])}), {passes}, temperature
  {report["temperature"]}, decode {report["decode"]}.
- Training (this folder's run; a fine-tune's earlier stages belong in the notes below): {last.get("step", "?")}
  optimizer steps in {float(last.get("time_s", 0)) / 60:.0f} min on a 2-core CPU (1 thread), batch
  {config["train"]["batch_size"]}; last training loss {last.get("total", "?")}.
- Data: the synthetic co-speech corpus (`mira data synth`; TTS speech, rule-based gestures), not BEAT —
  see docs/rosco.md for training on real BEAT.

## Evaluation (`mira eval rosco`)

```
{tables}
```
"""
    path = checkpoint / "MODEL_CARD.md"
    earlier = path.read_text() if path.exists() else ""
    notes = earlier[earlier.index(CARD_NOTES) :] if CARD_NOTES in earlier else CARD_NOTES + "\n"
    path.write_text(f"{card}\n{notes}")
