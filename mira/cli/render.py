"""`mira render CLIP --out clip.mp4`: a motion clip as a video with its speech."""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path


def cmd_render(args: argparse.Namespace) -> int:
    from mira.footage import load_footage
    from mira.video import render_video
    from mira_common.robot import load_robot
    from mira_common.video import VideoError

    robot = load_robot()
    try:
        footage = load_footage(Path(args.clip), robot)
        if args.seconds is not None:
            footage = replace(footage, duration_s=min(footage.duration_s, args.seconds))
        video = render_video(footage, robot.load_model(), Path(args.out), args.fps, args.width, args.height)
    except (OSError, ValueError, VideoError) as error:
        print(f"mira render: {error}", file=sys.stderr)
        return 2
    speech = "with speech" if footage.audio is not None else "silent"
    print(
        f"{video.path}: {video.frames} frames, {video.duration_s:.2f} s ({footage.source}, {speech}); "
        f"{video.seconds:.1f} s to render ({video.ms_per_frame:.1f} ms a frame)"
    )
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    render = sub.add_parser(
        "render", help="render a motion clip as an MP4 with its audio (three-quarter view, time bar)"
    )
    render.add_argument(
        "clip", help="a mira-motion/1 clip (.npz), a behavior clip (.yaml) or a demo run's sim_state.npz"
    )
    render.add_argument("--out", required=True, help="the MP4 to write")
    render.add_argument("--seconds", type=float, help="render only the clip's first SECONDS (an excerpt)")
    render.add_argument("--fps", type=float, default=30.0, help="video frame rate (poses are interpolated)")
    render.add_argument("--width", type=int, default=640, help="even, at most the model's offscreen width (1280)")
    render.add_argument("--height", type=int, default=480, help="even, at most the model's offscreen height (960)")
    render.set_defaults(func=cmd_render)
