// Microphone capture on the audio thread: hand each render quantum (128 samples) to the page.
// An AudioWorklet cannot open a WebSocket, so the page resamples, frames and sends.
class CaptureProcessor extends AudioWorkletProcessor {
  process(inputs) {
    const channel = inputs[0] && inputs[0][0];
    if (channel) this.port.postMessage(channel.slice(0));
    return true;
  }
}
registerProcessor("mira-capture", CaptureProcessor);
