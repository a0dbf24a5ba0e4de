// Audio for the MIRA web client: microphone → 16 kHz PCM frames, and reply playback by response_id with a playhead.
// Frame layout (mira_common/protocol/audio_frame.py): "MA", version 1, format 1 (PCM s16le), rate u32,
// response_id u64, seq u32, then samples.

const HEADER_BYTES = 20;
const FRAME_SAMPLES = 320; // 20 ms at 16 kHz

export function encodeFrame(samples, rate, responseId, seq) {
  const buffer = new ArrayBuffer(HEADER_BYTES + samples.length * 2);
  const view = new DataView(buffer);
  view.setUint8(0, 0x4d); view.setUint8(1, 0x41); view.setUint8(2, 1); view.setUint8(3, 1);
  view.setUint32(4, rate, true);
  view.setBigUint64(8, BigInt(responseId), true);
  view.setUint32(16, seq, true);
  for (let i = 0; i < samples.length; i++) {
    const s = Math.max(-1, Math.min(32767 / 32768, samples[i]));
    view.setInt16(HEADER_BYTES + i * 2, Math.round(s * 32768), true);
  }
  return buffer;
}

export function decodeFrame(buffer) {
  const view = new DataView(buffer);
  if (buffer.byteLength < HEADER_BYTES || view.getUint8(0) !== 0x4d || view.getUint8(1) !== 0x41) return null;
  const rate = view.getUint32(4, true);
  const responseId = Number(view.getBigUint64(8, true));
  const samples = new Float32Array((buffer.byteLength - HEADER_BYTES) / 2);
  for (let i = 0; i < samples.length; i++) samples[i] = view.getInt16(HEADER_BYTES + i * 2, true) / 32768;
  return { rate, responseId, samples };
}

// Microphone: echo cancellation on (the robot must not hear itself), resampled to `rate` by linear interpolation.
export class Microphone {
  constructor(rate, onFrame) {
    this.rate = rate;
    this.onFrame = onFrame;
    this.pending = [];
    this.position = 0; // fractional read position in the input stream
    this.previous = 0;
    this.seq = 0;
    this.level = 0;
    this.loudest = 0; // largest sample seen: a silent device (e.g. a 24-bit fake capture) shows as 0
  }

  async start() {
    this.stream = await navigator.mediaDevices.getUserMedia({
      audio: { echoCancellation: true, noiseSuppression: true, autoGainControl: true, channelCount: 1 },
    });
    this.context = new AudioContext();
    await this.context.audioWorklet.addModule("capture-worklet.js");
    const source = this.context.createMediaStreamSource(this.stream);
    const node = new AudioWorkletNode(this.context, "mira-capture");
    node.port.onmessage = (event) => this.push(event.data);
    source.connect(node);
  }

  push(chunk) {
    const step = this.context.sampleRate / this.rate;
    let peak = 0;
    for (let i = 0; i < chunk.length; i++) peak = Math.max(peak, Math.abs(chunk[i]));
    this.level = 0.9 * this.level + 0.1 * peak;
    this.loudest = Math.max(this.loudest, peak);
    // Linear interpolation between input samples; `position` runs over the concatenated input.
    while (this.position < chunk.length) {
      const index = Math.floor(this.position);
      const frac = this.position - index;
      const a = index === 0 ? this.previous : chunk[index - 1];
      const b = chunk[index];
      this.pending.push(a + (b - a) * frac);
      this.position += step;
    }
    this.position -= chunk.length;
    this.previous = chunk[chunk.length - 1];
    while (this.pending.length >= FRAME_SAMPLES) {
      const frame = Float32Array.from(this.pending.splice(0, FRAME_SAMPLES));
      this.onFrame(encodeFrame(frame, this.rate, 0, this.seq++));
    }
  }
}

// Reply playback: each response's audio is queued back to back; the playhead is reported as CORTEX asks.
const START_LEAD_S = 0.05; // a response's first audio is scheduled this far ahead, so its buffers join up

export class Player {
  constructor(report) {
    this.context = new AudioContext();
    this.report = report; // (type, responseId, playedMs, interrupted) → sends the message
    this.responses = new Map();
    setInterval(() => this.tick(), 100);
  }

  // When a response's first audio is heard after it arrives: the scheduling lead plus the device's own latency.
  playoutDelayMs() {
    return 1000 * (START_LEAD_S + (this.context.outputLatency || this.context.baseLatency || 0));
  }

  state(responseId) {
    if (!this.responses.has(responseId)) {
      this.responses.set(responseId, { start: null, next: 0, total: 0, sources: [], ended: false, done: false });
    }
    return this.responses.get(responseId);
  }

  play({ rate, responseId, samples }) {
    const state = this.state(responseId);
    if (state.done) return; // the response was stopped: its stragglers are dropped
    const buffer = this.context.createBuffer(1, samples.length, rate);
    buffer.copyToChannel(samples, 0);
    const source = this.context.createBufferSource();
    source.buffer = buffer;
    source.connect(this.context.destination);
    const now = this.context.currentTime;
    if (state.start === null) { state.start = now + START_LEAD_S; state.next = state.start; }
    const at = Math.max(state.next, now);
    if (at > state.next) state.start += at - state.next; // an underrun delays the rest of the response
    source.start(at);
    state.next = at + buffer.duration;
    state.total += buffer.duration;
    state.sources.push(source);
  }

  playedS(state) {
    if (state.start === null) return 0;
    return Math.max(0, Math.min(state.total, this.context.currentTime - state.start));
  }

  end(responseId) { this.state(responseId).ended = true; }

  stop(responseId) {
    const state = this.state(responseId);
    for (const source of state.sources) { try { source.stop(); } catch (_) { /* already ended */ } }
    if (!state.done) { state.done = true; this.report("playback_done", responseId, this.playedS(state) * 1000, true); }
  }

  pause() { this.context.suspend(); }
  resume() { this.context.resume(); }

  playing() {
    for (const state of this.responses.values()) if (!state.done && state.start !== null) return true;
    return false;
  }

  tick() {
    for (const [responseId, state] of this.responses) {
      if (state.done || state.start === null) continue;
      const played = this.playedS(state);
      if (state.ended && played >= state.total - 1e-3) {
        state.done = true;
        this.report("playback_done", responseId, played * 1000, false);
      } else {
        this.report("playback_progress", responseId, played * 1000, false);
      }
    }
  }
}
