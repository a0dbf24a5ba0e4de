"""The `mira` command: `mira up`, `mira <service>`, `mira doctor`, `mira trace`, `mira protocol`."""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from mira_common.launcher import SERVICE_ORDER, available_services, launch, service_module


def cmd_up(args: argparse.Namespace) -> int:
    from mira_common.config import get_config

    config = get_config()
    built = available_services()
    names = args.services.split(",") if args.services else built
    missing = [name for name in names if name not in built]
    if missing:
        print(f"mira up: not built yet: {', '.join(missing)} (built: {', '.join(built) or 'none'})")
        return 2
    from mira_common.launcher import service_processes

    processes = service_processes(config, names)
    return launch(processes, config.launcher.health_timeout_s, config.launcher.stop_grace_s)


def cmd_service(args: argparse.Namespace) -> int:
    if args.command not in available_services():
        print(f"mira {args.command}: this service is not built yet", file=sys.stderr)
        return 2
    from mira_common.config import get_config

    module = importlib.import_module(service_module(args.command))
    module.main(get_config())
    return 0


def cmd_sim_stats(args: argparse.Namespace) -> int:
    import httpx

    from mira_common.config import get_config

    url = f"{get_config().services.sim.http_url}/stats"
    try:
        stats = httpx.get(url, timeout=2.0).json()
    except httpx.HTTPError as exc:
        print(f"mira sim stats: no simulator at {url} ({exc})", file=sys.stderr)
        return 1
    rows = [*stats["telemetry"].items(), ("mode", stats["mode"]), *sorted(stats["counters"].items())]
    width = max(len(name) for name, _ in rows)
    for name, value in rows:
        print(f"{name.ljust(width)}  {value:.3f}" if isinstance(value, float) else f"{name.ljust(width)}  {value}")
    if args.json:
        print(json.dumps(stats))
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    import asyncio
    import time

    from mira_common.config import get_config
    from mira_common.demo import run_demo

    config = get_config()
    out_dir = config.tracing.runs_dir / time.strftime("demo-%Y%m%d-%H%M%S")
    return asyncio.run(run_demo(config, out_dir))


def cmd_behavior_validate(args: argparse.Namespace) -> int:
    from mira_common.config import get_config
    from mira_common.robot import load_robot
    from services.behavior.library import check_library
    from services.behavior.validation import format_reports

    checked = check_library(get_config().behavior, load_robot())
    print(format_reports(checked.reports))
    if args.json:
        print(json.dumps({"ok": checked.ok, "clips": [report.__dict__ for report in checked.reports]}))
    return 0 if checked.ok else 1


def cmd_behavior_render(args: argparse.Namespace) -> int:
    from mira_common.config import get_config
    from mira_common.robot import load_robot
    from services.behavior.library import check_library
    from services.behavior.render import render_contact_sheet

    robot = load_robot()
    clips = check_library(get_config().behavior, robot).clips
    if args.cue not in clips:
        print(f"mira behavior render: no family {args.cue!r}; known: {', '.join(sorted(clips))}", file=sys.stderr)
        return 2
    render_contact_sheet(clips[args.cue], robot, Path(args.out))
    print(args.out)
    return 0


def cmd_parse_cue(args: argparse.Namespace) -> int:
    """JSON lines `{"chunks": [...]}` on stdin → `{"cue", "text", "fallback"}` per line on stdout."""
    from mira_common.config import get_config
    from services.cortex.cues import parse_reply

    cues = get_config().cues
    status = 0
    for line_no, line in enumerate(sys.stdin, start=1):
        if not line.strip():
            continue
        try:
            chunks = json.loads(line)["chunks"]
            if not isinstance(chunks, list) or not all(isinstance(chunk, str) for chunk in chunks):
                raise TypeError("chunks must be a list of strings")
        except (ValueError, KeyError, TypeError) as exc:
            print(json.dumps({"line": line_no, "error": f"{type(exc).__name__}: {exc}"}))
            status = 1
            continue
        decision, text = parse_reply(chunks, cues.names(), cues.fallback_nonempty, cues.fallback_empty)
        print(json.dumps({"cue": decision.cue, "text": text, "fallback": decision.fallback}))
    return status


def cmd_arbitrate(args: argparse.Namespace) -> int:
    """Run the turn arbiter (the service's code path and configured backend) over JSON-lines cases."""
    from collections import Counter

    from mira_common.config import get_config
    from services.cortex.arbiter import Turn, TurnContext
    from services.cortex.backends import build_arbiter

    arbiter = build_arbiter(get_config())
    results, confusion = [], Counter()
    for line in Path(args.file).read_text().splitlines():
        if not line.strip():
            continue
        case = json.loads(line)
        context = TurnContext(
            transcript=case["transcript"],
            playback_active=case["playback_active"],
            robot_utterance=case.get("robot_utterance", ""),
            history=tuple(Turn(t["role"], t["text"]) for t in case.get("history", [])),
            affect=case.get("affect"),
        )
        verdict = arbiter.decide(context)
        expected = case.get("expected")
        confusion[expected, verdict.decision.value] += 1
        results.append({
            "id": case.get("id"), "decision": verdict.decision.value, "expected": expected,
            "basis": verdict.rule or verdict.basis, "latency_ms": round(verdict.latency_ms, 3),
            "category": case.get("category"),
        })  # fmt: skip
        mark = "" if expected is None else ("ok " if expected == verdict.decision.value else "XX ")
        print(f"{mark}{case.get('id')}: {verdict.decision.value} ({verdict.rule or verdict.basis}, "
              f"{verdict.latency_ms:.2f} ms) {verdict.reason}")  # fmt: skip
    scored = [r for r in results if r["expected"] is not None]
    accuracy = sum(r["decision"] == r["expected"] for r in scored) / len(scored) if scored else None
    labels = ["IGNORE", "REPLY", "INTERRUPT_AND_REPLY"]
    print(f"\naccuracy {accuracy:.3f} over {len(scored)} cases" if accuracy is not None else "\nno expected labels")
    print("expected \\ decided".ljust(22) + "".join(label.ljust(22) for label in labels))
    for row in labels:
        print(row.ljust(22) + "".join(str(confusion[row, col]).ljust(22) for col in labels))
    if args.json:
        matrix = {row: {col: confusion[row, col] for col in labels} for row in labels}
        print(json.dumps({"accuracy": accuracy, "cases": results, "confusion": matrix}))
    return 0


def cmd_bench_bridge(args: argparse.Namespace) -> int:
    import asyncio

    from mira_common.config import get_config
    from services.bridge.bench import format_report, run_bench

    report = asyncio.run(run_bench(get_config(), args.seconds, args.aborts))
    print(format_report(report))
    if args.json:
        print(json.dumps(report))
    return 0


def cmd_bench_cortex(args: argparse.Namespace) -> int:
    import asyncio

    from mira_common.config import get_config
    from services.cortex.bench import format_report, run_bench

    report = asyncio.run(run_bench(get_config(), args.turns, args.timeout))
    print(format_report(report))
    if args.json:
        print(json.dumps(report))
    return 0


def cmd_bench_rosco(args: argparse.Namespace) -> int:
    from mira_common.config import get_config
    from services.rosco.bench import format_report, run_bench

    steps = tuple(int(s) for s in args.steps.split(","))
    report = run_bench(get_config(), args.repeats, steps)
    print(format_report(report))
    if args.json:
        print(json.dumps(report))
    return 0


def cmd_bench_train(args: argparse.Namespace) -> int:
    from models.rosco.bench_training import command

    return command(args)


def cmd_bench_e2e(args: argparse.Namespace) -> int:
    import asyncio

    from mira_common.config import get_config
    from mira_common.e2e import print_bench, run_bench

    print_bench(asyncio.run(run_bench(get_config(), args.sessions, args.fake_llm_ms)), args.json)
    return 0


def cmd_talk(args: argparse.Namespace) -> int:
    from mira_common.talk import command

    return command(args)


def cmd_doctor(args: argparse.Namespace) -> int:
    from mira_common.doctor import format_results, results_json, run_checks

    results = run_checks()
    summary = results_json(results)
    print(format_results(results))
    if args.json:
        print(json.dumps(summary))
    return 0 if summary["ok"] else 1


def cmd_trace_summarize(args: argparse.Namespace) -> int:
    from mira_common.config import get_config
    from mira_common.tracing import format_table, read_events, summarize, summary_json

    config = get_config()
    t_motion_ms = 1000.0 * config.rhpc.commit_frames / config.motion.source_rate_hz
    rows = summarize(read_events(Path(args.path)), t_motion_ms)
    print(format_table(rows))
    if args.json:
        print(summary_json(rows))
    return 0


def cmd_protocol_schema(args: argparse.Namespace) -> int:
    from mira_common.protocol import export_schemas

    for path in export_schemas(Path(args.out)):
        print(path)
    return 0


def cmd_data_retarget(args: argparse.Namespace) -> int:
    from models.data.retarget import command

    return command(args)


def cmd_data_synth(args: argparse.Namespace) -> int:
    from models.data.synth import command

    return command(args)


def cmd_train_rosco(args: argparse.Namespace) -> int:
    from models.rosco.train import command

    return command(args)


def cmd_rosco_stream(args: argparse.Namespace) -> int:
    from services.rosco.offline import command

    return command(args)


def cmd_eval_rosco(args: argparse.Namespace) -> int:
    from models.rosco.evaluate import command

    return command(args)


def cmd_eval_motion(args: argparse.Namespace) -> int:
    from models.rosco.metrics import command

    return command(args)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mira", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    up = sub.add_parser("up", help="start every built service, each in its own process")
    up.add_argument("--services", help="comma-separated subset, in start order (default: all built)")
    up.set_defaults(func=cmd_up)

    for name in SERVICE_ORDER:
        service = sub.add_parser(name, help=f"run the {name} service alone")
        service.set_defaults(func=cmd_service)
        if name == "sim":
            actions = service.add_subparsers(dest="action", metavar="ACTION")
            stats = actions.add_parser("stats", help="telemetry of the running simulator")
            stats.add_argument("--json", action="store_true", help="print one JSON object as the last line")
            stats.set_defaults(func=cmd_sim_stats)
        if name == "rosco":
            actions = service.add_subparsers(dest="action", metavar="ACTION")
            offline = actions.add_parser("stream", help="the RHPC loop on a WAV file, without real-time pacing")
            offline.add_argument("--wav", required=True)
            offline.add_argument("--out", required=True, help="writes raw/ and projected/ mira-motion/1 clips")
            offline.add_argument("--seed", type=int, default=0)
            offline.add_argument("--checkpoint", help="checkpoint folder (default: rosco.checkpoint)")
            offline.set_defaults(func=cmd_rosco_stream)
        if name == "behavior":
            actions = service.add_subparsers(dest="action", metavar="ACTION")
            validate = actions.add_parser("validate", help="validate every clip; a table per clip")
            validate.add_argument("--json", action="store_true", help="print one JSON object as the last line")
            validate.set_defaults(func=cmd_behavior_validate)
            render = actions.add_parser("render", help="contact sheet of a cue family's clips")
            render.add_argument("cue")
            render.add_argument("--out", required=True, help="PNG file to write")
            render.set_defaults(func=cmd_behavior_render)

    sub.add_parser("demo", help="start the stack and run the scripted scenario").set_defaults(func=cmd_demo)

    talk = sub.add_parser("talk", help="speak a WAV file (or type) to CORTEX; print events, save reply audio")
    talk.add_argument("--wav", help="speech to stream as microphone audio, in real time")
    talk.add_argument("--mic", action="store_true", help="stream the sound card's microphone until Ctrl-C")
    talk.add_argument("--text", action="append", help="a typed turn (repeatable)")
    talk.add_argument("--save", help="folder for reply_<σ>.wav files")
    talk.add_argument("--url", help="default: ws://<services.cortex>/v1/session")
    talk.add_argument("--token", help="the hello token, when CORTEX requires one")
    talk.add_argument("--wait", type=float, default=60.0, help="seconds to wait for the reply")
    talk.set_defaults(func=cmd_talk)

    bench = sub.add_parser("bench", help="benchmarks that print tables").add_subparsers(dest="bench", required=True)
    bench_bridge = bench.add_parser("bridge", help="projection latency, tick timing, abort → halted")
    bench_bridge.add_argument("--seconds", type=float, default=20.0, help="streaming time per load level")
    bench_bridge.add_argument("--aborts", type=int, default=10, help="abort cycles per load level")
    bench_bridge.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    bench_bridge.set_defaults(func=cmd_bench_bridge)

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
    synth.set_defaults(func=cmd_data_synth)

    train = sub.add_parser("train", help="training").add_subparsers(dest="train_command", required=True)
    train_rosco = train.add_parser("rosco", help="train ROSCO-DiT on mira-motion/1 clips (train/ and val/)")
    train_rosco.add_argument("--config", required=True, help="YAML: preset + overrides, e.g. configs/rosco/small.yaml")
    train_rosco.add_argument("--data", required=True, help="folder with train/ and val/ clip folders")
    train_rosco.add_argument("--out", required=True, help="checkpoint folder")
    train_rosco.add_argument("--resume", action="store_true", help="continue from the checkpoint in --out")
    train_rosco.add_argument(
        "--init", help="fine-tune: start from this checkpoint's weights and normalization (fresh optimizer)"
    )
    train_rosco.add_argument("--max-steps", type=int, help="override train.max_steps")
    train_rosco.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override a config field, e.g. loss.rollout=0"
    )
    train_rosco.add_argument("--time-budget-min", type=float, help="stop (and checkpoint) after this many minutes")
    train_rosco.add_argument("--quiet", action="store_true", help="no progress bar")
    train_rosco.set_defaults(func=cmd_train_rosco)

    evaluate = sub.add_parser("eval", help="evaluations that print tables").add_subparsers(dest="eval", required=True)
    eval_motion = evaluate.add_parser("motion", help="BC, BeatAlign, FID-G, collisions (paper Table 2)")
    eval_motion.add_argument("--pred", required=True, help="a mira-motion/1 clip or folder")
    eval_motion.add_argument("--ref", help="reference clips for FID-G")
    eval_motion.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    eval_motion.set_defaults(func=cmd_eval_motion)
    eval_rosco = evaluate.add_parser("rosco", help="Table 2 for GT, ROSCO and baselines on held-out data")
    eval_rosco.add_argument("--data", default="runs/data/synth-1h", help="training corpus folder (test/ is scored)")
    eval_rosco.add_argument(
        "--held-out",
        help="score these clips instead of <data>/test: e.g. a corpus of another seed, all of it unseen in training",
    )
    eval_rosco.add_argument("--checkpoint", help="default: rosco.checkpoint")
    eval_rosco.add_argument("--ablation", help="a checkpoint trained without rollout")
    eval_rosco.add_argument("--beat", help="a retargeted BEAT clip or folder (mira data retarget)")
    eval_rosco.add_argument("--clips", type=int, help="score at most this many held-out clips (default: all)")
    eval_rosco.add_argument("--steps", type=int, help="DDIM steps (default: rosco.sample_steps)")
    eval_rosco.add_argument("--guidance", type=float, help="audio guidance scale (default: rosco.guidance)")
    eval_rosco.add_argument(
        "--timing-guidance", type=float, help="weight of the delayed-audio contrast (default: rosco.timing_guidance)"
    )
    eval_rosco.add_argument("--temperature", type=float, help="sampler noise scale (default: rosco.temperature)")
    eval_rosco.add_argument("--decode", choices=("q", "q_dq"), help="window decode (default: rosco.decode)")
    eval_rosco.add_argument("--seed", type=int, default=0)
    eval_rosco.add_argument("--long-minutes", type=float, help="also stream this many minutes of speech: NaN/collapse")
    eval_rosco.add_argument("--card", action="store_true", help="write MODEL_CARD.md into the checkpoint")
    eval_rosco.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    eval_rosco.set_defaults(func=cmd_eval_rosco)

    bench_cortex = bench.add_parser("cortex", help="speech_end → user_turn, → first token, → first audio")
    bench_cortex.add_argument("--turns", type=int, default=6, help="spoken turns")
    bench_cortex.add_argument("--timeout", type=float, default=60.0, help="seconds to wait for each reply")
    bench_cortex.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    bench_cortex.set_defaults(func=cmd_bench_cortex)

    bench_e2e = bench.add_parser("e2e", help="the paper's runtime table from scripted sessions on the whole stack")
    bench_e2e.add_argument("--sessions", type=int, default=1, help="scripted sessions, one after another")
    bench_e2e.add_argument(
        "--fake-llm-ms", type=float, help="a loopback OpenAI-compatible LLM with this fixed time to first token"
    )
    bench_e2e.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    bench_e2e.set_defaults(func=cmd_bench_e2e)

    bench_rosco = bench.add_parser("rosco", help="T_gen and RTF per RHPC step for 1-8 concurrent streams")
    bench_rosco.add_argument("--repeats", type=int, default=10)
    bench_rosco.add_argument("--steps", default="5,10", help="DDIM step counts to compare, comma-separated")
    bench_rosco.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    bench_rosco.set_defaults(func=cmd_bench_rosco)

    bench_train = bench.add_parser("train", help="ROSCO training: seconds per step and samples/s, per step kind")
    bench_train.add_argument("--config", default="configs/rosco/small.yaml", help="YAML: preset + overrides")
    bench_train.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override a config field, e.g. train.bf16=true"
    )
    bench_train.add_argument("--steps", type=int, default=5, help="timed steps per row (after one warm-up)")
    bench_train.add_argument("--threads", default="1,2", help="torch CPU thread counts to compare, comma-separated")
    bench_train.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    bench_train.set_defaults(func=cmd_bench_train)

    arbitrate = sub.add_parser("arbitrate", help="run the turn arbiter over cases (JSON lines)")
    arbitrate.add_argument("file", help="cases like ../shared/eval/arbitration_dev.jsonl")
    arbitrate.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    arbitrate.set_defaults(func=cmd_arbitrate)

    parse_cue = sub.add_parser("parse-cue", help="parse embodiment cues from chunked replies (JSON lines on stdin)")
    parse_cue.set_defaults(func=cmd_parse_cue)

    doctor = sub.add_parser("doctor", help="check models, tools, ports and config; say how to fix")
    doctor.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    doctor.set_defaults(func=cmd_doctor)

    trace = sub.add_parser("trace", help="trace files").add_subparsers(dest="trace_command", required=True)
    summarize = trace.add_parser("summarize", help="P50/P90 of the paper's runtime windows (Table 3)")
    summarize.add_argument("path", help="a trace .jsonl file or a directory of them (e.g. runs/traces)")
    summarize.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    summarize.set_defaults(func=cmd_trace_summarize)

    protocol = sub.add_parser("protocol", help="protocol tools").add_subparsers(dest="protocol_command", required=True)
    schema = protocol.add_parser("schema", help="export the JSON Schema of every message")
    schema.add_argument("--out", default="docs/schema", help="output directory")
    schema.set_defaults(func=cmd_protocol_schema)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
