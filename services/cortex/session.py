"""One client connection's runtime: the InteractionController and Listener driven by real I/O.

Everything the controller decides runs on the event loop; blocking work (ASR, the dialogue model,
TTS, tools, an LLM arbiter) runs on the components' worker threads, and each result comes back to the
loop as a controller event. ASR, the dialogue model and TTS are shared fairly between the sessions
(services/cortex/fair_queue.py): each job names its session, and the response it serves, whose audio
this session reports as it sends it (how far ahead of its listener that response is). Cancellation is
cooperative: a cancelled stream stops at its next piece, and whatever it still delivers is dropped by
the controller as stale (and counted there).
"""

from __future__ import annotations

import asyncio
import logging
import time
from collections import Counter
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, Future
from contextlib import closing
from functools import partial
from typing import Any

from mira_common.audio import pcm16_to_float, resample, resample_pcm16
from mira_common.config import MiraConfig
from mira_common.control_auth import auth_headers
from mira_common.outbox import Outbox
from mira_common.protocol import ProtocolError, encode, parse
from mira_common.protocol.audio_frame import AudioFrame
from mira_common.protocol.base import ErrorMessage
from mira_common.protocol.behavior import FROM_BEHAVIOR
from mira_common.protocol.bridge import FROM_BRIDGE
from mira_common.protocol.client import (
    CLIENT_MESSAGE,
    AudioSpec,
    Bye,
    Hello,
    PlaybackDone,
    PlaybackProgress,
    SessionStarted,
    TextInput,
    TtsPause,
    TtsStop,
)
from mira_common.protocol.rosco import FROM_ROSCO
from mira_common.service import Supervisor, TaskMetrics, TaskPolicy
from mira_common.tracing import TraceWriter
from services.cortex.backends.base import TextPiece
from services.cortex.commands import (
    Arbitrate,
    CancelGeneration,
    CancelTool,
    ClearTts,
    ClientAudio,
    ClientError,
    Command,
    Generate,
    Prefill,
    RoscoAudio,
    RunTool,
    Synthesize,
    ToBehavior,
    ToBridge,
    ToClient,
    ToRosco,
    Trace,
    TranscribeNow,
)
from services.cortex.components import Components
from services.cortex.core import InteractionController
from services.cortex.echo import EchoGuard
from services.cortex.echo_fallback import FallbackEchoCanceller
from services.cortex.end_of_turn import transcript_is_complete
from services.cortex.events import (
    Arbitrated,
    Event,
    LlmDelta,
    LlmDone,
    LlmFailed,
    LlmToolCall,
    ToolDone,
    TranscriptFinal,
    TranscriptPartial,
    TtsAudio,
    TtsFailed,
    TtsSegmentDone,
    UserText,
)
from services.cortex.fair_worker import Job
from services.cortex.links import Link, Payload
from services.cortex.listener import JudgeTurn, Listener, ListenerOutput, Transcribe
from services.cortex.transcription import (
    Count,
    EmitFinal,
    EmitPartial,
    PauseTranscript,
    ReportFailure,
    StartDecode,
    TranscriptionCommand,
    TranscriptionScheduler,
)

log = logging.getLogger("mira.cortex.session")


class Session:
    def __init__(
        self,
        session_id: str,
        config: MiraConfig,
        components: Components,
        client: Outbox,
        capabilities: tuple[str, ...],
        input_audio: AudioSpec,
        playout_delay_ms: float | None,
        robot: str,
        tracer: TraceWriter,
        counters: Counter[str],
        task_metrics: TaskMetrics,
    ) -> None:
        self.session_id = session_id
        self.robot = robot  # a configured robot's name (the server resolved the hello's)
        self.config = config
        self.components = components
        self.client = client
        self.input_audio = input_audio
        self.tracer = tracer
        self.counters = counters
        self.controller = InteractionController(
            session_id,
            config,
            components.tools.schemas(),
            client_reports_playback="playback_progress" in capabilities,
            router=components.router,
            playout_delay_ms=playout_delay_ms,
            robot=robot,
        )
        self.echo = EchoGuard(config.echo, config.audio.sample_rate_hz)
        self.echo_fallback = (  # a client that cancels no echo itself: CORTEX does, against the frames it sent
            FallbackEchoCanceller(config.aec, config.audio.sample_rate_hz, (playout_delay_ms or 0.0) / 1000)
            if config.aec.fallback_capability in capabilities
            else None
        )
        self.listener = Listener(config, components.new_vad(), self.echo)
        self.affect = components.new_affect()
        self.loop = asyncio.get_running_loop()
        self._streams: dict[tuple[str, int], Job] = {}  # ("llm" | "tts", response_id) → its queued or running job
        self._workers = {"llm": components.llm, "tts": components.tts}
        self._prefill_job: Job | None = None  # the latest prefill asked for
        self._tts_queue: asyncio.Queue[Synthesize] = asyncio.Queue()
        self.transcription = TranscriptionScheduler()
        self._asr_turn = asyncio.Event()  # set when a transcription request is queued
        self._cleared_tts: set[int] = set()
        self.supervisor = Supervisor(task_metrics, config.supervision, log)
        self.links = {
            name: Link(
                name,
                f"ws://{endpoint.host}:{endpoint.port}{path}",
                config.cortex.link_retry_s,
                # Guarded: a message the controller fails on is logged and counted, and the link reads on (its
                # own loop reconnects on every connection failure, so this is the one way it could die).
                self.supervisor.guard(
                    f"cortex-{name}-link", lambda payload, name=name: self._downstream(name, payload)
                ),
                self._link_state,
                config.cortex.link_outbox_messages,
                auth_headers(config.udp.key_bytes, name),
            )
            for name, endpoint, path in (
                ("rosco", config.services.rosco, "/v1/cospeech"),
                ("behavior", config.services.behavior, "/v1/behavior"),
                ("bridge", config.services.fleet()[robot].bridge, "/v1/control"),  # the session's robot's own
            )
        }

    # --- lifecycle -----------------------------------------------------------------------------

    def start(self) -> None:
        tts_rate = self.components.synthesizer.sample_rate_hz
        self.client.offer(
            encode(
                SessionStarted(
                    session_id=self.session_id, output_audio=AudioSpec(sample_rate_hz=tts_rate), robot=self.robot
                )
            )
        )
        self.execute(self.controller.open())
        for name, link in self.links.items():  # a link's own loop reconnects; a crash of it is restarted
            self.supervisor.spawn(f"link-{name}", link.run)
        # Restarted: each loop's state is the controller's, the transcription scheduler's or its queue, which a
        # crash leaves in place, so a fresh run goes on with the next tick, decode or sentence. The client hears
        # of each crash; a loop that keeps crashing is given up and CORTEX's /healthz says so.
        for name, body in (
            ("cortex-tick", self._ticks),
            ("cortex-asr", self._asr_worker),
            ("cortex-tts", self._tts_worker),
        ):
            self.supervisor.spawn(
                name, body, TaskPolicy.RESTART, on_crash=lambda error, name=name: self._crashed(name, error)
            )

    async def close(self) -> None:
        if self.echo_fallback is not None and (alignment := self.echo_fallback.alignment()):
            log.info("session %s: echo fallback, %s", self.session_id, alignment)
        self.execute(self.controller.close(time.monotonic()))
        await asyncio.sleep(self.config.cortex.close_flush_ms / 1000)  # let the abort reach the bridge
        for (kind, _), job in self._streams.items():
            self._workers[kind].cancel(job)
        await self.supervisor.stop()
        self.components.forget(self.session_id)
        self.tracer.close_session(self.session_id)

    # --- inputs ----------------------------------------------------------------------------------

    def handle(self, event: Event) -> None:
        self.execute(self.controller.handle(event, time.monotonic()))

    def on_text(self, raw: str) -> None:
        try:
            message = parse(CLIENT_MESSAGE, raw, self.config.cortex.max_message_bytes)
        except ProtocolError as exc:
            self._error(exc.code, str(exc))
            return
        if isinstance(message, PlaybackProgress | PlaybackDone):
            if message.session_id != self.session_id:
                self._error("wrong_session", f"session {message.session_id} is not this connection's")
                return
            if self.echo_fallback is not None:
                done = isinstance(message, PlaybackDone)
                self.echo_fallback.report(message.response_id, message.played_ms / 1000, done, time.monotonic())
            self._handle_client(message)
        elif isinstance(message, TextInput):
            self._handle_client(UserText(self.listener.next_utterance_id(), message.text))
        elif isinstance(message, Hello):
            self._error("duplicate_hello", "this session has already started")
        elif isinstance(message, Bye):
            raise SessionEnded
        else:
            self.counters["client_error_messages"] += 1
            log.info("client reported an error: %s", message)

    def _handle_client(self, event: Event) -> None:
        """A client's message into the controller. Input it still cannot take (a value out of range that got past
        the checks above) is that client's error event and a counter, not the end of its session."""
        try:
            self.handle(event)
        except (ValueError, ArithmeticError) as exc:
            log.exception("session %s: the controller could not take %s", self.session_id, type(event).__name__)
            self._error("internal_error", f"{type(event).__name__} was not handled: {type(exc).__name__}: {exc}")

    def _crashed(self, task: str, error: BaseException) -> None:
        detail = f"{task} crashed ({type(error).__name__}: {error}); it restarts unless it keeps crashing"
        self._error("internal_error", detail)
        if task == "cortex-asr":
            self._asr_turn.set()  # look for queued decodes at once when it is back

    def on_audio(self, frame: AudioFrame) -> None:
        spec = self.input_audio
        if frame.sample_rate != spec.sample_rate_hz:
            self._error("bad_audio_format", f"frame at {frame.sample_rate} Hz; hello declared {spec.sample_rate_hz} Hz")
            return
        if frame.duration_s * 1000 > self.config.cortex.max_input_frame_ms:
            self._error(
                "frame_too_long", f"{frame.duration_s * 1000:.0f} ms > {self.config.cortex.max_input_frame_ms} ms"
            )
            return
        audio = resample(frame.samples(), frame.sample_rate, self.config.audio.sample_rate_hz)
        if self.echo_fallback is not None:
            audio = self.echo_fallback.clean(audio, time.monotonic())
        self._listened(self.listener.feed(audio, time.monotonic()))

    def _listened(self, outputs: list[ListenerOutput]) -> None:
        for output in outputs:
            if isinstance(output, Transcribe):
                self.transcription.requested(output)
                self._asr_turn.set()
            elif isinstance(output, JudgeTurn):
                self._judge_turn(output)
            else:
                self.handle(output)

    def _judge_turn(self, ask: JudgeTurn) -> None:
        """The transcript rule judges on the pause's own decode; the Smart Turn model runs on its own thread
        (while the pause's decode runs on the ASR thread)."""
        detector = self.components.turn_detector
        if detector is None:
            self._transcription(self.transcription.judge(ask.utterance_id, ask.voiced_until_s))
            return
        threshold = self.config.turn.complete_threshold

        def judge() -> None:
            try:
                complete = detector.complete_probability(ask.audio) >= threshold
            except Exception as exc:  # the pause is judged incomplete: the longest silence still ends the turn
                self.loop.call_soon_threadsafe(self._error, "turn_detector_failed", f"{detector.name}: {exc}")
                return
            self.loop.call_soon_threadsafe(self._verdict, ask.utterance_id, ask.voiced_until_s, complete)

        self._submit(self.components.turn_pool, judge)

    def _verdict(self, utterance_id: int, voiced_until_s: float, complete: bool) -> None:
        self._listened(self.listener.judged(utterance_id, voiced_until_s, complete))

    # --- commands ----------------------------------------------------------------------------------

    def execute(self, commands: list[Command]) -> None:
        for command in commands:
            match command:
                case ClientError(code=code, message=text):
                    self._error(code, text)
                case ToClient(message=message):
                    self.client.offer(encode(message))
                    if isinstance(message, TtsStop | TtsPause):
                        self.echo.stop(time.monotonic())
                case ClientAudio():
                    self._client_audio(command)
                case ToRosco() | ToBehavior() | ToBridge():
                    link = {ToRosco: "rosco", ToBehavior: "behavior", ToBridge: "bridge"}[type(command)]
                    self.links[link].send(encode(command.message))
                case RoscoAudio():
                    rate = self.config.audio.sample_rate_hz
                    pcm = resample_pcm16(command.pcm, command.sample_rate_hz, rate)
                    self.links["rosco"].send(AudioFrame(command.response_id, command.seq, rate, pcm).encode())
                case TranscribeNow(utterance_id=utterance_id):
                    self._listened(self.listener.transcribe_now(utterance_id))
                case Arbitrate():
                    self._arbitrate(command)
                case Generate():
                    self._generate(command)
                case Prefill():
                    self._prefill(command)
                case CancelGeneration():
                    self._cancel("llm", command.response_id)
                case Synthesize():
                    self._tts_queue.put_nowait(command)
                case ClearTts():
                    self._cleared_tts.add(command.response_id)
                    self._cancel("tts", command.response_id)
                case RunTool():
                    self._run_tool(command)
                case CancelTool():
                    pass  # tools are short; the controller never acts on the result of a cancelled call
                case Trace():
                    self.tracer.record(command, self.session_id)

    def _client_audio(self, command: ClientAudio) -> None:
        frame = AudioFrame(command.response_id, command.seq, command.sample_rate_hz, command.pcm)
        self.client.offer(frame.encode())
        reference = resample(pcm16_to_float(command.pcm), command.sample_rate_hz, self.config.audio.sample_rate_hz)
        self.echo.played(reference, command.plays_at)
        runs_out = command.plays_at + len(reference) / self.config.audio.sample_rate_hz
        for worker in self._workers.values():  # how far ahead of its listener the response now is
            worker.playing(self.session_id, command.response_id, runs_out)
        if self.echo_fallback is not None:
            samples = pcm16_to_float(command.pcm)
            self.echo_fallback.sent(command.response_id, samples, command.sample_rate_hz, time.monotonic())

    # --- workers -----------------------------------------------------------------------------------

    def _post(self, event: Event) -> None:
        self.loop.call_soon_threadsafe(self.handle, event)

    def _submit(self, executor: Executor, work: Callable[[], None]) -> None:
        future = self.loop.run_in_executor(executor, work)
        future.add_done_callback(self._worker_done)

    def _worker_done(self, future: asyncio.Future[Any]) -> None:
        if not future.cancelled() and future.exception() is not None:
            log.error("worker failed: %r", future.exception())
            self.counters["worker_failures"] += 1

    def _watch(self, future: Future[Any]) -> asyncio.Future[Any]:
        """A fair worker's job on the loop: its failure is logged and counted, as `_submit`'s are."""
        watched = asyncio.wrap_future(future, loop=self.loop)
        watched.add_done_callback(self._worker_done)
        return watched

    def _stream(self, kind: str, response_id: int, events: Iterator[Event]) -> asyncio.Future[Any]:
        """`events` become controller events one by one, on the `kind` worker, as work for `response_id`; each is a
        step after which the worker may serve another session first."""

        def post() -> Iterator[None]:
            with closing(events):  # a cancelled job is closed: the backend's stream closes with it
                for event in events:
                    self._post(event)
                    yield

        key = (kind, response_id)
        job = self._streams[key] = self._workers[kind].submit(self.session_id, post(), lane=response_id)
        watched = self._watch(job.future)
        watched.add_done_callback(lambda _: self._ended(key, job))
        return watched

    def _ended(self, key: tuple[str, int], job: Job) -> None:
        if self._streams.get(key) is job:
            del self._streams[key]

    def _arbitrate(self, command: Arbitrate) -> None:
        arbiter = self.components.arbiter

        def decide() -> None:
            self._post(Arbitrated(command.utterance_id, arbiter.decide(command.context)))

        if self.components.arbiter_pool is None:  # the LLM arbiter: on the dialogue model's worker
            self._watch(self.components.llm.call(self.session_id, decide).future)
        else:
            self._submit(self.components.arbiter_pool, decide)

    def _generate(self, command: Generate) -> None:
        response_id = command.response_id
        model = self.components.model

        def produce() -> Iterator[Event]:
            try:
                for piece in model.stream(command.request):
                    if isinstance(piece, TextPiece):
                        yield LlmDelta(response_id, piece.text)
                    else:
                        yield LlmToolCall(response_id, piece.call_id, piece.name, piece.arguments)
            except Exception as exc:  # any backend failure becomes the controller's failure path
                yield LlmFailed(response_id, f"{model.name}: {type(exc).__name__}: {exc}")
                return
            yield LlmDone(response_id)

        self._stream("llm", response_id, produce())

    def _prefill(self, command: Prefill) -> None:
        """On the dialogue model's thread, so a generation queued after it finds the cache warm: background work, run
        only while the model has nothing else to do (the state it overwrites is kept, backends/kv_switch.py)."""
        model = self.components.model

        def prefill() -> None:
            try:
                model.prefill(command.request)
            except Exception as exc:  # a cold cache only costs the next turn time
                log.warning("session %s: prefill failed: %s", self.session_id, exc)
                self.counters["prefill_failures"] += 1

        if self._prefill_job is not None:  # superseded: the conversation has moved on (a longer partial transcript)
            self.components.llm.cancel(self._prefill_job)
        self._prefill_job = self.components.llm.call(self.session_id, prefill, background=True)
        self._watch(self._prefill_job.future)

    def _cancel(self, kind: str, response_id: int) -> None:
        job = self._streams.pop((kind, response_id), None)
        if job is not None:
            self._workers[kind].cancel(job)

    def _run_tool(self, command: RunTool) -> None:
        tools = self.components.tools

        def call() -> None:
            self._post(ToolDone(command.response_id, command.call_id, tools.call(command.name, command.arguments)))

        self._submit(self.components.tool_pool, call)

    async def _tts_worker(self) -> None:
        synthesizer = self.components.synthesizer
        while True:
            command = await self._tts_queue.get()
            if command.response_id in self._cleared_tts:
                continue

            def produce(command: Synthesize = command) -> Iterator[Event]:
                try:
                    for pcm in synthesizer.synthesize(command.text):
                        yield TtsAudio(command.response_id, command.segment, pcm, synthesizer.sample_rate_hz)
                except Exception as exc:
                    yield TtsFailed(command.response_id, command.segment, f"{type(exc).__name__}: {exc}")
                    return
                yield TtsSegmentDone(command.response_id, command.segment)

            await self._stream("tts", command.response_id, produce())

    async def _asr_worker(self) -> None:
        """The TranscriptionScheduler's decodes, one at a time on the ASR thread."""
        recognizer = self.components.recognizer
        while True:
            await self._asr_turn.wait()
            self._asr_turn.clear()
            request = self._transcription(self.transcription.turn())
            while request is not None:
                decode = partial(recognizer.transcribe, request.audio, request.final)
                try:
                    text = await asyncio.wrap_future(self.components.asr.call(self.session_id, decode).future)
                except Exception as exc:
                    commands = self.transcription.failed(request, f"{type(exc).__name__}: {exc}")
                else:
                    commands = self.transcription.decoded(request, text)
                request = self._transcription(commands)

    def _transcription(self, commands: list[TranscriptionCommand]) -> Transcribe | None:
        """Carries out the scheduler's commands; returns the request to decode next, if any."""
        decode: Transcribe | None = None
        for command in commands:
            match command:
                case StartDecode(request=request):
                    decode = request
                case EmitPartial(utterance_id=utterance_id, text=text):
                    self.handle(TranscriptPartial(utterance_id, text))
                case EmitFinal(request=request, text=text):
                    estimate = self.affect.estimate(request.audio, text) if self.config.affect.enabled else None
                    affect = estimate.describe() if estimate is not None else None
                    self.handle(TranscriptFinal(request.utterance_id, text, affect))
                case PauseTranscript(utterance_id=utterance_id, voiced_until_s=voiced_until_s, text=text):
                    self._verdict(utterance_id, voiced_until_s, transcript_is_complete(text))
                case ReportFailure(detail=detail):
                    self._error("asr_failed", f"{self.components.recognizer.name}: {detail}")
                case Count(counter=counter):
                    self.counters[counter] += 1
        return decode

    async def _ticks(self) -> None:
        period = self.config.cortex.tick_ms / 1000
        while True:
            await asyncio.sleep(period)
            now = time.monotonic()
            self._listened(self.listener.idle(now))
            self.execute(self.controller.tick(now))

    # --- downstream ----------------------------------------------------------------------------------

    def _downstream(self, name: str, payload: Payload) -> None:
        if isinstance(payload, bytes):
            self.counters[f"{name}_unexpected_binary"] += 1
            return
        adapter = {"rosco": FROM_ROSCO, "behavior": FROM_BEHAVIOR, "bridge": FROM_BRIDGE}[name]
        try:
            message = parse(adapter, payload)
        except ProtocolError as exc:
            self.counters[f"{name}_malformed"] += 1
            log.warning("%s sent a message CORTEX cannot read: %s", name, exc)
            return
        if isinstance(message, ErrorMessage):
            self.counters[f"{name}_errors"] += 1
            log.warning("%s refused a message: %s %s", name, message.code, message.message)
            return
        if getattr(message, "session_id", None) != self.session_id:
            self.counters[f"{name}_other_session"] += 1
            return
        self.handle(message)

    def _link_state(self, link: Link) -> None:
        if not link.up:
            reason = f"{link.name} unreachable at {link.url} ({link.last_error}); speech goes on without it"
            self._error(f"{link.name}_unavailable", reason)

    def _error(self, code: str, message: str) -> None:
        self.counters[f"error_{code}"] += 1
        self.client.offer(encode(ErrorMessage(code=code, message=message, session_id=self.session_id)))


class SessionEnded(Exception):
    """The client said bye."""
