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
