"""Several robots: their configuration, how a named robot is resolved, and the processes `mira up` starts for them."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import ValidationError

from mira.cli import main
from mira.launcher import service_processes
from mira_common.config import get_config, load_config
from mira_common.fleet import resolve_robot
from mira_common.protocol import ProtocolError, parse
from mira_common.protocol.client import CLIENT_MESSAGE, Hello
from mira_common.rejection import Rejection


def robot_ports(first: int) -> dict[str, dict[str, int]]:
    fields = ("bridge", "bridge_motion_udp", "bridge_state_udp", "sim", "sim_command_udp")
    return {field: {"port": first + offset} for offset, field in enumerate(fields)}


@pytest.fixture(autouse=True)
def _clean_env(monkeypatch: pytest.MonkeyPatch) -> None:
    import os

    for name in list(os.environ):
        if name.startswith("MIRA_"):
            monkeypatch.delenv(name)
    get_config.cache_clear()  # the CLI reads the process-wide configuration


def test_by_default_there_is_one_robot_at_the_services_own_endpoints() -> None:
    services = load_config().services
    [(name, robot)] = services.fleet().items()
    assert name == services.robot == "s1"
    assert (robot.bridge, robot.bridge_motion_udp, robot.sim) == (
        services.bridge,
        services.bridge_motion_udp,
        services.sim,
    )
    assert services.all_endpoints() == services.endpoints()


def test_more_robots_come_from_yaml_and_each_process_reads_its_own_endpoints(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    extra = tmp_path / "robots.yaml"
    extra.write_text("services:\n  robots:\n    r2: " + str(robot_ports(9100)).replace("'", '"') + "\n")
    monkeypatch.setenv("MIRA_CONFIG", str(extra))
    config = load_config()
    assert list(config.services.fleet()) == ["s1", "r2"]
    second = config.for_robot("r2").services
    assert (second.bridge.port, second.bridge_motion_udp.port, second.sim_command_udp.port) == (9100, 9101, 9104)
    assert second.robot == "r2" and list(second.fleet()) == ["r2", "s1"]  # the same robots, its own first
    assert config.for_robot("s1").services.bridge == config.services.bridge
    assert "robots.r2.sim" in config.services.all_endpoints()
    with pytest.raises(KeyError):
        config.for_robot("r3")


@pytest.mark.parametrize(
    ("services", "message"),
    [
        ({"robots": {"R 2": robot_ports(9100)}}, "should match pattern"),
        ({"robots": {"s1": robot_ports(9100)}}, "is services.robot"),
        ({"robots": {"r2": robot_ports(8727)}}, "robots.r2.sim and bridge both bind 127.0.0.1:8730"),
        ({"robots": {"r2": {"bridge": {"port": 9100}}}}, "Field required"),
    ],
)
def test_a_robot_configuration_that_cannot_run_is_refused_with_a_reason(services: dict, message: str) -> None:
    with pytest.raises(ValidationError, match=message):
        load_config(services=services)


def test_the_development_key_is_refused_for_a_robot_beyond_loopback() -> None:
    ports = robot_ports(9100) | {"sim": {"host": "10.0.0.2", "port": 9103}}
    with pytest.raises(ValidationError, match=r"robots\.r2\.sim"):
        load_config(services={"robots": {"r2": ports}})


def test_a_robot_name_resolves_to_itself_none_to_the_first_and_an_unknown_one_is_refused() -> None:
    robots = ("s1", "r2")
    assert resolve_robot(robots, None) == "s1"
    assert resolve_robot(robots, "r2") == "r2"
    refused = resolve_robot(robots, "10.0.0.9:8731")  # a name, never an address: nothing to aim datagrams with
    assert isinstance(refused, Rejection) and refused.reason == "unknown_robot" and "s1, r2" in refused.detail


def test_a_hello_names_its_robot_within_bounds() -> None:
    assert parse(CLIENT_MESSAGE, '{"type": "hello", "robot": "r2"}') == Hello(robot="r2")
    assert parse(CLIENT_MESSAGE, '{"type": "hello"}').robot is None
    with pytest.raises(ProtocolError):
        parse(CLIENT_MESSAGE, '{"type": "hello", "robot": "' + "r" * 65 + '"}')


def test_mira_up_starts_a_sim_and_a_bridge_per_robot_each_on_its_own_ports() -> None:
    config = load_config(services={"robots": {"r2": robot_ports(9100)}})
    processes = service_processes(config, ["sim", "bridge", "cortex"])
    assert [p.name for p in processes] == ["sim-s1", "sim-r2", "bridge-s1", "bridge-r2", "cortex"]
    assert processes[1].argv[-3:] == ("sim", "--robot", "r2")
    assert processes[3].health_url == "http://127.0.0.1:9100/healthz"
    single = service_processes(load_config(), ["sim", "bridge"])
    assert [(p.name, p.argv[-1]) for p in single] == [("sim", "sim"), ("bridge", "bridge")]  # as they always were


def test_the_cli_refuses_robots_that_are_not_configured(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "e2e", "--robots", "2"]) == 2
    assert "1 robot(s) configured" in capsys.readouterr().err
    assert main(["sim", "--robot", "r9"]) == 2
    assert "no robot 'r9'; configured: s1" in capsys.readouterr().err


def test_the_shipped_fleet_file_adds_seven_robots_on_ports_of_their_own(monkeypatch: pytest.MonkeyPatch) -> None:
    """configs/fleet.yaml is what `mira bench e2e --robots 8` runs on: eight robots, no port shared with the stack."""
    monkeypatch.setenv("MIRA_CONFIG", "configs/fleet.yaml")
    services = load_config().services
    assert list(services.fleet()) == ["s1", *(f"r{i}" for i in range(2, 9))]
    ports = [(name.endswith("_udp"), endpoint.port) for name, endpoint in services.all_endpoints().items()]
    assert len(ports) == len(set(ports))
