"""One strict base for every schema model: the same refusals in every section of a file."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import pytest
from pydantic import ValidationError

from bench.config.base import StrictModel
from bench.config.uncertainty import UncertaintyConfig

BENCH = Path(__file__).resolve().parents[1] / "bench"


def test_no_schema_model_derives_from_pydantic_directly():
    """A model on BaseModel itself would not refuse unknown keys or NaN unless it repeated the rules."""
    direct = [f"{p.relative_to(BENCH.parent)}:{node.name}" for p in sorted(BENCH.rglob("*.py"))
              if p != BENCH / "config" / "base.py"
              for node in ast.walk(ast.parse(p.read_text())) if isinstance(node, ast.ClassDef)
              and any(getattr(b, "id", getattr(b, "attr", "")) == "BaseModel" for b in node.bases)]
    assert direct == []


def test_the_strict_base_refuses_unknown_keys_nan_and_edits():
    class Section(StrictModel):
        gain: float = 1.0

    with pytest.raises(ValidationError, match="gian"):
        Section.model_validate({"gian": 2.0})
    with pytest.raises(ValidationError, match="finite"):
        Section(gain=math.nan)
    with pytest.raises(ValidationError, match="frozen"):
        Section().gain = 3.0


def test_a_nan_in_an_uncertainty_tuple_is_refused():
    """uncertainty had its own base without allow_inf_nan=False: a NaN gust direction passed."""
    with pytest.raises(ValidationError, match=r"gust\.direction\.0"):
        UncertaintyConfig.model_validate({"gust": {"magnitude_fps": 5.0, "direction": [math.nan, 0.0, 1.0]}})


@pytest.mark.parametrize("mode", [{"wn_rad_s": 1e-170, "zeta": 0.7}, {"wn_rad_s": 1e308, "zeta": 0.7},
                                  {"wn_rad_s": 50.0, "zeta": 1e308}], ids=["wn^2 is 0", "wn^2 overflows",
                                                                           "2 zeta wn overflows"])
@pytest.mark.parametrize("config, rest", [
    ("bench.config.flying_wing.ActuatorConfig", {}),
    ("bench.config.jsbsim.SecondOrderActuatorConfig", {"type": "second_order", "rate_limit_per_s": 1.0}),
    ("bench.config.jsbsim.ModelActuatorConfig", {"deviation": "a", "bypass": "b",
                                                 "deviation_min": "c", "deviation_max": "d"}),
], ids=["wing", "second_order", "model_actuator"])
def test_every_second_order_actuator_refuses_a_mode_beyond_double_precision(config, rest, mode):
    """The three actuator configs with a mode wn^2 / (s^2 + 2 zeta wn s + wn^2) share one check
    (bench.config.jsbsim.second_order_mode), each through a validator of its own; the shipped
    mode passes."""
    import importlib
    module, name = config.rsplit(".", 1)
    cls = getattr(importlib.import_module(module), name)
    with pytest.raises(ValidationError, match="beyond double precision"):
        cls.model_validate({**rest, **mode})
    assert cls.model_validate({**rest, "wn_rad_s": 50.0, "zeta": 0.7}).wn_rad_s == 50.0
