"""`mira up`, `mira <service>` and each service's own actions (`mira sim stats`, `mira rosco stream`, …)."""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from mira.cli.output import add_json_flag, emit
from mira.launcher import ROBOT_SERVICES, SERVICE_ORDER, available_services, launch, service_module
from mira.remote_backends import backend_env, config_with, endpoint_url

if TYPE_CHECKING:
    from mira_common.config import MiraConfig


def cmd_up(args: argparse.Namespace) -> int:
    from mira.deployment_key import generated_key_env
    from mira.launcher import service_processes
    from mira_common.config import get_config

    env = backend_env(args.llm, args.llm_model, args.asr, args.asr_model)
    config = config_with(env) if env else get_config()
    built = available_services()
    names = args.services.split(",") if args.services else built
    missing = [name for name in names if name not in built]
    if missing:
        print(f"mira up: not built yet: {', '.join(missing)} (built: {', '.join(built) or 'none'})")
        return 2
    if args.llm and not args.llm_model and config.llm.model == "bundled":
        print(f"mira up --llm: name the server's model with --llm-model NAME (GET {args.llm}/models lists them)")
        return 2
    if env:
        from mira.doctor import check_endpoints, format_results

        print("\n".join(f"mira up: {name}={value}" for name, value in env.items()))
        if probes := check_endpoints(config):  # a warning, not a refusal: the server may start later
            print(format_results(probes))
    if key := generated_key_env(config, os.environ):
        env = {**env, **key}
        print("mira up: no udp.key configured; generated a per-deployment key for this run's services only")
    processes = service_processes(config, names, env)
    limits = config.launcher
    return launch(processes, limits.health_timeout_s, limits.stop_grace_s, limits.restart)


def robot_config(args: argparse.Namespace) -> MiraConfig | None:
    """The configuration, as `--robot NAME`'s bridge or sim reads it (its own endpoints); None: no such robot."""
    from mira_common.config import get_config
    from mira_common.fleet import resolve_robot
    from mira_common.rejection import Rejection

    config = get_config()
    robot = resolve_robot(tuple(config.services.fleet()), getattr(args, "robot", None))
    if isinstance(robot, Rejection):
        print(f"mira {args.command}: {robot.detail}", file=sys.stderr)
        return None
    return config.for_robot(robot)


def cmd_service(args: argparse.Namespace) -> int:
    if args.command not in available_services():
        print(f"mira {args.command}: this service is not built yet", file=sys.stderr)
        return 2
    if (config := robot_config(args)) is None:
        return 2
    module = importlib.import_module(service_module(args.command))
    module.main(config)
    return 0


def cmd_sim_stats(args: argparse.Namespace) -> int:
    import httpx

    if (config := robot_config(args)) is None:
        return 2
    url = f"{config.services.sim.http_url}/stats"
    try:
        stats = httpx.get(url, timeout=2.0).json()
    except httpx.HTTPError as exc:
        print(f"mira sim stats: no simulator at {url} ({exc})", file=sys.stderr)
        return 1
    rows = [*stats["telemetry"].items(), ("mode", stats["mode"]), *sorted(stats["counters"].items())]
    width = max(len(name) for name, _ in rows)
    lines = [f"{name.ljust(width)}  {value:.3f}" if isinstance(value, float) else f"{name.ljust(width)}  {value}"
             for name, value in rows]  # fmt: skip
    emit("\n".join(lines), stats, args.json)
    return 0


def cmd_rosco_stream(args: argparse.Namespace) -> int:
    import time

    import torch

    from mira_common.audio import read_wav, resample
    from mira_common.config import get_config
    from mira_common.robot import load_robot
    from models.data.motion_file import MotionClip
    from models.rosco.inference import RoscoModel
    from models.rosco.offline import project, stream_wav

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
    projected = MotionClip(project(config, q), fps, names, f"rosco+bridge:{name}", audio=audio, meta=meta)
    projected.save(out / "projected" / name)
    duration = len(audio) / config.audio.sample_rate_hz
    print(f"{name}: {len(q)} frames for {duration:.1f} s of audio in {elapsed:.1f} s (RTF {elapsed / duration:.3f})")
    print(f"wrote {out / 'raw' / name}.npz and {out / 'projected' / name}.npz")
    return 0


def cmd_behavior_validate(args: argparse.Namespace) -> int:
    from mira_common.config import get_config
    from mira_common.robot import load_robot
    from services.behavior.library import check_library
    from services.behavior.validation import format_reports

    checked = check_library(get_config().behavior, load_robot())
    emit(format_reports(checked.reports), {"ok": checked.ok, "clips": [r.__dict__ for r in checked.reports]}, args.json)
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


def _sim_actions(actions: argparse._SubParsersAction) -> None:
    stats = actions.add_parser("stats", help="telemetry of the running simulator")
    add_json_flag(stats)
    stats.set_defaults(func=cmd_sim_stats)


def _rosco_actions(actions: argparse._SubParsersAction) -> None:
    offline = actions.add_parser("stream", help="the RHPC loop on a WAV file, without real-time pacing")
    offline.add_argument("--wav", required=True)
    offline.add_argument("--out", required=True, help="writes raw/ and projected/ mira-motion/1 clips")
    offline.add_argument("--seed", type=int, default=0)
    offline.add_argument("--checkpoint", help="checkpoint folder (default: rosco.checkpoint)")
    offline.set_defaults(func=cmd_rosco_stream)


def _behavior_actions(actions: argparse._SubParsersAction) -> None:
    validate = actions.add_parser("validate", help="validate every clip; a table per clip")
    add_json_flag(validate)
    validate.set_defaults(func=cmd_behavior_validate)
    render = actions.add_parser("render", help="contact sheet of a cue family's clips")
    render.add_argument("cue")
    render.add_argument("--out", required=True, help="PNG file to write")
    render.set_defaults(func=cmd_behavior_render)


SERVICE_ACTIONS = {"sim": _sim_actions, "rosco": _rosco_actions, "behavior": _behavior_actions}


def register(sub: argparse._SubParsersAction) -> None:
    up = sub.add_parser("up", help="start every built service, each in its own process")
    up.add_argument("--services", help="comma-separated subset, in start order (default: all built)")
    remote = up.add_argument_group(
        "bring your own model",
        "OpenAI-compatible servers (Ollama, vLLM, a llama.cpp server, OpenAI), set for this run without editing "
        "YAML; keys stay in MIRA_LLM__API_KEY / MIRA_ASR__API_KEY. TTS is local only (espeak-ng or piper: "
        "tts.backend). Each server is asked for GET URL/models first, as `mira doctor` does for configured ones.",
    )
    remote.add_argument(
        "--llm", type=endpoint_url, metavar="URL", help="dialogue model at URL, e.g. http://HOST:PORT/v1"
    )
    remote.add_argument(
        "--llm-model", metavar="NAME", help="the server's model name (without --llm: a local GGUF file for llama.cpp)"
    )
    remote.add_argument("--asr", type=endpoint_url, metavar="URL", help="speech recognition: URL/audio/transcriptions")
    remote.add_argument(
        "--asr-model", metavar="NAME", help="default whisper-1 (without --asr: a local faster-whisper model folder)"
    )
    up.set_defaults(func=cmd_up)

    for name in SERVICE_ORDER:
        service = sub.add_parser(name, help=f"run the {name} service alone")
        service.set_defaults(func=cmd_service)
        if name in ROBOT_SERVICES:
            service.add_argument(
                "--robot", metavar="NAME", help="the robot whose process this is (services.robots; default the first)"
            )
        if name in SERVICE_ACTIONS:  # `mira <service> ACTION`: tools around one service
            SERVICE_ACTIONS[name](service.add_subparsers(dest="action", metavar="ACTION"))
