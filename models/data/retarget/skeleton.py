"""Skeleton families: which BVH joints play the human landmarks (pelvis, hips, chest, head, arms)."""

from __future__ import annotations

from dataclasses import dataclass

SIDES = ("left", "right")
_CMU_UNIT_M = 0.0254 / 0.45  # the cgspeed CMU conversion's unit (its README: inches / 0.45)


@dataclass(frozen=True)
class SkeletonMap:
    """Which BVH joints play the human landmarks in one skeleton family; ``arms``: shoulder, elbow, wrist, hand."""

    family: str
    unit_m: float
    pelvis: str
    hips: tuple[str, str]  # left, right: their line gives the body's heading
    chest: str
    head: str
    arms: dict[str, tuple[str, str, str, str]]

    def names(self) -> set[str]:
        return {self.pelvis, *self.hips, self.chest, self.head, *(n for arm in self.arms.values() for n in arm)}


SKELETON_MAPS = (
    SkeletonMap(
        "beat",
        0.01,
        "Hips",
        ("LeftUpLeg", "RightUpLeg"),
        "Spine3",
        "Head",
        {s: (f"{s.title()}Arm", f"{s.title()}ForeArm", f"{s.title()}Hand", f"{s.title()}HandMiddle1") for s in SIDES},
    ),
    SkeletonMap(
        "cmu",
        _CMU_UNIT_M,
        "Hips",
        ("LeftUpLeg", "RightUpLeg"),
        "Spine1",
        "Head",
        {s: (f"{s.title()}Arm", f"{s.title()}ForeArm", f"{s.title()}Hand", f"{s[0].upper()}Fingers") for s in SIDES},
    ),
    # Biovision-style names (Ab / Chest / Collar), e.g. assimp's Boxing_Toes.bvh; centimetres.
    SkeletonMap(
        "biovision",
        0.01,
        "Hips",
        ("LeftHip", "RightHip"),
        "Chest",
        "Head",
        {s: (f"{s.title()}Shoulder", f"{s.title()}Elbow", f"{s.title()}Wrist", f"{s.title()}Wrist.end") for s in SIDES},
    ),
)


def detect_skeleton_map(names: tuple[str, ...]) -> SkeletonMap:
    """The first family whose landmark joints all exist in the skeleton."""
    present = set(names)
    for mapping in SKELETON_MAPS:
        if mapping.names() <= present:
            return mapping
    raise ValueError(f"unknown skeleton family (joints: {', '.join(names[:12])}, ...)")
