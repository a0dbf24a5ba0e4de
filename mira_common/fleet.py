"""Which robot a session moves: a name from a message, resolved against the configured robots, never an address.

Every robot is its own bridge and simulator process pair; CORTEX, ROSCO and the behavior library serve them all.
A message names a robot (or none: the first configured one); what that name reaches (a motion UDP endpoint,
a control WebSocket) only the receiver's own configuration says, so no message can aim datagrams anywhere.
"""

from __future__ import annotations

from collections.abc import Sequence

from mira_common.rejection import Rejection

DEFAULT_ROBOT = "s1"  # the one robot of a configuration that lists no others
ROBOT_NAME_PATTERN = r"^[a-z][a-z0-9_-]{0,31}$"


def resolve_robot(robots: Sequence[str], requested: str | None) -> str | Rejection:
    """`requested` if it is one of `robots`; the first of them when nothing was requested."""
    if requested is None:
        return robots[0]
    if requested in robots:
        return requested
    return Rejection("unknown_robot", f"no robot {requested!r}; configured: {', '.join(robots)}")
