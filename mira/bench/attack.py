"""`mira bench attack`: every probe of issue 32 replayed against a stack, pass/fail per probe.

By default it starts the whole stack as `mira up` would, with what makes each probe decisive and quick: a fresh
per-deployment key (the bench holds it, as every service of the deployment does), a client token on CORTEX
(so guessing it is a probe), a hello timeout of 2 s, a cap of 3 sessions, a 3 s deadline for a connection's
first request, and the loopback LLM and ASR of `mira bench e2e --fake-llm-ms` (a story with co-speech motion
for the live probes). With `--running` it attacks the stack at the configured endpoints instead; it must read
the stack's configuration (key, token, limits), and the probes that need the key are skipped when it does not
hold the stack's.

Order: the probes that need the robot at rest first, then the live ones while a client session tells its story.
An eavesdropping control connection joins before that story opens, so it would hear its `motion_started`. Last,
on a stack it started, it kills ROSCO with SIGKILL mid-reply (the launcher restarts it, as under `mira up`).
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import secrets
import signal
import time
from collections.abc import Callable
from typing import Any

from mira.bench.attack_probes import EAVESDROPPING, IDLE, KILL, LIVE, Probe
from mira.bench.attack_target import LiveResponse, Target, Verdict
from mira.bench.e2e import fixed_latency_llm
from mira.launcher import SERVICE_ORDER, running_stack
from mira.remote_backends import config_with
from mira_common.config import MiraConfig

FAKE_FIRST_TOKEN_MS = 100.0


def stack_env(llm_url: str) -> dict[str, str]:
    """The environment of the stack the bench starts (module docstring)."""
    return {
        "MIRA_UDP__KEY": secrets.token_hex(32),
        "MIRA_CORTEX__AUTH_TOKEN": secrets.token_hex(16),
        "MIRA_CORTEX__HELLO_TIMEOUT_S": "2",
        "MIRA_CORTEX__MAX_SESSIONS": "3",
        "MIRA_SERVICES__REQUEST_DEADLINE_S": "3",
        "MIRA_LLM__BACKEND": "openai",
        "MIRA_LLM__URL": llm_url,
        "MIRA_LLM__MODEL": "fixed",
        "MIRA_ASR__BACKEND": "openai",
        "MIRA_ASR__URL": llm_url,
    }


def judge(probe: Probe, target: Target, *context: Any) -> Verdict:
    """Run one probe; what it raises is its failure (a probe that cannot finish did not show the attack failed)."""
    started = time.monotonic()
    if probe.needs_key and not target.holds_key:
        return Verdict(probe.name, None, "the bench does not hold the stack's udp.key")
    try:
        passed, detail = probe.run(target, *context)
    except Exception as exc:
        passed, detail = False, f"{type(exc).__name__}: {exc}"
    return Verdict(probe.name, passed, detail, round(time.monotonic() - started, 2))


def run_probes(target: Target, kill_rosco: Callable[[], None] | None = None) -> list[Verdict]:
    """Every probe in order; `kill_rosco` (kill -9 of the stack's ROSCO) only where the bench started the stack."""
    verdicts: list[Verdict] = []
    for probe in IDLE:
        verdicts.append(judge(probe, target))
    with contextlib.ExitStack() as stack:
        ears = stack.enter_context(target.bridge()) if target.holds_key else None  # skipped without the key
        try:
            live = LiveResponse(target)
            stack.callback(live.close)
            live.speak()
        except Exception as exc:
            for probe in (EAVESDROPPING, *LIVE, KILL):
                verdicts.append(Verdict(probe.name, False, f"no live response to probe: {type(exc).__name__}: {exc}"))
            return verdicts
        verdicts.append(judge(EAVESDROPPING, target, live, ears))
        for probe in LIVE:
            verdicts.append(judge(probe, target, live))
        if kill_rosco is None:
            verdicts.append(Verdict(KILL.name, None, "only on a stack the bench started (it must hold the process)"))
        else:
            verdicts.append(judge(KILL, target, live, kill_rosco))
    return verdicts


async def run_bench(config: MiraConfig, running: bool) -> dict[str, Any]:
    started = time.monotonic()
    if running:
        verdicts = await asyncio.to_thread(run_probes, Target(config))
    else:
        with fixed_latency_llm(FAKE_FIRST_TOKEN_MS) as fake:
            env = stack_env(fake.base_url)
            stack = config_with(env)
            async with running_stack(stack, SERVICE_ORDER, env) as launcher:

                def kill_rosco() -> None:
                    os.kill(launcher.children["rosco"].pid, signal.SIGKILL)  # the launcher restarts it

                verdicts = await asyncio.to_thread(run_probes, Target(stack), kill_rosco)
    return report(verdicts, "already running" if running else "started by the bench", time.monotonic() - started)


def result(passed: bool | None) -> str:
    return {True: "pass", False: "fail", None: "skip"}[passed]


def report(verdicts: list[Verdict], stack: str, elapsed_s: float) -> dict[str, Any]:
    return {
        "stack": stack,
        "elapsed_s": round(elapsed_s, 1),
        "passed": sum(v.passed is True for v in verdicts),
        "failed": sum(v.passed is False for v in verdicts),
        "skipped": sum(v.passed is None for v in verdicts),
        "probes": [
            {"probe": v.probe, "result": result(v.passed), "detail": v.detail, "seconds": v.seconds} for v in verdicts
        ],
    }


def format_report(report: dict[str, Any]) -> str:
    width = max(len(p["probe"]) for p in report["probes"])
    lines = [f"{'probe'.ljust(width)}  result  detail", f"{'-' * width}  ------  ------"]
    for probe in report["probes"]:
        lines.append(f"{probe['probe'].ljust(width)}  {probe['result'].upper():6}  {probe['detail']}")
    lines.append(
        f"{report['passed']} passed, {report['failed']} failed, {report['skipped']} skipped "
        f"(stack {report['stack']}, {report['elapsed_s']:.0f} s)"
    )
    return "\n".join(lines)
