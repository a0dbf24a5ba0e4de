"""Many conversations on one llama.cpp context: each generation decodes with its own KV cache in place.

The context holds one KV cache (sequence 0), and evaluating a prompt is slow here (~130 tokens/s on a busy
2-core machine: a story session's 400-token history costs 3 s, as one step no scheduler can cut). Two things
would overwrite a session's cache with another's:

- CORTEX's fair scheduler suspends a generation between two pieces and runs another session's. The generation
  that takes the model first saves the suspended one's cache (llama.cpp's state of sequence 0: ~23 kB a token
  for SmolLM2-135M, 5.5 MB in 5–12 ms for 237 tokens) with its tokens and its sampler (which holds the grammar
  and repetition-penalty state); the suspended one puts them back when it continues (1–4 ms). A generation that
  finds the model as it left it restores nothing; one whose cache was overwritten unsaved (by a caller that
  bypassed this class) is evaluated again from the tokens it shares with what is there.
- A session's next turn starts with its whole conversation so far, which another session's turn has replaced
  in the meantime. So what a finished reply or a prefill left is kept when another conversation takes the model,
  and a generation or prefill starts from the state covering most of its prompt, the model's own or a kept one.
  The prompt renders the last reply in tokens of its own, where that state holds the tokens the model generated
  (the same text, cut differently): up to where both spell the same text, the prompt takes the generated tokens,
  so a turn evaluates only its own new words, not the reply before it again (a story: 150 tokens, over a second).

Memory: a suspended generation's copy lives only while another runs (at most one per session, each at most
`llm.n_ctx` tokens: 47 MB for SmolLM2-135M at 2048); kept conversations take at most `keep_bytes` (the least
recently used go first, and a conversation's newer state replaces its older one).

This reaches into llama-cpp-python's `Llama` (`_ctx`, `_sampler`, `_requires_eval`, `input_ids`, `n_tokens`,
and its `generate`, wrapped to start from a kept state): written against 0.3.
"""

from __future__ import annotations

import ctypes
import mmap
from collections import OrderedDict
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from itertools import count
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np

if TYPE_CHECKING:
    import llama_cpp

SEQUENCE = 0  # llama-cpp-python decodes everything as sequence 0
# A spare state is kept only if a new prompt would overwrite this many of its tokens: not for a partial transcript
# that grew or changed its last words, but for another conversation (a session's history beyond the system prompt).
KEEP_MIN_TOKENS = 16
T = TypeVar("T")


@dataclass(frozen=True, eq=False)
class Snapshot:
    tokens: np.ndarray  # what the cache holds: input_ids[:n_tokens]
    kv: ctypes.Array[ctypes.c_uint8]


@dataclass(eq=False)
class Turn:
    """Where one generation stands in the model: the tokens its cache holds, its sampler, a saved cache."""

    tokens: np.ndarray | None = None  # None until its first step
    sampler: Any = None
    saved: Snapshot | None = None


class KvSwitch:
    def __init__(
        self, llama: llama_cpp.Llama, acquire: Callable[[], None], release: Callable[[], None], keep_bytes: int
    ) -> None:
        self.llama = llama
        self._acquire = acquire
        self._release = release
        self.keep_bytes = keep_bytes
        self._resident: Turn | None = None  # the generation whose state the model holds, unless it was overwritten
        self._spare = False  # the model holds a finished reply's or a prefill's state: kept before it is overwritten
        self._kept: OrderedDict[int, Snapshot] = OrderedDict()  # least recently used first
        self._keys = count()
        self.counters = {"saved": 0, "restored": 0, "replayed": 0, "kept": 0, "recalled": 0}
        self._generate = llama.generate
        llama.generate = self._generating  # type: ignore[method-assign]

    def run(self, chunks: Iterator[T]) -> Iterator[T]:
        """The items of one generation's `chunks`, each decoded with its state in the model; closing this closes
        them. Between two items the model is free for another generation."""
        turn = Turn()
        try:
            while True:
                with self.step(turn):
                    chunk = next(chunks, None)
                if chunk is None:
                    return
                yield chunk
        finally:
            close = getattr(chunks, "close", None)
            if close is not None:
                close()
            if self._resident is turn:
                self._resident, self._spare = None, True  # its cache stays: kept once another conversation comes
            turn.saved = None

    @contextmanager
    def step(self, turn: Turn) -> Iterator[None]:
        """One step of `turn`'s generation, with the model's lock held and its state in the model."""
        self._acquire()
        try:
            if self._resident is not turn:
                self._vacate()
                if turn.tokens is not None and not self._holds(turn):
                    self._keep(turn.tokens)
                    if not self._restore(turn):
                        self._replay(turn)
                self._resident = turn
            yield
            turn.tokens = self.llama.input_ids[: self.llama.n_tokens].copy()
            turn.sampler = self.llama._sampler
            self._spare = False
        finally:
            self._release()

    def prefill(self, tokens: Sequence[int]) -> None:
        """Evaluate `tokens` into the cache (the caller holds the model's lock), from the kept state or the model's
        own sharing most of them; a suspended generation's state is saved first."""
        self._vacate()
        prompt = self._start(np.asarray(tokens, dtype=self.llama.input_ids.dtype))
        self.llama.n_tokens = _shared(self.llama.input_ids[: self.llama.n_tokens], prompt)
        if self.llama.n_tokens < len(prompt):
            self.llama.eval(prompt[self.llama.n_tokens :].tolist())  # `eval` drops the cache past n_tokens first
        self._spare = True

    @property
    def kept_bytes(self) -> int:
        return sum(len(snapshot.kv) for snapshot in self._kept.values())

    def _vacate(self) -> None:
        """Another generation or a prefill takes the model: a suspended generation's state is saved with it."""
        resident, self._resident = self._resident, None
        if resident is not None and self._holds(resident):
            resident.saved = self._save()

    def _holds(self, turn: Turn) -> bool:
        """Whether the model's cache, tokens and sampler are still `turn`'s."""
        tokens = turn.tokens
        if tokens is None or self.llama._sampler is not turn.sampler or self.llama.n_tokens != len(tokens):
            return False
        return bool(np.array_equal(self.llama.input_ids[: len(tokens)], tokens))

    # --- kept conversations --------------------------------------------------------------------------

    def _keep(self, incoming: np.ndarray) -> None:
        """Keep the model's spare state before `incoming` overwrites it, unless little of it would be lost."""
        tokens = self.llama.input_ids[: self.llama.n_tokens]
        if not self._spare or self.keep_bytes <= 0 or len(tokens) - _shared(tokens, incoming) < KEEP_MIN_TOKENS:
            return
        self._spare = False
        for key, kept in list(self._kept.items()):
            shared = _shared(kept.tokens, tokens)
            if shared == len(tokens):
                self._kept.move_to_end(key)  # kept already, or part of a longer state kept
                return
            if shared == len(kept.tokens):
                del self._kept[key]  # the same conversation, further on
        snapshot = self._save()
        if snapshot is None:
            return
        self._kept[next(self._keys)] = snapshot
        self.counters["kept"] += 1
        while self.kept_bytes > self.keep_bytes:
            self._kept.popitem(last=False)

    def _start(self, prompt: np.ndarray) -> np.ndarray:
        """Before `prompt` is evaluated: the state covering most of it goes in the model (the model's own or a kept
        one; a spare one it overwrites is kept first). Returns the prompt to evaluate: `prompt`, with the part that
        state spells in other tokens (a reply as the model wrote it) in that state's tokens."""
        current = self.llama.input_ids[: self.llama.n_tokens]
        covered, spliced = self._covers(current, prompt)
        best: int | None = None
        for key, kept in self._kept.items():
            kept_covers, kept_spliced = self._covers(kept.tokens, prompt)
            if kept_covers > covered:
                covered, spliced, best = kept_covers, kept_spliced, key
        self._keep(spliced)
        if best is not None:
            self._kept.move_to_end(best)
            if self._load(self._kept[best]):
                self.llama._requires_eval = True  # the logits are not this state's: one token is evaluated again
                self.counters["recalled"] += 1
            else:
                spliced = prompt
        return spliced

    def _covers(self, state: np.ndarray, prompt: np.ndarray) -> tuple[int, np.ndarray]:
        """How many of `state`'s tokens `prompt` can start from, and `prompt` spliced to start with them.

        A prompt renders an earlier reply in tokens of its own, where the model's cache holds the tokens it
        generated: the same text, cut differently (a grammar-held reply comes out a few characters a token). Up
        to where both spell the same bytes and end a token, the prompt takes the generated tokens, whose cache
        exists, and only what follows is evaluated.
        """
        shared = _shared(state, prompt)
        if shared == len(state):
            return shared, prompt
        in_state, in_prompt = self._same_text(state[shared:], prompt[shared:])
        if in_state == 0:
            return shared, prompt
        return shared + in_state, np.concatenate([state[: shared + in_state], prompt[shared + in_prompt :]])

    def _same_text(self, a: np.ndarray, b: np.ndarray) -> tuple[int, int]:
        """How many tokens at the start of `a` and of `b` spell the same bytes, ending a token in both."""
        text_a, text_b, i, j, best = b"", b"", 0, 0, (0, 0)
        while True:
            if len(text_a) == len(text_b):
                best = (i, j)
                if i == len(a) or j == len(b):
                    return best
                text_a += self._piece(a[i])
                i += 1
            elif len(text_a) < len(text_b):
                if i == len(a):
                    return best
                text_a += self._piece(a[i])
                i += 1
            else:
                if j == len(b):
                    return best
                text_b += self._piece(b[j])
                j += 1
            common = min(len(text_a), len(text_b))
            if text_a[:common] != text_b[:common]:
                return best

    def _piece(self, token: np.integer[Any]) -> bytes:
        return bytes(self.llama.detokenize([int(token)], special=True))

    def _generating(self, tokens: Sequence[int], *args: Any, **kwargs: Any) -> Any:
        """`Llama.generate`, started from the best state for its prompt (within a step of a new generation)."""
        prompt = self._start(np.asarray(tokens, dtype=self.llama.input_ids.dtype))
        return self._generate(prompt.tolist(), *args, **kwargs)

    # --- llama.cpp's sequence state ------------------------------------------------------------------

    def _save(self) -> Snapshot | None:
        import llama_cpp

        ctx = self.llama._ctx.ctx
        size = llama_cpp.llama_state_seq_get_size(ctx, SEQUENCE)
        # Its own pages, returned to the OS when it is dropped: from malloc, megabytes of copies coming and going
        # stayed in glibc's heap (RSS grew by 250 MB over 50 sessions with 128 MB kept).
        buffer = (ctypes.c_uint8 * size).from_buffer(mmap.mmap(-1, size))
        written = llama_cpp.llama_state_seq_get_data(ctx, buffer, size, SEQUENCE)
        if not 0 < written <= size:
            return None  # without a copy, the generation is evaluated again when it continues
        self.counters["saved"] += 1
        return Snapshot(self.llama.input_ids[: self.llama.n_tokens].copy(), buffer)

    def _load(self, snapshot: Snapshot) -> bool:
        import llama_cpp

        self.llama._ctx.kv_cache_seq_rm(-1, 0, -1)
        if llama_cpp.llama_state_seq_set_data(self.llama._ctx.ctx, snapshot.kv, len(snapshot.kv), SEQUENCE) == 0:
            self.llama.n_tokens = 0  # nothing of the cache is left
            return False
        n_tokens = len(snapshot.tokens)
        self.llama.input_ids[:n_tokens] = snapshot.tokens
        self.llama.n_tokens = n_tokens
        return True

    def _restore(self, turn: Turn) -> bool:
        if turn.saved is None or not self._load(turn.saved):
            return False
        self.llama._sampler = turn.sampler
        self.counters["restored"] += 1
        return True

    def _replay(self, turn: Turn) -> None:
        """Evaluate `turn`'s tokens again, from the first one the model's cache does not share."""
        assert turn.tokens is not None
        self.llama.n_tokens = _shared(self.llama.input_ids[: self.llama.n_tokens], turn.tokens)
        self.llama.eval(turn.tokens[self.llama.n_tokens :].tolist())  # `eval` drops the cache past n_tokens first
        self.llama._sampler = turn.sampler
        self.counters["replayed"] += 1


def _shared(a: np.ndarray, b: np.ndarray) -> int:
    """How many tokens `a` and `b` share from the start."""
    length = min(len(a), len(b))
    differs = np.flatnonzero(a[:length] != b[:length])
    return int(differs[0]) if len(differs) else length
