"""The service-to-service credential: derived from the deployment key and the service, checked in constant time."""

from __future__ import annotations

import hashlib
import hmac

import pytest

from mira_common.control_auth import auth_headers, check_authorization, control_token

KEY = b"deployment-key"


def test_the_token_is_the_documented_hmac_of_the_service_name() -> None:
    expected = hmac.new(KEY, b"mira-control/1:bridge", hashlib.sha256).hexdigest()
    assert control_token(KEY, "bridge") == expected
    assert auth_headers(KEY, "bridge") == {"Authorization": f"Bearer {expected}"}


def test_a_token_opens_only_its_own_service_under_its_own_key() -> None:
    header = auth_headers(KEY, "bridge")["Authorization"]
    assert check_authorization(KEY, "bridge", header)
    assert check_authorization(KEY, "bridge", "bearer " + control_token(KEY, "bridge"))  # the scheme is caseless
    assert not check_authorization(KEY, "behavior", header)  # another service's
    assert not check_authorization(b"another-deployment", "bridge", header)  # another deployment's
    assert control_token(KEY, "rosco") != control_token(KEY, "behavior")


@pytest.mark.parametrize(
    "header",
    [None, "", "Bearer", "Bearer ", "Basic " + control_token(KEY, "bridge"), control_token(KEY, "bridge"),
     "Bearer " + control_token(KEY, "bridge")[:-1], "Bearer ünïcode"],
)  # fmt: skip
def test_a_missing_or_malformed_credential_is_refused(header: str | None) -> None:
    assert not check_authorization(KEY, "bridge", header)


def test_a_token_names_a_service() -> None:
    with pytest.raises(ValueError):
        control_token(KEY, "")
