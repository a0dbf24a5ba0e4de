"""The credential of the service-to-service WebSockets (bridge control, behavior, ROSCO) and of `POST /stats/reset`.

Any local process can reach a loopback port, so a socket that moves the robot must know who is speaking.
The datagrams already carry an HMAC over `udp.key`; the WebSockets use the same deployment key, so there is
one secret to provision: a caller proves it holds the key with

    token = hex(HMAC-SHA256(udp.key, "mira-control/1:" + service))

sent as ``Authorization: Bearer <token>`` in the handshake. The service name is in the MAC so a token for
one service (say, one that leaked from a log of the sim's HTTP calls) opens no other. Sans-I/O: deriving and
checking only; the shells refuse a bad one (1008, counted).
"""

from __future__ import annotations

import hashlib
import hmac

CONTEXT = "mira-control/1:"  # versioned: a later scheme cannot collide with tokens of this one
HEADER = "authorization"
SCHEME = "Bearer"


def control_token(key: bytes, service: str) -> str:
    """The credential for `service`'s control endpoints under the deployment key `key`."""
    if not service:
        raise ValueError("a control token names its service")
    return hmac.new(key, (CONTEXT + service).encode(), hashlib.sha256).hexdigest()


def auth_headers(key: bytes, service: str) -> dict[str, str]:
    """The handshake / request header that carries the credential (websockets' `additional_headers`, httpx)."""
    return {"Authorization": f"{SCHEME} {control_token(key, service)}"}


def check_authorization(key: bytes, service: str, header: str | None) -> bool:
    """True when `header` (an ``Authorization`` value, None when absent) carries `service`'s credential.

    Compared in constant time, so the time of a refusal says nothing about how much of a guess was right."""
    if not header:
        return False
    scheme, _, token = header.strip().partition(" ")
    if scheme.lower() != SCHEME.lower():
        return False
    return hmac.compare_digest(token.strip().encode(), control_token(key, service).encode())
