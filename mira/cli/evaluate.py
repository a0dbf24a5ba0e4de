"""`mira eval motion` (the paper's Table 2 for any clips), `mira eval corpus` (a corpus's motion statistics
beside a reference's, e.g. the retargeted BEAT take), `mira eval rosco` (GT, ROSCO and baselines),
`mira eval dialogue` (typed conversations with the real CORTEX, each turn checked) and `mira eval turn`
(end of turn: a fixed silence against the end-of-turn model on labelled pauses)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mira.cli.output import add_json_flag, emit
from models.rosco.sampling import GUIDANCE_MODES


def cmd_eval_motion(args: argparse.Namespace) -> int:
    from mira_common.config import get_config
    from models.data.motion_file import load_clips
    from models.rosco.metrics.evaluation import evaluate_clips

    pred_path = Path(args.pred)
    try:
        pred = load_clips(pred_path)
        ref = load_clips(Path(args.ref)) if args.ref else None
        table = evaluate_clips(pred, ref, get_config().rhpc.commit_frames, method=pred_path.resolve().name)
    except (FileNotFoundError, ValueError) as error:
        print(f"mira eval motion: {error}", file=sys.stderr)
        return 2
    emit(table.format(), table.as_dict(), args.json)
    return 0


def cmd_eval_corpus(args: argparse.Namespace) -> int:
    from mira_common.config import get_config
    from models.data.motion_file import load_clips
    from models.rosco.metrics.corpus import comparison, format_comparison, motion_statistics
    from models.rosco.metrics.evaluation import audio_check

    try:
        sets = {"corpus": load_clips(Path(args.data))[: args.clips], "reference": load_clips(Path(args.reference))}
        stats = {name: motion_statistics(clips) for name, clips in sets.items()}
    except (FileNotFoundError, ValueError) as error:
        print(f"mira eval corpus: {error}", file=sys.stderr)
        return 2
    report: dict = {"data_path": args.data, "reference_path": args.reference}
    report.update({name: s.as_dict() for name, s in stats.items()})
    report["comparison"] = comparison(stats["corpus"], stats["reference"])
    lines = [format_comparison(stats["corpus"], stats["reference"]), ""]
    for name, clips in sets.items():
        row, margins = audio_check(clips, get_config().rhpc.commit_frames)
        report[f"{name}_audio"] = {"row": row.as_dict(), "margins": {k: m.as_dict() for k, m in margins.items()}}
        lines.append(
            f"{name}: self-collision {100.0 * row.collision_self:.2f} % of {row.frames} frames; matched − shuffled "
            f"audio: BC {margins['bc'].format()}; BeatAlign {margins['beat_align'].format()}"
        )
    emit("\n".join(lines), report, args.json)
    return 0


def cmd_eval_rosco(args: argparse.Namespace) -> int:
    import torch

    from mira_common.config import get_config
    from models.data.motion_file import load_clips
    from models.rosco.evaluate import evaluate_checkpoint, write_card
    from models.rosco.inference import RoscoModel

    config = get_config()
    torch.set_num_threads(config.rosco.threads)
    try:
        model = RoscoModel.from_config(
            config.rosco,
            Path(args.checkpoint) if args.checkpoint else None,
            sample_steps=args.steps,
            guidance=args.guidance,
            temperature=args.temperature,
            decode=args.decode,
            timing_guidance=args.timing_guidance,
            guidance_mode=args.guidance_mode,
        )
        ablation = model.sibling(Path(args.ablation)) if args.ablation else None
    except (FileNotFoundError, ValueError) as error:  # no checkpoint; distilled sampling of a teacher
        print(f"mira eval rosco: {error}", file=sys.stderr)
        return 2
    data = Path(args.data)
    held_out_folder = Path(args.held_out) if args.held_out else data / "test"
    try:
        sets = {"held-out synthetic": load_clips(held_out_folder)[: args.clips]}
        if args.beat:
            sets["BEAT take (retargeted GT)"] = load_clips(Path(args.beat))
        pool = load_clips(data / "train")
    except (FileNotFoundError, ValueError) as error:
        print(f"mira eval rosco: {error} (a corpus: mira data synth --hours H --out {data})", file=sys.stderr)
        return 2
    report, text = evaluate_checkpoint(config, model, ablation, sets, pool, args.seed, args.long_minutes)
    report = {"held_out": str(held_out_folder), **report}
    if args.card:
        write_card(model.folder, text, report)
    emit(f"{text}\n\n({report['elapsed_s']} s)", report, args.json)
    return 0


def cmd_eval_dialogue(args: argparse.Namespace) -> int:
    from mira.evaluation.dialogue.command import default_cases, evaluate_dialogue
    from mira.evaluation.dialogue.runner import CortexUnavailable
    from mira_common.config import get_config

    try:
        table, report = evaluate_dialogue(get_config(), Path(args.cases or default_cases()), args.url, args.token)
    except (OSError, ValueError) as error:
        print(f"mira eval dialogue: {error}", file=sys.stderr)
        return 2
    except CortexUnavailable as error:
        print(f"mira eval dialogue: {error}", file=sys.stderr)
        return 1
    emit(table, report, args.json)
    return 0


def cmd_eval_turn(args: argparse.Namespace) -> int:
    from mira.evaluation.turn.command import default_beat_folder, default_cache, evaluate_turn
    from mira.evaluation.turn.sentences import sentences
    from mira.evaluation.turn.synthetic import ENGINES
    from mira_common.config import get_config
    from mira_common.voices import SynthesizerError
    from services.cortex.backends.turn import TurnDetectorError

    config = get_config()
    cache = Path(args.cache) if args.cache else default_cache(config)
    beat = None if args.no_beat else Path(args.beat) if args.beat else default_beat_folder()

    def progress(line: str) -> None:  # on stderr: stdout is the table, then the JSON
        print(line, file=sys.stderr, flush=True)

    try:
        table, report = evaluate_turn(config, sentences()[: args.sentences], ENGINES, beat, cache, progress)
    except (OSError, ValueError, SynthesizerError, TurnDetectorError) as error:
        print(f"mira eval turn: {error}", file=sys.stderr)
        return 2
    emit(table, report, args.json)
    return 0


def cmd_eval_speech(args: argparse.Namespace) -> int:
    from mira.evaluation.speech.command import evaluate_speech
    from mira_common.config import get_config, load_config
    from mira_common.voices import SynthesizerError
    from services.cortex.backends.asr import RecognizerError

    config = get_config() if args.tts is None else load_config(tts={"backend": args.tts})

    def progress(line: str) -> None:  # on stderr: stdout is the table, then the JSON
        print(line, file=sys.stderr, flush=True)

    try:
        table, report = evaluate_speech(config, args.time_step_min, progress)
    except (OSError, SynthesizerError, RecognizerError) as error:
        print(f"mira eval speech: {error}", file=sys.stderr)
        return 2
    emit(table, report, args.json)
    return 0


def cmd_eval_arbiter(args: argparse.Namespace) -> int:
    from mira.evaluation.arbiter import evaluate_arbiter
    from mira_common.config import get_config

    config = get_config()
    try:
        table, report = evaluate_arbiter(config, args.backend or [config.arbiter.backend])
    except FileNotFoundError as error:
        print(f"mira eval arbiter: {error}", file=sys.stderr)
        return 2
    emit(table, report, args.json)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    evaluate = sub.add_parser("eval", help="evaluations that print tables").add_subparsers(dest="eval", required=True)
    motion = evaluate.add_parser("motion", help="BC, BeatAlign, FID-G, collisions (paper Table 2)")
    motion.add_argument("--pred", required=True, help="a mira-motion/1 clip or folder")
    motion.add_argument("--ref", help="reference clips for FID-G")
    add_json_flag(motion)
    motion.set_defaults(func=cmd_eval_motion)

    corpus = evaluate.add_parser(
        "corpus", help="a corpus's speed, acceleration, gesture space and holds vs a reference"
    )
    corpus.add_argument("--data", required=True, help="a corpus folder (every clip under it) or a clip")
    corpus.add_argument("--reference", required=True, help="reference clips, e.g. runs/data/beat (retargeted BEAT)")
    corpus.add_argument("--clips", type=int, help="only the first N corpus clips (default: all)")
    add_json_flag(corpus)
    corpus.set_defaults(func=cmd_eval_corpus)

    rosco = evaluate.add_parser("rosco", help="Table 2 for GT, ROSCO and baselines on held-out data")
    rosco.add_argument("--data", default="runs/data/synth-1h", help="training corpus folder (test/ is scored)")
    rosco.add_argument(
        "--held-out",
        help="score these clips instead of <data>/test: e.g. a corpus of another seed, all of it unseen in training",
    )
    rosco.add_argument("--checkpoint", help="default: rosco.checkpoint")
    rosco.add_argument("--ablation", help="a checkpoint trained without rollout")
    rosco.add_argument("--beat", help="a retargeted BEAT clip or folder (mira data retarget)")
    rosco.add_argument("--clips", type=int, help="score at most this many held-out clips (default: all)")
    rosco.add_argument("--steps", type=int, help="DDIM steps (default: rosco.sample_steps)")
    rosco.add_argument("--guidance", type=float, help="audio guidance scale (default: rosco.guidance)")
    rosco.add_argument(
        "--timing-guidance", type=float, help="weight of the delayed-audio contrast (default: rosco.timing_guidance)"
    )
    rosco.add_argument(
        "--guidance-mode",
        choices=GUIDANCE_MODES,
        help="guidance from the model's passes, or one pass of a distilled checkpoint (default: rosco.guidance_mode)",
    )
    rosco.add_argument("--temperature", type=float, help="sampler noise scale (default: rosco.temperature)")
    rosco.add_argument("--decode", choices=("q", "q_dq"), help="window decode (default: rosco.decode)")
    rosco.add_argument("--seed", type=int, default=0)
    rosco.add_argument("--long-minutes", type=float, help="also stream this many minutes of speech: NaN/collapse")
    rosco.add_argument("--card", action="store_true", help="write MODEL_CARD.md into the checkpoint")
    add_json_flag(rosco)
    rosco.set_defaults(func=cmd_eval_rosco)

    dialogue = evaluate.add_parser("dialogue", help="typed conversations with CORTEX: tools, facts, cues, refusals")
    dialogue.add_argument("--cases", help="the case file (default: configs/eval/dialogue.yaml)")
    dialogue.add_argument("--url", help="a running CORTEX, ws://HOST:PORT/v1/session (default: start CORTEX alone)")
    dialogue.add_argument("--token", help="the hello token, when CORTEX requires one")
    add_json_flag(dialogue)
    dialogue.set_defaults(func=cmd_eval_dialogue)

    speech = evaluate.add_parser("speech", help="tool answers spoken by the TTS and heard back by the ASR")
    speech.add_argument("--tts", choices=("espeak", "piper"), help="the voice (default: tts.backend)")
    speech.add_argument("--time-step-min", type=int, default=37, help="minutes between the clock times said")
    add_json_flag(speech)
    speech.set_defaults(func=cmd_eval_speech)

    arbiter = evaluate.add_parser("arbiter", help="the turn arbiter on held-out wordings: accuracy per category")
    arbiter.add_argument(
        "--backend",
        action="append",
        choices=("learned", "lexical", "llm"),
        help="a backend to score (repeat to compare; default: arbiter.backend)",
    )
    add_json_flag(arbiter)
    arbiter.set_defaults(func=cmd_eval_arbiter)

    turn = evaluate.add_parser("turn", help="end of turn: silence vs the end-of-turn model on labelled pauses")
    turn.add_argument("--sentences", type=int, help="only the first N synthetic sentences (default: all 50)")
    turn.add_argument("--beat", help="BEAT takes, *.wav (default: ../shared/data/beat_sample; skipped when absent)")
    turn.add_argument("--no-beat", action="store_true", help="synthetic pauses only")
    turn.add_argument("--cache", help="synthesized speech and transcripts (default: runs/cache/turn-eval)")
    add_json_flag(turn)
    turn.set_defaults(func=cmd_eval_turn)
