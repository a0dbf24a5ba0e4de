// The MIRA web client: talk to CORTEX (WS /v1/session), hear the replies, watch the simulated robot.
// `window.mira` exposes counters for the browser test (tests/integration/test_browser.py).
import { Microphone, Player, decodeFrame } from "./audio.js";
import { RobotView } from "./robot-view.js";

const MIC_RATE = 16000;
const base = location.origin.replace(/^http/, "ws");
const params = new URLSearchParams(location.search);
const mira = (window.mira = { events: [], audioFrames: 0, sentFrames: 0, sessionId: null, view: null });
const log = document.getElementById("log");
const status = document.getElementById("status");
const replies = new Map(); // response_id → element holding its text

function line(text, kind) {
  const div = document.createElement("div");
  div.className = kind;
  div.textContent = text;
  log.prepend(div);
  return div;
}

const socket = new WebSocket(`${base}/v1/session`);
socket.binaryType = "arraybuffer";
const send = (message) => socket.readyState === WebSocket.OPEN && socket.send(JSON.stringify(message));

const player = new Player((type, responseId, playedMs, interrupted) => {
  const message = { type, session_id: mira.sessionId, response_id: responseId, played_ms: playedMs };
  send(type === "playback_done" ? { ...message, interrupted } : message);
});

socket.onopen = () => {
  status.textContent = "connected";
  send({
    type: "hello", client: "mira-web", capabilities: ["playback_progress"], token: params.get("token"),
    playout_delay_ms: player.playoutDelayMs(),
  });
};
socket.onclose = () => { status.textContent = "disconnected"; };

socket.onmessage = (event) => {
  if (event.data instanceof ArrayBuffer) {
    const frame = decodeFrame(event.data);
    if (frame) { mira.audioFrames++; player.play(frame); }
    return;
  }
  const message = JSON.parse(event.data);
  mira.events.push(message);
  const responseId = message.response_id;
  switch (message.type) {
    case "session": mira.sessionId = message.session_id; status.textContent = `session ${message.session_id}`; break;
    case "transcript":
      document.getElementById("partial").textContent = message.final ? "" : `… ${message.text}`;
      if (message.final) line(`you: ${message.text}`, "user");
      break;
    case "decision": line(`${message.decision}${message.rule ? ` (${message.rule})` : ""} — ${message.reason}`, "decision"); break;
    case "cue": replies.set(responseId, line(`robot <${message.cue}>: `, "robot")); break;
    case "text_delta": { const el = replies.get(responseId) || line("robot: ", "robot"); replies.set(responseId, el); el.textContent += message.text; break; }
    case "tool_call": if (message.result) line(`tool ${message.name}(${JSON.stringify(message.arguments)}) → ${JSON.stringify(message.result)}`, "decision"); break;
    case "tts_end": player.end(responseId); break;
    case "tts_stop": player.stop(responseId); line(`response ${responseId} stopped`, "decision"); break;
    case "tts_pause": player.pause(); break;
    case "tts_resume": player.resume(); break;
    case "error": line(`error ${message.code}: ${message.message}`, "error"); break;
  }
};

async function startMicrophone() {
  const microphone = new Microphone(MIC_RATE, (frame) => {
    if (socket.readyState === WebSocket.OPEN) { socket.send(frame); mira.sentFrames++; }
  });
  await microphone.start();
  mira.microphone = microphone;
  document.getElementById("start").disabled = true;
  setInterval(() => { document.getElementById("level").textContent = `mic ${(microphone.level * 100).toFixed(0)}%`; }, 200);
}
document.getElementById("start").onclick = () => startMicrophone().catch((e) => line(`microphone: ${e}`, "error"));
if (params.get("autostart") === "1") startMicrophone().catch((e) => line(`microphone: ${e}`, "error"));

const view = new RobotView(document.getElementById("view"));
mira.view = view;
view.load("v1/robot").then(() => view.follow(`${base}/v1/robot/state`)).catch((e) => line(`robot view: ${e}`, "error"));
