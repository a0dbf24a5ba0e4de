"""The ROSCO inference server's tunables (services/rosco); the RHPC sizes are `rhpc` (paper section 4.4)."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field

from mira_common.config.sections import Section


class RoscoServiceConfig(Section):
    checkpoint: Path = Field(Path("models/checkpoints/rosco-s1"), description="checkpoint folder, relative to the repo")
    sampler: str = Field("ddim", pattern="^(ddim|ddpm)$")
    sample_steps: int = Field(
        3, ge=1, description="DDIM steps per window: 3 for the shipped distilled checkpoint (see `mira bench rosco`)"
    )
    first_window_audio_s: float = Field(
        0.4,
        gt=0,
        description="a response's first window starts once this much of its audio exists, not a whole commit and "
        "lookahead (0.9 s): a short first phrase no longer waits for the next one's audio",
    )
    first_window_steps: int = Field(
        2,
        ge=1,
        description="DDIM steps of a response's first window, sampled plain (one pass a step): its motion plays under "
        "the bridge's cross-fade from the measured pose, so lateness, not detail, is what shows (20 vs 227 ms here)",
    )
    guidance: float = Field(
        3.0, ge=0, description="classifier-free audio guidance scale; 1 = the paper's plain sampler, > 1 costs 2 passes"
    )
    timing_guidance: float = Field(
        2.0,
        description="weight on x0(audio) − x0(the same audio delayed): what the model ties to the timing of the speech;"
        " 0 = off (the paper), else one more model pass",
    )
    guidance_mode: Literal["passes", "distilled"] = Field(
        "distilled",
        description="passes: guidance from the model's passes combined (one each for audio, no audio, late audio); "
        "distilled: one pass of a guidance-distilled checkpoint given (guidance, timing_guidance) — "
        "`mira train rosco --distil-from`; it needs that checkpoint (the shipped one is)",
    )
    timing_shift_frames: int = Field(8, ge=1, description="timing guidance: how late the contrasting audio is heard")
    timing_components: list[Literal["q", "dq", "p_local", "r6d"]] = Field(
        ["dq"], min_length=1, description="timing guidance moves these parts of the motion representation only"
    )
    temperature: float = Field(
        1.0, ge=0, description="scale of the sampler's noise; 1 = the paper's sampler, < 1 nearer the likeliest motion"
    )
    decode: str = Field(
        "q_dq",
        pattern="^(q|q_dq)$",
        description="q: a window's q slice as is (the paper); q_dq: fitted to its q and Δq slices (smoother)",
    )
    dq_weight: float = Field(16.0, gt=0, description="q_dq: weight of the Δq fit against the q fit")
    seed: int = Field(0, description="each co-speech session's sampling seed is derived from this and its response_id")
    threads: int = Field(1, ge=1, description="torch intra-op threads (2 collapse when the other core is busy)")
    max_batch: int = Field(8, ge=1, description="windows of concurrent sessions denoised together")
    max_lead_s: float = Field(1.0, gt=0, description="commit no further ahead of playback than this")
    deadline_margin_s: float = Field(
        0.05,
        ge=0,
        description="a commit whose first frame plays sooner than this after it is ready missed its deadline",
    )
    settle_frames: int = Field(
        30, ge=1, description="after the audio: minimum-jerk blend to rest over this many frames"
    )
    schedule_s: float = Field(
        0.01, gt=0, le=0.05, description="how often due RHPC steps are looked for (a step starts up to this late)"
    )
    outbox_messages: int = Field(
        256, ge=8, description="messages buffered per CORTEX connection; when full, it is closed as too slow"
    )
    max_clock_ahead_s: float = Field(
        10.0,
        gt=0,
        le=600,
        description="a cospeech_clock may put sample 0 at most this far after now (CORTEX: first audio + "
        "dialogue.playout_delay_ms); a later one is refused with `bad_clock`",
    )
    max_clock_behind_s: float = Field(
        3600.0,
        gt=0,
        le=86_400,
        description="… and at most this far before now (a resync from the client's playhead puts it up to the "
        "response's audio back; the protocol caps played_ms at one hour)",
    )
