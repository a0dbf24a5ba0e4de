"""The addressivity classifier's features and training, as one dataclass saved beside its weights."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Self


@dataclass(frozen=True)
class AddressivityConfig:
    # Hashed features: collisions among the ~40,000 distinct n-grams of the corpus stay rare at 2^18 buckets.
    hash_bits: int = 18
    word_ngrams: int = 2  # words and pairs of words
    char_ngrams: tuple[int, int] = (3, 5)  # within words: wordings the corpus never had still share their stems
    # Logistic regression's inverse regularisation strengths tried on held-out validation wordings (of the
    # training wordings: the test wordings are never looked at before the final report).
    c_grid: tuple[float, ...] = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0)
    max_iter: int = 2000
    corpus_seed: int = 0
    per_wording: int = 12  # fillings of each wording family
    test_share: float = 0.25  # of each category's wording families, held out for the report
    validation_share: float = 0.2  # of the remaining families, for choosing C
    split_seed: int = 0

    def __post_init__(self) -> None:
        if not 10 <= self.hash_bits <= 24:
            raise ValueError(f"hash_bits must be in [10, 24], got {self.hash_bits}")
        low, high = self.char_ngrams
        if not 1 <= low <= high <= 8:
            raise ValueError(f"char_ngrams must be 1 <= low <= high <= 8, got {self.char_ngrams}")
        if self.word_ngrams < 1 or not self.c_grid or min(self.c_grid) <= 0:
            raise ValueError("word_ngrams >= 1 and a non-empty c_grid of positive strengths")
        for name in ("test_share", "validation_share"):
            if not 0 < getattr(self, name) < 1:
                raise ValueError(f"{name} must be in (0, 1)")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Self:
        data = dict(data)
        data["char_ngrams"] = tuple(data["char_ngrams"])
        data["c_grid"] = tuple(data["c_grid"])
        return cls(**data)
