from __future__ import annotations

import pytest

from mira_common.config import load_config
from models.rosco.sampling import SamplingSettings


def test_settings_come_from_the_config_and_only_given_overrides_replace_them() -> None:
    config = load_config().rosco
    settings = SamplingSettings.from_config(config)
    assert (settings.guidance, settings.decode, settings.timing_shift_frames) == (
        config.guidance,
        config.decode,
        config.timing_shift_frames,
    )
    changed = settings.overridden(guidance=5.0, sample_steps=None)
    assert changed.guidance == 5.0 and changed.sample_steps == settings.sample_steps
    assert settings.guidance == config.guidance  # frozen: the original is untouched


def test_an_unknown_override_is_an_error_not_ignored() -> None:
    with pytest.raises(TypeError, match="guidence"):
        SamplingSettings().overridden(guidence=3.0)


def test_the_report_form_is_plain_json_values() -> None:
    report = SamplingSettings(timing_components=("dq", "q")).as_dict()
    assert report["timing_components"] == ["dq", "q"] and report["sampler"] == "ddim"


def test_every_setting_is_read_from_the_service_config_field_of_its_name() -> None:
    config = load_config().rosco.model_copy(update={"timing_shift_frames": 5, "timing_components": ["q", "dq"]})
    settings = SamplingSettings.from_config(config)
    assert settings.timing_shift_frames == 5 and settings.timing_components == ("q", "dq")
    assert {name: getattr(config, name) for name in settings.as_dict()} == {
        **settings.as_dict(),
        "timing_components": ["q", "dq"],
    }


def test_only_a_responses_first_window_takes_the_first_window_steps() -> None:
    settings = SamplingSettings(sample_steps=10, guidance=3.0, first_window_steps=4)
    assert settings.for_step(0) == settings.overridden(sample_steps=4, guidance=1.0, timing_guidance=0.0)
    assert settings.for_step(1) is settings and settings.for_step(7) is settings
    assert SamplingSettings(sample_steps=10).for_step(0).sample_steps == 10  # unset: every window alike
