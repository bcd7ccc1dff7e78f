"""Sweep files: their schema and limits (a grid, a list or random samples of scenario keys)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

from pydantic import ConfigDict, Field, model_validator

from bench.config.base import StrictModel
from bench.resources import SCENARIO_DIR


SWEEP_DIR = SCENARIO_DIR / "sweeps"
CASES_DIR = "cases"
RESULTS_STEM = "results"
#: Case statuses written to ``cases/``; ``lost`` (the worker died) is kept in memory only, so it re-runs.
FINISHED_STATUSES = ("ok", "departed", "no_trim", "error")
#: Statuses that are results of the sweep (the others, ``error`` and ``lost``, are failures).
OUTCOME_STATUSES = ("ok", "departed", "no_trim")
#: Most cases in one sweep: each is a full run (the cases themselves are made one at a time).
MAX_CASES = 100_000
#: Seconds to wait for a dask scheduler to answer before giving up.
DASK_CONNECT_TIMEOUT_S = 10
RUN_TIME_COLUMNS = ("sim_wall_time_s", "case_wall_time_s")
#: Rows of the results table assembled at a time from the case files (bounded memory).
TABLE_CHUNK_ROWS = 200
#: Cases handed to each worker ahead of the one it flies (the rest wait as specifications
#: not yet made: a sweep's memory does not grow with its number of cases).
CASES_IN_FLIGHT_PER_WORKER = 2


# --------------------------------------------------------------------------- schema
class _SweepModel(StrictModel):
    # SweepFile.fixed (YAML key `set`) may also be given by its field name, from Python
    model_config = ConfigDict(populate_by_name=True)


def _non_finite(value: Any, where: str) -> str | None:
    """The dotted place of the first NaN/inf inside ``value`` (lists, mappings), or None."""
    if isinstance(value, float) and not math.isfinite(value):
        return where
    if isinstance(value, Mapping):
        return next((w for k, v in value.items() if (w := _non_finite(v, f"{where}.{k}"))), None)
    if isinstance(value, (list, tuple)):
        return next((w for i, v in enumerate(value) if (w := _non_finite(v, f"{where}[{i}]"))), None)
    return None


class RandomSpec(_SweepModel):
    """``samples`` cases drawn uniformly (log-uniformly for ``log`` keys) from ``ranges``."""

    samples: int = Field(gt=0)
    seed: int = Field(0, ge=0, description="numpy.random.default_rng's seed: a whole number >= 0")
    ranges: dict[str, tuple[float, float]] = Field(min_length=1)
    log: list[str] = Field(default_factory=list, description="keys drawn log-uniformly")
    integer: list[str] = Field(default_factory=list, description="keys rounded to integers")
    step: dict[str, float] = Field(default_factory=dict,
                                   description="keys rounded to a multiple of a step (a delay in whole dt)")

    @model_validator(mode="after")
    def _consistent(self):
        for key, (lo, hi) in self.ranges.items():
            if not lo < hi:
                raise ValueError(f"range of {key!r} must be [low, high] with low < high, got [{lo}, {hi}]")
            if not math.isfinite(hi - lo):   # every uniform draw low + u (high - low) is then inf
                raise ValueError(f"range of {key!r}: its width {hi:g} - ({lo:g}) overflows a float "
                                 f"(every draw would be infinite); give a narrower range")
        for key in self.log + self.integer + list(self.step):
            if key not in self.ranges:
                raise ValueError(f"{key!r} is listed in log/integer/step but has no range")
        for key, step in self.step.items():
            if not (step > 0 and math.isfinite(step)):
                raise ValueError(f"step of {key!r} must be a positive number, got {step}")
            if key in self.ranges and not math.isfinite(max(map(abs, self.ranges[key])) / step):
                raise ValueError(f"step of {key!r}, {step:g}, is too fine for its range {list(self.ranges[key])}: "
                                 f"a draw over the step overflows a float; give a step of the range's scale")
        for key in self.log:
            if self.ranges[key][0] <= 0:
                raise ValueError(f"log-uniform key {key!r} needs a range > 0")
        return self


class MapSpec(_SweepModel):
    """The two varied keys of the departure/tracking map and the metric it colours."""

    x: str
    y: str
    metric: str = "rms_tracking_error"


class SweepFile(_SweepModel):
    """A sweep: base scenario(s), fixed overrides, and the cases to fly."""

    description: str = ""
    base: str | dict[str, str]
    fixed: dict[str, Any] = Field(default_factory=dict, alias="set")
    grid: dict[str, list[Any]] | None = None
    cases: list[dict[str, Any]] | None = None
    random: RandomSpec | None = None
    map: MapSpec | None = None
    monte_carlo: bool = Field(False, description="a Monte Carlo over the random draws: bench sweep "
                              "writes its statistics (bench.studies.sweep.monte_carlo)")

    @model_validator(mode="after")
    def _one_source(self):
        given = [k for k in ("grid", "cases", "random") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of grid, cases, random (got {given or 'none'})")
        if isinstance(self.base, dict) and not self.base:
            raise ValueError("base: name at least one variant")
        if self.grid is not None:
            if not self.grid:
                raise ValueError("grid: name at least one key")
            empty = [k for k, v in self.grid.items() if not v]
            if empty:
                raise ValueError(f"grid: key {empty[0]!r} has no values")
        if self.monte_carlo and self.random is None:
            raise ValueError("monte_carlo: true needs random draws (a 'random' section)")
        if self.cases is not None and not self.cases:
            raise ValueError("cases: give at least one case")
        bad = _non_finite({"set": self.fixed, "grid": self.grid or {}, "cases": self.cases or []}, "")
        if bad:
            raise ValueError(f"{bad.lstrip('.')}: NaN and infinity are not allowed")
        n = (math.prod(len(v) for v in self.grid.values()) if self.grid is not None
             else len(self.cases) if self.cases is not None else self.random.samples)
        if n * len(self.variants) > MAX_CASES:
            raise ValueError(f"{n} parameter points x {len(self.variants)} variants = "
                             f"{n * len(self.variants)} cases; at most {MAX_CASES} (bench.studies.sweep.MAX_CASES)")
        if self.map is not None:
            for axis in ("x", "y"):
                key = getattr(self.map, axis)
                if key not in self.varied_keys:
                    raise ValueError(f"map.{axis}: {key!r} is not one of the varied keys {self.varied_keys}")
            if self.map.x == self.map.y:
                raise ValueError(f"map: x and y are both {self.map.x!r}; a map needs two varied keys")
        return self

    @property
    def variants(self) -> dict[str, str]:
        """Variant label -> scenario name (one variant, named after the scenario, for a single base)."""
        return dict(self.base) if isinstance(self.base, dict) else {Path(self.base).stem: self.base}

    @property
    def varied_keys(self) -> list[str]:
        if self.grid is not None:
            return list(self.grid)
        if self.random is not None:
            return list(self.random.ranges)
        return list(dict.fromkeys(k for case in self.cases for k in case))
