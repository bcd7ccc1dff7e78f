"""Sweeps: many full scenario runs over a grid, a list or random samples of keys.

A sweep file (YAML, validated like a scenario) names a base scenario, or a set
of variants such as ``{baseline: ..., augmented: ...}``, fixed overrides, and
the keys to vary::

    description: simple example over the NN gains
    base: {baseline: simple_baseline, augmented: simple_augmented}
    set: {duration_s: 10}
    grid: {nn.gamma1: [10, 100, 1000], nn.k_z: [1, 10]}
    map: {x: nn.gamma1, y: nn.k_z, metric: rms_tracking_error}

Exactly one of ``grid`` (every combination), ``cases`` (a list of mappings)
or ``random`` (``samples``, ``seed``, ``ranges``, optional ``log``,
``integer`` and ``step`` keys) says which cases to fly.  Every case is flown once per
variant.

A case whose flight condition cannot be trimmed is an outcome of the sweep,
recorded with status ``no_trim`` (like ``departed``), not a failure.

Each finished case is written as ``DIR/cases/<key>.json`` (temp file +
``os.replace``), where the key is a hash of the scenario and every override, so
a sweep started again skips what it finished.  The table ``DIR/results.parquet``
(and ``.csv``) is assembled from those files, one row per case and variant, in
the sweep file's order.  Cases run serially in-process (``workers=1``), in
local worker processes, or on a dask.distributed cluster.  One process at a
time may write a sweep directory (:class:`bench.outdir.DirLock`; a second is
refused); temporaries left by a killed sweep are removed by the next.

This module never imports plotting code (see :mod:`bench.sweep_plots`).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import time
from concurrent.futures import as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator, Mapping

import numpy as np
import pandas as pd
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from bench.errors import UntrimmableError
from bench.atomic_files import atomic_write, atomic_write_text
from bench.outdir import DirLock, check_out_dir
from bench.workers import worker_pool
from bench.scenario import (SCENARIO_DIR, ScenarioError, apply_overrides, format_validation,
                            load_yaml_mapping, read_mapping, resolve_path, validate)

SWEEP_DIR = SCENARIO_DIR / "sweeps"
CASES_DIR = "cases"
RESULTS_STEM = "results"
#: Case statuses written to ``cases/``; ``lost`` (the worker died) is kept in memory only, so it re-runs.
FINISHED_STATUSES = ("ok", "departed", "no_trim", "error")
#: Statuses that are results of the sweep (the others, ``error`` and ``lost``, are failures).
OUTCOME_STATUSES = ("ok", "departed", "no_trim")
#: Most cases in one sweep: each is a full run, and the case list is built up front.
MAX_CASES = 100_000
#: Seconds to wait for a dask scheduler to answer before giving up.
DASK_CONNECT_TIMEOUT_S = 10
RUN_TIME_COLUMNS = ("sim_wall_time_s", "case_wall_time_s")


class SweepError(ScenarioError):
    """A sweep file that cannot be run: the message names the file and the key."""


# --------------------------------------------------------------------------- schema
class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True, allow_inf_nan=False)


def _non_finite(value: Any, where: str) -> str | None:
    """The dotted place of the first NaN/inf inside ``value`` (lists, mappings), or None."""
    if isinstance(value, float) and not math.isfinite(value):
        return where
    if isinstance(value, Mapping):
        return next((w for k, v in value.items() if (w := _non_finite(v, f"{where}.{k}"))), None)
    if isinstance(value, (list, tuple)):
        return next((w for i, v in enumerate(value) if (w := _non_finite(v, f"{where}[{i}]"))), None)
    return None


class RandomSpec(_Strict):
    """``samples`` cases drawn uniformly (log-uniformly for ``log`` keys) from ``ranges``."""

    samples: int = Field(gt=0)
    seed: int = 0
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
        for key in self.log + self.integer + list(self.step):
            if key not in self.ranges:
                raise ValueError(f"{key!r} is listed in log/integer/step but has no range")
        for key, step in self.step.items():
            if not (step > 0 and math.isfinite(step)):
                raise ValueError(f"step of {key!r} must be a positive number, got {step}")
        for key in self.log:
            if self.ranges[key][0] <= 0:
                raise ValueError(f"log-uniform key {key!r} needs a range > 0")
        return self


class MapSpec(_Strict):
    """The two varied keys of the departure/tracking map and the metric it colours."""

    x: str
    y: str
    metric: str = "rms_tracking_error"


class SweepFile(_Strict):
    """A sweep: base scenario(s), fixed overrides, and the cases to fly."""

    description: str = ""
    base: str | dict[str, str]
    fixed: dict[str, Any] = Field(default_factory=dict, alias="set")
    grid: dict[str, list[Any]] | None = None
    cases: list[dict[str, Any]] | None = None
    random: RandomSpec | None = None
    map: MapSpec | None = None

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
        if self.cases is not None and not self.cases:
            raise ValueError("cases: give at least one case")
        bad = _non_finite({"set": self.fixed, "grid": self.grid or {}, "cases": self.cases or []}, "")
        if bad:
            raise ValueError(f"{bad.lstrip('.')}: NaN and infinity are not allowed")
        n = (math.prod(len(v) for v in self.grid.values()) if self.grid is not None
             else len(self.cases) if self.cases is not None else self.random.samples)
        if n * len(self.variants) > MAX_CASES:
            raise ValueError(f"{n} parameter points x {len(self.variants)} variants = "
                             f"{n * len(self.variants)} cases; at most {MAX_CASES} (bench.sweep.MAX_CASES)")
        if self.map is not None:
            for axis in ("x", "y"):
                key = getattr(self.map, axis)
                if key not in self.varied_keys:
                    raise ValueError(f"map.{axis}: {key!r} is not one of the varied keys {self.varied_keys}")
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


# ------------------------------------------------------------------------- cases
@dataclass(frozen=True)
class CaseSpec:
    """One scenario run of a sweep, plain data so it pickles to any worker.

    Attributes
    ----------
    key : str
        ``<variant>-<hash of scenario and overrides>``: the name of its result file.
    index : int
        Position in the sweep (row order of the table).
    variant : str
    scenario : str
        A shipped scenario's name, or an absolute path (which a remote worker must also see).
    params : dict
        The varied keys and their values for this case.
    overrides : dict
        ``set`` then ``params``: everything passed to ``run_scenario``.
    log_dir : str or None
        Where the worker writes the case's log and figures (``--logs``); None keeps no log.
    """

    key: str
    index: int
    variant: str
    scenario: str
    params: dict
    overrides: dict
    log_dir: str | None = None


def _scenario_ref(path: Path) -> str:
    """The shipped name when the file ships (so remote workers resolve it in their own install)."""
    path = path.resolve()
    return path.stem if path.parent == SCENARIO_DIR.resolve() else str(path)


def case_key(variant: str, scenario: str, overrides: Mapping[str, Any]) -> str:
    """A stable name for a case: the variant plus a hash of scenario and overrides."""
    canonical = json.dumps({"scenario": scenario, "overrides": dict(sorted(overrides.items()))},
                           sort_keys=True, default=str)
    digest = hashlib.sha1(canonical.encode()).hexdigest()[:12]
    safe = "".join(c if c.isalnum() or c in "_-" else "_" for c in variant)
    return f"{safe}-{digest}"


def _plain(value: Any) -> Any:
    """numpy scalars -> Python scalars (so keys and JSON do not depend on the sampler)."""
    return value.item() if isinstance(value, np.generic) else value


def parameter_points(sweep: SweepFile) -> list[dict[str, Any]]:
    """The varied keys' values of every case, in a fixed order (deterministic for a seed)."""
    if sweep.grid is not None:
        keys = list(sweep.grid)
        return [dict(zip(keys, values)) for values in itertools.product(*sweep.grid.values())]
    if sweep.cases is not None:
        return [dict(case) for case in sweep.cases]
    spec = sweep.random
    rng = np.random.default_rng(spec.seed)
    points = []
    for _ in range(spec.samples):
        point = {}
        for key, (lo, hi) in spec.ranges.items():
            u = rng.uniform()
            value = (math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo))) if key in spec.log
                     else lo + u * (hi - lo))
            if key in spec.step:
                value = round(value / spec.step[key]) * spec.step[key]
            point[key] = int(round(value)) if key in spec.integer else float(value)
        points.append(point)
    return points


def expand_cases(sweep: SweepFile, scenario_paths: Mapping[str, Path],
                 log_root: Path | None = None) -> list[CaseSpec]:
    """Every (parameter point, variant) as a :class:`CaseSpec`, point-major."""
    specs = []
    for point in parameter_points(sweep):
        point = {k: _plain(v) for k, v in point.items()}
        for variant, path in scenario_paths.items():
            ref = _scenario_ref(path)
            overrides = {**sweep.fixed, **point}
            key = case_key(variant, ref, overrides)
            log_dir = str(log_root / key) if log_root is not None else None
            specs.append(CaseSpec(key, len(specs), variant, ref, point, overrides, log_dir))
    return specs


# ------------------------------------------------------------------------ loading
def resolve_sweep_path(name: str | Path) -> Path:
    """A sweep file as given, or a shipped sweep's name (``simple_gains``)."""
    p = Path(name)
    for candidate in (p, SWEEP_DIR / p, SWEEP_DIR / f"{p}.yaml"):
        if candidate.is_file():
            return candidate
    raise SweepError(f"{name}: no such sweep file (nor a shipped sweep of that name in {SWEEP_DIR})")


def _resolve_base(name: str, sweep_path: Path, source: str) -> Path:
    for candidate in (sweep_path.parent / name, sweep_path.parent / f"{name}.yaml"):
        if candidate.is_file():
            return candidate
    try:
        return resolve_path(name)
    except ScenarioError:
        raise SweepError(f"{source}: no scenario {name!r} (looked beside the sweep file and in "
                         f"{SCENARIO_DIR})") from None


def _has_key(node: Any, keys: list[str]) -> bool:
    """Whether a dotted key names a field of a validated scenario (or a key inside a mapping field)."""
    for k in keys:
        if isinstance(node, BaseModel):
            if k not in type(node).model_fields:
                return False
            node = getattr(node, k)
        elif isinstance(node, dict):
            return True  # free-form mapping (e.g. paper_figures): its keys are checked per case
        else:
            return False
    return True


def check_keys(sweep: SweepFile, scenario_paths: Mapping[str, Path], source: str) -> None:
    """Validate each base scenario with ``set`` and check that every varied key exists in it.

    Values of the varied keys are *not* checked here: a case whose value does not
    validate is recorded with its error and the sweep goes on.
    """
    for variant, path in scenario_paths.items():
        where = f"{source}: base {variant!r} ({path.name})"
        try:
            data = apply_overrides(read_mapping(path), sweep.fixed, where)
            scenario = validate(data, f"{where} with 'set'")
        except SweepError:
            raise
        except ScenarioError as exc:
            raise SweepError(str(exc)) from None
        for key in list(sweep.fixed) + sweep.varied_keys:
            if not _has_key(scenario, key.split(".")):
                section = "set" if key in sweep.fixed and key not in sweep.varied_keys else "varied keys"
                raise SweepError(f"{source}: key {key!r} ({section}): not a key of scenario "
                                 f"{path.stem!r} (see its YAML and bench/scenario.py)")


@dataclass(frozen=True)
class LoadedSweep:
    """A validated sweep file with its base scenarios resolved."""

    path: Path
    sweep: SweepFile
    scenario_paths: dict[str, Path]

    @property
    def name(self) -> str:
        return self.path.stem

    def cases(self, log_root: Path | None = None) -> list[CaseSpec]:
        return expand_cases(self.sweep, self.scenario_paths, log_root)


def load_sweep(name: str | Path) -> LoadedSweep:
    """Read, validate and key-check a sweep file.

    Raises
    ------
    SweepError
        Naming the file and the key, for bad YAML, unknown or missing keys,
        missing base scenarios and varied keys that no base scenario has.
    """
    path = resolve_sweep_path(name)
    source = str(path)
    data = load_yaml_mapping(path, SweepError)
    try:
        sweep = SweepFile.model_validate(data)
    except ValidationError as exc:
        raise SweepError(format_validation(exc, source)) from None
    paths = {variant: _resolve_base(scen, path, f"{source}: key 'base'")
             for variant, scen in sweep.variants.items()}
    check_keys(sweep, paths, source)
    return LoadedSweep(path, sweep, paths)


# --------------------------------------------------------------------- one case
def _flat_scalars(mapping: Mapping, prefix: str) -> dict[str, Any]:
    """Scalar leaves of a nested mapping as ``prefix.a.b`` columns (lists and arrays are left out)."""
    out: dict[str, Any] = {}
    for key, value in mapping.items():
        name = f"{prefix}.{key}"
        value = _plain(value)
        if isinstance(value, Mapping):
            out.update(_flat_scalars(value, name))
        elif isinstance(value, (bool, int, float, str)) or value is None:
            out[name] = value
    return out


def summary_row(summary: Mapping) -> dict[str, Any]:
    """The table columns of one run's summary: how it ended, its metrics, its design scalars."""
    run = summary["run"]
    row = {
        "departed": bool(run["departed"]),
        "departure_time_s": run["departure_time_s"],
        "departure_reason": run["departure_reason"],
        "duration_flown_s": run["duration_flown_s"],
        "sim_wall_time_s": run["wall_time_s"],
    }
    row.update({k: _plain(v) for k, v in summary["metrics"].items()})
    row.update(_flat_scalars(summary.get("design", {}), "design"))
    return row


def run_case(spec: CaseSpec) -> dict:
    """Fly one case; return its record (never raises for a case that fails or departs).

    Top level so that it pickles to worker processes and Dask workers.

    Returns
    -------
    dict
        ``key, index, variant, scenario, params, status`` (``ok``, ``departed``,
        ``no_trim`` or ``error``), ``error`` (``"Type: message"`` or None), ``row`` (the table
        columns of :func:`summary_row`), ``case_wall_time_s``, ``host``, ``pid``.
    """
    from bench.experiment import run_scenario
    start = time.perf_counter()
    record = {"key": spec.key, "index": spec.index, "variant": spec.variant, "scenario": spec.scenario,
              "params": spec.params, "overrides": spec.overrides, "status": "ok", "error": None,
              "row": {}, "host": os.uname().nodename, "pid": os.getpid()}
    try:
        outcome = run_scenario(spec.scenario, spec.overrides, out_dir=spec.log_dir,
                               plots=spec.log_dir is not None)
        if outcome.result.interrupted:   # Ctrl-C inside the serial runner: not a finished case
            raise KeyboardInterrupt
        record["row"] = summary_row(outcome.summary)
        record["status"] = "departed" if outcome.result.departed else "ok"
    except UntrimmableError as exc:   # an outcome at this flight condition, not a failure
        record["status"] = "no_trim"
        record["error"] = str(exc.__cause__ or exc)
    except Exception as exc:  # a case that cannot be flown is a result; the sweep goes on
        record["status"] = "error"
        record["error"] = f"{type(exc).__name__}: {exc}"
    record["case_wall_time_s"] = time.perf_counter() - start
    return record


def lost_record(spec: CaseSpec, exc: BaseException) -> dict:
    """The record of a case whose worker failed (not written, so the next start re-runs it)."""
    return {"key": spec.key, "index": spec.index, "variant": spec.variant, "scenario": spec.scenario,
            "params": spec.params, "overrides": spec.overrides, "status": "lost",
            "error": f"worker failed: {type(exc).__name__}: {exc}", "row": {},
            "case_wall_time_s": float("nan")}


# ---------------------------------------------------------------------- storage
def case_path(out_dir: Path, key: str) -> Path:
    return Path(out_dir) / CASES_DIR / f"{key}.json"


def write_case(out_dir: Path, record: Mapping) -> Path:
    """Write one finished case's record as ``cases/<key>.json``, atomically."""
    path = case_path(out_dir, record["key"])
    atomic_write_text(path, json.dumps(record, indent=1, default=str) + "\n")
    return path


def read_case(out_dir: Path, key: str) -> dict | None:
    """A finished case's record, or None if it is absent, unreadable or not finished."""
    try:
        record = json.loads(case_path(out_dir, key).read_text())
    except (OSError, ValueError):
        return None
    return record if record.get("status") in FINISHED_STATUSES else None


def record_row(record: Mapping, varied_keys: Iterable[str]) -> dict[str, Any]:
    """One table row: case, variant, the varied parameters, status, error, then the summary columns."""
    params = record["params"]
    row: dict[str, Any] = {"case": int(record["index"]), "variant": record["variant"]}
    for key in varied_keys:
        value = params.get(key)
        row[key] = json.dumps(value) if isinstance(value, (list, dict)) else value
    row.update({"status": record["status"], "error": record["error"]})
    row.update(record.get("row", {}))
    row.setdefault("departed", False)
    row["case_wall_time_s"] = record.get("case_wall_time_s")
    row["key"] = record["key"]
    return row


def assemble_table(records: Iterable[Mapping], varied_keys: list[str]) -> pd.DataFrame:
    """The results table, one row per case in sweep order."""
    rows = sorted((record_row(r, varied_keys) for r in records), key=lambda r: r["case"])
    table = pd.DataFrame(rows)
    tail = [c for c in (*RUN_TIME_COLUMNS, "key") if c in table]
    table = table[[c for c in table.columns if c not in tail] + tail]
    if "departure_time_s" in table:
        table["departure_time_s"] = pd.to_numeric(table["departure_time_s"], errors="coerce")
    for col in table.columns[table.dtypes == object]:   # one missing value (None), as Parquet reads back
        table[col] = table[col].astype(object).where(table[col].notna(), None)
    return table


def write_table(out_dir: Path, table: pd.DataFrame) -> tuple[Path, Path]:
    """``results.parquet`` and ``results.csv``, each written via a temp file + ``os.replace``."""
    out_dir = Path(out_dir)
    parquet, csv = out_dir / f"{RESULTS_STEM}.parquet", out_dir / f"{RESULTS_STEM}.csv"
    atomic_write(parquet, lambda tmp: table.to_parquet(tmp, index=False))
    atomic_write(csv, lambda tmp: table.to_csv(tmp, index=False))
    return parquet, csv


# -------------------------------------------------------------------- execution
def _run_serial(specs: list[CaseSpec]) -> Iterator[tuple[CaseSpec, dict]]:
    for spec in specs:
        yield spec, run_case(spec)


def _run_processes(specs: list[CaseSpec], workers: int) -> Iterator[tuple[CaseSpec, dict]]:
    """Local worker processes (:mod:`bench.workers`)."""
    with worker_pool(workers) as pool:
        futures = {pool.submit(run_case, spec): spec for spec in specs}
        for future in as_completed(futures):
            spec = futures[future]
            try:
                yield spec, future.result()
            except Exception as exc:   # worker died (BrokenProcessPool) or the spec did not pickle
                yield spec, lost_record(spec, exc)


def connect_dask(address: str):
    """A ``dask.distributed.Client`` for ``address``, or :class:`SweepError` at once saying why not.

    Refused: dask not installed (it is the optional ``dask`` extra), an address that is not
    ``[scheme://]host:port``, and a scheduler that does not answer within
    :data:`DASK_CONNECT_TIMEOUT_S`.
    """
    import re
    if not re.fullmatch(r"(?:(?:tcp|tls|ucx|ws|wss)://)?[A-Za-z0-9_.\-\[\]:]+:\d{1,5}", address):
        raise SweepError(f"--dask {address}: not a scheduler address; expected [tcp://]HOST:PORT, "
                         f"e.g. tcp://scheduler:8786")
    scheme, _, rest = address.rpartition("://")
    if scheme in ("", "tcp"):   # a refused port answers at once; dask itself retries until its timeout
        import socket
        host, _, port = rest.rpartition(":")
        try:
            socket.create_connection((host.strip("[]"), int(port)), timeout=DASK_CONNECT_TIMEOUT_S).close()
        except OSError as exc:
            raise SweepError(f"--dask {address}: cannot reach a scheduler there "
                             f"({exc.strerror or type(exc).__name__})") from None
    try:
        from dask.distributed import Client
    except ImportError:
        raise SweepError("--dask needs dask.distributed, an optional dependency: "
                         "pip install 'nn-augmentation-bench[dask]'") from None
    try:
        return Client(address, timeout=f"{DASK_CONNECT_TIMEOUT_S}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise SweepError(f"--dask {address}: no dask scheduler answered within "
                         f"{DASK_CONNECT_TIMEOUT_S} s ({type(exc).__name__}: {exc})") from None


def _run_dask(specs: list[CaseSpec], address: Any) -> Iterator[tuple[CaseSpec, dict]]:
    """A dask.distributed cluster: ``address`` is a scheduler address or a ``Client``."""
    from dask.distributed import Client
    from dask.distributed import as_completed as dask_as_completed
    own = not hasattr(address, "submit")
    client = Client(address) if own else address
    futures = {}
    try:
        for spec in specs:
            future = client.submit(run_case, spec, key=f"bench-case-{spec.key}", pure=False)
            futures[future.key] = (future, spec)
        for future in dask_as_completed([f for f, _ in futures.values()]):
            spec = futures[future.key][1]
            try:
                yield spec, future.result()
            except Exception as exc:   # the worker died more often than the scheduler allows
                yield spec, lost_record(spec, exc)
    finally:
        client.cancel([f for f, _ in futures.values() if not f.done()])
        if own:
            client.close()


def execute(specs: list[CaseSpec], workers: int | None = None,
            dask: Any = None) -> Iterator[tuple[CaseSpec, dict]]:
    """Yield ``(spec, record)`` as cases finish.

    Parameters
    ----------
    workers : int or None
        Local worker processes (None: all cores); 1 runs serially in this process.
    dask : str or dask.distributed.Client, optional
        A scheduler address (``tcp://host:8786``) or a client; overrides ``workers``.
    """
    if not specs:
        return iter(())
    if dask is not None:
        return _run_dask(specs, dask)
    workers = min(workers or os.cpu_count() or 1, len(specs))
    return _run_serial(specs) if workers <= 1 else _run_processes(specs, workers)


# ------------------------------------------------------------------------ sweep
@dataclass
class SweepResult:
    """What a sweep did: the table, and which cases ran now and which were already finished."""

    table: pd.DataFrame
    out_dir: Path
    ran: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    interrupted: bool = False

    def count(self, status: str) -> int:
        return int((self.table["status"] == status).sum()) if len(self.table) else 0

    @property
    def failures(self) -> int:
        """Cases that failed (``error``, ``lost``): not results of the sweep but failures of it."""
        return int((~self.table["status"].isin(OUTCOME_STATUSES)).sum()) if len(self.table) else 0


def _progress(total: int, enabled: bool, skipped: int):
    from tqdm import tqdm
    return tqdm(total=total, unit="case", disable=not enabled, dynamic_ncols=True,
                desc=f"sweep ({skipped} done before)" if skipped else "sweep")


def run_sweep(sweep: str | Path | LoadedSweep, out_dir: str | Path, workers: int | None = None,
              dask: Any = None, logs: bool = False, retry_failed: bool = False, progress: bool = True,
              on_case: Callable[[dict], None] | None = None) -> SweepResult:
    """Run every case of a sweep not already finished in ``out_dir``; write the table.

    Parameters
    ----------
    sweep : a sweep file, a shipped sweep's name, or a :class:`LoadedSweep`
    out_dir : directory of ``cases/``, ``results.parquet``, ``results.csv`` (and ``logs/``)
    workers, dask : see :func:`execute`
    logs : keep each case's log and figures in ``out_dir/logs/<key>/``
    retry_failed : run again the cases recorded with an error
    progress : show a progress bar (cases done, failed, ETA) on stderr
    on_case : called with each record as it is written

    Returns
    -------
    SweepResult
        ``interrupted`` is True after Ctrl-C (or SIGTERM in the CLI): the finished
        cases are kept and the table holds them; the next start resumes.

    Raises
    ------
    SweepError
        For a bad sweep file or an unusable ``dask`` address (before anything runs).
    bench.errors.OutputDirError
        For an ``out_dir`` that cannot be written or that another process is writing.
    """
    loaded = sweep if isinstance(sweep, LoadedSweep) else load_sweep(sweep)
    out = check_out_dir(out_dir, replace=False)
    client = connect_dask(dask) if isinstance(dask, str) else dask
    try:
        with DirLock(out):
            out.mkdir(parents=True, exist_ok=True)
            _clean_stale_files(out)
            return _run_locked(loaded, Path(out_dir), workers, client, logs, retry_failed, progress,
                               on_case)
    finally:
        if client is not None and client is not dask:
            client.close()


def _clean_stale_files(out: Path) -> None:
    """Temporary files of writers killed mid-write (``atomic_write``'s ``.<name>.*.tmp``)."""
    for folder in (out, out / CASES_DIR):
        if folder.is_dir():
            for tmp in folder.glob(".*.tmp"):
                tmp.unlink(missing_ok=True)


def _run_locked(loaded: LoadedSweep, out: Path, workers, dask, logs, retry_failed, progress,
                on_case) -> SweepResult:
    specs = loaded.cases(out / "logs" if logs else None)
    records: dict[str, dict] = {}
    pending = []
    for spec in specs:
        done = read_case(out, spec.key)
        if done is not None and not (retry_failed and done["status"] == "error"):
            records[spec.key] = {**done, "index": spec.index}
        else:
            pending.append(spec)
    result = SweepResult(pd.DataFrame(), out, skipped=list(records))
    failed = departed = 0
    bar = _progress(len(pending), progress, len(records))
    try:
        for spec, record in execute(pending, workers, dask):
            if record["status"] in FINISHED_STATUSES:
                write_case(out, record)
            records[spec.key] = record
            result.ran.append(spec.key)
            failed += record["status"] not in OUTCOME_STATUSES
            departed += record["status"] == "departed"
            bar.set_postfix(failed=failed, departed=departed, refresh=False)
            bar.update()
            if on_case is not None:
                on_case(record)
    except KeyboardInterrupt:
        result.interrupted = True
    finally:
        bar.close()
    result.table = assemble_table(records.values(), loaded.sweep.varied_keys)
    if len(result.table):
        write_table(out, result.table)
    return result


def comparable(table: pd.DataFrame) -> pd.DataFrame:
    """The table without its run-time columns: equal for equal sweep files (determinism checks)."""
    return table.drop(columns=[c for c in RUN_TIME_COLUMNS if c in table]).reset_index(drop=True)
