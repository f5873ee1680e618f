"""Settings declared once: defaults from the configuration, overrides checked against their limits."""

from dataclasses import FrozenInstanceError, dataclass

import pytest

from dexter_model import load_config
from dexter_model.settings import SettingsBase, setting, specs


@dataclass(frozen=True)
class Example(SettingsBase):
    rate_hz: float = setting("a rate, Hz", config_key="driver.state_rate_hz", low=1.0, high=1000.0)
    mode: str = setting("a mode", default="fast", choices=("fast", "realtime"))
    count: int = setting("a count", default=3, low=0, high=10)
    flag: bool = setting("a flag", default=False)


CONFIG = load_config("dexter")


def test_defaults_come_from_the_configuration_or_the_spec():
    s = Example.from_config(CONFIG)
    assert s.rate_hz == float(CONFIG["driver"]["state_rate_hz"]) and isinstance(s.rate_hz, float)
    assert (s.mode, s.count, s.flag) == ("fast", 3, False)
    with pytest.raises(FrozenInstanceError):
        s.mode = "realtime"


def test_overrides_are_checked_and_the_message_names_the_limit():
    assert Example.from_config(CONFIG, rate_hz=10).rate_hz == 10.0
    with pytest.raises(ValueError, match=r"rate_hz = 2000.0 outside \[1.0, 1000.0\]"):
        Example.from_config(CONFIG, rate_hz=2000.0)
    with pytest.raises(ValueError, match="must be one of fast, realtime"):
        Example.from_config(CONFIG, mode="slow")
    with pytest.raises(ValueError, match="must be of type int"):
        Example.from_config(CONFIG, count=True)
    with pytest.raises(ValueError, match="finite"):
        Example.from_config(CONFIG, rate_hz=float("nan"))
    with pytest.raises(ValueError, match="unknown setting"):
        Example.from_config(CONFIG, speed=1.0)


def test_a_missing_configuration_key_is_named():
    with pytest.raises(KeyError, match="driver.state_rate_hz"):
        Example.from_config({"driver": {}})


def test_specs_list_every_field_with_its_type():
    assert [(name, kind) for name, kind, _ in specs(Example)] == [
        ("rate_hz", float), ("mode", str), ("count", int), ("flag", bool)]


def test_a_setting_needs_exactly_one_source_of_default():
    with pytest.raises(ValueError, match="exactly one"):
        setting("nothing")
    with pytest.raises(ValueError, match="exactly one"):
        setting("both", config_key="a.b", default=1)
