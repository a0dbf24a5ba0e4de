"""Bring your own model: `mira up --llm URL --asr URL` as the MIRA_* variables of every launched service.

Environment variables, because they are the configuration's top layer: the flags win over the YAML files
without editing them, and every service of the stack reads the same values. TTS has no remote backend
(espeak-ng or piper, both local), so it has no flag.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Mapping
from urllib.parse import urlsplit

from mira_common.config import MiraConfig, load_config


def endpoint_url(text: str) -> str:
    """An argparse type: an http(s) base URL such as `http://127.0.0.1:11434/v1`, without a trailing slash."""
    parts = urlsplit(text)
    if parts.scheme not in ("http", "https") or not parts.netloc:
        raise argparse.ArgumentTypeError(f"{text!r} is not an http(s) URL (e.g. http://127.0.0.1:11434/v1)")
    return text.rstrip("/")


def backend_env(
    llm: str | None = None, llm_model: str | None = None, asr: str | None = None, asr_model: str | None = None
) -> dict[str, str]:
    """The variables that select the backends named on the command line; a flag left out changes nothing.

    A model without a URL keeps the configured backend: for the embedded ones it is a local GGUF file
    (`llm.model`) or faster-whisper folder (`asr.model`).
    """
    env: dict[str, str] = {}
    if llm:
        env |= {"MIRA_LLM__BACKEND": "openai", "MIRA_LLM__URL": llm}
    if llm_model:
        env["MIRA_LLM__MODEL"] = llm_model
    if asr:
        env |= {"MIRA_ASR__BACKEND": "openai", "MIRA_ASR__URL": asr}
    if asr_model:
        env["MIRA_ASR__MODEL"] = asr_model
    return env


def config_with(env: Mapping[str, str]) -> MiraConfig:
    """The configuration the launched services will load: this process's, with `env` over its environment.

    Loading it here validates the combination before any service starts, and gives `mira up` the endpoints
    to probe.
    """
    saved = {name: os.environ.get(name) for name in env}
    os.environ.update(env)
    try:
        return load_config()
    finally:
        for name, value in saved.items():
            if value is None:
                del os.environ[name]
            else:
                os.environ[name] = value
