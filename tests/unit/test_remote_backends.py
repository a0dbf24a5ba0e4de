"""Bringing your own model: `mira up --llm/--asr` as the services' environment, and `mira doctor`'s endpoint probe."""

from __future__ import annotations

import asyncio
import os
import socket
import sys
from collections.abc import Iterator

import pytest

from mira.cli import build_parser, main
from mira.doctor import Status, check_endpoints
from mira.fake_llm import FakeOpenAI
from mira.launcher import Launcher, ServiceProcess, service_processes
from mira.remote_backends import backend_env, config_with
from mira_common.config import load_config

LLM = {"MIRA_LLM__BACKEND": "openai", "MIRA_LLM__URL": "http://llm-host:8080/v1", "MIRA_LLM__MODEL": "qwen2.5:7b"}


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@pytest.fixture(scope="module")
def fake() -> Iterator[FakeOpenAI]:
    with FakeOpenAI(model="served-model") as server:
        yield server


def test_the_flags_become_the_backend_variables() -> None:
    args = build_parser().parse_args(
        ["up", "--llm", "http://llm-host:8080/v1/", "--llm-model", "qwen2.5:7b", "--asr", "https://asr.example/v1"]
    )
    assert backend_env(args.llm, args.llm_model, args.asr, args.asr_model) == {
        **LLM,  # the trailing slash is gone: the backends append /chat/completions
        "MIRA_ASR__BACKEND": "openai",
        "MIRA_ASR__URL": "https://asr.example/v1",
    }
    assert backend_env(asr_model="/models/whisper-small") == {"MIRA_ASR__MODEL": "/models/whisper-small"}
    assert backend_env() == {}


def test_a_url_without_a_scheme_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        build_parser().parse_args(["up", "--llm", "127.0.0.1:11434/v1"])
    assert "is not an http(s) URL" in capsys.readouterr().err


def test_the_variables_are_validated_and_leave_this_process_alone() -> None:
    config = config_with(LLM)
    assert (config.llm.backend, config.llm.url, config.llm.model) == ("openai", LLM["MIRA_LLM__URL"], "qwen2.5:7b")
    assert config.llm.max_tokens == load_config().llm.max_tokens  # everything else stays as configured
    assert not any(name in os.environ for name in LLM)


def test_up_needs_the_servers_model_name(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["up", "--llm", "http://127.0.0.1:9/v1"]) == 2
    assert "--llm-model NAME" in capsys.readouterr().out


def test_every_launched_service_gets_the_variables(capsys: pytest.CaptureFixture[str]) -> None:
    processes = service_processes(load_config(), ["cortex", "sim"], LLM)
    assert [dict(process.env) for process in processes] == [LLM, LLM]
    # A child that prints what it was given (and exits, so the launcher stops at once).
    echo = "import os; print(os.environ['MIRA_LLM__URL'], os.environ['MIRA_LLM__MODEL'])"
    child = ServiceProcess("cortex", (sys.executable, "-c", echo), f"http://127.0.0.1:{free_port()}/healthz", env=LLM)
    assert asyncio.run(Launcher([child], health_timeout_s=10, color=False).run()) == 1
    assert "cortex | http://llm-host:8080/v1 qwen2.5:7b" in capsys.readouterr().out


def test_doctor_finds_the_served_model(fake: FakeOpenAI) -> None:
    config = load_config(llm={"backend": "openai", "url": fake.base_url, "model": "served-model"})
    [llm] = check_endpoints(config)
    assert (llm.name, llm.status) == ("endpoint llm", Status.OK)
    assert "serves served-model" in llm.detail


def test_doctor_warns_of_a_model_the_server_does_not_list(fake: FakeOpenAI) -> None:
    config = load_config(asr={"backend": "openai", "url": fake.base_url})  # 'bundled' asks for whisper-1
    [asr] = check_endpoints(config)
    assert (asr.name, asr.status) == ("endpoint asr", Status.WARN)
    assert "'whisper-1'" in asr.detail and "served-model" in asr.detail
    assert "--asr-model NAME" in asr.fix


def test_doctor_warns_of_a_url_that_is_not_the_openai_base(fake: FakeOpenAI) -> None:
    config = load_config(llm={"backend": "openai", "url": fake.base_url.removesuffix("/v1"), "model": "served-model"})
    [llm] = check_endpoints(config)
    assert llm.status == Status.WARN and "ends in /v1" in llm.fix


def test_doctor_fails_a_server_that_does_not_answer() -> None:
    url = f"http://127.0.0.1:{free_port()}/v1"  # nothing listens there
    [llm] = check_endpoints(load_config(llm={"backend": "openai", "url": url, "model": "m"}))
    assert llm.status == Status.FAIL and "no answer" in llm.detail
    assert "--llm URL" in llm.fix


def test_doctor_probes_nothing_for_the_embedded_backends() -> None:
    assert check_endpoints(load_config(llm={"backend": "llama_cpp"}, asr={"backend": "whisper"})) == []
