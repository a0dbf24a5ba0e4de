"""Contact sheets of behavior clips: one row per clip, evenly spaced frames across, rendered kinematically."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import mujoco
import numpy as np

from mira_common.render import grid, render_frames, three_quarter_view, write_png
from mira_common.robot import RobotDescription
from services.behavior.clip import Clip

_GAP_PX = 2  # dark separator between cells, so the frames of a row read as a sequence
_GAP_RGB = (40, 40, 40)


def render_contact_sheet(
    clips: Sequence[Clip],
    robot: RobotDescription,
    out_path: Path,
    frames_per_clip: int = 6,
    camera: str | mujoco.MjvCamera = "front",
    cell_width: int = 160,
    cell_height: int = 120,
    model: mujoco.MjModel | None = None,
) -> np.ndarray:
    """Render a grid (rows = clips, columns = evenly spaced frames from first to last) to a PNG; returns it."""
    if not clips:
        raise ValueError("no clips to render")
    if frames_per_clip < 2:
        raise ValueError(f"frames_per_clip must be >= 2 (first and last frame), got {frames_per_clip}")
    model = model if model is not None else robot.load_model()
    poses = []
    for clip in clips:
        picks = np.linspace(0, len(clip.frames) - 1, frames_per_clip).round().astype(int)
        poses.extend(clip.frames[picks])
    cells = render_frames(model, poses, camera=camera, width=cell_width, height=cell_height)
    sheet = grid(cells, frames_per_clip, _GAP_PX, _GAP_RGB)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    write_png(out_path, sheet)
    return sheet


def main() -> None:
    """Render one contact sheet per family of the library into ``docs/behaviors/<family>.png``."""
    from mira_common.config import get_config
    from mira_common.paths import repo_root
    from mira_common.robot import load_robot
    from services.behavior.clip import load_library

    robot = load_robot()
    model = robot.load_model()
    library = load_library(repo_root() / get_config().behavior.library_dir, robot)
    for family, clips in library.items():
        out = repo_root() / "docs" / "behaviors" / f"{family}.png"
        render_contact_sheet(clips, robot, out, camera=three_quarter_view(), model=model)
        print(out)


if __name__ == "__main__":
    main()
