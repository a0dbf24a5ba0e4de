"""`mira up`: one OS process per service, health-checked, logs prefixed, restarted, stopped together.

Each robot (`services.robot`, `services.robots`) has its own sim and bridge process, named `sim-NAME` and
`bridge-NAME` when there are several; CORTEX, ROSCO and behavior serve them all.

Policy: start services in dependency order, each only after the previous one is healthy. A child that
exits while the stack runs is reported and restarted after a back-off (doubling per quick crash), the
others running on: every link between services reconnects, so one dead process costs its own work, not
the stack's. A child that keeps dying young (`launcher.restart.max_crashes`) is given up: the rest
are stopped and the launcher exits non-zero. On SIGINT/SIGTERM stop all children (SIGTERM, then SIGKILL
after a grace period) and exit 0.
"""

from __future__ import annotations

import asyncio
import contextlib
import importlib.util
import os
import signal
import sys
import time
from collections.abc import AsyncIterator, Mapping, Sequence
from dataclasses import dataclass, field

import httpx

from mira_common.config import Endpoint, LauncherConfig, MiraConfig, RestartConfig

SERVICE_ORDER = ("sim", "bridge", "behavior", "rosco", "cortex")
ROBOT_SERVICES = ("sim", "bridge")  # one process of each per robot (`--robot NAME` when there are several)
COLORS = ("\033[36m", "\033[33m", "\033[35m", "\033[32m", "\033[34m")
RESET = "\033[0m"


@dataclass(frozen=True)
class ServiceProcess:
    name: str
    argv: tuple[str, ...]
    health_url: str
    urls: tuple[str, ...] = ()
    env: Mapping[str, str] = field(default_factory=dict)  # over the launcher's own environment (`mira up --llm`)


def service_module(name: str) -> str:
    return f"services.{name}.server"


def available_services() -> list[str]:
    """The services built so far (a service exists once its `server` module does)."""
    return [name for name in SERVICE_ORDER if importlib.util.find_spec(service_module(name)) is not None]


def service_processes(
    config: MiraConfig, names: Sequence[str], env: Mapping[str, str] | None = None
) -> list[ServiceProcess]:
    endpoints, fleet = config.services.endpoints(), config.services.fleet()

    def process(label: str, endpoint: Endpoint, argv: tuple[str, ...]) -> ServiceProcess:
        return ServiceProcess(
            name=label,
            argv=(sys.executable, "-m", "mira", *argv),
            health_url=f"{endpoint.http_url}/healthz",
            urls=(endpoint.http_url,),
            env=dict(env or {}),
        )

    processes = []
    for name in names:
        if name not in ROBOT_SERVICES:
            processes.append(process(name, endpoints[name], (name,)))
            continue
        for robot, own in fleet.items():  # one robot: `mira sim`, `mira bridge` as they always were
            label, argv = (name, (name,)) if len(fleet) == 1 else (f"{name}-{robot}", (name, "--robot", robot))
            processes.append(process(label, getattr(own, name), argv))
    return processes


class Launcher:
    def __init__(
        self,
        processes: Sequence[ServiceProcess],
        health_timeout_s: float = 60.0,
        stop_grace_s: float = 4.0,
        color: bool | None = None,
        restart: RestartConfig | None = None,
    ) -> None:
        self.processes = list(processes)
        self.health_timeout_s = health_timeout_s
        self.stop_grace_s = stop_grace_s
        self.restart = restart or LauncherConfig().restart
        self.color = sys.stdout.isatty() if color is None else color
        self.children: dict[str, asyncio.subprocess.Process] = {}  # the latest process of each service
        self._started_at: dict[str, float] = {}
        self._log_tasks: list[asyncio.Task[None]] = []
        self._stop = asyncio.Event()
        self.ready = asyncio.Event()  # set once every service is healthy
        self._width = max((len(p.name) for p in self.processes), default=4)

    def say(self, message: str) -> None:
        print(f"{'mira'.ljust(self._width)} | {message}", flush=True)

    async def run(self) -> int:
        loop = asyncio.get_running_loop()
        for sig in (signal.SIGINT, signal.SIGTERM):
            loop.add_signal_handler(sig, self._stop.set)
        try:
            for index, process in enumerate(self.processes):
                if not await self._start(process, index):
                    return 1
            for process in self.processes:
                for url in process.urls:
                    self.say(f"{process.name} ready at {url}")
            self.say("all services up; Ctrl-C stops them")
            self.ready.set()
            return await self._supervise()
        finally:
            await self._stop_all()

    def request_stop(self) -> None:
        self._stop.set()

    async def _start(self, process: ServiceProcess, index: int) -> bool:
        env = {**os.environ, **process.env, "PYTHONUNBUFFERED": "1"}
        child = await asyncio.create_subprocess_exec(
            *process.argv,
            stdout=asyncio.subprocess.PIPE,
            stderr=asyncio.subprocess.STDOUT,
            env=env,
            start_new_session=True,  # Ctrl-C reaches the launcher only; it stops children in order
        )
        self.children[process.name] = child
        self._started_at[process.name] = time.monotonic()
        self._log_tasks.append(asyncio.create_task(self._pump_logs(process.name, index, child)))
        deadline = time.monotonic() + self.health_timeout_s
        async with httpx.AsyncClient(timeout=1.0) as http:
            while time.monotonic() < deadline:
                if child.returncode is not None:
                    self.say(f"{process.name} exited with status {child.returncode} during start-up")
                    return False
                if self._stop.is_set():
                    return False
                with contextlib.suppress(httpx.HTTPError):
                    if (await http.get(process.health_url)).status_code == 200:
                        return True
                await asyncio.sleep(0.1)
        self.say(f"{process.name} not healthy at {process.health_url} after {self.health_timeout_s:.0f} s")
        return False

    async def _pump_logs(self, name: str, index: int, child: asyncio.subprocess.Process) -> None:
        assert child.stdout is not None
        prefix = name.ljust(self._width)
        if self.color:
            prefix = f"{COLORS[index % len(COLORS)]}{prefix}{RESET}"
        async for raw in child.stdout:
            print(f"{prefix} | {raw.decode(errors='replace').rstrip()}", flush=True)

    async def _supervise(self) -> int:
        keepers = [asyncio.create_task(self._keep(process, i)) for i, process in enumerate(self.processes)]
        stop = asyncio.create_task(self._stop.wait())
        done, _ = await asyncio.wait([stop, *keepers], return_when=asyncio.FIRST_COMPLETED)
        for task in [stop, *keepers]:
            task.cancel()
        # A keeper cancelled mid-restart leaves its new child in `children`, where `_stop_all` stops it.
        await asyncio.gather(*keepers, return_exceptions=True)
        if stop in done:
            self.say("stopping")
            return 0
        return 1  # a keeper only returns when it gave its service up

    async def _keep(self, process: ServiceProcess, index: int) -> None:
        """Restart `process` whenever it dies, until it dies young too often in a row; then return."""
        quick_crashes = 0
        while True:
            status = await self.children[process.name].wait()
            if time.monotonic() - self._started_at[process.name] >= self.restart.stable_after_s:
                quick_crashes = 0  # it ran long enough: this crash is a first one, not part of a loop
            quick_crashes += 1
            if self.restart.gives_up(quick_crashes):
                self.say(
                    f"{process.name} exited ({status}) {quick_crashes} times in a row, each within "
                    f"{self.restart.stable_after_s:.0f} s of its start; giving up, stopping the rest"
                )
                return
            delay = self.restart.delay_s(quick_crashes)
            self.say(f"{process.name} exited ({status}); restarting in {delay:.1f} s")
            await asyncio.sleep(delay)
            if not await self._start(process, index):
                child = self.children[process.name]
                if child.returncode is None:  # running but never healthy: end it, and count it as a crash
                    with contextlib.suppress(ProcessLookupError):
                        child.kill()
                    await child.wait()
                continue
            self.say(f"{process.name} restarted")

    async def _stop_all(self) -> None:
        running = {name: c for name, c in self.children.items() if c.returncode is None}
        for child in running.values():
            with contextlib.suppress(ProcessLookupError):
                child.send_signal(signal.SIGTERM)
        deadline = time.monotonic() + self.stop_grace_s
        for name, child in running.items():
            try:
                await asyncio.wait_for(child.wait(), max(0.0, deadline - time.monotonic()))
            except TimeoutError:
                self.say(f"{name} did not stop within {self.stop_grace_s:.0f} s; killing it")
                with contextlib.suppress(ProcessLookupError):
                    child.kill()
                await child.wait()
        if self._log_tasks:
            await asyncio.wait(self._log_tasks, timeout=1.0)
        for task in self._log_tasks:
            task.cancel()


def launch(
    processes: Sequence[ServiceProcess],
    health_timeout_s: float,
    stop_grace_s: float,
    restart: RestartConfig | None = None,
) -> int:
    if not processes:
        print("mira up: no services are built yet", file=sys.stderr)
        return 1
    return asyncio.run(Launcher(processes, health_timeout_s, stop_grace_s, restart=restart).run())


@contextlib.asynccontextmanager
async def running_stack(
    config: MiraConfig, names: Sequence[str], env: Mapping[str, str] | None = None
) -> AsyncIterator[Launcher]:
    """Start `names` as `mira up` would (`env` over this process's environment), yield once all are healthy, stop
    them on exit."""
    limits = config.launcher
    launcher = Launcher(
        service_processes(config, names, env),
        limits.health_timeout_s,
        limits.stop_grace_s,
        restart=limits.restart,
    )
    stack = asyncio.create_task(launcher.run())
    try:
        while not launcher.ready.is_set():
            if stack.done():
                raise RuntimeError(f"the stack did not come up (launcher exited with {stack.result()})")
            await asyncio.sleep(0.1)
        yield launcher
    finally:
        launcher.request_stop()
        await stack
