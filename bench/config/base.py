"""The one base of every scenario-file schema model: unknown keys refused, values frozen, no NaN.

Every section of a scenario (plants, controllers, NN, uncertainty, commands) and of a
sweep file derives from :class:`StrictModel`, so one rule holds for all of them:

* ``extra="forbid"``: a misspelt key is an error naming it, never silently ignored;
* ``frozen=True``: a validated config is a value (hashable, not edited after checking);
* ``allow_inf_nan=False``: NaN and +-inf are refused in every float field (a NaN gain or
  amplitude would otherwise "depart" at t = 0 and exit as if the run had flown);
* a number is a number: a YAML ``true`` or a quoted ``'5'`` in a numeric field (or in a
  list of numbers) is refused, where pydantic's lax mode would fly 1.0 or 5.0 while the
  summary recorded what was written.  (pydantic's ``strict`` mode would do it, but also
  refuse the YAML list a tuple field is written as.)

A schema that needs more (the sweep file's ``populate_by_name``) adds it in its own
``model_config``; pydantic merges that with this one.
"""

from __future__ import annotations

import functools
import math
import types
import typing

from pydantic import BaseModel, ConfigDict, model_validator

__all__ = ["StrictModel"]


def _number_kinds(annotation) -> frozenset:
    """What of a number a field's type holds: ``"number"`` (float, int, either optional),
    ``"numbers"`` (a tuple or list of them), both for a union of the two, else nothing."""
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if annotation in (float, int):
        return frozenset({"number"})
    if origin is typing.Annotated:
        return _number_kinds(args[0])
    if origin in (typing.Union, types.UnionType):
        parts = [_number_kinds(a) for a in args if a is not type(None)]
        return frozenset().union(*parts) if all(parts) else frozenset()
    if origin in (tuple, list):
        items = [a for a in args if a is not Ellipsis]
        if items and all(_number_kinds(a) == {"number"} for a in items):
            return frozenset({"numbers"})
    return frozenset()


@functools.cache
def _numeric_fields(cls) -> dict[str, frozenset]:
    """Input key -> :func:`_number_kinds` of each numeric field of model ``cls``."""
    out = {}
    for name, field in cls.model_fields.items():
        kinds = _number_kinds(field.annotation)
        if kinds:
            out[name] = kinds
            if field.alias:
                out[field.alias] = kinds
    return out


class _NotANumber:
    """A boolean or a text where a number belongs, handed on to pydantic in its place: no
    number type accepts it, so the error is pydantic's own, at the value's key, and shows
    what was written (``got true, a boolean``)."""

    def __init__(self, value):
        self.value = value

    def __repr__(self) -> str:
        if isinstance(self.value, bool):
            return f"{str(self.value).lower()}, a boolean"
        try:
            number = float(self.value)
        except ValueError:
            return f"{self.value!r}, a text"
        if not math.isfinite(number):    # inf, nan: no number YAML reads, and none the bench takes
            return f"{self.value!r}, a text: the bench takes finite numbers only"
        return f"{self.value!r}, a text: write the number without quotes"

    @staticmethod
    def wrap(value):
        return _NotANumber(value) if isinstance(value, (bool, str)) else value


class StrictModel(BaseModel):
    """A pydantic model with the bench's strict validation settings (see the module docstring)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @model_validator(mode="before")
    @classmethod
    def _numbers_are_numbers(cls, data):
        if not isinstance(data, dict):
            return data
        marked = None
        for key, kinds in _numeric_fields(cls).items():
            value = data.get(key)
            if isinstance(value, (list, tuple)) and "numbers" in kinds:
                new = [_NotANumber.wrap(v) for v in value]
            elif "number" in kinds:
                new = _NotANumber.wrap(value)
            else:
                continue
            if new is not value and new != value:
                marked = marked if marked is not None else dict(data)
                marked[key] = new
        return data if marked is None else marked
