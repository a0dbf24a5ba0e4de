"""Contact sheets of behavior clips: one row per clip, evenly spaced frames across, rendered kinematically."""

from __future__ import annotations

import struct
import zlib
from collections.abc import Sequence
from pathlib import Path

import mujoco
import numpy as np

from mira_common.robot import RobotDescription
from services.behavior.clip import Clip

_GAP_PX = 2  # dark separator between cells, so the frames of a row read as a sequence
_GAP_RGB = (40, 40, 40)


def write_png(path: Path, image: np.ndarray) -> None:
    """Write an ``(h, w, 3)`` uint8 RGB image as PNG (zlib + struct: no imaging dependency is installed)."""
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        raise ValueError(f"expected an (h, w, 3) uint8 image, got {image.shape} {image.dtype}")
    height, width, _ = image.shape
    # Each scanline is prefixed by its filter type; 0 (none) keeps the writer trivial, zlib does the rest.
    raw = np.concatenate([np.zeros((height, 1), np.uint8), image.reshape(height, width * 3)], axis=1).tobytes()

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)  # 8-bit RGB, no interlace
    path.write_bytes(
        b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    )


def three_quarter_view() -> mujoco.MjvCamera:
    """A free camera ahead and to the robot's left, framing the upper body: bows and nods read from here."""
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    # The robot faces world -x; azimuth 30° puts the camera at -x, -y (its front-left), looking slightly down.
    camera.azimuth, camera.elevation, camera.distance = 30.0, -8.0, 1.9
    camera.lookat[:] = (0.0, 0.0, 1.1)
    return camera


def render_frames(
    model: mujoco.MjModel,
    poses: Sequence[np.ndarray],
    camera: str | mujoco.MjvCamera = "front",
    width: int = 160,
    height: int = 120,
) -> list[np.ndarray]:
    """Render each joint configuration kinematically (qpos set, ``mj_forward``; no dynamics)."""
    data = mujoco.MjData(model)
    images = []
    with mujoco.Renderer(model, height=height, width=width) as renderer:
        for q in poses:
            data.qpos[:] = q
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=camera)
            images.append(renderer.render().copy())
    return images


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
    rows, cols = len(clips), frames_per_clip
    sheet = np.empty(
        (rows * cell_height + (rows + 1) * _GAP_PX, cols * cell_width + (cols + 1) * _GAP_PX, 3), dtype=np.uint8
    )
    sheet[:] = _GAP_RGB
    for k, cell in enumerate(cells):
        r, c = divmod(k, cols)
        y, x = _GAP_PX + r * (cell_height + _GAP_PX), _GAP_PX + c * (cell_width + _GAP_PX)
        sheet[y : y + cell_height, x : x + cell_width] = cell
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
