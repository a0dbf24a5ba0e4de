"""The addressivity classifier: the probability that something heard is meant for the robot.

A logistic regression over `Featurizer`'s hashed features. Meant for the robot, it is answered (REPLY) or, while
the robot speaks, answered at once (INTERRUPT_AND_REPLY); otherwise IGNORE — which of the three follows from
the robot's state, so the model learns one thing, addressivity. Saved as the non-zero weights (a few hundred
KB) with the config and the report of the training that made them.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from models.addressivity.configuration import AddressivityConfig
from models.addressivity.features import Featurizer, Heard

WEIGHTS = "weights.npz"


class AddressivityModel:
    def __init__(self, config: AddressivityConfig, coef: np.ndarray, intercept: float, report: dict[str, Any]) -> None:
        self.config = config
        self.featurizer = Featurizer(config)
        if coef.shape != (self.featurizer.size,):
            raise ValueError(f"coef has shape {coef.shape}, the features {self.featurizer.size}")
        self.coef = coef.astype(np.float32)
        self.intercept = float(intercept)
        self.report = report

    def probabilities(self, heard: list[Heard]) -> np.ndarray:
        logits = self.featurizer.transform(heard) @ self.coef + self.intercept
        return 1.0 / (1.0 + np.exp(-logits))

    def probability(self, heard: Heard) -> float:
        return float(self.probabilities([heard])[0])

    def save(self, directory: Path) -> Path:
        directory.mkdir(parents=True, exist_ok=True)
        index = np.flatnonzero(self.coef).astype(np.int32)
        path = directory / WEIGHTS
        np.savez_compressed(
            path,
            index=index,
            value=self.coef[index].astype(np.float32),
            intercept=np.float64(self.intercept),
            config=json.dumps(self.config.to_dict()),
            report=json.dumps(self.report),
        )
        return path

    @classmethod
    def load(cls, directory: Path) -> AddressivityModel:
        path = directory / WEIGHTS
        if not path.is_file():
            raise FileNotFoundError(f"no addressivity weights at {path} (`mira train addressivity` writes them)")
        with np.load(path) as saved:
            config = AddressivityConfig.from_dict(json.loads(str(saved["config"])))
            coef = np.zeros(2**config.hash_bits, dtype=np.float32)
            coef[saved["index"]] = saved["value"]
            return cls(config, coef, float(saved["intercept"]), json.loads(str(saved["report"])))
