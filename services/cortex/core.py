"""CORTEX's decisions for one client connection (paper sections 3.2–3.3): events in, commands out.

Pure and synchronous; `now` is host-monotonic seconds, passed with every event. Policy:

- **Fast Interruption Gate.** While a response's audio plays and listening mode is off, user speech
  sustained for `interruption.threshold_ms` early-aborts the response: generation, synthesis and tools
  are cancelled, the client stops the response's audio, ROSCO and the behavior library stop, the bridge
  halts its motion. Audio keeps flowing to ASR. With `false_interruption: resume` the gate pauses the
  response instead (audio paused, motion held).
- **Turn arbitration** starts on each final transcript (or typed input), with the playback state *at
  the utterance's start*: an utterance that began over the robot's speech is judged as a barge-in
  even though the gate has stopped that speech since.
- **Decisions.** IGNORE does not admit the input. If the utterance early-aborted a response, a new
  response continues it word for word: the configured bridge phrase, then the interrupted text from the
  word that was playing on (`continuation.py`); the model writes only what it had not written yet. If the
  utterance paused the response, that response resumes where it stopped. REPLY and
  INTERRUPT_AND_REPLY stop whatever response is still active (a new turn always supersedes) and admit
  the turn under a fresh response_id.
- **Generation.** LLM text goes through the incremental cue parser; the cue opens the response's motion
  (`speak`: a ROSCO co-speech session fed with its TTS audio; any other cue: a validated behavior), the
  text goes to TTS sentence by sentence and never contains markup, through a loop guard that cuts a phrase
  or number repeated `loop_repeats` times (`repetition.py`). Tool calls run when their LLM round ends;
  their results enter the history and the model gets another round (up to `max_tool_rounds`).
- **What is said must answer.** A keyword-routed tool call (`tool_router.py`; an elliptical follow-up such
  as "And tomorrow?" repeats the last routed call, `follow_up.py`) is answered by the verbalizer's sentence
  of its result (`verbalizer.py`; `tools.result_speech`), a routed request without a required argument by a
  question for it, a request the robot cannot carry out ("Can you bring me …?") by the persona's honest line
  (`capability.py`). Otherwise a round's first sentence is held and judged (`screening.py`): after a tool
  result it must state the result's facts, else the verbalizer's sentence replaces it; asked about the last
  turn it must name what that turn named, else the turn is said back (`recall.py`); to a greeting, question
  or request it must not be a bare refusal, and to a greeting or a question about the robot's name or
  abilities it must mention them, else the persona's introduction answers a greeting or a question about
  the robot, and anything else gets one retry, then the persona's fallback.
- **Identity.** Every command carries its response_id; an event of any response other than the active
  one (of an aborted response above all) is dropped and counted in `counters["stale_<event>"]`, so
  nothing of an aborted response — audio, motion, behavior, tool effect — is emitted after its abort.
- **Lifecycle.** A response completes when its text is exhausted, all its segments are synthesized,
  and its audio has played (the client's `playback_done`, or the audio clock plus `playback_grace_ms`
  for a client without playback reports). Motion ends when ROSCO or the behavior library says so.
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass
from typing import Any

from mira_common.config import CueRoute, MiraConfig
from mira_common.protocol.behavior import BehaviorFinished, BehaviorPlay, BehaviorStop
from mira_common.protocol.bridge import (
    BridgeAbort,
    BridgeAck,
    BridgeEnd,
    BridgeOpen,
    BridgePause,
    BridgeResume,
    MotionKind,
)
from mira_common.protocol.client import (
    CueEvent,
    Decision,
    DecisionEvent,
    PlaybackDone,
    PlaybackProgress,
    ResponseEnd,
    ResponseStart,
    SessionEvent,
    TextDelta,
    ToolCall,
    TranscriptEvent,
    TtsEnd,
    TtsPause,
    TtsResume,
    TtsSegment,
    TtsStop,
    VadEvent,
    VadState,
)
from mira_common.protocol.rosco import CoSpeechAbort, CoSpeechAudioEnd, CoSpeechClock, CoSpeechClosed, CoSpeechOpen
from mira_common.tracing import EventName
from services.cortex.arbiter import TurnContext
from services.cortex.backchannels import Backchannels
from services.cortex.capability import cannot_do, uses_capability_guard
from services.cortex.capability import reply as capability_reply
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
from services.cortex.continuation import continuation_text, own_words, uses_prefix_continuation, without_bridge
from services.cortex.cue_prior import CuePrior, uses_cue_prior
from services.cortex.cues import CueDecision, CueParser, ParseEvent, TextChunk
from services.cortex.dialogue import ChatMessage, DialogueHistory, GenerationRequest, PromptBuilder, ToolCallRequest
from services.cortex.events import (
    Arbitrated,
    Event,
    LlmDelta,
    LlmDone,
    LlmFailed,
    LlmToolCall,
    SpeechContinues,
    SpeechEnded,
    SpeechStarted,
    ToolDone,
    TranscriptFinal,
    TranscriptPartial,
    TtsAudio,
    TtsFailed,
    TtsSegmentDone,
    UserText,
)
from services.cortex.gate import Approaching, GateEvent, InterruptionGate
from services.cortex.hold import HoldPhrases
from services.cortex.recall import recall
from services.cortex.refusal import answerable_act, is_bare_refusal, mentions, uses_refusal_guard
from services.cortex.repetition import RepetitionGuard
from services.cortex.response import Response, Segment, Status
from services.cortex.screening import Answers, Recalls, Screen, StatesFacts, passes
from services.cortex.sentences import SentenceSplitter
from services.cortex.story import asks_for_story
from services.cortex.tool_router import Call, Missing, ToolRouter
from services.cortex.verbalizer import ask, combine, speaks_tool_results, timer_done, verbalize

STOP_RULE = "stop_command"  # the arbiter's rule for an explicit "stop": abort, no reply
CANNED_ACTS = ("greeting", "name", "abilities", "self")  # a reply that misses these: the persona's introduction
KEPT_RESPONSES = 16  # finished responses remembered, to close their motion and recognise their stragglers


@dataclass
class Utterance:
    id: int
    during_playback: bool  # the robot was speaking when it began
    robot_utterance: str
    ended_at: float | None = None
    interrupted: int | None = None  # the response the gate aborted (or paused) during this utterance
    transcript: str = ""
    affect: str | None = None
    partial: str = ""  # its latest partial transcript
    gate_waiting_since: float | None = None  # the gate fired and waits for words (interruption.confirm_with_words)
    gate_sustained_ms: float = 0.0


@dataclass(frozen=True)
class Timer:
    due: float
    label: str
    seconds: float


class InteractionController:
    def __init__(
        self,
        session_id: str,
        config: MiraConfig,
        tools: tuple[dict[str, Any], ...] = (),
        client_reports_playback: bool = False,
        router: ToolRouter | None = None,
        playout_delay_ms: float | None = None,
        robot: str | None = None,
    ) -> None:
        self.session_id = session_id
        self.robot = robot  # the robot this session moves, by name: ROSCO and behavior send its motion there
        self.config = config
        self.tools = tools  # JSON schemas offered to the dialogue model
        self.router = router  # keyword tool routing, for a model that cannot call tools
        self.speaks_tool_results = speaks_tool_results(config.tools, router is not None)  # not the model
        self.refusal_guard = uses_refusal_guard(config)
        self.prefix_continuation = uses_prefix_continuation(config)
        self.capability_guard = uses_capability_guard(config)
        self.cue_prior = CuePrior(config.cues) if uses_cue_prior(config) else None
        self.client_reports_playback = client_reports_playback
        # When the client plays a response's first audio after it arrives (its hello says, else the config's).
        self.playout_delay_s = (
            playout_delay_ms if playout_delay_ms is not None else config.dialogue.playout_delay_ms
        ) / 1000
        interruption = config.interruption
        lead_s = interruption.words_lead_ms / 1000 if interruption.confirm_with_words else 0.0
        self.gate = InterruptionGate(interruption.threshold_ms / 1000, lead_s)
        self.holds = HoldPhrases(config.arbiter)
        self.backchannels = Backchannels(config.arbiter)
        self.prompts = PromptBuilder(config.dialogue, config.cues.names())
        self.history = DialogueHistory(config.dialogue.history_turns)
        self.response: Response | None = None  # the newest response
        self.responses: dict[int, Response] = {}
        self.utterances: dict[int, Utterance] = {}
        self.timers: list[Timer] = []
        self.counters: Counter[str] = Counter()
        self._last_response_id = 0
        self._speaking: int | None = None  # the utterance VAD is in
        self._gate_playback = False
        self._last_robot_text = ""
        self._asked: Missing | None = None  # the tool argument the robot's last reply asked for
        self._last_call: Call | None = None  # the call the last turn was routed to, for a follow-up ("And tomorrow?")
        self._prefilled: GenerationRequest | None = None  # the prompt last sent to warm the model's cache

    # --- entry points ------------------------------------------------------------------------

    def open(self) -> list[Command]:
        """The session began: the dialogue model takes in the system prompt before the first turn needs it."""
        return self._prefill(self._request())

    def handle(self, event: Event, now: float) -> list[Command]:
        commands = self._dispatch(event, now)
        return commands + self._sync_gate(now)

    def tick(self, now: float) -> list[Command]:
        """Time-driven decisions: missing final transcripts, estimated playback end, due timers."""
        commands: list[Command] = []
        timeout = self.config.interruption.final_transcript_timeout_ms / 1000
        for utterance in list(self.utterances.values()):
            ended = utterance.ended_at
            if utterance.interrupted is not None and ended is not None and now - ended >= timeout:
                self.counters["final_transcript_timeout"] += 1  # no transcript: treated as IGNORE
                del self.utterances[utterance.id]
                commands += self._ignored(utterance, now)
        response = self.response
        if response is not None and not self.client_reports_playback and response.audio_start is not None:
            grace = self.config.dialogue.playback_grace_ms / 1000
            played_out = now >= response.audio_start + response.audio_sent_s + grace
            if response.tts_done and response.paused_at is None and not response.playback_done and played_out:
                response.playback_done = True
                commands += self._maybe_complete(response, now)
        if self.timers and (self.response is None or not self.response.active):
            due = [timer for timer in self.timers if timer.due <= now]
            if due:
                self.timers.remove(due[0])
                commands += self._timer_done(due[0], now)
        return commands + self._sync_gate(now)

    def close(self, now: float) -> list[Command]:
        """The client left: stop the active response (above all its motion) and let any held behavior go."""
        response = self.response
        if response is not None and response.active:
            return self._abort(response, now, "client left")
        return self._release_hold(now)

    @property
    def playback_active(self) -> bool:
        response = self.response
        return (
            response is not None
            and response.active
            and response.has_audio
            and not response.playback_done
            and response.paused_at is None
        )

    def _dispatch(self, event: Event, now: float) -> list[Command]:
        match event:
            case SpeechStarted():
                return self._on_speech_started(event, now)
            case SpeechContinues():
                return self._on_gate(self.gate.on_speech(event.voiced_ms / 1e3, now), now)
            case SpeechEnded():
                return self._on_speech_ended(event, now)
            case TranscriptPartial():
                shown = self._client(TranscriptEvent, utterance_id=event.utterance_id, text=event.text, final=False)
                return [shown, *self._on_partial(event, now)]
            case TranscriptFinal():
                return self._on_final(event.utterance_id, event.text, event.affect, now, spoken=True)
            case UserText():
                return self._on_final(event.utterance_id, event.text, None, now, spoken=False)
            case Arbitrated():
                return self._on_decision(event, now)
            case LlmDelta():
                return self._on_llm_delta(event, now)
            case LlmToolCall():
                return self._on_tool_call(event)
            case LlmDone():
                return self._on_llm_done(event, now)
            case LlmFailed():
                return self._on_llm_failed(event, now)
            case ToolDone():
                return self._on_tool_done(event, now)
            case TtsAudio():
                return self._on_tts_audio(event, now)
            case TtsSegmentDone() | TtsFailed():
                return self._on_segment_done(event, now)
            case PlaybackProgress() | PlaybackDone():
                return self._on_playback(event, now)
            case CoSpeechClosed() | BehaviorFinished():
                return self._on_motion_closed(event, now)
            case _:
                return self._on_downstream(event)

    # --- voice activity, the gate and transcripts ------------------------------------------------

    def _on_speech_started(self, event: SpeechStarted, now: float) -> list[Command]:
        self._speaking = event.utterance_id
        during = self.playback_active or self._paused is not None
        self.utterances[event.utterance_id] = Utterance(event.utterance_id, during, self._robot_utterance())
        commands: list[Command] = [
            self._trace(EventName.SPEECH_STARTED, now, utterance_id=event.utterance_id, during_playback=during),
            self._client(VadEvent, state=VadState.SPEECH_STARTED, at_ms=event.audio_ms),
        ]
        if not self._busy():
            commands += self._prefill(self._request())  # while the person speaks: the conversation so far
        return commands + self._on_gate(self.gate.on_speech_start(event.voiced_ms / 1e3, now), now)

    def _on_speech_ended(self, event: SpeechEnded, now: float) -> list[Command]:
        self.gate.on_speech_end()
        self._speaking = None
        utterance = self.utterances.get(event.utterance_id)
        if utterance is not None:
            utterance.ended_at = now
        return [
            self._trace(EventName.SPEECH_END, now, utterance_id=event.utterance_id),
            self._client(VadEvent, state=VadState.SPEECH_ENDED, at_ms=event.audio_ms),
        ]

    def _on_gate(self, event: GateEvent | None, now: float) -> list[Command]:
        response = self.response
        if event is None or response is None or not response.active:
            return []
        utterance = self.utterances.get(self._speaking) if self._speaking is not None else None
        confirm = self.config.interruption.confirm_with_words
        if isinstance(event, Approaching):
            # Decoded now, the words are in when the gate fires: a stop waits for no decode of its own.
            if confirm and utterance is not None and self.backchannels.says_nothing(utterance.partial):
                self.counters["gate_words_decoded_ahead"] += 1
                return [TranscribeNow(utterance.id)]
            return []
        sustained_ms = round(event.sustained_s * 1e3, 1)
        if confirm and utterance is not None:
            if not self.backchannels.says_nothing(utterance.partial):
                return self._interrupt(response, utterance, now, "early barge-in", sustained_ms=sustained_ms)
            # A filler or backchannel lasts the gate's 450 ms too ("Mhm.", "Okay."): its words decide.
            utterance.gate_waiting_since, utterance.gate_sustained_ms = now, sustained_ms
            self.counters["gate_waits_for_words"] += 1
            return [TranscribeNow(utterance.id)]
        return self._interrupt(response, utterance, now, "early barge-in", sustained_ms=sustained_ms)

    def _on_partial(self, event: TranscriptPartial, now: float) -> list[Command]:
        """To an idle robot, the turn so far is prefilled; a stop or hold phrase heard while the robot speaks
        stops it now, before the turn ends (hold.py), and so do words other than backchannels once the gate
        waits for them."""
        response, utterance = self.response, self.utterances.get(event.utterance_id)
        if utterance is not None:
            utterance.partial = event.text
        if utterance is not None and not utterance.during_playback and not self._busy():
            base = self._request()
            turn = ChatMessage("user", event.text)
            return self._prefill(GenerationRequest((*base.messages, turn), base.tools, cues=base.cues))
        if response is None or utterance is None or utterance.interrupted is not None or not self.playback_active:
            return []
        held = self.holds.heard(event.text)
        if held is not None:
            self.counters["stopped_on_partial"] += 1
            return self._interrupt(response, utterance, now, f"'{held}' heard", phrase=held)
        if utterance.gate_waiting_since is None:
            return []
        if self.backchannels.says_nothing(event.text):
            self.counters["gate_kept_on_no_words"] += 1
            return []
        waited_ms = round((now - utterance.gate_waiting_since) * 1e3, 1)
        return self._interrupt(
            response, utterance, now, "early barge-in", sustained_ms=utterance.gate_sustained_ms, words_ms=waited_ms
        )

    def _interrupt(
        self, response: Response, utterance: Utterance | None, now: float, reason: str, **attrs: Any
    ) -> list[Command]:
        """The user cut in: the response stops (or pauses) until the utterance's arbitration says what follows."""
        if utterance is not None:
            utterance.interrupted = response.id
        pause = self.config.interruption.false_interruption == "resume"
        attrs["action"] = "pause" if pause else "abort"
        commands: list[Command] = [self._trace(EventName.EARLY_BARGE_IN_ABORT, now, response.id, **attrs)]
        if pause:
            return commands + self._pause(response, now)
        return commands + self._abort(response, now, reason)

    def _on_final(self, utterance_id: int, text: str, affect: str | None, now: float, spoken: bool) -> list[Command]:
        utterance = self.utterances.setdefault(
            utterance_id, Utterance(utterance_id, self.playback_active, self._robot_utterance())
        )
        utterance.transcript, utterance.affect = text, affect
        commands: list[Command] = [self._trace(EventName.USER_TURN, now, utterance_id=utterance_id, typed=not spoken)]
        if spoken:
            commands.append(self._client(TranscriptEvent, utterance_id=utterance_id, text=text, final=True))
        context = TurnContext(
            transcript=text,
            playback_active=utterance.during_playback or self.playback_active,
            robot_utterance=utterance.robot_utterance,
            robot_played=self._played_recently(now),
            history=self.history.recent_turns(self.config.dialogue.arbiter_history_turns),
            affect=affect,
        )
        return [*commands, Arbitrate(utterance_id, context)]

    def _on_decision(self, event: Arbitrated, now: float) -> list[Command]:
        result = event.result
        utterance = self.utterances.pop(event.utterance_id, None)
        commands: list[Command] = [
            self._client(
                DecisionEvent,
                utterance_id=event.utterance_id,
                decision=result.decision,
                basis=result.basis,
                rule=result.rule,
                reason=result.reason,
            ),
            self._trace(
                EventName.DECISION,
                now,
                utterance_id=event.utterance_id,
                decision=result.decision.value,
                basis=result.basis,
                rule=result.rule,
                latency_ms=round(result.latency_ms, 3),
            ),
        ]
        if utterance is None:
            self.counters["decision_unknown_utterance"] += 1
            return commands
        if result.decision is Decision.IGNORE:
            return commands + self._ignored(utterance, now)
        if result.rule == STOP_RULE:
            return commands + self._stopped(utterance, now)
        return commands + self._admit(utterance, result.reason, now)

    def _ignored(self, utterance: Utterance, now: float) -> list[Command]:
        """Not a turn. Undo the gate's false alarm: resume a paused response, or continue an aborted one."""
        response = self.response
        if utterance.interrupted is None or response is None or response.id != utterance.interrupted:
            return []  # nothing was interrupted, or a newer response has begun since
        if response.paused_at is not None:
            return self._resume(response, now)
        if response.status is Status.ABORTED:
            return self._continue(response, now)
        return []

    def _stopped(self, utterance: Utterance, now: float) -> list[Command]:
        """A stop command: speech and motion stop and the robot stays quiet; the words stay in the history."""
        return self._take_turn(utterance, now, "stop command")

    def _take_turn(self, utterance: Utterance, now: float, reason: str) -> list[Command]:
        """The user's turn ends any response still running and enters the history."""
        self._asked = None  # a question of the robot's is answered by this turn or not at all
        self._last_call = None  # and a follow-up leans on the turn right before it only
        running = self.response is not None and self.response.active
        commands = self._abort(self.response, now, reason) if self.response is not None and running else []
        self.history.add(ChatMessage("user", utterance.transcript, affect=utterance.affect))
        return commands

    def _admit(self, utterance: Utterance, reason: str, now: float) -> list[Command]:
        asked, previous = self._asked, self._last_call  # taking the turn forgets them
        earlier = tuple(self.history.messages)
        commands = self._take_turn(utterance, now, f"superseded by a new turn ({reason})")
        text = utterance.transcript
        routed = self.router.route(text, asked, previous) if self.router is not None else None
        capabilities = self.config.dialogue.capabilities
        inability = cannot_do(text, capabilities) if routed is None and self.capability_guard else None
        cues = self.cue_prior.allowed(text) if self.cue_prior is not None else ()
        request = self._request(cues=cues, opening=self.config.dialogue.story_opening if asks_for_story(text) else "")
        generate = routed is None and inability is None
        commands += self._start_response(now, request, utterance_id=utterance.id, generate=generate)
        response = self.response
        assert response is not None
        if inability is not None:
            # The controller declines, not the model: asked for a glass of water, the 135M model said "I've
            # brought you a glass of water.", and a robot must never claim what it cannot do.
            self.counters["cannot_do"] += 1
            self.counters[f"cannot_do_{inability.kind}"] += 1
            commands += self._say(response, capability_reply(inability, capabilities), now)
            return commands + self._finish_text(response, now)
        if routed is None:
            response.screen = self._screen(text, earlier)
            return commands
        if isinstance(routed, Missing):
            # The controller asks, not the model: asked to find out how long, the 135M model said "Three.".
            self._asked = routed
            self.counters["tool_arguments_asked"] += 1
            commands += self._say(response, ask(routed.name, routed.argument), now)
            return commands + self._finish_text(response, now)
        call = ToolCallRequest(f"routed-{response.id}", routed.name, routed.arguments)
        self.counters["tool_calls_routed"] += 1
        self._last_call = routed
        response.round_tool_calls.append(call)
        announce = self._client(ToolCall, response.id, name=call.name, arguments=call.arguments)
        return [*commands, announce, *self._run_round_tools(response)]

    def _screen(self, text: str, earlier: tuple[ChatMessage, ...]) -> Screen | None:
        """What the first sentence of the model's reply to `text` must pass (`earlier`: the history before it)."""
        if not self.refusal_guard:
            return None
        recalled = recall(text, earlier, self.config.dialogue, self.config.arbiter.robot_name)
        if recalled is not None:
            return Recalls(recalled)
        act = answerable_act(text)
        return Answers(act, mentions(act, self.config)) if act is not None else None

    # --- responses ------------------------------------------------------------------------------

    def _busy(self) -> bool:
        """A response is under way (its model, or its speech): a prefill now would only get in its way."""
        return self.response is not None and self.response.active

    def _prefill(self, request: GenerationRequest) -> list[Command]:
        if request == self._prefilled:
            return []
        self._prefilled = request
        return [Prefill(request)]

    def _request(
        self,
        note: str | None = None,
        continuation: bool = False,
        cues: tuple[str, ...] = (),
        opening: str = "",
        prefix: str = "",
    ) -> GenerationRequest:
        return self.prompts.build(
            self.history, self.tools, note=note, continuation=continuation, cues=cues, opening=opening, prefix=prefix
        )

    def _start_response(
        self,
        now: float,
        request: GenerationRequest,
        utterance_id: int | None = None,
        continuation_of: int | None = None,
        generate: bool = True,
    ) -> list[Command]:
        """The next response (response_id + 1) begins.

        `generate=False` when a routed tool call runs before the model's first round, or when a continuation
        leaves the model nothing to write.
        """
        commands = self._release_hold(now)
        self._last_response_id += 1
        cues = self.config.cues
        response = Response(
            id=self._last_response_id,
            parser=CueParser(cues.names(), cues.fallback_nonempty, cues.fallback_empty),
            splitter=SentenceSplitter(self.config.dialogue.sentence_max_chars, self.config.dialogue.first_piece_words),
            utterance_id=utterance_id,
            continuation_of=continuation_of,
            request=request,
            guard=self._guard(),
        )
        self.response = response
        self.responses[response.id] = response
        for old in sorted(self.responses)[:-KEPT_RESPONSES]:
            del self.responses[old]
        return [
            *commands,
            self._client(ResponseStart, response.id, continuation=continuation_of is not None),
            self._trace(
                EventName.RESPONSE_START, now, response.id, utterance_id=utterance_id, continuation_of=continuation_of
            ),
            *([Generate(response.id, request)] if generate else []),
        ]

    def _timer_done(self, timer: Timer, now: float) -> list[Command]:
        """A timer went off: the robot says so (in the verbalizer's words when it speaks tool results)."""
        if not self.speaks_tool_results:
            return self._start_response(now, self._request(note=self.prompts.timer_note(timer.label)))
        commands = self._start_response(now, self._request(), generate=False)
        response = self.response
        assert response is not None
        commands += self._say(response, timer_done(timer.label, timer.seconds), now)
        return commands + self._finish_text(response, now)

    def _release_hold(self, now: float) -> list[Command]:
        """A finished response whose behavior still holds (listen) lets go when the next one begins."""
        previous = self.response
        if previous is None or previous.active or previous.status is Status.ABORTED:
            return []
        if previous.route is CueRoute.BEHAVIOR and previous.motion_open and not previous.motion_ended:
            return [ToBehavior(self._scoped(BehaviorStop, previous.id))]
        return []

    def _continue(self, aborted: Response, now: float) -> list[Command]:
        """The aborted response goes on under a fresh response_id and its cue: the bridge phrase, then its own
        remainder word for word; the model is asked only for what comes after, when it had not finished."""
        saved, cue, bridge = aborted.saved_context, aborted.cue, self.config.dialogue.continuation_bridge
        if saved is None or cue is None:
            return []  # nothing was said
        nested = aborted.continuation_of is not None
        remainder = without_bridge(saved.heard, saved.remainder, bridge) if nested else saved.remainder
        if not remainder and saved.generation_done:
            return []  # it had said everything: nothing to continue
        self.counters["continuations"] += 1
        # The reply as the model wrote it, up to where it was cut off: the words before this response's own,
        # what was heard of its own, and the remainder.
        earlier = " ".join(t for t in (aborted.resumes, own_words(saved.heard, bridge) if nested else saved.heard) if t)
        if self.prefix_continuation:
            prefix = " ".join(t for t in (earlier, remainder) if t)
            request = self._request(continuation=True, cues=(cue.cue,), prefix=prefix)
        else:
            note = self.prompts.continuation_note(saved.heard, remainder)
            request = self._request(note=note, continuation=True, cues=(cue.cue,))
        generate = not saved.generation_done
        commands = self._start_response(now, request, continuation_of=aborted.id, generate=generate)
        response = self.response
        assert response is not None
        response.resumes = earlier
        response.parser.resume(cue, lead="" if self.prefix_continuation else " ")
        commands += self._route(response, cue, now)  # motion re-opens for the new response_id
        text = continuation_text(bridge, remainder)
        commands += self._parsed(response, [TextChunk(text)], now)
        return commands if generate else commands + self._finish_text(response, now)

    def _abort(self, response: Response, now: float, reason: str) -> list[Command]:
        response_id = response.id
        saved = response.resumption(
            response.playhead_s(now), self.config.dialogue.continuation_resume, response.status is not Status.GENERATING
        )
        response.saved_context = saved
        response.status = Status.ABORTED
        response.held_audio.clear()
        commands: list[Command] = [CancelGeneration(response_id), ClearTts(response_id)]
        commands += [CancelTool(response_id, call_id) for call_id in response.pending_tools]
        for call_id in response.pending_tools:
            # The call in the history keeps an answer: a chat endpoint refuses a tool call left without one.
            self.history.add(ChatMessage("tool", json.dumps({"error": "cancelled"}), tool_call_id=call_id))
        response.pending_tools.clear()
        if response.has_audio:
            commands.append(self._client(TtsStop, response_id))
        if response.route is CueRoute.ROSCO:
            commands.append(ToRosco(self._scoped(CoSpeechAbort, response_id)))
        elif response.route is CueRoute.BEHAVIOR:
            commands.append(ToBehavior(self._scoped(BehaviorStop, response_id)))
        commands += [
            # also invalidates a response whose motion has not opened yet
            ToBridge(self._scoped(BridgeAbort, response_id)),
            self._trace(EventName.ABORT_CMD_SENT, now, response_id, reason=reason),
            self._client(ResponseEnd, response_id, status="aborted", reason=reason),
            self._trace(
                EventName.RESPONSE_END, now, response_id, status="aborted", spoken_words=len(saved.heard.split())
            ),
        ]
        if saved.heard:
            self.history.add(ChatMessage("assistant", saved.heard, interrupted=True, cue=self._cue(response)))
        self._last_robot_text = saved.heard
        return commands

    def _pause(self, response: Response, now: float) -> list[Command]:
        response.paused_at = now
        commands: list[Command] = []
        if response.has_audio:
            commands.append(self._client(TtsPause, response.id))
        if response.motion_open:
            commands.append(ToBridge(self._scoped(BridgePause, response.id)))
        return [
            *commands,
            self._trace(EventName.ABORT_CMD_SENT, now, response.id, reason="early barge-in", action="pause"),
        ]

    def _resume(self, response: Response, now: float) -> list[Command]:
        assert response.paused_at is not None
        paused_s = now - response.paused_at
        response.paused_at = None
        commands: list[Command] = []
        if response.has_audio:
            commands.append(self._client(TtsResume, response.id))
        if response.motion_open:
            commands.append(ToBridge(self._scoped(BridgeResume, response.id)))
        if response.audio_start is not None:
            response.audio_start += paused_s  # the audio clock stood still while paused
            response.reported_starts.clear()  # reports from before the pause imply the old start
            commands += self._clock(response, now)
        commands.append(self._trace(EventName.RESPONSE_RESUMED, now, response.id, paused_ms=round(paused_s * 1e3, 1)))
        held, response.held_audio = response.held_audio, []
        for audio in held:
            commands += self._send_audio(response, audio, now)
        return commands + self._audio_end(response) + self._maybe_complete(response, now)

    def _maybe_complete(self, response: Response, now: float) -> list[Command]:
        if not response.active or not response.tts_done:
            return []
        if response.has_audio and not response.playback_done:
            return []
        response.status = Status.FAILED if response.failure else Status.COMPLETED
        status = "failed" if response.failure else "completed"
        new_text = " ".join(s.text for s in response.segments[response.recorded_segments :])
        if new_text:
            self.history.add(ChatMessage("assistant", new_text, cue=self._cue(response)))
        self._last_robot_text = response.text
        return [
            self._client(ResponseEnd, response.id, status=status, reason=response.failure),
            self._trace(EventName.RESPONSE_END, now, response.id, status=status),
        ]

    # --- the dialogue model ----------------------------------------------------------------------

    def _on_llm_delta(self, event: LlmDelta, now: float) -> list[Command]:
        response = self._generating(event.response_id, "llm_delta")
        if response is None:
            return []
        commands: list[Command] = []
        if not response.first_token:
            response.first_token = True
            commands.append(self._trace(EventName.LLM_FIRST_TOKEN, now, response.id))
        return commands + self._parsed(response, response.parser.feed(event.text), now)

    def _parsed(self, response: Response, events: list[ParseEvent], now: float) -> list[Command]:
        commands: list[Command] = []
        for parsed in events:
            if isinstance(parsed, CueDecision):
                commands += self._route(response, parsed, now)
            elif parsed.text:
                commands += self._text(response, parsed.text, now)
        return commands

    def _text(self, response: Response, text: str, now: float) -> list[Command]:
        """Model text on its way to TTS: through the loop guard, into sentences, the first one screened."""
        if response.muted:
            return []
        guard = response.guard
        was_looped = guard is not None and guard.looped
        kept = guard.feed(text) if guard is not None else text
        commands = self._show(response, kept) + self._sentences(response, response.splitter.feed(kept), now)
        looped = guard is not None and guard.looped
        if looped and not was_looped:
            self.counters["repetition_cut"] += 1
        done_early = looped or (response.muted and response.retry_note is None)
        if done_early and response.status is Status.GENERATING:
            # Nothing more of this round will be spoken: stop the model, say what is kept.
            return [*commands, CancelGeneration(response.id), *self._finish_text(response, now)]
        return commands

    def _show(self, response: Response, text: str) -> list[Command]:
        """The client sees model text as it streams; while the first sentence is screened, once it has passed."""
        if not text:
            return []
        if response.screen is not None:
            response.held_text += text
            return []
        return [self._client(TextDelta, response.id, text=text)]

    def _sentences(self, response: Response, sentences: list[str], now: float, final: bool = False) -> list[Command]:
        """Pieces go to TTS; a pending screen judges the first (at the round's end: whatever there is).

        A first piece cut before its sentence ended (sentences.py) is spoken at once if it passes the screen on
        its own; if not, it is held and the whole sentence is judged when it is complete."""
        screen = response.screen
        if screen is None or not (sentences or final):
            return self._synthesize(response, sentences)
        if response.held_piece:
            sentences = [" ".join([response.held_piece, *sentences[:1]]), *sentences[1:]]
            response.held_piece = ""
        elif self._hold_piece(response, screen, sentences, final):
            return []
        response.screen = None
        held, response.held_text = response.held_text, ""
        first = sentences[0] if sentences else ""
        if not passes(screen, first):
            return self._replace(response, screen, first, now)
        shown = [self._client(TextDelta, response.id, text=held)] if held else []
        return shown + self._synthesize(response, sentences)

    @staticmethod
    def _hold_piece(response: Response, screen: Screen, pieces: list[str], final: bool) -> bool:
        """Hold a first piece that ends before its sentence and fails the screen on its own words."""
        partial = response.splitter.first_is_partial and len(pieces) == 1 and not final
        if partial and not passes(screen, pieces[0]):
            response.held_piece = pieces[0]
            return True
        return False

    def _replace(self, response: Response, screen: Screen, sentence: str, now: float) -> list[Command]:
        """The round's first sentence failed its screen: neither it nor the rest of the round is spoken."""
        response.muted = True
        response.splitter.flush()
        match screen:
            case StatesFacts(statement):
                self.counters["tool_result_verbalized"] += 1
                return self._say(response, statement.sentence, now)
            case Recalls(recollection):
                self.counters["recall_said_back"] += 1
                return self._say(response, recollection.statement.sentence, now)
            case Answers(act, needed, retried):
                bare = is_bare_refusal(sentence)
                self.counters["bare_refusals" if bare else f"unanswered_{act}"] += 1
                if act in CANNED_ACTS:
                    # The persona's own introduction greets, names the robot and says what it can do; a retry
                    # would only cost a round.
                    self.counters["bare_refusal_introduction" if bare else "introductions"] += 1
                    return self._say(response, self.config.dialogue.introduction, now)
                if retried or response.status is not Status.GENERATING:
                    self.counters["bare_refusal_fallback"] += 1
                    return self._say(response, self.config.dialogue.refusal_reply, now)
                # One retry, when the round ends: its text is dropped until then (no cancel, so no straggler
                # of this round can be taken for the next one's).
                self.counters["bare_refusal_retries"] += 1
                response.retry_note = self.config.dialogue.refusal_instruction
                response.screen = Answers(act, needed, retried=True)
                return []

    def _say(self, response: Response, text: str, now: float) -> list[Command]:
        """Words the controller speaks itself: a tool's result, a question for a missing argument, a persona line."""
        commands: list[Command] = []
        if response.parser.decision is None:
            cue = (response.request.cues or (self.config.cues.fallback_nonempty,))[0]
            commands += self._parsed(response, response.parser.feed(f"<motion:{cue}> "), now)
        shown = f" {text}" if response.segments else text
        first_words = 0 if response.segments else self.config.dialogue.first_piece_words
        splitter = SentenceSplitter(self.config.dialogue.sentence_max_chars, first_words)
        commands.append(self._client(TextDelta, response.id, text=shown))
        return commands + self._synthesize(response, splitter.feed(text) + splitter.flush())

    def _guard(self) -> RepetitionGuard:
        return RepetitionGuard(self.config.dialogue.loop_repeats, self.config.dialogue.loop_max_words)

    def _new_round(self, response: Response) -> None:
        """Another LLM round of the response: its text starts unmuted, with a fresh loop guard."""
        response.muted, response.held_text, response.guard = False, "", self._guard()

    def _route(self, response: Response, decision: CueDecision, now: float) -> list[Command]:
        route = self.config.cues.route(decision.cue)
        response.cue, response.route = decision, route
        response.listening = decision.cue in self.config.dialogue.listening_cues
        response.motion_open = True
        response_id = response.id
        if route is CueRoute.ROSCO:
            kind, start = (
                MotionKind.SPEAK,
                ToRosco(
                    self._scoped(
                        CoSpeechOpen, response_id, sample_rate_hz=self.config.audio.sample_rate_hz, robot=self.robot
                    )
                ),
            )
        else:
            play = self._scoped(BehaviorPlay, response_id, cue=decision.cue, robot=self.robot)
            kind, start = MotionKind.BEHAVIOR, ToBehavior(play)
        return [
            self._client(CueEvent, response_id, cue=decision.cue, route=route.value, fallback=decision.fallback),
            self._trace(
                EventName.CUE_PARSED,
                now,
                response_id,
                cue=decision.cue,
                fallback=decision.fallback,
                reason=decision.reason,
            ),
            ToBridge(self._scoped(BridgeOpen, response_id, kind=kind)),
            start,
        ]

    def _synthesize(self, response: Response, sentences: list[str]) -> list[Command]:
        commands: list[Command] = []
        for sentence in sentences:
            segment = Segment(len(response.segments), sentence)
            response.segments.append(segment)
            commands.append(Synthesize(response.id, segment.index, sentence))
        return commands

    def _on_tool_call(self, event: LlmToolCall) -> list[Command]:
        response = self._generating(event.response_id, "tool_call")
        if response is None:
            return []  # a call of an aborted response never runs
        response.round_tool_calls.append(ToolCallRequest(event.call_id, event.name, event.arguments))
        return [self._client(ToolCall, response.id, name=event.name, arguments=event.arguments)]

    def _on_llm_done(self, event: LlmDone, now: float) -> list[Command]:
        response = self._generating(event.response_id, "llm_done")
        if response is None:
            return []
        if not response.round_tool_calls:
            commands = self._drain(response, now)
            if response.retry_note is not None:
                return commands + self._retry(response)
            return commands + self._finish_text(response, now)
        if response.rounds >= self.config.dialogue.max_tool_rounds:
            response.round_tool_calls = []
            self.counters["tool_rounds_exhausted"] += 1
            return self._finish_text(response, now)
        return self._run_round_tools(response)

    def _run_round_tools(self, response: Response) -> list[Command]:
        calls, response.round_tool_calls = response.round_tool_calls, []
        # One assistant message with the round's words and calls, as chat-completions expects.
        round_text = " ".join(s.text for s in response.segments[response.recorded_segments :])
        response.recorded_segments = len(response.segments)
        self.history.add(ChatMessage("assistant", round_text, tool_calls=tuple(calls)))
        response.pending_tools = {call.call_id: call for call in calls}
        return [RunTool(response.id, call.call_id, call.name, call.arguments) for call in calls]

    def _on_tool_done(self, event: ToolDone, now: float) -> list[Command]:
        response = self._current(event.response_id, "tool_result")
        call = response.pending_tools.pop(event.call_id, None) if response is not None else None
        if response is None or call is None:
            if response is not None:
                self.counters["unknown_tool_result"] += 1
            return []  # the result of a cancelled call is never acted on
        self.history.add(ChatMessage("tool", json.dumps(event.result), tool_call_id=call.call_id))
        response.round_results.append((call, event.result))
        if call.name == "set_timer" and "error" not in event.result:
            seconds = float(event.result["seconds"])
            self.timers.append(Timer(now + seconds, str(event.result.get("timer", "timer")), seconds))
        commands: list[Command] = [
            self._client(ToolCall, response.id, name=call.name, arguments=call.arguments, result=event.result)
        ]
        if response.pending_tools:
            return commands
        statement = combine(verbalize(c.name, c.arguments, result) for c, result in response.round_results)
        response.round_results = []
        if self.speaks_tool_results:
            # The verbalizer's sentence is the answer and the model adds nothing: the 135M model contradicted
            # results it was given ("I'm sorry, no." after the weather, a date for the time, number loops), and
            # any follow-up it wrote could do the same. The person hears the facts at once, with no LLM latency.
            self.counters["tool_results_verbalized"] += 1
            return [*commands, *self._say(response, statement.sentence, now), *self._finish_text(response, now)]
        # A model that can read the result words it; its first sentence must state the facts (screening.py).
        response.rounds += 1
        self._new_round(response)
        response.screen = StatesFacts(statement)
        request = self._request(continuation=response.request.continuation, cues=response.request.cues)
        return [*commands, Generate(response.id, request)]

    def _retry(self, response: Response) -> list[Command]:
        """The round after a bare refusal: the same turn, with the refusal instruction as a closing note."""
        note, response.retry_note = response.retry_note, None
        self._new_round(response)
        request = self._request(note=note, cues=response.request.cues, opening=response.request.opening)
        return [Generate(response.id, request)]

    def _on_llm_failed(self, event: LlmFailed, now: float) -> list[Command]:
        response = self._generating(event.response_id, "llm_failed")
        if response is None:
            return []
        self.counters["llm_failed"] += 1
        response.failure = event.reason
        commands: list[Command] = [self._trace("llm_failed", now, response.id, reason=event.reason)]
        if response.cue is None and not response.segments:
            # Nothing said yet: the robot apologises rather than going silent (the persona's words, not screened).
            response.screen, response.held_text = None, ""
            commands += self._parsed(response, response.parser.feed(self.config.dialogue.failure_reply), now)
        return commands + self._finish_text(response, now)

    def _drain(self, response: Response, now: float) -> list[Command]:
        """The end of a round's text: what the parser, the loop guard and the splitter still hold (screened)."""
        commands = self._parsed(response, response.parser.finish(), now)
        if response.muted:
            return commands
        rest = response.guard.finish() if response.guard is not None else ""
        commands += self._show(response, rest)
        sentences = response.splitter.feed(rest) + response.splitter.flush()
        return commands + self._sentences(response, sentences, now, final=True)

    def _finish_text(self, response: Response, now: float) -> list[Command]:
        response.status = Status.SPEAKING  # first: what is drained now can no longer start another round
        commands = self._drain(response, now)
        return commands + self._audio_end(response) + self._maybe_complete(response, now)

    # --- speech synthesis and playback -------------------------------------------------------------

    def _on_tts_audio(self, event: TtsAudio, now: float) -> list[Command]:
        response = self._current(event.response_id, "tts_audio")
        if response is None or not 0 <= event.segment < len(response.segments):
            return []
        if response.paused_at is not None:
            response.held_audio.append(event)
            return []
        return self._send_audio(response, event, now)

    def _send_audio(self, response: Response, audio: TtsAudio, now: float) -> list[Command]:
        commands: list[Command] = []
        if not response.has_audio:
            response.audio_start = now + self.playout_delay_s
            commands.append(self._trace(EventName.TTS_FIRST_AUDIO, now, response.id))
            commands += self._clock(response, now)
        seq = response.audio_seq
        assert response.audio_start is not None
        plays_at = response.audio_start + response.audio_sent_s
        segment = response.segments[audio.segment]
        if not segment.announced:
            segment.announced = True
            audio_ms = round(response.audio_sent_s * 1e3, 1)
            commands.append(
                self._client(TtsSegment, response.id, segment=segment.index, text=segment.text, audio_ms=audio_ms)
            )
        response.audio_seq += 1
        response.audio_sent_s += audio.duration_s
        segment.audio_s += audio.duration_s
        commands.append(ClientAudio(response.id, seq, audio.pcm, audio.sample_rate_hz, plays_at))
        if response.route is CueRoute.ROSCO:
            commands.append(RoscoAudio(response.id, seq, audio.pcm, audio.sample_rate_hz))
        return commands

    def _on_segment_done(self, event: TtsSegmentDone | TtsFailed, now: float) -> list[Command]:
        response = self._current(event.response_id, "tts_segment")
        if response is None or not 0 <= event.segment < len(response.segments):
            return []
        if isinstance(event, TtsFailed):
            self.counters["tts_failed"] += 1
        response.segments[event.segment].done = True
        return self._audio_end(response) + self._maybe_complete(response, now)

    def _audio_end(self, response: Response) -> list[Command]:
        """Once a response's audio is complete: the client reports when it has played it, ROSCO generates to the end."""
        if not response.tts_done or response.audio_ended or response.paused_at is not None:
            return []
        response.audio_ended = True
        commands: list[Command] = []
        if response.has_audio:
            audio_ms = round(response.audio_sent_s * 1e3, 1)
            commands.append(self._client(TtsEnd, response.id, frames=response.audio_seq, audio_ms=audio_ms))
        if response.route is CueRoute.ROSCO:
            commands.append(ToRosco(self._scoped(CoSpeechAudioEnd, response.id)))
        return commands

    def _clock(self, response: Response, now: float) -> list[Command]:
        """The response's audio clock to ROSCO (traced when sent, so a frame's anchor is the last one before it)."""
        if response.route is not CueRoute.ROSCO or response.audio_start is None:
            return []
        start_ns = round(response.audio_start * 1e9)
        return [
            ToRosco(self._scoped(CoSpeechClock, response.id, audio_start_ns=start_ns)),
            self._trace(EventName.AUDIO_CLOCK, now, response.id, audio_start_ns=start_ns),
        ]

    def _on_playback(self, event: PlaybackProgress | PlaybackDone, now: float) -> list[Command]:
        response = self._current(event.response_id, event.type)
        if response is None or not response.has_audio:
            return []
        sent_ms = response.audio_sent_s * 1000
        if event.played_ms > sent_ms + self.config.cortex.playback_slack_ms:
            # No client plays audio it was not sent; adopted, such a playhead would put the audio clock (now −
            # played) far from now, and every motion frame with it. The protocol bounds it to an hour.
            reason = f"played_ms {event.played_ms:.0f} is beyond the {sent_ms:.0f} ms of audio sent"
            return [ClientError("implausible_playback", f"{reason} for r{response.id}")]
        response.played_s = event.played_ms / 1000
        if isinstance(event, PlaybackDone):
            response.playback_done = True
            return self._maybe_complete(response, now)
        reports = response.reported_starts
        reports.append(now - response.played_s)
        while len(reports) > self.config.dialogue.clock_reports:
            reports.popleft()
        reported_start = min(reports)  # a report only arrives late, never early
        assert response.audio_start is not None
        drift = abs(reported_start - response.audio_start)
        if response.paused_at is None and drift > self.config.dialogue.clock_resync_ms / 1000:
            response.audio_start = reported_start  # the client's playhead is the audio clock
            self.counters["audio_clock_resync"] += 1
            return self._clock(response, now)
        return []

    # --- motion and other downstream reports ------------------------------------------------------

    def _on_motion_closed(self, event: CoSpeechClosed | BehaviorFinished, now: float) -> list[Command]:
        response = self.responses.get(event.response_id)
        if response is None or response.status is Status.ABORTED or response.motion_ended:
            self.counters[f"stale_{event.type}"] += 1
            return []
        response.motion_ended = True
        return [ToBridge(self._scoped(BridgeEnd, response.id))]  # play out what is committed, then hold

    def _on_downstream(self, event: Event) -> list[Command]:
        kind = getattr(event, "type", type(event).__name__)
        response_id = getattr(event, "response_id", None)
        response = self.responses.get(response_id) if response_id is not None else None
        if response is None or response.status is Status.ABORTED:
            self.counters[f"stale_{kind}"] += 1
        elif isinstance(event, BridgeAck) and not event.ok:
            self.counters[f"bridge_refused_{event.command}"] += 1
        else:
            self.counters[kind] += 1
        return []

    # --- helpers ----------------------------------------------------------------------------------

    @property
    def _paused(self) -> Response | None:
        response = self.response
        return response if response is not None and response.active and response.paused_at is not None else None

    def _generating(self, response_id: int, kind: str) -> Response | None:
        """The active response while the model still writes it, else None: also counted as stale when a round
        was stopped early (a loop cut, a reply replaced) and the model's last pieces arrive after that."""
        response = self._current(response_id, kind)
        if response is not None and response.status is not Status.GENERATING:
            self.counters[f"stale_{kind}"] += 1
            return None
        return response

    def _current(self, response_id: int, kind: str) -> Response | None:
        """The active response, or None (counted as stale) for anything else."""
        response = self.response
        if response is None or response.id != response_id or not response.active:
            self.counters[f"stale_{kind}"] += 1
            return None
        return response

    @staticmethod
    def _cue(response: Response) -> str | None:
        return response.cue.cue if response.cue is not None else None

    def _played_recently(self, now: float) -> str:
        """What the robot's audio played in the last `arbiter.echo_window_s`, by the playhead: what an echo repeats."""
        response = self.response
        if response is None or not response.has_audio:
            return ""
        head = response.playhead_s(now)
        return response.played_text(head - self.config.arbiter.echo_window_s, head)

    def _robot_utterance(self) -> str:
        """What the robot is saying now, or said last."""
        if self.response is not None and self.response.active and self.response.segments:
            return self.response.text
        return self._last_robot_text

    def _sync_gate(self, now: float) -> list[Command]:
        response = self.response
        self.gate.set_listening(response is not None and response.active and response.listening)
        active = self.playback_active
        if active == self._gate_playback:
            return []
        self._gate_playback = active
        return self._on_gate(self.gate.on_playback(active, now), now)

    def _scoped(self, message_type: type, response_id: int, **fields: Any) -> Any:
        return message_type(session_id=self.session_id, response_id=response_id, **fields)

    def _client(self, message_type: type[SessionEvent], response_id: int | None = None, **fields: Any) -> ToClient:
        if response_id is None:
            return ToClient(message_type(session_id=self.session_id, **fields))
        return ToClient(self._scoped(message_type, response_id, **fields))

    def _trace(self, name: str, now: float, response_id: int | None = None, **attrs: Any) -> Trace:
        return Trace(name, round(now * 1e9), response_id=response_id, attrs=attrs)
