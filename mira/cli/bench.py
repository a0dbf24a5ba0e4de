"""`mira bench …`: latency and throughput of the bridge, CORTEX, ROSCO, training, the whole stack; a conversation
through simulated rooms; attack probes."""

from __future__ import annotations

import argparse
import asyncio
import sys
from pathlib import Path

from mira.cli.output import add_json_flag, emit
from models.rosco.sampling import GUIDANCE_MODES


def cmd_bench_bridge(args: argparse.Namespace) -> int:
    from mira.bench.bridge import format_report, run_bench
    from mira_common.config import get_config

    report = asyncio.run(run_bench(get_config(), args.seconds, args.aborts, args.replay_only))
    emit(format_report(report), report, args.json)
    return 0


def cmd_bench_cortex(args: argparse.Namespace) -> int:
    from mira.bench.cortex import format_report, run_bench
    from mira_common.config import get_config

    report = asyncio.run(run_bench(get_config(), args.turns, args.timeout))
    emit(format_report(report), report, args.json)
    return 0


def cmd_bench_sessions(args: argparse.Namespace) -> int:
    from mira.bench.sessions import format_report, run_bench
    from mira_common.config import get_config

    report = asyncio.run(run_bench(get_config(), args.loaders, args.probes, args.churn, args.rss_every, args.timeout))
    emit(format_report(report), report, args.json)
    return 0


def cmd_bench_rosco(args: argparse.Namespace) -> int:
    from mira.bench.rosco import LOADS, format_report, run_bench
    from mira_common.config import get_config

    loads = tuple(args.loads.split(","))
    if not loads or not set(loads) <= set(LOADS):
        print(f"mira bench rosco: --loads takes idle and/or busy, got {args.loads!r}", file=sys.stderr)
        return 2
    checkpoint = Path(args.checkpoint) if args.checkpoint else None
    config = get_config()
    steps = tuple(int(s) for s in args.steps.split(",")) if args.steps else (config.rosco.sample_steps,)
    try:
        report = run_bench(config, args.repeats, steps, checkpoint, args.guidance_mode, loads)
    except (FileNotFoundError, ValueError) as error:
        print(f"mira bench rosco: {error}", file=sys.stderr)
        return 2
    emit(format_report(report), report, args.json)
    return 0


def cmd_bench_train(args: argparse.Namespace) -> int:
    from mira.bench.training import format_report, run_bench
    from models.rosco.train import read_config

    report = run_bench(read_config(Path(args.config), args.set), args.steps, [int(n) for n in args.threads.split(",")])
    emit(format_report(report), report, args.json)
    return 0


def cmd_bench_e2e(args: argparse.Namespace) -> int:
    from mira.bench.e2e import format_bench, run_bench, without_tables
    from mira_common.config import get_config

    config = get_config()
    if not 1 <= args.robots <= (configured := len(config.services.fleet())):
        print(
            f"mira bench e2e --robots {args.robots}: {configured} robot(s) configured (from 1; more in "
            "services.robots, docs/configuration.md)",
            file=sys.stderr,
        )
        return 2
    report = asyncio.run(run_bench(config, args.sessions, args.fake_llm_ms, args.robots))
    emit(format_bench(report), without_tables(report), args.json)
    return 0


def cmd_bench_room(args: argparse.Namespace) -> int:
    from mira.bench.room import format_report, run_bench
    from mira_common.config import get_config

    report = asyncio.run(run_bench(get_config(), args.rooms, args.minutes, args.seed, args.aec))
    emit(format_report(report), report, args.json)
    return 0


def cmd_bench_attack(args: argparse.Namespace) -> int:
    from mira.bench.attack import format_report, run_bench
    from mira_common.config import get_config

    report = asyncio.run(run_bench(get_config(), args.running))
    emit(format_report(report), report, args.json)
    return 1 if report["failed"] else 0


def register(sub: argparse._SubParsersAction) -> None:
    bench = sub.add_parser("bench", help="benchmarks that print tables").add_subparsers(dest="bench", required=True)

    bridge = bench.add_parser("bridge", help="projection latency, tick timing, abort → halted, 250 Hz replay")
    bridge.add_argument("--seconds", type=float, default=20.0, help="streaming time per load level")
    bridge.add_argument("--aborts", type=int, default=10, help="abort cycles per load level")
    bridge.add_argument(
        "--replay-only", action="store_true", help="only the in-process adversarial replay at 250 Hz (no stack)"
    )
    add_json_flag(bridge)
    bridge.set_defaults(func=cmd_bench_bridge)

    cortex = bench.add_parser("cortex", help="speech_end → user_turn, → first token, → first audio")
    cortex.add_argument("--turns", type=int, default=6, help="spoken turns")
    cortex.add_argument("--timeout", type=float, default=60.0, help="seconds to wait for each reply")
    add_json_flag(cortex)
    cortex.set_defaults(func=cmd_bench_cortex)

    e2e = bench.add_parser("e2e", help="the paper's runtime table from scripted sessions on the whole stack")
    e2e.add_argument("--sessions", type=int, default=1, help="scripted sessions per robot, one after another")
    e2e.add_argument(
        "--robots",
        type=int,
        default=1,
        help="robots at once, each its own bridge and sim and one client (the first configured; a table each)",
    )
    e2e.add_argument(
        "--fake-llm-ms", type=float, help="a loopback OpenAI-compatible LLM with this fixed time to first token"
    )
    add_json_flag(e2e)
    e2e.set_defaults(func=cmd_bench_e2e)

    room = bench.add_parser(
        "room", help="a scripted conversation through simulated rooms: self-interruptions, echo replies, barge-ins"
    )
    room.add_argument("--rooms", type=int, default=4, help="simulated rooms (mira/bench/rooms.py), besides the control")
    room.add_argument("--minutes", type=float, default=1.5, help="robot speech per room, minutes")
    room.add_argument("--seed", type=int, default=0, help="places the people and draws the lines' timing and noise")
    room.add_argument(
        "--aec",
        choices=("client", "cortex", "off"),
        default="client",
        help="who cancels the echo: the robot's audio client, CORTEX's fallback for raw microphones, nobody",
    )
    add_json_flag(room)
    room.set_defaults(func=cmd_bench_room)

    sessions = bench.add_parser(
        "sessions", help="a probe session's first audio idle vs beside story-telling sessions; RSS over many sessions"
    )
    sessions.add_argument("--loaders", type=int, default=6, help="sessions telling stories while the probe asks")
    sessions.add_argument("--probes", type=int, default=8, help="questions the probe asks, idle and loaded")
    sessions.add_argument("--churn", type=int, default=50, help="short sessions opened and closed for the RSS rows")
    sessions.add_argument("--rss-every", type=int, default=10, help="read CORTEX's RSS after this many churn sessions")
    sessions.add_argument("--timeout", type=float, default=60.0, help="seconds to wait for each reply")
    add_json_flag(sessions)
    sessions.set_defaults(func=cmd_bench_sessions)

    attack = bench.add_parser("attack", help="replay the trust-boundary probes (issue 32): pass/fail per probe")
    attack.add_argument(
        "--running",
        action="store_true",
        help="attack the stack already running at the configured endpoints (this configuration must carry its "
        "udp.key and cortex.auth_token) instead of starting one",
    )
    add_json_flag(attack)
    attack.set_defaults(func=cmd_bench_attack)

    rosco = bench.add_parser("rosco", help="T_gen and RTF per RHPC step for 1-8 concurrent streams")
    rosco.add_argument("--repeats", type=int, default=10)
    rosco.add_argument("--steps", help="DDIM step counts to compare, comma-separated (default: rosco.sample_steps)")
    rosco.add_argument("--checkpoint", help="default: rosco.checkpoint")
    rosco.add_argument(
        "--guidance-mode", choices=GUIDANCE_MODES, help="default: rosco.guidance_mode (see `mira eval rosco`)"
    )
    rosco.add_argument(
        "--loads", default="idle,busy", help="idle and/or busy (the other core kept loaded), comma-separated"
    )
    add_json_flag(rosco)
    rosco.set_defaults(func=cmd_bench_rosco)

    train = bench.add_parser("train", help="ROSCO training: seconds per step and samples/s, per step kind")
    train.add_argument("--config", default="configs/rosco/small.yaml", help="YAML: preset + overrides")
    train.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE", help="override a config field, e.g. train.bf16=true"
    )
    train.add_argument("--steps", type=int, default=5, help="timed steps per row (after one warm-up)")
    train.add_argument("--threads", default="1,2", help="torch CPU thread counts to compare, comma-separated")
    add_json_flag(train)
    train.set_defaults(func=cmd_bench_train)
