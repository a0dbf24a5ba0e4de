"""The model card: `mira eval rosco --card` rewrites the measured part and keeps the hand-written notes."""

from __future__ import annotations

import shutil
from pathlib import Path

from mira_common.paths import repo_root
from models.rosco.evaluate import CARD_NOTES, write_card
from models.rosco.sampling import SamplingSettings


def test_a_rewritten_card_has_the_new_tables_and_keeps_the_notes(tmp_path: Path) -> None:
    shutil.copy(repo_root() / "models" / "checkpoints" / "rosco-s1" / "config.json", tmp_path)
    report = SamplingSettings(guidance=3.0, timing_guidance=2.0).as_dict()
    write_card(tmp_path, "first table", report)
    card = tmp_path / "MODEL_CARD.md"
    assert card.read_text().endswith(CARD_NOTES + "\n") and "first table" in card.read_text()
    card.write_text(card.read_text() + "Fine-tuned from the base in two stages.\n")
    write_card(tmp_path, "second table", report)
    text = card.read_text()
    assert "second table" in text and "first table" not in text
    assert text.count(CARD_NOTES) == 1 and text.endswith("Fine-tuned from the base in two stages.\n")
    assert "timing guidance 2.0 (audio 8 frames late, on dq)" in " ".join(text.split())
