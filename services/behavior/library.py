"""The configured clip library, loaded and validated: what the service plays and `mira behavior` inspects."""

from __future__ import annotations

from dataclasses import dataclass

from mira_common.collision import SelfCollisionChecker
from mira_common.config import BehaviorConfig
from mira_common.paths import repo_root
from mira_common.robot import RobotDescription
from services.behavior.clip import Clip, load_library
from services.behavior.validation import ClipReport, validate_library


class InvalidLibrary(ValueError):
    """A clip failed validation: the library is refused as a whole, naming every bad clip and why."""


@dataclass(frozen=True)
class CheckedLibrary:
    clips: dict[str, tuple[Clip, ...]]
    reports: list[ClipReport]

    @property
    def ok(self) -> bool:
        return all(report.ok for report in self.reports)

    def require_valid(self) -> dict[str, tuple[Clip, ...]]:
        bad = [report for report in self.reports if not report.ok]
        if bad:
            raise InvalidLibrary("; ".join(f"{r.clip}: {', '.join(r.problems)}" for r in bad))
        return self.clips


def check_library(config: BehaviorConfig, robot: RobotDescription) -> CheckedLibrary:
    clips = load_library(repo_root() / config.library_dir, robot)
    checker = SelfCollisionChecker(robot.load_model(), robot)
    return CheckedLibrary(clips, validate_library(clips, robot, config.validation, checker))
