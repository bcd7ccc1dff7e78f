"""A sweep's cases: expansion from the file, keys (hashes of scenario and overrides), one case's
run, and the case store (``cases/<key>.json``) the results table is assembled from."""

from __future__ import annotations

import functools
import hashlib
import itertools
import json
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Iterator, Mapping

import numpy as np
import pandas as pd
from pydantic import BaseModel, ValidationError

from bench.config.file_kinds import wrong_kind
from bench.errors import ScenarioError, SweepError, UntrimmableError
from bench.io.atomic_files import atomic_write, atomic_write_text
from bench.config.scenario import (SCENARIO_DIR, Scenario, apply_overrides, format_validation,
                            load_yaml_mapping, read_mapping, resolve_path, validate, validation_problems,
                            with_yaml_suffix)
from bench.sim import kept_models
from bench.studies.sweep.schema import (CASES_DIR, FINISHED_STATUSES, RESULTS_STEM, RUN_TIME_COLUMNS, SWEEP_DIR,
                                RandomSpec, SweepFile, TABLE_CHUNK_ROWS)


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


def iter_parameter_points(sweep: SweepFile) -> Iterator[dict[str, Any]]:
    """The varied keys' values of every case, one at a time, in a fixed order (deterministic
    for a seed): a 10,000-draw Monte Carlo is never held as a list."""
    if sweep.grid is not None:
        keys = list(sweep.grid)
        for values in itertools.product(*sweep.grid.values()):
            yield dict(zip(keys, values))
        return
    if sweep.cases is not None:
        for case in sweep.cases:
            yield dict(case)
        return
    spec = sweep.random
    rng = np.random.default_rng(spec.seed)
    for _ in range(spec.samples):
        yield {key: draw_value(spec, key, rng.uniform()) for key in spec.ranges}


def draw_value(spec: RandomSpec, key: str, u: float) -> int | float:
    """The value of ``key`` at the fraction ``u`` in [0, 1] of its range: uniform (log-uniform
    for a ``log`` key), rounded to its ``step`` or to an integer as the sweep file says.

    The Monte Carlo draws (``u`` uniform) and the worst-case search (``u`` chosen by the
    optimizer, :mod:`bench.studies.worst_case`) both map through it.
    """
    lo, hi = spec.ranges[key]
    value = (math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo))) if key in spec.log
             else lo + u * (hi - lo))
    return rounded_draw(spec, key, value)


def rounded_draw(spec: RandomSpec, key: str, value: float) -> int | float:
    """A value of ``key``'s range rounded to its ``step`` or to an integer, as the sweep file says."""
    if key in spec.step:
        value = round(value / spec.step[key]) * spec.step[key]
    return int(round(value)) if key in spec.integer else float(value)


def parameter_points(sweep: SweepFile) -> list[dict[str, Any]]:
    """The varied keys' values of every case, in a fixed order (deterministic for a seed)."""
    return list(iter_parameter_points(sweep))


def iter_cases(sweep: SweepFile, scenario_paths: Mapping[str, Path],
               log_root: Path | None = None) -> Iterator[CaseSpec]:
    """Every (parameter point, variant) as a :class:`CaseSpec`, point-major, one at a time."""
    index = 0
    refs = {variant: _scenario_ref(path) for variant, path in scenario_paths.items()}
    for point in iter_parameter_points(sweep):
        point = {k: _plain(v) for k, v in point.items()}
        for variant, ref in refs.items():
            overrides = {**sweep.fixed, **point}
            key = case_key(variant, ref, overrides)
            log_dir = str(log_root / key) if log_root is not None else None
            yield CaseSpec(key, index, variant, ref, point, overrides, log_dir)
            index += 1


def expand_cases(sweep: SweepFile, scenario_paths: Mapping[str, Path],
                 log_root: Path | None = None) -> list[CaseSpec]:
    """Every (parameter point, variant) as a :class:`CaseSpec`, point-major."""
    return list(iter_cases(sweep, scenario_paths, log_root))


# ------------------------------------------------------------------------ loading
def resolve_sweep_path(name: str | Path) -> Path:
    """A sweep file as given, or a shipped sweep's name (``simple_gains``), or last the path
    given with ``.yaml`` added (:func:`bench.config.scenario.with_yaml_suffix`)."""
    p = Path(name)
    for candidate in (p, SWEEP_DIR / p, SWEEP_DIR / f"{p}.yaml", *with_yaml_suffix(p)):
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


def _value_at(node: Any, keys: list[str]) -> Any:
    """The value of a dotted key of a validated scenario (None past a free-form mapping)."""
    for k in keys:
        node = getattr(node, k, None) if isinstance(node, BaseModel) else None
    return node


def check_keys(sweep: SweepFile, scenario_paths: Mapping[str, Path], source: str) -> None:
    """Validate each base scenario with ``set`` and check that every varied key exists in it,
    and that a random range of a whole-number key is rounded (``random.integer``).

    Other values of the varied keys are *not* checked here: a case whose value does not
    validate is recorded with its error and the sweep goes on.
    """
    for variant, path in scenario_paths.items():
        where = f"{source}: base {variant!r} ({path.name})"
        try:
            data = apply_overrides(read_mapping(path), sweep.fixed, where)
            scenario = validate(data, f"{where} with 'set'", path)
        except SweepError:
            raise
        except ScenarioError as exc:
            raise SweepError(str(exc)) from None
        for key in list(sweep.fixed) + sweep.varied_keys:
            if not _has_key(scenario, key.split(".")):
                section = "set" if key in sweep.fixed and key not in sweep.varied_keys else "varied keys"
                raise SweepError(f"{source}: key {key!r} ({section}): not a key of scenario "
                                 f"{path.stem!r} (see its YAML and bench/config/scenario.py)")
        random = sweep.random
        for key in (random.ranges if random is not None else ()):
            value = _value_at(scenario, key.split("."))
            if (isinstance(value, int) and not isinstance(value, bool) and key not in random.integer
                    and key not in random.step):
                raise SweepError(f"{source}: key 'random.ranges.{key}': scenario {path.stem!r} takes a "
                                 f"whole number there ({value}) and a range draws real numbers; list "
                                 f"it under random.integer, which rounds each draw")


def check_range_ends(sweep: SweepFile, scenario_paths: Mapping[str, Path], source: str) -> None:
    """Refuse, before anything flies, a ``random`` range whose draws near an end its key itself
    refuses, whatever the other keys: a gain's range reaching below 0, a range over a boolean or
    a section.  The key's bounds are an interval, so the draws just inside the ends show it.
    Each key is drawn alone on each base (with ``set``); a problem that depends on the other
    keys stays the case's own outcome, recorded when it flies, as a grid's or a case's values
    are (``docs/sweeps.md``).  The draws checked are the floats next to each end, rounded as the
    file says (``step``, ``integer``).

    Raises
    ------
    bench.errors.SweepError
        Naming the file, ``random.ranges.<key>``, the end, what the key expects and the base.
    """
    spec = sweep.random
    if spec is None:
        return
    for variant, path in scenario_paths.items():
        base = apply_overrides(read_mapping(path), sweep.fixed, str(path))
        for key in spec.ranges:
            lo, hi = spec.ranges[key]      # the floats just inside the ends: a draw is almost
            for inside, end in ((np.nextafter(lo, hi), "low"), (np.nextafter(hi, lo), "high")):
                value = rounded_draw(spec, key, float(inside))   # never an end, so a range [0, 1]
                # of a key that must be > 0 is fine
                try:
                    Scenario.model_validate(apply_overrides(base, {key: value}, str(path)),
                                            context={"scenario_file": path})
                except ValidationError as exc:
                    for loc, msg, got in validation_problems(exc):
                        if loc == key or loc.startswith(key + "."):
                            raise SweepError(f"{source}: key 'random.ranges.{key}': its draws near the "
                                             f"{end} end: {msg}{got} (base {variant!r}, {path.name})") from None


def varied_over(key: str, varied: Iterable[str]) -> str | None:
    """The first of the ``varied`` dotted keys that sets ``key``: the key itself, one inside
    it or one around it (``nn`` and ``nn.k_z`` overlap); None when none does."""
    return next((v for v in varied if v == key or v.startswith(key + ".") or key.startswith(v + ".")), None)


def check_set_not_varied(sweep: SweepFile, source: str) -> None:
    """Refuse a key both fixed (``set``) and varied: each case's value would replace the fixed
    one without a word, so ``set`` would say what no case flies.

    Raises
    ------
    bench.errors.SweepError
        Naming the file, ``set.<key>`` and where else the key is given.
    """
    varied = "grid" if sweep.grid is not None else "cases" if sweep.cases is not None else "random.ranges"
    for key, value in sweep.fixed.items():
        other = varied_over(key, sweep.varied_keys)
        if other is not None:
            also = "also varied" if other == key else f"inside or around the varied {other!r}"
            raise SweepError(f"{source}: key 'set.{key}': {also} ({varied}), whose values would "
                             f"replace set's {value!r} in every case; give it in one of them")


def check_steps(spec: RandomSpec | None, source: str) -> None:
    """Refuse a ``random.step`` that rounds draws out of their range: rounding is monotone, so
    every draw stays within ``[low, high]`` exactly when the ends, rounded, do.  A step larger
    than the range's width rounds every draw to one multiple (``step: 10`` over ``[1, 2]``: all 0).

    Raises
    ------
    bench.errors.SweepError
        Naming the file, ``random.step.<key>``, the step and the range.
    """
    for key, step in (spec.step.items() if spec is not None else ()):
        lo, hi = spec.ranges[key]
        lo_r, hi_r = round(lo / step) * step, round(hi / step) * step
        slack = 1e-9 * max(abs(lo), abs(hi), hi - lo)     # rounding's, not the step's: a step of
        # 1e300 over [1, 2] rounds every draw to 0, which a slack of 1e-9 step would have let by
        if lo_r >= lo - slack and hi_r <= hi + slack:
            continue
        where = f"{source}: key 'random.step.{key}': step {step:g}"
        if step > hi - lo:
            raise SweepError(f"{where} is larger than the width {hi - lo:g} of its range [{lo:g}, {hi:g}], "
                             f"so draws round to {lo_r:g} .. {hi_r:g}, outside the range; give a step at "
                             f"most the width, with the range's ends multiples of it")
        raise SweepError(f"{where} rounds the ends of its range [{lo:g}, {hi:g}] to {lo_r:g} and {hi_r:g}, "
                         f"so draws near an end leave the range; give ends that are multiples of the step")


def check_integers(spec: RandomSpec | None, source: str) -> None:
    """Refuse a ``random.integer`` key whose range has draws that round out of it: rounding is
    monotone, so the draws just inside the ends (a draw is never exactly an end) show it.
    ``[0.2, 0.4]`` rounds every draw to 0; ``[-0.499, 3.499]`` (0 to 3, equally likely) and
    ``[0.5, 2.5]`` are fine.

    Raises
    ------
    bench.errors.SweepError
        Naming the file, ``random.integer``, the key and its range.
    """
    for key in (spec.integer if spec is not None else ()):
        lo, hi = spec.ranges[key]
        inside = 1e-9 * max(hi - lo, 1e-300)
        lo_r, hi_r = round(lo + inside), round(hi - inside)
        if lo_r < lo or hi_r > hi:
            raise SweepError(f"{source}: key 'random.integer': {key!r} over [{lo:g}, {hi:g}] rounds its draws "
                             f"to {lo_r} .. {hi_r}, outside the range; give a range that holds the whole "
                             f"numbers to draw ([n - 0.499, m + 0.499] draws n .. m equally likely)")


@dataclass(frozen=True)
class LoadedSweep:
    """A validated sweep file with its base scenarios resolved."""

    path: Path
    sweep: SweepFile
    scenario_paths: dict[str, Path]

    @property
    def name(self) -> str:
        return self.path.stem

    @functools.cached_property
    def bases(self) -> dict[str, Scenario]:
        """Each variant's base scenario with ``set``, validated (once, for the notes below)."""
        return {variant: validate(apply_overrides(read_mapping(path), self.sweep.fixed, str(path)), str(path))
                for variant, path in self.scenario_paths.items()}

    def cases(self, log_root: Path | None = None) -> list[CaseSpec]:
        return list(self.iter_cases(log_root))

    def iter_cases(self, log_root: Path | None = None) -> Iterator[CaseSpec]:
        """The cases one at a time (:func:`iter_cases`); what :meth:`cases` lists."""
        return iter_cases(self.sweep, self.scenario_paths, log_root)


def idle_command_notes(loaded: LoadedSweep) -> list[str]:
    """What of the command never moves in the sweep's runs, once per file: each note of the
    base scenarios with ``set`` (:meth:`bench.config.scenario.Scenario.idle_commands`) once,
    naming the file and the first variant that has it; none when the cases vary
    ``duration_s`` or the command (each case then has its own)."""
    varied = loaded.sweep.varied_keys
    if any(k == "duration_s" or k == "command" or k.startswith(("command.", "command[")) for k in varied):
        return []
    notes: dict[str, str] = {}
    for variant, scenario in loaded.bases.items():
        for note in scenario.idle_commands():
            notes.setdefault(note, variant)
    return [f"{loaded.path}: base {variant!r} with set: {note}" for note, variant in notes.items()]


def inert_key_notes(loaded: LoadedSweep) -> list[str]:
    """The sweep's keys (``set`` and varied) that change nothing for a base scenario flying
    another adaptive law, once per base (:meth:`bench.config.scenario.Scenario.inert_keys`: a
    law's keys where the law is not enabled), saying so when every varied key is one (its
    cases then repeat one flight).  A baseline base is left out: flying it at every point of
    a law's keys is how a sweep pairs each case with its baseline."""
    sweep, notes = loaded.sweep, []
    keys = list(sweep.fixed) + list(sweep.varied_keys)
    for variant, scenario in loaded.bases.items():
        inert = scenario.inert_keys(keys) if scenario.adaptive is not None else []
        if not inert:
            continue
        varied_inert = not any(scenario.inert_keys([k]) == [] for k in sweep.varied_keys)
        repeat = "; its cases repeat one flight" if varied_inert and sweep.varied_keys else ""
        notes += [f"{loaded.path}: base {variant!r}: {n}{repeat}" for n in inert]
    return notes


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
        raise SweepError(wrong_kind(data, source, "sweep file") or format_validation(exc, source)) from None
    paths = {variant: _resolve_base(scen, path, f"{source}: key 'base'")
             for variant, scen in sweep.variants.items()}
    check_set_not_varied(sweep, source)
    check_map_metric(sweep, source)
    check_steps(sweep.random, source)
    check_integers(sweep.random, source)
    check_keys(sweep, paths, source)
    check_range_ends(sweep, paths, source)
    return LoadedSweep(path, sweep, paths)


# ------------------------------------------------------------------ metric names
#: The table columns of :func:`summary_row` and :func:`record_row` that are numbers of a run
#: besides its metrics and its ``design.`` and ``robustness.`` entries.
RUN_COLUMNS = ("departed", "departure_time_s", "duration_flown_s", "sim_wall_time_s", "case_wall_time_s")
#: Prefixes of the table columns a run's summary names for itself (its design facts, its
#: requirements): which exist is known only once a case has flown.
RUN_PREFIXES = ("design.", "robustness.")


@functools.cache
def metric_names() -> tuple[frozenset[str], frozenset[str]]:
    """The metric names :func:`bench.analysis.metrics.run_metrics` gives on some plant, and those
    it also gives per controlled output (``<name>_<i>``): read off its results on two small
    logs with every signal it reads (one and two outputs, the aircraft's elevon channels)."""
    from bench.analysis.metrics import LAW_NORM_COLUMNS, run_metrics
    ramp = np.linspace(0.0, 1.0, 4)
    signals = {c: ramp for c in ("u", "u_nominal", "u_adaptive", "u_robust", "nn_weight_norm",
                                 "elevon_pos_deg", "elevon_rate_deg_s", *LAW_NORM_COLUMNS)}
    plant = {"actuator": {"rate_limit_deg_s": 1.0, "position_limit_deg": 1.0}}
    names = []
    for outputs in (("",), ("_0", "_1")):
        frame = pd.DataFrame({**signals, **{f"{c}{i}": ramp for i in outputs for c in ("y", "y_model", "y_cmd")}})
        frame.attrs["metadata"] = {"plant": plant}
        names.append(set(run_metrics(frame, 0.01)))
    per_output = {n[:-2] for n in names[1] if n.endswith("_0")}
    return frozenset(names[0] | names[1]), frozenset(per_output)


def is_run_column(name: str) -> bool:
    """Whether ``name`` can be a numeric column of a sweep's table for some run: a metric
    (:func:`metric_names`, per output too), a run column, or a ``design.``/``robustness.`` entry."""
    from bench.analysis.metrics import MAPPED_CONTROL_METRIC
    metrics, per_output = metric_names()
    base, _, index = name.rpartition("_")
    return (name in metrics or name in RUN_COLUMNS or name.startswith(RUN_PREFIXES)
            or (index.isdigit() and base in per_output) or MAPPED_CONTROL_METRIC.fullmatch(name) is not None)


def check_map_metric(sweep: SweepFile, source: str) -> None:
    """Refuse a ``map.metric`` that no run of the bench has as a column, before anything flies
    (a ``design.`` or ``robustness.`` name is checked once the cases have flown).

    Raises
    ------
    bench.errors.SweepError
        Naming the file, ``map.metric``, the name given and the nearest metric names.
    """
    metric = sweep.map.metric if sweep.map is not None else None
    if metric is None or is_run_column(metric):
        return
    import difflib
    metrics, per_output = metric_names()
    known = sorted(m for m in metrics if not (m.rpartition("_")[2].isdigit()
                                              and m.rpartition("_")[0] in per_output)) + list(RUN_COLUMNS)
    near = difflib.get_close_matches(metric, known, n=3, cutoff=0.5)
    hint = (f"did you mean {', '.join(near)}?" if near
            else f"the metrics: {', '.join(known)} (and the tracking ones per output, <name>_<i>)")
    raise SweepError(f"{source}: key 'map.metric': {metric!r} is no metric the bench computes "
                     f"(bench/analysis/metrics.py) nor a column of a run ({', '.join(p + '<name>' for p in RUN_PREFIXES)}); "
                     f"{hint}")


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
    """The table columns of one run's summary: how it ended, its metrics, its design scalars,
    and ``robustness.<name>`` of each requirement when the scenario has ``requirements:``."""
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
    # a scenario (or the sweep's set) with `requirements:`: each one's STL robustness
    row.update({f"robustness.{name}": value for name, value
                in summary.get("requirements", {}).get("robustness", {}).items()})
    return row


def run_case(spec: CaseSpec, design: Mapping | None = None) -> dict:
    """Fly one case; return its record (never raises for a case that fails or departs).

    Top level so that it pickles to worker processes and Dask workers.  ``design``: the
    linearisations this process would otherwise compute, computed by the sweep's own process
    (:func:`bench.flight.build.known_derivatives`; the same code, so the same bits).

    Returns
    -------
    dict
        ``key, index, variant, scenario, params, status`` (``ok``, ``departed``,
        ``no_trim`` or ``error``), ``error`` (``"Type: message"`` or None), ``row`` (the table
        columns of :func:`summary_row`), ``case_wall_time_s``, ``host``, ``pid``.
    """
    from bench.flight.experiment import fly_whole
    start = time.perf_counter()
    if design:
        from bench.flight.build import preset_derivatives
        preset_derivatives(design)
    record = {"key": spec.key, "index": spec.index, "variant": spec.variant, "scenario": spec.scenario,
              "params": spec.params, "overrides": spec.overrides, "status": "ok", "error": None,
              "row": {}, "host": os.uname().nodename, "pid": os.getpid()}
    try:
        with kept_models.lending():      # the JSBSim models this process loaded before, restored
            # Ctrl-C inside the serial runner raises KeyboardInterrupt: not a finished case
            outcome = fly_whole(spec.scenario, spec.overrides, out_dir=spec.log_dir,
                                plots=spec.log_dir is not None)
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


#: What a case record holds for the table to be built from it (:func:`record_row`).
RECORD_KEYS = ("key", "index", "variant", "params", "status", "error")


def read_case(out_dir: Path, key: str) -> dict | None:
    """A finished case's record, or None (the case is flown again) if it is absent, unreadable,
    not the whole record of case ``key`` (a damaged file, one edited by hand or written by
    another program: JSON that is not an object, or lacks :data:`RECORD_KEYS`), or not finished."""
    try:
        record = json.loads(case_path(out_dir, key).read_text())
    except (OSError, ValueError):
        return None
    if (not isinstance(record, dict) or any(k not in record for k in RECORD_KEYS)
            or record["key"] != key or not isinstance(record["params"], dict)
            or not isinstance(record.get("row", {}), dict) or not isinstance(record["index"], int)):
        return None
    return record if record["status"] in FINISHED_STATUSES else None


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
    """The results table, one row per case in sweep order (``records`` in any order)."""
    rows = sorted((record_row(r, varied_keys) for r in records), key=lambda r: r["case"])
    return table_of_rows(rows)


def table_of_rows(rows: Iterable[Mapping], chunk_rows: int = TABLE_CHUNK_ROWS) -> pd.DataFrame:
    """The results table of rows already in sweep order (:func:`record_row`), built
    ``chunk_rows`` rows at a time: the rows are never all held as dicts, and the table is the
    one a single ``pandas.DataFrame(rows)`` gives (same columns, order and dtypes)."""
    table = _frame_in_chunks(rows, chunk_rows)
    tail = [c for c in (*RUN_TIME_COLUMNS, "key") if c in table]
    table = table[[c for c in table.columns if c not in tail] + tail]
    if "departure_time_s" in table:
        table["departure_time_s"] = pd.to_numeric(table["departure_time_s"], errors="coerce")
    for col in table.columns[table.dtypes == object]:   # one missing value (None), as Parquet reads back
        table[col] = table[col].astype(object).where(table[col].notna(), None)
    return table


def _frame_in_chunks(rows: Iterable[Mapping], chunk_rows: int) -> pd.DataFrame:
    """``pandas.DataFrame(list(rows))``, from frames of ``chunk_rows`` rows.  A column whose
    chunks pandas typed differently (missing or None in one, say) is typed again from all its
    values, the way the one frame would have typed it."""
    chunks, buffer = [], []
    for row in rows:
        buffer.append(row)
        if len(buffer) == chunk_rows:
            chunks.append(pd.DataFrame(buffer))
            buffer = []
    if buffer or not chunks:
        chunks.append(pd.DataFrame(buffer))
    if len(chunks) == 1:
        return chunks[0]
    table = pd.concat(chunks, ignore_index=True, sort=False)
    for col in table.columns:
        if len({c[col].dtype if col in c else None for c in chunks}) > 1:
            table[col] = pd.DataFrame([{col: v} for v in table[col].astype(object)])[col]
    return table


def write_table(out_dir: Path, table: pd.DataFrame) -> tuple[Path, Path]:
    """``results.parquet`` and ``results.csv``, each written via a temp file + ``os.replace``,
    :data:`TABLE_CHUNK_ROWS` rows at a time (one Parquet row group each): the table is never
    copied whole into Arrow's memory or into text."""
    out_dir = Path(out_dir)
    parquet, csv = out_dir / f"{RESULTS_STEM}.parquet", out_dir / f"{RESULTS_STEM}.csv"
    atomic_write(parquet, lambda tmp: _write_parquet(table, tmp))
    atomic_write(csv, lambda tmp: _write_csv(table, tmp))
    return parquet, csv


def _slices(table: pd.DataFrame) -> Iterator[pd.DataFrame]:
    for start in range(0, max(len(table), 1), TABLE_CHUNK_ROWS):
        yield table.iloc[start:start + TABLE_CHUNK_ROWS]


def _write_parquet(table: pd.DataFrame, path: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq
    schema = pa.Schema.from_pandas(table, preserve_index=False)
    with pq.ParquetWriter(path, schema) as writer:
        for part in _slices(table):
            writer.write_table(pa.Table.from_pandas(part, schema=schema, preserve_index=False))


def _write_csv(table: pd.DataFrame, path: Path) -> None:
    with open(path, "w", newline="") as f:
        for i, part in enumerate(_slices(table)):
            part.to_csv(f, index=False, header=i == 0)
