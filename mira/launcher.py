"""`mira up`: one OS process per service, health-checked, logs prefixed, stopped together.

Policy: start services in dependency order, each only after the previous one is healthy; if any
child exits while the stack runs, report its exit status, stop the rest and exit non-zero; on
SIGINT/SIGTERM stop all children (SIGTERM, then SIGKILL after a grace period) and exit 0.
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

from mira_common.config import MiraConfig

SERVICE_ORDER = ("sim", "bridge", "behavior", "rosco", "cortex")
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
    endpoints = config.services.endpoints()
    processes = []
    for name in names:
        endpoint = endpoints[name]
        processes.append(
            ServiceProcess(
                name=name,
                argv=(sys.executable, "-m", "mira", name),
                health_url=f"{endpoint.http_url}/healthz",
                urls=(endpoint.http_url,),
                env=dict(env or {}),
            )
        )
    return processes


class Launcher:
    def __init__(
        self,
        processes: Sequence[ServiceProcess],
        health_timeout_s: float = 60.0,
        stop_grace_s: float = 4.0,
        color: bool | None = None,
    ) -> None:
        self.processes = list(processes)
        self.health_timeout_s = health_timeout_s
        self.stop_grace_s = stop_grace_s
        self.color = sys.stdout.isatty() if color is None else color
        self.children: dict[str, asyncio.subprocess.Process] = {}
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
        waits = {asyncio.create_task(child.wait()): name for name, child in self.children.items()}
        stop = asyncio.create_task(self._stop.wait())
        done, _ = await asyncio.wait([stop, *waits], return_when=asyncio.FIRST_COMPLETED)
        for task in waits:
            task.cancel()
        if stop in done:
            self.say("stopping")
            return 0
        stop.cancel()
        for task in done:
            self.say(f"{waits[task]} exited unexpectedly with status {task.result()}; stopping the rest")
        return 1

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


def launch(processes: Sequence[ServiceProcess], health_timeout_s: float, stop_grace_s: float) -> int:
    if not processes:
        print("mira up: no services are built yet", file=sys.stderr)
        return 1
    return asyncio.run(Launcher(processes, health_timeout_s, stop_grace_s).run())


@contextlib.asynccontextmanager
async def running_stack(config: MiraConfig, names: Sequence[str]) -> AsyncIterator[Launcher]:
    """Start `names` as `mira up` would, yield once all are healthy, stop them on exit."""
    limits = config.launcher
    launcher = Launcher(service_processes(config, names), limits.health_timeout_s, limits.stop_grace_s)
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
