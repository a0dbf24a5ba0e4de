"""Configuration sections shared by several services (the paper's constants live here)."""

from __future__ import annotations

import ipaddress
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Literal, Self

from pydantic import BaseModel, ConfigDict, Field, SecretStr, StringConstraints, field_validator, model_validator

from mira_common.fleet import DEFAULT_ROBOT, ROBOT_NAME_PATTERN
from mira_common.udp import controller_key

DEV_UDP_KEY = "mira-dev-key-change-me"  # documented, loopback-only development key


class Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class AudioConfig(Section):
    """Audio formats on the wire (paper section 5.1: ROSCO consumes 16 kHz mono)."""

    sample_rate_hz: int = Field(16_000, gt=0)  # paper 5.1: ROSCO and ASR consume 16 kHz mono
    client_frame_ms: int = Field(20, ge=10, le=100, description="Client PCM frame length (20-32 ms)")
    vad_chunk_samples: int = Field(512, gt=0, description="Silero VAD chunk at 16 kHz (32 ms)")


class MotionConfig(Section):
    """Motion rates (paper section 3.4): 30 Hz source frames, 250 Hz joint-position control."""

    source_rate_hz: float = Field(30.0, gt=0)  # paper 3.4: generated/retrieved frames at 30 Hz
    control_rate_hz: float = Field(250.0, gt=0)  # paper 3.4: joint-position control loop at 250 Hz

    @model_validator(mode="after")
    def _control_faster_than_source(self) -> Self:
        if self.control_rate_hz < self.source_rate_hz:
            raise ValueError("control_rate_hz must be >= source_rate_hz")
        return self


class RhpcConfig(Section):
    """Receding-Horizon Prefix Commitment (paper section 4.4): predict 50, commit 15, keep 10 as prefix."""

    window_frames: int = Field(50, gt=0)  # paper 4.4: predicted horizon per step
    commit_frames: int = Field(15, gt=0)  # paper 4.4: frames committed per step (0.5 s at 30 Hz)
    prefix_frames: int = Field(10, ge=0)  # paper 4.4: latest committed frames reused as the next prefix

    @model_validator(mode="after")
    def _fits_window(self) -> Self:
        if self.commit_frames > self.window_frames:
            raise ValueError("commit_frames must not exceed window_frames")
        if self.prefix_frames > self.window_frames:
            raise ValueError("prefix_frames must not exceed window_frames")
        return self


class InterruptionConfig(Section):
    """Fast Interruption Gate (paper section 3.2): sustained speech this long during playback aborts."""

    threshold_ms: float = Field(450.0, gt=0)  # paper 3.2: sustained speech during playback that aborts
    false_interruption: Literal["abort", "resume"] = Field(
        "abort",
        description="abort: the paper's early abort (IGNORE then continues in a new response); resume "
        "(beyond the paper): pause audio and hold motion at the gate, resume both on IGNORE",
    )
    final_transcript_timeout_ms: float = Field(
        6000.0, gt=0, description="after an early abort, no final transcript this long after speech end = IGNORE"
    )
    confirm_with_words: bool = Field(
        True,
        description="beyond the paper: when the gate fires, the speech so far is transcribed at once and stops "
        "the robot only if it has words other than fillers and backchannels ('mhm', 'okay', a cough heard as "
        "nothing); otherwise the next partial transcript with such words does, or the final transcript's "
        "decision. False: the paper's gate, on voiced time alone",
    )
    words_lead_ms: float = Field(
        250.0,
        ge=0,
        description="with confirm_with_words: the speech so far is decoded this long before the gate's "
        "threshold, so its words are in when the gate fires (a decode takes ~70 ms idle here, several hundred "
        "with both cores busy); 0 = decode when it fires",
    )

    @model_validator(mode="after")
    def _lead_within_threshold(self) -> Self:
        if self.words_lead_ms >= self.threshold_ms:
            raise ValueError("words_lead_ms must be less than threshold_ms")
        return self


class CueRoute(StrEnum):
    ROSCO = "rosco"
    BEHAVIOR = "behavior"


class Cue(Section):
    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    route: CueRoute
    role: str = ""


class CuesConfig(Section):
    """The embodiment-cue vocabulary (paper Table 1) and the parser's deterministic fallbacks."""

    vocabulary: tuple[Cue, ...] = (
        Cue(name="speak", route=CueRoute.ROSCO, role="General verbal response"),
        Cue(name="greeting", route=CueRoute.BEHAVIOR, role="Greeting or positive social opening"),
        Cue(name="wave", route=CueRoute.BEHAVIOR, role="Greeting or positive social opening"),
        Cue(name="listen", route=CueRoute.BEHAVIOR, role="Turn yielding or invitation to elaborate"),
        Cue(name="confused", route=CueRoute.BEHAVIOR, role="Uncertainty or failed understanding"),
        Cue(name="apologize", route=CueRoute.BEHAVIOR, role="Conversational repair or explicit apology"),
        Cue(name="idle", route=CueRoute.BEHAVIOR, role="Neutral hold or fallback"),
    )
    fallback_nonempty: str = "speak"
    fallback_empty: str = "idle"
    prior: Literal["auto", "on", "off"] = Field(
        "auto",
        description="dialogue-act cue prior: a greeting may only be answered with greeting cues, a question "
        "with speak, … (auto: on for the embedded llama_cpp model, too small to choose well on its own)",
    )
    prior_acts: dict[Literal["greeting", "thanks", "objection", "question"], tuple[str, ...]] = Field(
        default_factory=lambda: {
            "greeting": ("greeting", "wave"),
            "objection": ("apologize", "confused", "speak"),
            "question": ("speak",),
        },
        description="dialogue act → the cues allowed for its reply (acts in services/cortex/cue_prior.py)",
    )

    @model_validator(mode="after")
    def _consistent(self) -> Self:
        names = [cue.name for cue in self.vocabulary]
        if len(set(names)) != len(names):
            raise ValueError(f"duplicate cue names in vocabulary: {names}")
        for fallback in (self.fallback_nonempty, self.fallback_empty):
            if fallback not in names:
                raise ValueError(f"fallback cue {fallback!r} is not in the vocabulary")
        for act, cues in self.prior_acts.items():
            if not cues or set(cues) - set(names):
                raise ValueError(f"cues.prior_acts.{act}: {list(cues)} must be a non-empty subset of {names}")
        return self

    def names(self) -> tuple[str, ...]:
        return tuple(cue.name for cue in self.vocabulary)

    def route(self, name: str) -> CueRoute:
        for cue in self.vocabulary:
            if cue.name == name:
                return cue.route
        raise KeyError(name)


class Endpoint(Section):
    host: str = "127.0.0.1"
    port: int = Field(ge=1, le=65535)

    @property
    def is_loopback(self) -> bool:
        try:
            return ipaddress.ip_address(self.host).is_loopback
        except ValueError:
            return self.host == "localhost"

    @property
    def http_url(self) -> str:
        return f"http://{self.host}:{self.port}"

    @property
    def ws_url(self) -> str:
        return f"ws://{self.host}:{self.port}"


class RobotEndpoints(Section):
    """Where one robot's own processes listen: its bridge (control WebSocket, motion and state UDP) and its sim."""

    bridge: Endpoint
    bridge_motion_udp: Endpoint
    bridge_state_udp: Endpoint
    sim: Endpoint
    sim_command_udp: Endpoint


ROBOT_FIELDS = tuple(RobotEndpoints.model_fields)
RobotName = Annotated[str, StringConstraints(pattern=ROBOT_NAME_PATTERN)]


class ServicesConfig(Section):
    """Where each process listens. Everything binds loopback unless configured otherwise."""

    cortex: Endpoint = Endpoint(port=8700)
    behavior: Endpoint = Endpoint(port=8710)
    rosco: Endpoint = Endpoint(port=8720)
    bridge: Endpoint = Endpoint(port=8730)
    bridge_motion_udp: Endpoint = Endpoint(port=8731)
    bridge_state_udp: Endpoint = Endpoint(port=8732)
    sim: Endpoint = Endpoint(port=8740)
    sim_command_udp: Endpoint = Endpoint(port=8741)
    request_deadline_s: float = Field(
        10.0,
        gt=0,
        le=300,
        description="a connection to any service that has not sent its whole first request (HTTP or WebSocket "
        "handshake) this long after it opened is closed: a half-open handshake holds nothing for good",
    )
    robot: RobotName = Field(
        DEFAULT_ROBOT,
        description="the name of the robot at this section's bridge* and sim* endpoints: the first robot, the one a "
        "client that names none in its hello talks to",
    )
    robots: dict[RobotName, RobotEndpoints] = Field(
        default_factory=dict,
        description="more robots, name → their bridge and sim endpoints: each its own bridge and sim process pair "
        "(`mira up` starts every robot's, `mira bridge|sim --robot NAME` one), all sharing CORTEX, ROSCO and "
        "behavior; a client names its robot in `hello`",
    )

    @model_validator(mode="after")
    def _robots_apart(self) -> Self:
        if self.robot in self.robots:
            raise ValueError(f"services.robots: {self.robot!r} is services.robot, the robot at this section's ports")
        bound: dict[tuple[bool, str, int], str] = {}
        for name, endpoint in self.all_endpoints().items():
            address = (name.endswith("_udp"), endpoint.host, endpoint.port)  # a TCP and a UDP port may share a number
            if address in bound:
                raise ValueError(f"services: {name} and {bound[address]} both bind {endpoint.host}:{endpoint.port}")
            bound[address] = name
        return self

    def endpoints(self) -> dict[str, Endpoint]:
        """The shared services' endpoints and the first robot's (this section's own fields)."""
        fields = ((name, getattr(self, name)) for name in type(self).model_fields)
        return {name: value for name, value in fields if isinstance(value, Endpoint)}

    def all_endpoints(self) -> dict[str, Endpoint]:
        """`endpoints()` and every further robot's, as `robots.NAME.FIELD`."""
        more = {
            f"robots.{name}.{field}": getattr(robot, field)
            for name, robot in self.robots.items()
            for field in ROBOT_FIELDS
        }
        return {**self.endpoints(), **more}

    def fleet(self) -> dict[str, RobotEndpoints]:
        """Every robot by name, the first (`robot`, at this section's own endpoints) first."""
        first = RobotEndpoints(**{field: getattr(self, field) for field in ROBOT_FIELDS})
        return {self.robot: first, **self.robots}

    def for_robot(self, name: str) -> Self:
        """This section as robot `name`'s bridge and sim read it: `name`'s endpoints become its own (the first
        robot's join `robots`). KeyError for a robot not configured."""
        fleet = self.fleet()
        own = fleet.pop(name)
        update = {field: getattr(own, field) for field in ROBOT_FIELDS}
        return self.model_copy(update={**update, "robot": name, "robots": fleet})


class UdpConfig(Section):
    """Motion/control datagrams: authenticated with a truncated HMAC-SHA256 over a deployment key."""

    key: SecretStr = SecretStr(DEV_UDP_KEY)
    controller_key: SecretStr | None = Field(
        None,
        description="the bridge↔controller key; unset: derived from `key` (HMAC, mira_common/udp.py). Set it, for "
        "the bridge and the sim only, where a process holding `key` must not be able to derive it either",
    )
    max_datagram_bytes: int = Field(1400, ge=256, description="Stay under a typical path MTU")

    @field_validator("key", "controller_key")
    @classmethod
    def _key_not_empty(cls, value: SecretStr | None) -> SecretStr | None:
        if value is not None and len(value.get_secret_value()) < 8:
            raise ValueError("the UDP key must be at least 8 characters")
        return value

    @property
    def key_bytes(self) -> bytes:
        return self.key.get_secret_value().encode()

    @property
    def controller_key_bytes(self) -> bytes:
        """What the bridge and the controller sign their link with: never the producers' motion key."""
        if self.controller_key is not None:
            return self.controller_key.get_secret_value().encode()
        return controller_key(self.key_bytes)


class RestartConfig(Section):
    """When something that died is started again: a service shell's asyncio task (`supervision`) or a service
    process under `mira up` (`launcher.restart`). One policy, two scales."""

    backoff_s: float = Field(
        0.1, gt=0, le=300, description="the first restart comes after this; each crash in a row doubles it"
    )
    max_backoff_s: float = Field(5.0, gt=0, le=300, description="the longest wait before a restart")
    stable_after_s: float = Field(
        30.0, gt=0, description="what ran this long since its start counts its next crash as a first one"
    )
    max_crashes: int = Field(
        5,
        ge=1,
        le=1000,
        description="the crash in a row (never stable in between) that is not restarted: a crash loop needs a "
        "person, not more restarts (a task: /healthz turns 503 and says why; a service: `mira up` stops all)",
    )

    @model_validator(mode="after")
    def _backoff_ordered(self) -> Self:
        if self.max_backoff_s < self.backoff_s:
            raise ValueError("max_backoff_s must be >= backoff_s")
        return self

    def delay_s(self, crashes_in_a_row: int) -> float:
        """The wait before the restart that follows the `crashes_in_a_row`-th crash in a row (from 1)."""
        return min(self.backoff_s * 2 ** (crashes_in_a_row - 1), self.max_backoff_s)

    def gives_up(self, crashes_in_a_row: int) -> bool:
        return crashes_in_a_row >= self.max_crashes


class TracingConfig(Section):
    enabled: bool = True
    runs_dir: Path = Path("runs")


class LauncherConfig(Section):
    health_timeout_s: float = Field(60.0, gt=0, description="How long `mira up` waits for each /healthz")
    stop_grace_s: float = Field(4.0, gt=0, description="SIGTERM-to-SIGKILL grace (total stop stays < 5 s)")
    probe_timeout_s: float = Field(
        2.0, gt=0, description="How long `mira doctor` and `mira up --llm/--asr` wait for a server's GET /models"
    )
    restart: RestartConfig = Field(
        RestartConfig(backoff_s=0.5, max_backoff_s=10.0, max_crashes=6),
        description="`mira up` restarts a service that died; the 6th quick death in a row stops the stack",
    )
