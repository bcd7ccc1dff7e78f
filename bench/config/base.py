"""The one base of every scenario-file schema model: unknown keys refused, values frozen, no NaN.

Every section of a scenario (plants, controllers, NN, uncertainty, commands) and of a
sweep file derives from :class:`StrictModel`, so one rule holds for all of them:

* ``extra="forbid"``: a misspelt key is an error naming it, never silently ignored;
* ``frozen=True``: a validated config is a value (hashable, not edited after checking);
* ``allow_inf_nan=False``: NaN and +-inf are refused in every float field (a NaN gain or
  amplitude would otherwise "depart" at t = 0 and exit as if the run had flown).

A schema that needs more (the sweep file's ``populate_by_name``) adds it in its own
``model_config``; pydantic merges that with this one.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

__all__ = ["StrictModel"]


class StrictModel(BaseModel):
    """A pydantic model with the bench's strict validation settings (see the module docstring)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)
