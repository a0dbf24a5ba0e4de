"""`mira up`'s per-deployment UDP key: never the public development key for a stack it starts.

The development key is in the source, so anyone on the host could sign motion datagrams with it. When no
key is configured, `mira up` makes one for this run and hands it to its children only, through the
environment: the children of one `mira up` share it, nothing else knows it, and it dies with the stack.
"""

from __future__ import annotations

import secrets
from collections.abc import Mapping

from mira_common.config import DEV_UDP_KEY, MiraConfig

KEY_ENV = "MIRA_UDP__KEY"
KEY_BYTES = 32  # 256 bits: the HMAC-SHA256 key size


def generated_key_env(config: MiraConfig, environ: Mapping[str, str]) -> dict[str, str]:
    """`{MIRA_UDP__KEY: random}` when nothing configured a key, else `{}` (a configured key is the operator's)."""
    # Set in the environment, even to the development key, is a choice: tests and tools that sign datagrams
    # themselves set it so their key matches the stack's.
    if KEY_ENV in environ or config.udp.key.get_secret_value() != DEV_UDP_KEY:
        return {}
    return {KEY_ENV: secrets.token_hex(KEY_BYTES)}
