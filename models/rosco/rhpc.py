"""Receding-Horizon Prefix Commitment (paper section 4.4): streaming windows → committed motion.

The loop, separate from the model (in the manner of diffusion_policy's inference loop):

1. At session start the motion prefix and the prefix audio are zeros (the training-time "no prefix").
2. Each step samples a window of `window_frames` (50) after the prefix, conditioned on the audio of the
   prefix frames and the window frames.
3. Its first `commit_frames` (15) are committed; the last `prefix_frames` (10) of them become the next
   prefix (the rich prediction itself, not a re-encoding), and the window advances by 15 frames. The
   committed frames are decoded to joint positions given the last executed pose (`rosco.decode`).

What a step waits for: with causal self- and cross-attention, committed frame t depends on audio only
up to frame t. A step therefore needs audio features through the last *committed* frame, not the
whole window: later window frames get zero audio, which changes only the uncommitted tail (a test
checks that the committed frames are identical either way). So a step runs as soon as TTS has produced
0.5 s of audio past the commit start; the window's look past the commit costs neither quality nor
latency. A model trained to hear L frames ahead (`audio_lookahead_frames`, not in the paper) conditions
frame t on the audio of frame t + L, and its steps wait for L more frames of audio.

At the end of the audio, the steps go on over silence until the whole audio is covered, then the
motion settles to rest (`settle_frames` of minimum-jerk blending to the rest pose, in joint space).
Everything here is on frame indices; the server maps frames to play times on the response's audio clock.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch

from mira_common.blend import min_jerk
from mira_common.config import RhpcConfig

# (normalized prefix [C, D], audio features [C + W, A], generator) → normalized window [W, D]
WindowSampler = Callable[[torch.Tensor, torch.Tensor, torch.Generator], torch.Tensor]
# (normalized rich frames [N, D], the last executed pose [nq] or None at the start) → joint positions [N, nq]
Decoder = Callable[[torch.Tensor, np.ndarray | None], np.ndarray]


@dataclass(frozen=True)
class WindowRequest:
    prefix: torch.Tensor  # [C, D] normalized
    audio: torch.Tensor  # [C + W, A]
    generator: torch.Generator  # the session's own: batching never changes a session's samples


@dataclass(frozen=True)
class Commit:
    step: int
    first_frame: int  # audio-clock frame index of q[0]
    q: np.ndarray  # [commit_frames, nq] (fewer while settling)
    window: torch.Tensor | None  # the full normalized window, for look-ahead checks (None while settling)
    settling: bool = False


class RecedingHorizon:
    def __init__(
        self,
        sampler: WindowSampler,
        decode: Decoder,
        config: RhpcConfig,
        motion_dim: int,
        audio_dim: int,
        rest_q: np.ndarray,
        seed: int = 0,
        settle_frames: int = 30,
        normalize_audio: Callable[[np.ndarray], np.ndarray] | None = None,
        audio_lookahead: int = 0,
        silence: np.ndarray | None = None,
        first_audio_frames: int | None = None,
    ) -> None:
        if config.prefix_frames > config.commit_frames:
            raise ValueError("the prefix is taken from the committed frames: prefix_frames <= commit_frames")
        if audio_lookahead < 0:
            raise ValueError("audio_lookahead must be >= 0")
        self.audio_lookahead = audio_lookahead  # motion frame t is conditioned on the audio of frame t + this
        if first_audio_frames is not None and first_audio_frames < 1:
            raise ValueError("first_audio_frames must be >= 1")
        # The first step starts once this much audio exists (None: as every step, a whole commit + lookahead);
        # frames past it hear "no audio yet", the zeros RHPC pads with where TTS has not produced audio.
        self.first_audio_frames = first_audio_frames
        self.sampler = sampler
        self.decode = decode
        self.config = config
        self.rest_q = np.asarray(rest_q, dtype=np.float64)
        self.settle_frames = settle_frames
        self.normalize_audio = normalize_audio
        self.generator = torch.Generator().manual_seed(seed)
        self.prefix = torch.zeros(config.prefix_frames, motion_dim)
        self.audio = np.zeros((0, audio_dim), dtype=np.float32)  # features of frames 0, 1, … (audio clock)
        # What frames past the end of the audio hear (raw features, e.g. `features.silence_features()`);
        # training pads every clip with silence, so a horizon that knows it matches; None: zeros.
        self.silence = np.zeros(audio_dim, np.float32) if silence is None else self._normalized(silence[None])[0]
        self.audio_ended = False
        self.next_frame = 0
        self.steps = 0
        self.settled = False
        self._last_q: np.ndarray | None = None

    # --- inputs ------------------------------------------------------------------------------------

    def push_features(self, features: np.ndarray) -> None:
        """Causal audio features of the next frames (models/rosco/features.py streams them)."""
        if self.audio_ended:
            raise RuntimeError("audio already ended")
        self.audio = np.concatenate([self.audio, self._normalized(features)])

    def _normalized(self, features: np.ndarray) -> np.ndarray:
        features = np.asarray(features, dtype=np.float32)
        if self.normalize_audio is not None and len(features):
            features = self.normalize_audio(features)
        return features

    def end_audio(self) -> None:
        self.audio_ended = True

    # --- the loop --------------------------------------------------------------------------------------

    @property
    def done(self) -> bool:
        return self.settled

    def ready(self) -> bool:
        """Is there audio for every frame the next commit covers, `audio_lookahead` frames ahead (or has
        the audio ended)? The first step needs only `first_audio_frames`, when set."""
        if self.settled:
            return False
        needed = self.next_frame + self.config.commit_frames + self.audio_lookahead
        if self.steps == 0 and self.first_audio_frames is not None:
            needed = min(needed, self.first_audio_frames)
        return self.audio_ended or len(self.audio) >= needed

    def step(self) -> Commit:
        """One RHPC step with this horizon's own sampler (a server may batch `request`/`accept` instead)."""
        request = self.request()
        if request is None:
            return self._settle()
        return self.accept(self.sampler(request.prefix, request.audio, self.generator))

    def request(self) -> WindowRequest | None:
        """What the next window is conditioned on; None when the audio is exhausted (the next commit settles)."""
        if not self.ready():
            raise RuntimeError("not enough audio for the next commit")
        if self.audio_ended and self.next_frame >= len(self.audio):
            return None
        return WindowRequest(self.prefix, self._audio_window(), self.generator)

    def accept(self, window: torch.Tensor) -> Commit:
        """Commit the first frames of a sampled window; its last committed frames become the prefix."""
        config = self.config
        committed = window[: config.commit_frames]
        self.prefix = committed[config.commit_frames - config.prefix_frames :].clone()
        q = self.decode(committed, self._last_q)
        commit = Commit(self.steps, self.next_frame, q, window)
        self._last_q = q[-1]
        self.next_frame += config.commit_frames
        self.steps += 1
        return commit

    def _audio_window(self) -> torch.Tensor:
        """Audio heard by the prefix frames and the window frames (each `audio_lookahead` frames ahead);
        zeros for frames before frame 0 (as in training: before the response nothing is heard) and where
        no audio exists yet; silence past the end of ended audio."""
        config = self.config
        start = self.next_frame - config.prefix_frames + self.audio_lookahead
        length = config.prefix_frames + config.window_frames
        window = np.zeros((length, self.audio.shape[1]), dtype=np.float32)
        heard, ended = len(self.audio), self.audio_ended
        if self.steps == 0 and self.first_audio_frames is not None and heard > self.first_audio_frames:
            # Exactly the audio the first step waits for, however much has arrived (or ended) by the time it runs:
            # the first window is the same for the same audio, streamed or offline.
            heard, ended = self.first_audio_frames, False
        if ended:
            heard_silence = max(heard, self.audio_lookahead) - start  # first row past the audio
            window[max(heard_silence, 0) :] = self.silence
        lo, hi = max(start, self.audio_lookahead), min(start + length, heard)
        if lo < hi:
            window[lo - start : hi - start] = self.audio[lo:hi]
        return torch.from_numpy(window)

    def _settle(self) -> Commit:
        """Minimum-jerk blend from the last committed pose to rest."""
        start = self._last_q if self._last_q is not None else self.rest_q
        s = np.arange(1, self.settle_frames + 1) / self.settle_frames
        blend = min_jerk(s)[:, None]
        q = start + (self.rest_q - start) * blend
        self.settled = True
        commit = Commit(self.steps, self.next_frame, q, None, settling=True)
        self.next_frame += self.settle_frames
        self.steps += 1
        return commit


def run_offline(horizon: RecedingHorizon, features: np.ndarray) -> list[Commit]:
    """RHPC over a whole clip's features at once (the offline form; same commits as streaming)."""
    horizon.push_features(features)
    horizon.end_audio()
    commits = []
    while horizon.ready():
        commits.append(horizon.step())
    return commits
