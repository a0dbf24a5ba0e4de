"""`mira demo` (the scripted spoken conversation on the whole stack) and `mira talk` (speak to CORTEX yourself)."""

from __future__ import annotations

import argparse


def cmd_demo(args: argparse.Namespace) -> int:
    import asyncio
    import time

    from mira.demo import run_demo
    from mira_common.config import get_config

    config = get_config()
    out_dir = config.tracing.runs_dir / time.strftime("demo-%Y%m%d-%H%M%S")
    return asyncio.run(run_demo(config, out_dir))


def cmd_talk(args: argparse.Namespace) -> int:
    from mira.talk import command

    return command(args)


def register(sub: argparse._SubParsersAction) -> None:
    sub.add_parser("demo", help="start the stack and run the scripted scenario").set_defaults(func=cmd_demo)

    talk = sub.add_parser("talk", help="speak a WAV file (or type) to CORTEX; show the conversation, save reply audio")
    talk.add_argument("--wav", help="speech to stream as microphone audio, in real time")
    talk.add_argument("--mic", action="store_true", help="stream the sound card's microphone until Ctrl-C")
    talk.add_argument("--text", action="append", help="a typed turn (repeatable)")
    talk.add_argument("--save", help="folder for reply_<response_id>.wav files")
    talk.add_argument("--url", help="default: ws://<services.cortex>/v1/session")
    talk.add_argument("--token", help="the hello token, when CORTEX requires one")
    talk.add_argument("--wait", type=float, default=60.0, help="seconds to wait for the reply")
    talk.add_argument(
        "--json",
        action="store_true",
        help="JSON lines instead of the readable conversation: one object per line, as it arrives — each event "
        'CORTEX sends (its own "type"), {"type": "text_input"} for each typed turn, {"type": "saved"} per reply file',
    )
    talk.set_defaults(func=cmd_talk)
