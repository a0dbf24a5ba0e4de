"""`mira bench …`: latency and throughput of the bridge, CORTEX, ROSCO, training and the whole stack."""

from __future__ import annotations

import argparse
import asyncio
from pathlib import Path

from mira.cli.output import add_json_flag, emit


def cmd_bench_bridge(args: argparse.Namespace) -> int:
    from mira.bench.bridge import format_report, run_bench
    from mira_common.config import get_config

    report = asyncio.run(run_bench(get_config(), args.seconds, args.aborts))
    emit(format_report(report), report, args.json)
    return 0


def cmd_bench_cortex(args: argparse.Namespace) -> int:
    from mira.bench.cortex import format_report, run_bench
    from mira_common.config import get_config

    report = asyncio.run(run_bench(get_config(), args.turns, args.timeout))
    emit(format_report(report), report, args.json)
    return 0


def cmd_bench_rosco(args: argparse.Namespace) -> int:
    from mira.bench.rosco import format_report, run_bench
    from mira_common.config import get_config

    report = run_bench(get_config(), args.repeats, tuple(int(s) for s in args.steps.split(",")))
    emit(format_report(report), report, args.json)
    return 0


def cmd_bench_train(args: argparse.Namespace) -> int:
    from mira.bench.training import format_report, run_bench
    from models.rosco.train import read_config

    report = run_bench(read_config(Path(args.config), args.set), args.steps, [int(n) for n in args.threads.split(",")])
    emit(format_report(report), report, args.json)
    return 0


def cmd_bench_e2e(args: argparse.Namespace) -> int:
    from mira.bench.e2e import format_bench, run_bench
    from mira_common.config import get_config

    report = asyncio.run(run_bench(get_config(), args.sessions, args.fake_llm_ms))
    emit(format_bench(report), {k: v for k, v in report.items() if k != "table"}, args.json)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    bench = sub.add_parser("bench", help="benchmarks that print tables").add_subparsers(dest="bench", required=True)

    bridge = bench.add_parser("bridge", help="projection latency, tick timing, abort → halted")
    bridge.add_argument("--seconds", type=float, default=20.0, help="streaming time per load level")
    bridge.add_argument("--aborts", type=int, default=10, help="abort cycles per load level")
    add_json_flag(bridge)
    bridge.set_defaults(func=cmd_bench_bridge)

    cortex = bench.add_parser("cortex", help="speech_end → user_turn, → first token, → first audio")
    cortex.add_argument("--turns", type=int, default=6, help="spoken turns")
    cortex.add_argument("--timeout", type=float, default=60.0, help="seconds to wait for each reply")
    add_json_flag(cortex)
    cortex.set_defaults(func=cmd_bench_cortex)

    e2e = bench.add_parser("e2e", help="the paper's runtime table from scripted sessions on the whole stack")
    e2e.add_argument("--sessions", type=int, default=1, help="scripted sessions, one after another")
    e2e.add_argument(
        "--fake-llm-ms", type=float, help="a loopback OpenAI-compatible LLM with this fixed time to first token"
    )
    add_json_flag(e2e)
    e2e.set_defaults(func=cmd_bench_e2e)

    rosco = bench.add_parser("rosco", help="T_gen and RTF per RHPC step for 1-8 concurrent streams")
    rosco.add_argument("--repeats", type=int, default=10)
    rosco.add_argument("--steps", default="5,10", help="DDIM step counts to compare, comma-separated")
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
