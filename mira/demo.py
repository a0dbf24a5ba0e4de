"""`mira demo`: the whole stack on its embedded defaults, and a scripted spoken conversation with it.

The script (`mira.conversation.DEMO_SCRIPT`): a greeting, an open question, an objection and a
bystander remark mid-answer, a filler during speech, a weather request and a stop command. Per turn it
prints what CORTEX heard and decided, what the robot said and how it moved, and whether that is what
the turn should do; then the runtime table. Under `runs/demo-<time>/`: the services' traces, the
simulator's joint states with the robot's speech as heard (`sim_state.npz`), `session.mp4` (the session as a
video, `mira render`), `turns.json` and `report.html` (the video, timeline and joint trajectories).
Exit status 0 when every turn behaved as described.
"""

from __future__ import annotations

import asyncio
import json
import shutil
from dataclasses import asdict
from pathlib import Path

import numpy as np

from mira.bench.e2e import converse, format_runtime, runtime_rows
from mira.conversation import DEMO_SCRIPT, TurnRecord
from mira.footage import load_footage
from mira.launcher import SERVICE_ORDER, running_stack
from mira.report import write_report
from mira.session_audio import heard_audio
from mira.video import render_video
from mira_common.config import MiraConfig
from mira_common.robot import load_robot
from mira_common.video import VideoError
from models.data.motion_file import AUDIO_RATE_HZ

# Smaller than `mira render`'s default: rendered after the run, ~75 s of session cost ~45 s of CPU here.
SESSION_VIDEO_FPS, SESSION_VIDEO_SIZE = 25.0, (480, 360)


def print_turns(records: list[TurnRecord]) -> None:
    for index, record in enumerate(records, start=1):
        mark = "ok  " if record.ok else "FAIL"
        print(f"\n[{mark}] {index}. {record.turn.name} ({record.turn.timing}): user says {record.turn.says!r}")
        print(f"       heard {record.heard!r} → {record.decision or 'no decision'} {record.rule or ''}".rstrip())
        for reply in record.responses:
            tools = "".join(f" [tool {t['name']} → {t['result']}]" for t in reply["tools"])
            kind = "continues" if reply["continuation"] else "replies"
            said = reply["said"][:140]
            print(f"       response {reply['response_id']} {kind} <{reply['cue']}> ({reply['route']}): {said!r}{tools}")
            moved = f"peak joint speed {reply['peak_speed']:.2f} rad/s, ROSCO steps {reply['motion_steps']}"
            print(f"          {reply['status']}, {reply['audio_s']:.1f} s of audio played, {moved}")
        for check in record.checks:
            print(f"       {'✓' if check.ok else '✗'} {check.what}")


async def run_demo(config: MiraConfig, out_dir: Path) -> int:
    traces = Path(config.tracing.runs_dir) / "traces"
    async with running_stack(config, SERVICE_ORDER):
        conversation, records = await asyncio.to_thread(converse, config, DEMO_SCRIPT)
    events = conversation.records(records, traces)
    print_turns(records)
    table = format_runtime(runtime_rows(events, [conversation.client], config.t_motion_ms))
    print(f"\nruntime (1 session, LLM {config.llm.backend})\n{table}")

    out_dir.mkdir(parents=True, exist_ok=True)
    if (traces / conversation.session_id).exists():
        shutil.copytree(traces / conversation.session_id, out_dir / "traces", dirs_exist_ok=True)
    t, q = conversation.state.arrays()
    audio = heard_audio(conversation.client, float(t[0]), float(t[-1] - t[0])) if len(t) else np.zeros(0, np.float32)
    names = np.asarray(conversation.state.joint_names)
    state_path = out_dir / "sim_state.npz"
    np.savez_compressed(state_path, t=t, q=q, joint_names=names, audio=audio, audio_rate=AUDIO_RATE_HZ)
    video = _session_video(state_path, out_dir / "session.mp4")
    (out_dir / "turns.json").write_text(json.dumps([_record_dict(r) for r in records], indent=2, ensure_ascii=False))
    robot = load_robot()
    groups = {name: robot.groups[name] for name in ("left_arm", "right_arm", "head", "torso") if name in robot.groups}
    starts = {
        response_id: p.started for response_id, p in conversation.client.playback.items() if p.started is not None
    }
    state = (t, q, conversation.state.joint_names)
    write_report(
        out_dir / "report.html", records, events, conversation.client.events, starts, state, groups, table, video
    )
    behaving = sum(record.ok for record in records)
    print(f"\n{behaving} of {len(records)} turns behaved as described; report: {out_dir / 'report.html'}")
    return 0 if behaving == len(records) else 1


def _session_video(state_path: Path, out_path: Path) -> Path | None:
    """The session as a video beside the report (the robot from a three-quarter view, with what it said)."""
    try:
        robot = load_robot()
        footage = load_footage(state_path, robot)
        video = render_video(footage, robot.load_model(), out_path, SESSION_VIDEO_FPS, *SESSION_VIDEO_SIZE)
    except (ValueError, VideoError) as error:
        # The run's verdict does not depend on the video: say why there is none and go on.
        print(f"no session video: {error}")
        return None
    print(f"session video: {video.path} ({video.duration_s:.0f} s, {video.ms_per_frame:.0f} ms a frame)")
    return video.path


def _record_dict(record: TurnRecord) -> dict:
    return {
        "turn": asdict(record.turn),
        "heard": record.heard,
        "decision": record.decision,
        "rule": record.rule,
        "interrupted": record.interrupted,
        "responses": record.responses,
        "checks": [asdict(check) for check in record.checks],
        "ok": record.ok,
    }
