"""`mira data …` (motion corpora) and `mira train rosco` (ROSCO-DiT training)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from models.data.gestures.style import STYLES


def cmd_data_retarget(args: argparse.Namespace) -> int:
    """One take to DIR/<take>.npz, a summary table, and optionally the preview."""
    from mira_common.robot import load_robot
    from models.data.retarget.preview import render_preview
    from models.data.retarget.retargeter import Retargeter, RetargetSettings
    from models.data.retarget.take import retarget_take

    bvh = Path(args.bvh)
    out = Path(args.out)
    retargeter = Retargeter(load_robot(), RetargetSettings.from_config())
    take = retarget_take(retargeter, bvh, Path(args.wav) if args.wav else None)
    path = take.clip.save(out / bvh.stem)
    for note in take.notes:
        print(f"note: {note}")
    result = take.result
    r = result.wrist_height_correlation()
    print(
        f"{'take':<24} {'frames':>6} {'duration_s':>10} {'ms/frame':>8} {'min_clear_mm':>12} {'below_clear':>11} "
        f"{'colliding':>9} {'wrist_r L/R':>11}"
    )
    print(
        f"{bvh.stem:<24} {len(result.q):>6} {take.clip.duration_s:>10.1f} {1000 * result.seconds_per_frame:>8.1f} "
        f"{1000 * result.clearance_m.min():>12.1f} {result.frames_below_clearance:>11} {result.colliding_frames:>9} "
        f"{r['left']:>5.2f}/{r['right']:.2f}"
    )
    print(path)
    if args.preview:
        preview = out / f"{bvh.stem}_preview.png"
        render_preview(take, retargeter, preview)
        print(preview)
    if result.colliding_frames:
        print(f"mira data retarget: {result.colliding_frames} frames in self-contact", file=sys.stderr)
        return 1
    return 0


def cmd_data_synth(args: argparse.Namespace) -> int:
    from mira_common.voices import SynthesizerError
    from models.data.synth import build_corpus

    try:
        summary = build_corpus(Path(args.out), hours=float(args.hours), seed=int(args.seed), style=STYLES[args.style])
    except (FileExistsError, ValueError, SynthesizerError) as error:
        print(f"mira data synth: {error}", file=sys.stderr)
        return 2
    print(summary.table())
    return 0


def cmd_train_addressivity(args: argparse.Namespace) -> int:
    from mira_common.config import get_config
    from mira_common.paths import repo_root
    from models.addressivity.configuration import AddressivityConfig
    from models.addressivity.train import train

    model = train(AddressivityConfig())
    out = Path(args.out) if args.out else repo_root() / get_config().arbiter.learned_model
    path = model.save(out)
    report = model.report
    print(
        f"held-out wordings: accuracy {report['test_accuracy']:.3f} over {report['examples']['test']} utterances "
        f"({report['wordings']['test']} wordings never trained on); C = {report['c']}; {report['seconds']} s"
    )
    for category, row in report["test_by_category"].items():
        print(f"  {category:26}{row['n']:>6}{row['accuracy']:>8.3f}")
    print(f"wrote {path} ({path.stat().st_size / 1e3:.0f} KB)")
    return 0


def cmd_train_rosco(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from models.rosco.train import read_config, train

    config = read_config(Path(args.config), args.set)
    if args.max_steps is not None:
        config = replace(config, train=replace(config.train, max_steps=args.max_steps))
    budget = args.time_budget_min * 60 if args.time_budget_min else None
    init = Path(args.init) if args.init else None
    teacher = Path(args.distil_from) if args.distil_from else None
    try:
        summary = train(config, Path(args.data), Path(args.out), args.resume, budget, not args.quiet, init, teacher)
    except ValueError as error:
        print(f"mira train rosco: {error}", file=sys.stderr)
        return 2
    name = "val_rich" if teacher is None else "val_distil"  # against the data, or against the teacher
    print(
        f"trained {summary['steps']} steps in {summary['elapsed_s'] / 60:.1f} min; "
        f"{name} {summary[name]:.4f}; checkpoint in {args.out}"
    )
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    data = sub.add_parser("data", help="motion data").add_subparsers(dest="data_command", required=True)
    retarget = data.add_parser("retarget", help="retarget a BEAT/CMU BVH take to the S1 (mira-motion/1 clip)")
    retarget.add_argument("--bvh", required=True, help="BVH file (BEAT: 75 joints, cm, Y-up)")
    retarget.add_argument("--wav", help="its speech; embedded in the clip")
    retarget.add_argument("--out", required=True, help="output folder")
    retarget.add_argument("--preview", action="store_true", help="also render a contact-sheet PNG")
    retarget.set_defaults(func=cmd_data_retarget)
    synth = data.add_parser("synth", help="deterministic synthetic co-speech corpus (TTS speech + S1 gestures)")
    synth.add_argument("--hours", type=float, required=True)
    synth.add_argument("--seed", type=int, default=0)
    synth.add_argument("--out", required=True, help="output folder of mira-motion/1 clips")
    synth.add_argument(
        "--style",
        choices=tuple(STYLES),
        default="calm",
        help="the gestures' liveliness (models/data/gestures/style.py): calm, what the shipped checkpoint learned; "
        "lively, set against the retargeted BEAT take",
    )
    synth.set_defaults(func=cmd_data_synth)

    train = sub.add_parser("train", help="training").add_subparsers(dest="train_command", required=True)
    addressivity = train.add_parser("addressivity", help="the turn arbiter's classifier on its generated corpus")
    addressivity.add_argument("--out", help="weights folder (default: arbiter.learned_model)")
    addressivity.set_defaults(func=cmd_train_addressivity)
    rosco = train.add_parser("rosco", help="train ROSCO-DiT on mira-motion/1 clips (train/ and val/)")
    rosco.add_argument("--config", required=True, help="YAML: preset + overrides, e.g. configs/rosco/small.yaml")
    rosco.add_argument("--data", required=True, help="folder with train/ and val/ clip folders")
    rosco.add_argument("--out", required=True, help="checkpoint folder")
    rosco.add_argument("--resume", action="store_true", help="continue from the checkpoint in --out")
    rosco.add_argument(
        "--init", help="fine-tune: start from this checkpoint's weights and normalization (fresh optimizer)"
    )
    rosco.add_argument(
        "--distil-from",
        help="guidance distillation: this checkpoint is the frozen teacher whose guided x0 the student learns "
        "(a config with guidance_embedding: true, started from the teacher with --init)",
    )
    rosco.add_argument("--max-steps", type=int, help="override train.max_steps")
    rosco.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override a config field, e.g. loss.rollout=0"
    )
    rosco.add_argument("--time-budget-min", type=float, help="stop (and checkpoint) after this many minutes")
    rosco.add_argument("--quiet", action="store_true", help="no progress bar")
    rosco.set_defaults(func=cmd_train_rosco)
