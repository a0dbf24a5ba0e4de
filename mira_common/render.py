"""Offscreen pictures without an imaging library: MuJoCo frames, a free camera, PNG output, grids, lines, a time bar.

Used by contact sheets (``mira behavior render``), retargeting previews (``mira data retarget --preview``) and
videos (``mira render``); ``mira_common`` selects MuJoCo's offscreen GL backend before ``mujoco`` is imported.
"""

from __future__ import annotations

import copy
import struct
import zlib
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path

import mujoco
import numpy as np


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


def iter_frames(
    model: mujoco.MjModel,
    poses: Iterable[np.ndarray],
    camera: str | mujoco.MjvCamera = "front",
    width: int = 160,
    height: int = 120,
    plain: bool = False,
) -> Iterator[np.ndarray]:
    """Render each joint configuration kinematically (qpos set, ``mj_forward``; no dynamics), one at a time.

    A generator, so a video of minutes never holds all its frames; each image is a fresh copy. `plain`
    drops shadows, floor reflections and multisampling and sizes the offscreen buffer to the frame: in
    software GL that is ~20× faster (27 vs 524 ms a 640×480 frame, measured on a busy 2-core machine),
    what thousands of video frames need.
    """
    if plain:
        model = copy.copy(model)  # the caller's model keeps its settings
        model.vis.global_.offwidth, model.vis.global_.offheight = width, height
        model.vis.quality.offsamples = 0
    data = mujoco.MjData(model)
    with mujoco.Renderer(model, height=height, width=width) as renderer:
        for q in poses:
            data.qpos[:] = q
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=camera)
            if plain:
                renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
                renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
            yield renderer.render().copy()


def render_frames(
    model: mujoco.MjModel,
    poses: Sequence[np.ndarray],
    camera: str | mujoco.MjvCamera = "front",
    width: int = 160,
    height: int = 120,
) -> list[np.ndarray]:
    """`iter_frames`, all of them: for contact sheets and previews of a few frames."""
    return list(iter_frames(model, poses, camera, width, height))


def draw_time_bar(image: np.ndarray, fraction: float, height_px: int = 6) -> None:
    """A progress bar along the bottom edge of an (h, w, 3) image, in place: played share in blue on grey."""
    filled = round(min(max(fraction, 0.0), 1.0) * image.shape[1])
    image[-height_px:] = (70, 70, 70)
    image[-height_px:, :filled] = (31, 119, 180)


def project(points: np.ndarray, camera: mujoco.MjvCamera, fovy_deg: float, width: int, height: int) -> np.ndarray:
    """Pixel coordinates (..., 2) as x right, y down of world points (..., 3) seen by a free camera.

    The same pinhole MuJoCo renders a free camera with (``model.vis.global_.fovy``), so drawings of other
    things (a human skeleton) line up with rendered frames of the same camera.
    """
    azimuth, elevation = np.radians(camera.azimuth), np.radians(camera.elevation)
    forward = np.array([np.cos(elevation) * np.cos(azimuth), np.cos(elevation) * np.sin(azimuth), np.sin(elevation)])
    up = np.array([-np.sin(elevation) * np.cos(azimuth), -np.sin(elevation) * np.sin(azimuth), np.cos(elevation)])
    right = np.cross(forward, up)
    relative = np.asarray(points) - (np.asarray(camera.lookat) - camera.distance * forward)
    depth = np.maximum(relative @ forward, 1e-6)
    focal = 0.5 * height / np.tan(np.radians(fovy_deg) / 2)
    return np.stack(
        [0.5 * width + focal * (relative @ right) / depth, 0.5 * height - focal * (relative @ up) / depth], -1
    )


def draw_segments(
    image: np.ndarray, starts: np.ndarray, ends: np.ndarray, color: Sequence[int], radius: float = 1.0
) -> None:
    """Draw thick lines from ``starts`` to ``ends`` (N, 2 pixel x, y) into an (h, w, 3) image in place."""
    starts, ends = np.atleast_2d(starts), np.atleast_2d(ends)
    height, width = image.shape[:2]
    reach = int(np.ceil(radius))
    stencil = [
        (dy, dx) for dy in range(-reach, reach + 1) for dx in range(-reach, reach + 1) if dx * dx + dy * dy <= radius**2
    ]
    for start, end in zip(starts, ends, strict=True):
        if not (np.isfinite(start).all() and np.isfinite(end).all()):
            continue
        steps = int(np.ceil(2 * np.abs(end - start).max())) + 1  # half-pixel spacing: no gaps
        samples = np.rint(start + np.linspace(0.0, 1.0, steps)[:, None] * (end - start)).astype(int)
        for dy, dx in stencil:
            x, y = samples[:, 0] + dx, samples[:, 1] + dy
            inside = (x >= 0) & (x < width) & (y >= 0) & (y < height)
            image[y[inside], x[inside]] = color


def grid(
    cells: Sequence[np.ndarray], columns: int, gap_px: int = 2, gap_rgb: Sequence[int] = (40, 40, 40)
) -> np.ndarray:
    """Equal-sized (h, w, 3) cells row by row into one image, with a separator around every cell."""
    if not cells:
        raise ValueError("no cells")
    cell_height, cell_width = cells[0].shape[:2]
    rows = -(-len(cells) // columns)
    sheet = np.empty(
        (rows * cell_height + (rows + 1) * gap_px, columns * cell_width + (columns + 1) * gap_px, 3), dtype=np.uint8
    )
    sheet[:] = gap_rgb
    for k, cell in enumerate(cells):
        r, c = divmod(k, columns)
        y, x = gap_px + r * (cell_height + gap_px), gap_px + c * (cell_width + gap_px)
        sheet[y : y + cell_height, x : x + cell_width] = cell
    return sheet
