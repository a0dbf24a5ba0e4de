"""`mira up` never starts its services on the public development key."""

from __future__ import annotations

from mira.deployment_key import KEY_ENV, generated_key_env
from mira_common.config import DEV_UDP_KEY, load_config


def test_no_configured_key_gets_a_fresh_random_one_per_run() -> None:
    config = load_config()
    assert config.udp.key.get_secret_value() == DEV_UDP_KEY
    first, second = generated_key_env(config, {}), generated_key_env(config, {})
    assert set(first) == {KEY_ENV}
    assert len(first[KEY_ENV]) == 64 and first[KEY_ENV] != second[KEY_ENV] != DEV_UDP_KEY
    assert load_config(udp={"key": first[KEY_ENV]}).udp.key.get_secret_value() == first[KEY_ENV]  # it validates


def test_a_configured_key_is_left_alone() -> None:
    assert generated_key_env(load_config(udp={"key": "the-operators-secret"}), {}) == {}
    assert generated_key_env(load_config(), {KEY_ENV: DEV_UDP_KEY}) == {}  # set on purpose, e.g. by a test
