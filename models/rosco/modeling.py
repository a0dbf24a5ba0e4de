"""ROSCO-DiT (paper section 4.2): a prefix-conditioned diffusion transformer over motion windows.

Input: the clean prefix (C frames of the rich motion vector, the last committed frames), the noisy
target (K frames), the diffusion timestep, and audio features for prefix and target frames on the
same time axis. Output: the predicted clean target chunk.

- A shared causal dilated convolutional audio encoder (dilations 1, 2, 4, 8, 16) encodes prefix and
  target audio as one sequence. Normalization is per frame (LayerNorm over channels): anything that
  normalizes over time would leak future audio into earlier frames.
- Prefix and noisy target tokens are concatenated in time, tagged by a learned type embedding
  (prefix / target), projected to d and given sinusoidal temporal positions.
- Each Prefix-DiT block: causally masked self-attention, causal audio cross-attention (a motion token
  sees audio at its own frame or earlier), and a feed-forward, each with its own AdaLN shift, scale and
  gate from the timestep embedding (zero-initialized, so every block starts as the identity).
- The head drops the prefix tokens and predicts the clean target (optional causal output taps filter it
  over time first, reading either the clean prefix or the head's own prefix outputs as their history).

Because every attention is causal, frame t of the output depends only on prefix, audio and noisy
target at frames <= t: the first committed frames of a window never depend on its uncommitted tail.
"""

from __future__ import annotations

import math

import torch
from torch import Tensor, nn

from models.rosco.configuration import RoscoConfig


def sinusoid(positions: Tensor, dim: int) -> Tensor:
    """Sinusoidal embedding of (possibly negative, fractional) positions: [..., dim]."""
    half = dim // 2
    frequencies = torch.exp(-math.log(10_000.0) * torch.arange(half, device=positions.device) / half)
    angles = positions.to(torch.float32)[..., None] * frequencies
    return torch.cat([angles.sin(), angles.cos()], dim=-1)


class CausalConv(nn.Module):
    """A dilated 1-D convolution padded on the left only: output frame t sees input frames <= t."""

    def __init__(self, channels: int, kernel: int, dilation: int) -> None:
        super().__init__()
        self.pad = (kernel - 1) * dilation
        self.conv = nn.Conv1d(channels, channels, kernel, dilation=dilation)

    def forward(self, x: Tensor) -> Tensor:  # x: [B, C, T]
        return self.conv(nn.functional.pad(x, (self.pad, 0)))


class AudioEncoder(nn.Module):
    """Causal dilated residual stack over per-frame audio features, normalized per frame."""

    def __init__(self, config: RoscoConfig) -> None:
        super().__init__()
        d = config.d_model
        self.input = nn.Linear(config.audio_dim, d)
        self.convs = nn.ModuleList(CausalConv(d, config.audio_kernel, dilation) for dilation in config.audio_dilations)
        self.norms = nn.ModuleList(nn.LayerNorm(d) for _ in config.audio_dilations)
        self.dropout = nn.Dropout(config.dropout)

    def forward(self, audio: Tensor) -> Tensor:  # [B, T, audio_dim] → [B, T, d]
        x = self.input(audio)
        for conv, norm in zip(self.convs, self.norms, strict=True):
            x = x + self.dropout(nn.functional.gelu(conv(norm(x).transpose(1, 2)).transpose(1, 2)))
        return x


class Attention(nn.Module):
    """Multi-head attention written out (matmul + softmax): fast in bf16 on CPU, and the mask is explicit."""

    def __init__(self, d: int, heads: int, dropout: float) -> None:
        super().__init__()
        self.heads = heads
        self.query = nn.Linear(d, d)
        self.key_value = nn.Linear(d, 2 * d)
        self.out = nn.Linear(d, d)
        self.dropout = nn.Dropout(dropout)

    def forward(self, x: Tensor, context: Tensor, mask: Tensor) -> Tensor:
        batch, length, d = x.shape
        q = self.query(x).view(batch, length, self.heads, -1).transpose(1, 2)
        k, v = self.key_value(context).view(batch, context.shape[1], 2, self.heads, -1).permute(2, 0, 3, 1, 4)
        scores = q @ k.transpose(-2, -1) / math.sqrt(q.shape[-1])
        weights = self.dropout(scores.masked_fill(~mask, float("-inf")).softmax(dim=-1))
        return self.out((weights @ v).transpose(1, 2).reshape(batch, length, d))


def modulate(x: Tensor, shift: Tensor, scale: Tensor) -> Tensor:
    return x * (1 + scale[:, None]) + shift[:, None]


class PrefixDiTBlock(nn.Module):
    def __init__(self, config: RoscoConfig) -> None:
        super().__init__()
        d = config.d_model
        self.norm_self = nn.LayerNorm(d, elementwise_affine=False)
        self.self_attention = Attention(d, config.n_heads, config.dropout)
        self.norm_cross = nn.LayerNorm(d, elementwise_affine=False)
        self.cross_attention = Attention(d, config.n_heads, config.dropout)
        self.norm_ffn = nn.LayerNorm(d, elementwise_affine=False)
        self.ffn = nn.Sequential(
            nn.Linear(d, config.ffn_dim), nn.GELU(), nn.Dropout(config.dropout), nn.Linear(config.ffn_dim, d)
        )
        self.dropout = nn.Dropout(config.dropout)
        # AdaLN-Zero: shift, scale and gate for each of the three branches, from the timestep embedding.
        self.modulation = nn.Sequential(nn.SiLU(), nn.Linear(d, 9 * d))
        nn.init.zeros_(self.modulation[1].weight)
        nn.init.zeros_(self.modulation[1].bias)

    def forward(self, x: Tensor, audio: Tensor, condition: Tensor, mask: Tensor) -> Tensor:
        (shift_s, scale_s, gate_s, shift_c, scale_c, gate_c, shift_f, scale_f, gate_f) = self.modulation(
            condition
        ).chunk(9, dim=-1)
        h = modulate(self.norm_self(x), shift_s, scale_s)
        x = x + gate_s[:, None] * self.dropout(self.self_attention(h, h, mask))
        h = modulate(self.norm_cross(x), shift_c, scale_c)
        x = x + gate_c[:, None] * self.dropout(self.cross_attention(h, audio, mask))
        h = modulate(self.norm_ffn(x), shift_f, scale_f)
        return x + gate_f[:, None] * self.dropout(self.ffn(h))


def causal_fir(x: Tensor, taps: tuple[float, ...], history: Tensor) -> Tensor:
    """y_k = Σ_j taps[j] · x_{k−j} along dim 1 of x [B, K, D], reading frames before x from history [B, C, D].

    The history is the window's clean prefix, so the first frames continue the executed motion rather
    than starting from rest; a history shorter than the taps repeats its first frame (x's, when empty).
    """
    if len(taps) == 1:  # taps sum to 1, so this is the plain head
        return x
    needed, length = len(taps) - 1, x.shape[1]
    frames = torch.cat([history[:, -needed:], x], dim=1)
    if frames.shape[1] < length + needed:
        frames = torch.cat([frames[:, :1].expand(-1, length + needed - frames.shape[1], -1), frames], dim=1)
    return sum(tap * frames[:, needed - j : needed - j + length] for j, tap in enumerate(taps))


class RoscoDiT(nn.Module):
    # Zero-initialized optional modules: a run may resume with one switched on and go on where it was.
    ADDABLE_ON_RESUME = ("frame_audio.", "guidance_embedding.")
    PLAIN_GUIDANCE = (1.0, 0.0)  # (w, w_τ) of the plain conditional sampler: what the teacher's one pass gives

    def __init__(self, config: RoscoConfig) -> None:
        super().__init__()
        self.config = config
        d = config.d_model
        self.audio_encoder = AudioEncoder(config)
        self.motion_in = nn.Linear(config.motion_dim, d)
        self.token_type = nn.Embedding(2, d)  # 0 = clean prefix, 1 = noisy target
        self.time_mlp = nn.Sequential(nn.Linear(d, d), nn.SiLU(), nn.Linear(d, d))
        self.blocks = nn.ModuleList(PrefixDiTBlock(config) for _ in range(config.n_blocks))
        self.norm_out = nn.LayerNorm(d, elementwise_affine=False)
        self.out_modulation = nn.Sequential(nn.SiLU(), nn.Linear(d, 2 * d))
        nn.init.zeros_(self.out_modulation[1].weight)
        nn.init.zeros_(self.out_modulation[1].bias)
        self.head = nn.Linear(d, config.motion_dim)
        self.frame_audio = nn.Linear(d, d) if config.frame_audio else None
        if self.frame_audio is not None:
            nn.init.zeros_(self.frame_audio.weight)
            nn.init.zeros_(self.frame_audio.bias)
        # (w, w_τ) → the timestep condition's space. Raw weights in, not sinusoids: the student is trained on a
        # range of weights and should interpolate smoothly between them. The zeroed output layer makes the
        # embedding start as nothing, so the teacher's weights load into it unchanged.
        self.guidance_embedding = (
            nn.Sequential(nn.Linear(2, d), nn.SiLU(), nn.Linear(d, d)) if config.guidance_embedding else None
        )
        if self.guidance_embedding is not None:
            nn.init.zeros_(self.guidance_embedding[2].weight)
            nn.init.zeros_(self.guidance_embedding[2].bias)

    def forward(
        self, prefix: Tensor, noisy: Tensor, timestep: Tensor, audio: Tensor, guidance: Tensor | None = None
    ) -> Tensor:
        """prefix [B, C, D], noisy [B, K, D], timestep [B] (ints), audio [B, C + K, audio_dim] → clean [B, K, D].

        `guidance` [B, 2]: the (w, w_τ) a model with the guidance embedding predicts the guided x0 of (None: the
        plain conditional x0, `PLAIN_GUIDANCE`); a model without it takes none."""
        prefix_len = prefix.shape[1]
        length = prefix_len + noisy.shape[1]
        if audio.shape[1] != length:
            raise ValueError(f"audio has {audio.shape[1]} frames for {length} motion frames")
        types = torch.cat([torch.zeros(prefix_len, dtype=torch.long), torch.ones(noisy.shape[1], dtype=torch.long)]).to(
            prefix.device
        )
        positions = torch.arange(length, device=prefix.device) - prefix_len  # target frame 0 at position 0
        time_code = sinusoid(positions, self.config.d_model)
        x = self.motion_in(torch.cat([prefix, noisy], dim=1)) + self.token_type(types) + time_code
        encoded = self.audio_encoder(audio)
        if self.frame_audio is not None:
            x = x + self.frame_audio(encoded)
        audio_tokens = encoded + time_code
        condition = self.time_mlp(sinusoid(timestep, self.config.d_model))
        if self.guidance_embedding is not None:
            if guidance is None:
                guidance = prefix.new_tensor(self.PLAIN_GUIDANCE).expand(prefix.shape[0], 2)
            condition = condition + self.guidance_embedding(guidance.to(condition))
        elif guidance is not None:
            raise ValueError("guidance weights given to a model without the guidance embedding")
        mask = torch.ones(length, length, dtype=torch.bool, device=prefix.device).tril()
        for block in self.blocks:
            x = block(x, audio_tokens, condition, mask)
        shift, scale = self.out_modulation(condition).chunk(2, dim=-1)
        head = self.head(modulate(self.norm_out(x), shift, scale))
        if self.config.taps_history == "head":
            return causal_fir(head, self.config.output_taps, head[:, :0])[:, prefix_len:]
        return causal_fir(head[:, prefix_len:], self.config.output_taps, prefix)

    def parameter_count(self) -> int:
        return sum(p.numel() for p in self.parameters())
