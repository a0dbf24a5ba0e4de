"""The contact sheet of a take: the S1 and the person at the same instants, and the wrist heights over time."""

from __future__ import annotations

import copy
from pathlib import Path

import mujoco
import numpy as np

from mira_common.render import draw_segments, grid, project, render_frames, three_quarter_view, write_png
from models.data.retarget.retargeter import Retargeted, Retargeter
from models.data.retarget.skeleton import SIDES
from models.data.retarget.take import Take

_LEFT_RGB, _RIGHT_RGB, _MIDDLE_RGB = (50, 100, 230), (225, 60, 50), (70, 70, 70)
_BACKGROUND_RGB = (236, 236, 232)


def render_preview(
    take: Take, retargeter: Retargeter, out_path: Path, columns: int = 8, cell_px: int = 200
) -> np.ndarray:
    """A PNG comparing the S1 with the person at the same instants; returns the image.

    Rows: the S1 (left arm tinted blue, right red; yellow dots: its wrist targets), the person as a stick
    figure seen by the same camera (left blue, right red), and a strip of wrist heights over the whole take
    (top band left wrist, bottom band right; pale: target, dark: the S1; grey lines: the instants above).
    """
    result = take.result
    frames = len(result.q)
    picks = np.linspace(0, frames - 1, columns).round().astype(int)
    camera = three_quarter_view()
    model = _side_tinted(retargeter.model)
    fovy = float(model.vis.global_.fovy)
    robot_cells = render_frames(model, result.q[picks], camera=camera, width=cell_px, height=cell_px)
    for cell, t in zip(robot_cells, picks, strict=True):
        dots = project(result.wrist_targets[t], camera, fovy, cell_px, cell_px)
        draw_segments(cell, dots, dots, (240, 200, 0), radius=3.0)
    human_cells = [_stick_figure(take, retargeter, t, camera, fovy, cell_px) for t in picks]
    sheet = grid([*robot_cells, *human_cells], columns)
    chart = _wrist_chart(result, picks, sheet.shape[1], 2 * cell_px // 3)
    image = np.concatenate([sheet, chart], axis=0)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    write_png(out_path, image)
    return image


def _stick_figure(
    take: Take, retargeter: Retargeter, t: int, camera: mujoco.MjvCamera, fovy: float, cell_px: int
) -> np.ndarray:
    """The person at frame ``t``: bones, a head disc with a nose tick (its facing), in the S1's place.

    Placed in the S1's base frame with the person's shoulder midpoint (first frame) on the S1's, so
    arms start at the same height in both rows.
    """
    human, mapping = take.result.human, take.result.mapping
    shoulders = [human.names.index(mapping.arms[side][0]) for side in SIDES]
    offset = retargeter.shoulder_midpoint - human.joints[0, shoulders].mean(axis=0)
    points = human.joints[t] + offset
    head = points[human.names.index(mapping.head)] + human.head[t] @ np.array([0.0, 0.0, 0.1])
    nose = head + human.head[t] @ np.array([0.13, 0.0, 0.0])
    world = retargeter.base + np.vstack([points, head, nose]) @ retargeter.base_rotation.T
    pixels = project(world, camera, fovy, cell_px, cell_px)
    cell = np.empty((cell_px, cell_px, 3), np.uint8)
    cell[:] = _BACKGROUND_RGB
    side = [_side_rgb(name) for name in human.names]
    for color in (_MIDDLE_RGB, _LEFT_RGB, _RIGHT_RGB):
        bones = [j for j, p in enumerate(human.parents) if p >= 0 and side[j] == color]
        draw_segments(cell, pixels[[human.parents[j] for j in bones]], pixels[bones], color, radius=1.5)
    edge = project(world[-2] + 0.09 * retargeter.base_rotation[:, 1], camera, fovy, cell_px, cell_px)
    draw_segments(cell, pixels[-2], pixels[-2], _MIDDLE_RGB, radius=float(np.linalg.norm(edge - pixels[-2])))
    draw_segments(cell, pixels[-2], pixels[-1], _MIDDLE_RGB, radius=1.5)
    return cell


def _side_rgb(name: str) -> tuple[int, int, int]:
    """BEAT / CMU / Biovision names: ``Left…``, ``Right…``, or CMU's ``L…`` / ``R…`` (``LHipJoint``)."""
    if name.startswith("Left") or (name[:1] == "L" and name[1:2].isupper()):
        return _LEFT_RGB
    if name.startswith("Right") or (name[:1] == "R" and name[1:2].isupper()):
        return _RIGHT_RGB
    return _MIDDLE_RGB


def _side_tinted(model: mujoco.MjModel) -> mujoco.MjModel:
    """A copy of the model whose left arm and hand are drawn blue-ish and right ones red-ish."""
    model = copy.copy(model)
    for g in range(model.ngeom):
        body = model.body(model.geom_bodyid[g]).name
        tint = _LEFT_RGB if "_left_" in body else _RIGHT_RGB if "_right_" in body else None
        if tint is not None and model.geom_group[g] == 2:
            model.geom_rgba[g, :3] = 0.5 * model.geom_rgba[g, :3] + 0.5 * np.array(tint) / 255
    return model


def _wrist_chart(result: Retargeted, picks: np.ndarray, width: int, height: int) -> np.ndarray:
    chart = np.empty((height, width, 3), np.uint8)
    chart[:] = _BACKGROUND_RGB
    frames = len(result.q)
    x = np.linspace(4, width - 5, frames)
    for t in picks:
        draw_segments(chart, np.array([x[t], 0]), np.array([x[t], height - 1]), (180, 180, 180), radius=0.5)
    band = height // 2
    draw_segments(chart, np.array([0, band]), np.array([width - 1, band]), (150, 150, 150), radius=0.5)
    for k, color in enumerate((_LEFT_RGB, _RIGHT_RGB)):
        target, reached = result.wrist_targets[:, k, 2], result.wrists[:, k, 2]
        lo, hi = min(target.min(), reached.min()), max(target.max(), reached.max())
        scale = (band - 8) / max(hi - lo, 1e-3)
        for series, rgb, radius in ((target, tuple((np.array(color) + 2 * 255) // 3), 1.5), (reached, color, 1.0)):
            y = k * band + band - 4 - (series - lo) * scale
            points = np.stack([x, y], axis=1)
            draw_segments(chart, points[:-1], points[1:], rgb, radius=radius)
    return chart
