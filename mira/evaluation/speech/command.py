"""`mira eval speech`: every tool answer spoken by the configured TTS and heard back by the configured ASR.

A person hears the robot's voice, not its text: an answer is right only when what comes back through the
speaker states the tool's facts (the same judge the controller screens a model's words with,
`verbalizer.states`). Whisper tiny.en stands in for the listener: stricter than a person, and the project's
own ear.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from mira.evaluation.speech.listening import Listener, heard_states
from mira.evaluation.speech.statements import statements
from mira_common.config import MiraConfig


def evaluate_speech(
    config: MiraConfig, time_step_min: int, progress: Callable[[str], None] = lambda _: None
) -> tuple[str, dict[str, Any]]:
    """The table and the JSON report."""
    clock = time.monotonic()
    listener = Listener(config)
    cases = statements(config.tools, time_step_min)
    results = []
    for index, said in enumerate(cases):
        heard = listener.hear(said.statement.sentence)
        ok = heard_states(heard, said.statement)
        results.append({"tool": said.tool, "said": said.statement.sentence, "heard": heard, "ok": ok})
        progress(f"{index + 1}/{len(cases)} {'ok ' if ok else 'MISS'} {said.statement.sentence!r} → {heard!r}")
    rows = []
    for tool in dict.fromkeys(r["tool"] for r in results):
        mine = [r for r in results if r["tool"] == tool]
        right = sum(r["ok"] for r in mine)
        rows.append({"tool": tool, "answers": len(mine), "heard_right": right, "rate": round(right / len(mine), 3)})
    right = sum(r["ok"] for r in results)
    rows.append({"tool": "all", "answers": len(results), "heard_right": right, "rate": round(right / len(results), 3)})
    tts = config.tts
    voice = f"espeak-ng {tts.voice} {tts.rate_wpm} wpm" if tts.backend == "espeak" else f"piper {tts.piper_model}"
    heading = (
        f"mira eval speech: {len(results)} tool answers spoken by {voice}, heard by "
        f"{listener.recognizer.name} {config.asr.model} ({config.asr.window} window); "
        f"{time.monotonic() - clock:.0f} s"
    )
    lines = [heading, "", f"{'tool':<12} {'answers':>7} {'heard right':>11} {'rate':>6}"]
    lines += [f"{r['tool']:<12} {r['answers']:>7} {r['heard_right']:>11} {r['rate']:>6.1%}" for r in rows]
    misses = [r for r in results if not r["ok"]]
    if misses:
        lines += ["", "misheard (said → heard):"] + [f"  {r['said']}  →  {r['heard']}" for r in misses]
    report = {
        "tts": {"backend": tts.backend, "voice": tts.voice, "rate_wpm": tts.rate_wpm, "piper_model": tts.piper_model},
        "asr": {"backend": config.asr.backend, "model": config.asr.model, "window": config.asr.window},
        "elapsed_s": round(time.monotonic() - clock, 1),
        "rows": rows,
        "answers": results,
    }
    return "\n".join(lines), report
