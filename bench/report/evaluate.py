"""``bench evaluate``: one scorecard for a baseline and its adaptive variants.

What a variant is judged by, one job each (:class:`Job`), each a plain-data result:

* ``nominal``: the scenario as written: tracking (peak and rms ``|y - y_model|`` per output),
  control activity (peak plant-input rate, reversals per second), requirement robustness
  when the scenario states requirements;
* ``delay_margin``: the time-delay margin (:mod:`bench.studies.delay_margin`), with the linear
  prediction of the baseline beside it;
* ``gain_up`` / ``gain_down``: the loop-gain margin each way (:mod:`bench.studies.gain_margin`), with
  the linear gain margins of the baseline;
* ``failure:<case>``: each case of a failure set flown from its start time (departs or not,
  peak error, recovery);
* Monte Carlo over a sweep file's ``random.ranges`` (:mod:`bench.studies.sweep`): departure
  probability with its Clopper-Pearson interval, error percentiles;
* the worst case found by search over the same ranges (:mod:`bench.studies.worst_case`).

The variants: the baseline (the first scenario with every adaptive law switched off) and each
scenario's own law.  They must fly the same aircraft, baseline controller and command: a
scorecard compares laws, not aircraft.

Resumable: each job's result is written to ``OUT/parts/<variant>/<job>.json`` (atomically,
with the inputs it was computed from) as it finishes, and a later ``bench evaluate`` with the
same inputs reads it instead of flying again; the Monte Carlo draws resume through the sweep's
own per-case records (``OUT/monte_carlo/<variant>/``).  The scorecard files
(``scorecard.json``, ``scorecard.md``, ``scorecard.png``, ``scorecard.html``) are written
last, each whole.

Budgets (:class:`Budgets`): ``--quick`` is a first look (:data:`QUICK`), the default the full
evaluation (:data:`FULL`); both are written into the scorecard.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Sequence

from bench.errors import WorkerLostError
from bench.parallel.workers import WORKER_DIED
from bench.studies.delay_margin import TRACKING_BOUND_PCT
from bench.studies.notices import Warn, warn_idle_commands, warn_on_stderr

#: Shipped Monte Carlo ranges used when a flying-wing evaluation names none.
DEFAULT_RANGES = "monte_carlo_600"
#: Shipped failure set used when a flying-wing evaluation names none.
DEFAULT_FAILURES = "failures_600"
#: Shipped STL requirements of the flight cases (``scenarios/requirements/flight.yaml``).
DEFAULT_REQUIREMENTS = "flight"
#: The requirement the worst-case search falsifies by default: the elevon kept off its stop.
#: The tracking band and the q limit are violated by 54 % and 43 % of the 600-ft/s augmented
#: design's Monte Carlo draws (random sampling finds those in two runs); no draw of 300 puts the
#: elevon on its stop, and that is where a search earns its runs (docs/sweeps.md).
DEFAULT_SEARCH_REQUIREMENT = "elevon_off_stop"
#: Seed of the worst-case search's optimizer.
SEARCH_SEED = 0


@dataclass(frozen=True)
class Budgets:
    """How much flying an evaluation may do.

    Attributes
    ----------
    monte_carlo_draws : int
        Draws of the ranges per variant (0: no Monte Carlo).
    search_runs : int
        Runs of the worst-case search per variant (0: no search).
    delay_tolerance_s : float
        Resolution of the delay-margin bisection, s.
    delay_native_dt : bool
        Bisect the delay in the scenario's own steps (coarser than the tolerance: quicker).
    gain_tolerance_db : float
        Resolution of the gain-margin bisection, dB.
    """

    monte_carlo_draws: int
    search_runs: int
    delay_tolerance_s: float
    delay_native_dt: bool
    gain_tolerance_db: float


#: A first look: a few minutes for two flight variants on two cores.
QUICK = Budgets(monte_carlo_draws=20, search_runs=20, delay_tolerance_s=2.5e-3, delay_native_dt=True,
                gain_tolerance_db=1.0)
#: The full evaluation: the Monte Carlo file's own draw count, margins to 1 ms and 0.25 dB.
FULL = Budgets(monte_carlo_draws=-1, search_runs=100, delay_tolerance_s=1e-3, delay_native_dt=False,
               gain_tolerance_db=0.25)


@dataclass(frozen=True)
class Variant:
    """One column of the scorecard: a scenario file and the overrides that make the variant."""

    name: str
    scenario: str
    law: str
    overrides: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Job:
    """One measure of one variant; ``params`` are what it depends on beyond the variant."""

    variant: Variant
    kind: str
    params: dict = field(default_factory=dict)

    @property
    def name(self) -> str:
        case = self.params.get("case")
        return f"{self.kind}:{case}" if case else self.kind

    def fingerprint(self) -> str:
        """A digest of every input of the job: the scenario as read (its ``extends`` parents
        merged in), and the text of the requirements and ranges files it names."""
        from bench.config.scenario import read_mapping
        files = {}
        if self.params.get("requirements"):
            from bench.analysis.requirements import resolve_requirements_path
            files["requirements"] = resolve_requirements_path(
                self.params["requirements"], Path(self.variant.scenario)).read_text(encoding="utf-8")
        if self.params.get("ranges"):
            from bench.studies.sweep.cases import resolve_sweep_path
            files["ranges"] = resolve_sweep_path(self.params["ranges"]).read_text(encoding="utf-8")
        blob = json.dumps({"variant": asdict(self.variant), "kind": self.kind, "params": self.params,
                           "scenario": read_mapping(Path(self.variant.scenario)), "files": files},
                          sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]


# ------------------------------------------------------------------------- variants
def variants_of(scenarios: Sequence[str | Path],
                overrides: Mapping[str, Any] | Sequence[str] = ()) -> list[Variant]:
    """The baseline of the first scenario and each scenario's own adaptive law, each with
    ``overrides`` (a mapping or ``--set`` strings) applied.

    Raises
    ------
    bench.errors.ScenarioError
        For a scenario that does not validate, one given twice, or scenarios that differ in
        anything but their adaptive law (naming the two files and the first section that differs).
    """
    from bench.studies.delay_margin import override_mapping, variant_overrides
    from bench.errors import ScenarioError
    from bench.config.scenario import load_scenario, resolve_path
    if not scenarios:
        raise ScenarioError("bench evaluate: name at least one scenario")
    out: list[Variant] = []
    reference = None
    given: dict[Path, str] = {}
    for name in scenarios:
        path = resolve_path(name)
        first = given.get(path.resolve())
        if first is not None:
            also = "" if first == str(name) else f", first as {first!r}"
            raise ScenarioError(f"bench evaluate: scenario {name!r} is given twice ({path}{also}): "
                                f"each scenario is one column of the scorecard")
        given[path.resolve()] = str(name)
        common = override_mapping(path, overrides)
        scenario, _ = load_scenario(path, common)
        base, _ = load_scenario(path, {**common, **variant_overrides("baseline", scenario)})
        shared = _shared_sections(base)
        if reference is None:
            reference = (path, shared)
            out.append(Variant("baseline", str(path), "none",
                               {**common, **variant_overrides("baseline", scenario)}))
        elif shared != reference[1]:
            key = next(k for k in shared if shared[k] != reference[1].get(k))
            raise ScenarioError(f"bench evaluate: {path} and {reference[0]} differ in '{key}'; a "
                                f"scorecard compares adaptive laws on one aircraft, controller and "
                                f"command")
        law = scenario.adaptive.section if scenario.adaptive is not None else None
        if law is None:
            continue                       # a baseline scenario adds only the baseline
        label = law if all(v.name != law for v in out) else path.stem
        out.append(Variant(label, str(path), law, common))
    return out


#: Scenario keys that do not change what is flown (text, figures of the paper to draw).
PRESENTATION_KEYS = ("description", "paper_figures")


def _shared_sections(scenario) -> dict:
    """What every variant of a scorecard must share: everything flown but the adaptive laws."""
    from bench.config.scenario import ADAPTIVE_SECTIONS
    dump = scenario.model_dump(mode="json")
    return {k: v for k, v in dump.items() if k not in ADAPTIVE_SECTIONS and k not in PRESENTATION_KEYS}


# ------------------------------------------------------------------------------ jobs
def margin_jobs(variants: Sequence[Variant], budgets: Budgets,
                requirements: str | None = None) -> list[Job]:
    """Nominal flight (with the requirements' robustness), delay margin and gain margins of
    each variant."""
    jobs = []
    for v in variants:
        jobs.append(Job(v, "nominal", {"requirements": requirements}))
        jobs.append(Job(v, "delay_margin", {"tolerance_s": budgets.delay_tolerance_s,
                                            "native_dt": budgets.delay_native_dt}))
        for direction in ("up", "down"):
            jobs.append(Job(v, f"gain_{direction}", {"tolerance_db": budgets.gain_tolerance_db}))
    return jobs


def case_overrides(v: Variant, case: Mapping[str, Any]) -> dict:
    """A failure case's overrides for variant ``v``: the case's failures after the scenario's
    own, so that a case adds to what the scenario flies (its own sensor bias or CG shift
    stays), as the margins are measured beyond its own delay and gain."""
    from bench.config.scenario import load_scenario
    scenario, _ = load_scenario(v.scenario, v.overrides)
    own = [f.model_dump() for f in scenario.failures]
    return {**case, "failures": own + list(case["failures"])}


def measurement_size(scenario) -> int:
    """The entries of the measurement ``x`` the controller of ``scenario`` sees (what a sensor
    failure's ``entry`` indexes), from its plant section alone: an aircraft's mapped states
    (no JSBSim model is loaded), or a polynomial plant's measured states (its arrays built)."""
    cfg = scenario.plant
    if cfg.type == "flying_wing":
        from bench.sim.plants.flying_wing import flying_wing_mapping
        cfg = flying_wing_mapping(cfg)
    if cfg.type == "jsbsim":
        return len(cfg.states)
    from bench.flight.build import build_plant
    return build_plant(cfg, scenario.dt_s).n_states


def sensor_entry_problem(case: Sequence[Mapping], n: int) -> tuple[int, str] | None:
    """The first sensor failure of ``case`` (its failures as plain data) whose ``entry`` is not
    one of the ``n`` entries of the measurement: ``(its index in the case, why)``, or None."""
    from bench.config.failures import SENSOR_TYPES
    for j, failure in enumerate(case):
        if failure["type"] in SENSOR_TYPES and failure["entry"] >= n:
            return j, f"{failure['entry']}, but the measurement x has {n} entries (0 .. {n - 1})"
    return None


def check_failure_cases(variants: Sequence[Variant], cases: Sequence[tuple[str, dict]],
                        failures: str | Path) -> None:
    """Each failure case validated on each variant, before anything flies: a case the aircraft
    cannot take (a stuck surface on a polynomial plant, a sensor entry beyond the measurement)
    is refused naming the failure set and the case, not met halfway through the evaluation.

    Raises
    ------
    bench.errors.ScenarioError
    """
    from bench.config.scenario import load_scenario
    from bench.errors import ScenarioError
    for v in variants:
        for name, overrides in cases:
            try:
                scenario, _ = load_scenario(v.scenario, {**v.overrides, **case_overrides(v, overrides)})
            except ScenarioError as exc:
                raise ScenarioError(f"--failures {failures}: case {name!r} on variant {v.name!r}: "
                                    f"{exc}") from None
            problem = sensor_entry_problem(overrides["failures"], measurement_size(scenario))
            if problem is not None:
                j, why = problem
                raise ScenarioError(f"--failures {failures}: key 'cases.{name}[{j}].entry' "
                                    f"({overrides['failures'][j]['type']}): {why} on variant {v.name!r} "
                                    f"(plant {scenario.plant.type!r})")


def check_requirements_fit(variants: Sequence[Variant], cases: Sequence[tuple[str, dict]],
                           requirements: Sequence) -> None:
    """Each requirement read within each flight of the evaluation (every variant's nominal
    flight and failure cases), before anything flies: one reading past a run's end, or with a
    time bound longer than the run (:func:`bench.analysis.requirements.check_duration`), is
    refused naming the requirements file, the requirement and ``duration_s``.

    Raises
    ------
    bench.errors.ScenarioError
    """
    from bench.analysis.requirements import check_duration, failure_start_s
    from bench.config.scenario import load_scenario
    from bench.errors import ScenarioError
    for v in variants:
        for name, overrides in [(None, {})] + [(n, case_overrides(v, o)) for n, o in cases]:
            scenario, resolved = load_scenario(v.scenario, {**v.overrides, **overrides})
            try:
                check_duration(requirements, scenario.duration_s, failure_start_s(resolved))
            except ScenarioError as exc:
                flight = "nominal flight" if name is None else f"failure case {name!r}"
                raise ScenarioError(f"{exc} [variant {v.name!r}, {flight}]") from None


def failure_jobs(variants: Sequence[Variant], cases: Sequence[tuple[str, dict]],
                 requirements: str | None = None) -> list[Job]:
    """One flight per variant and failure case (on top of the variant's own failures); its
    recovery is judged from the case's first failure on."""
    return [Job(v, "failure", {"case": name, "overrides": case_overrides(v, overrides),
                               "start_s": min(f["start_s"] for f in overrides["failures"]),
                               "requirements": requirements})
            for v in variants for name, overrides in cases]


def search_jobs(variants: Sequence[Variant], ranges: str | Path, requirement: str,
                requirements: str, budget: int, out: Path) -> list[Job]:
    """One worst-case search per variant over the Monte Carlo ranges."""
    return [Job(v, "worst_case", {"ranges": str(ranges), "requirement": requirement,
                                  "requirements": requirements, "budget": budget, "seed": SEARCH_SEED,
                                  "case_file": str(out / "worst_case" / f"{v.name}.yaml")})
            for v in variants]


def run_job(job: Job) -> dict:
    """Fly one job; plain data (``kind``, the measure's fields, ``runs``, ``wall_time_s``)."""
    t0 = time.perf_counter()
    v = job.variant
    if job.kind == "nominal":
        result = _nominal(v, job.params.get("requirements"))
    elif job.kind == "delay_margin":
        result = _delay_margin(v, **job.params)
    elif job.kind in ("gain_up", "gain_down"):
        result = _gain_margin(v, job.kind.split("_")[1], **job.params)
    elif job.kind == "failure":
        result = _failure(v, job.params["case"], job.params["overrides"], job.params["start_s"],
                          job.params.get("requirements"))
    elif job.kind == "worst_case":
        result = _worst_case(v, **job.params)
    else:
        raise ValueError(f"unknown job kind {job.kind!r}")
    result["wall_time_s"] = time.perf_counter() - t0
    return result


def _tracking(summary: Mapping) -> dict:
    """Tracking and control activity of a summary, per output where there are several."""
    m = summary["metrics"]
    keys = ("peak_tracking_error_pct", "peak_tracking_error", "rms_tracking_error", "peak_u_rate_per_s",
            "chatter_u_per_s", "peak_elevon_rate_deg_s", "time_on_rate_limit_s")
    out = {k: m[k] for k in keys if k in m}
    per_output = sorted(k for k in m if k.startswith(("peak_tracking_error_pct_", "rms_tracking_error_")))
    out.update({k: m[k] for k in per_output})
    return out


def _with_requirements(requirements: str | None) -> dict:
    return {} if requirements is None else {"requirements": requirements}


def _robustness(summary: Mapping) -> dict:
    """``{"requirements": {name: robustness}}`` of a summary that has them, else ``{}``."""
    found = summary.get("requirements")
    return {"requirements": dict(found["robustness"])} if isinstance(found, Mapping) else {}


def _nominal(v: Variant, requirements: str | None = None) -> dict:
    """The variant as written; its final-window peak error is the reference every failure
    case's recovery is judged against (:mod:`bench.studies.failure_outcome`)."""
    from bench.studies.failure_outcome import outcome_of
    o, s = outcome_of(v.scenario, {**v.overrides, **_with_requirements(requirements)})
    return {"kind": "nominal", "runs": 1, "departed": o.departed,
            "departure_time_s": o.departure_time_s, "final_window_peak_error": o.final_window_peak_error,
            **_tracking(s), **_robustness(s)}


def _delay_margin(v: Variant, tolerance_s: float, native_dt: bool) -> dict:
    from bench.studies.delay_margin import delay_margins
    r = delay_margins(v.scenario, v.overrides, tolerance_s=tolerance_s, native_dt=native_dt,
                      variants=("baseline" if v.law == "none" else "augmented",), warn=None)
    (m,) = r["variants"].values()
    return {"kind": "delay_margin", "runs": len(m["trials"]), "status": m["status"],
            "margin_s": m["margin_s"], "first_failing_s": m["first_failing_s"], "dt_s": r["dt_s"],
            "linear": r["linear"] if v.law == "none" else None}


def _gain_margin(v: Variant, direction: str, tolerance_db: float) -> dict:
    from bench.studies.gain_margin import failing_how, gain_margins
    r = gain_margins(v.scenario, v.overrides, tolerance_db=tolerance_db, directions=(direction,),
                     variants=("baseline" if v.law == "none" else "augmented",), warn=None)
    (dirs,) = r["variants"].values()
    m = dirs[direction]
    return {"kind": f"gain_{direction}", "runs": len(m["trials"]), "status": m["status"],
            "margin_db": m["margin_db"], "first_failing_db": m["first_failing_db"],
            "fails_by": failing_how(m), "linear": r["linear"] if v.law == "none" else None}


def _failure(v: Variant, case: str, overrides: Mapping[str, Any], start_s: float,
             requirements: str | None = None) -> dict:
    """The failure case flown: departs, peak error after the case's first failure
    (``start_s``), and what its recovery is judged by (:func:`judge_recovery` against the
    nominal job's flight, once both are done)."""
    from bench.studies.failure_outcome import outcome_of
    o, s = outcome_of(v.scenario, {**v.overrides, **_with_requirements(requirements), **overrides},
                      start_s=start_s)
    return {"kind": "failure", "case": case, "runs": 1, "departed": o.departed,
            "departure_time_s": o.departure_time_s, "departure_reason": o.departure_reason,
            "peak_error_after_failure": o.peak_error, "final_window_peak_error": o.final_window_peak_error,
            "recovery_tolerance": o.recovery_tolerance, **_tracking(s), **_robustness(s)}


def judge_recovery(failure: Mapping, nominal: Mapping) -> dict:
    """``failure`` with ``recovered`` (:func:`bench.studies.failure_outcome.recovers`) and the reference
    it was judged against: the same variant's nominal flight."""
    from bench.studies.failure_outcome import RECOVERY_FRACTION, recovers
    reference = nominal["final_window_peak_error"]
    return {**failure, "reference_final_window_peak_error": reference, "recovery_fraction": RECOVERY_FRACTION,
            "recovered": recovers(failure["departed"], failure["final_window_peak_error"], reference,
                                  failure["recovery_tolerance"])}


def _worst_case(v: Variant, ranges: str, requirement: str, requirements: str, budget: int, seed: int,
                case_file: str) -> dict:
    """The worst-case search over the ranges; the case it found written to ``case_file``."""
    from bench.studies.worst_case import search_worst_case, write_case_scenario
    r = search_worst_case(monte_carlo_sweep(v, ranges, -1), v.name, requirement, budget, seed,
                          requirements_file=requirements)
    Path(case_file).parent.mkdir(parents=True, exist_ok=True)
    write_case_scenario(r, case_file)
    return {"kind": "worst_case", "runs": r.runs_used, "requirement": requirement,
            "robustness": r.robustness, "violated": r.violated, "budget": budget, "seed": seed,
            "case": r.params, "case_file": case_file}


# ------------------------------------------------------------------------ executors
def execute(jobs: Sequence[Job], workers: int = 1, dask: Any = None) -> Iterator[tuple[Job, dict]]:
    """Each job with its result, in the order they finish: in this process, on local worker
    processes (:mod:`bench.parallel.workers`) or on a ``dask.distributed`` client."""
    if dask is not None:
        from dask.distributed import as_completed
        from distributed import KilledWorker
        from bench.studies.sweep.executors import warn_about_allocator
        warn_about_allocator(dask)
        futures = {dask.submit(run_job, job, pure=False): job for job in jobs}
        for future in as_completed(futures):
            try:
                result = future.result()
            except KilledWorker as exc:     # its workers died more often than the scheduler allows
                raise WorkerLostError(f"{WORKER_DIED} (dask: {exc})") from None
            yield futures[future], result
        return
    if workers <= 1 or len(jobs) <= 1:
        for job in jobs:
            yield job, run_job(job)
        return
    from concurrent.futures import as_completed as done
    from bench.parallel.workers import worker_pool
    with worker_pool(min(workers, len(jobs)), imports=("bench.report.evaluate", "bench.flight.experiment")) as pool:
        futures = {pool.submit(run_job, job): job for job in jobs}
        for future in done(futures):
            yield futures[future], future.result()


# ------------------------------------------------------------------------ resumable parts
def part_path(out: Path, job: Job) -> Path:
    return out / "parts" / job.variant.name / (job.name.replace(":", "__").replace("/", "_") + ".json")


def read_part(out: Path, job: Job) -> dict | None:
    """A finished job's result written by an earlier run with the same inputs, or None (the
    job is flown again): also for a part that is not such a record (a damaged file, one edited
    by hand: JSON that is not an object, or whose ``result`` is not a result of the job's kind
    with its ``runs`` and ``wall_time_s``)."""
    path = part_path(out, job)
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(record, dict) or record.get("fingerprint") != job.fingerprint():
        return None
    result = record.get("result")
    if (not isinstance(result, dict) or result.get("kind") != job.kind
            or any(k not in result for k in ("runs", "wall_time_s"))):
        return None
    return result


def write_part(out: Path, job: Job, result: Mapping) -> None:
    from bench.io.atomic_files import atomic_write_text
    path = part_path(out, job)
    path.parent.mkdir(parents=True, exist_ok=True)
    record = {"fingerprint": job.fingerprint(), "job": job.name, "variant": job.variant.name,
              "result": result}
    atomic_write_text(path, json.dumps(record, indent=1, default=_json_default) + "\n")


def _json_default(value):
    try:
        return float(value)
    except (TypeError, ValueError):
        return str(value)


# ------------------------------------------------------------------------ Monte Carlo
def monte_carlo_sweep(variant: Variant, ranges: str | Path, draws: int):
    """The Monte Carlo of one variant: the ranges file's draws (``random``) and fixed keys
    (``set``) flown on the variant's scenario, ``draws`` of them (-1: the file's own count).

    Raises
    ------
    bench.errors.SweepError
        For a ranges file that does not validate or has no ``random`` section.
    """
    from bench.errors import SweepError
    from bench.studies.sweep.cases import LoadedSweep, load_sweep, varied_over
    from bench.studies.sweep.schema import MAX_CASES
    loaded = load_sweep(ranges)
    mc = loaded.sweep
    if mc.random is None:
        raise SweepError(f"{loaded.path}: --ranges needs a sweep file with a 'random' section "
                         f"(its ranges are what the Monte Carlo and the search draw from)")
    for key, value in variant.overrides.items():    # a draw would replace it, without a word
        varied = varied_over(key, mc.varied_keys)
        if varied is not None:
            raise SweepError(f"{loaded.path}: key 'random.ranges.{varied}': drawn in every case, so it "
                             f"would replace {key} = {value!r}, which the evaluation sets (by --set or "
                             f"for its variant {variant.name}); leave it out of one of them")
    random = mc.random if draws < 0 else mc.random.model_copy(update={"samples": int(draws)})
    sweep = mc.model_copy(update={"base": variant.scenario, "random": random, "map": None,
                                  "fixed": {**mc.fixed, **variant.overrides}})
    if random.samples > MAX_CASES:      # (model_copy does not validate: SweepFile's own limit)
        raise SweepError(f"--draws {draws}: the Monte Carlo over {loaded.path} would fly {random.samples} "
                         f"draws per variant; at most {MAX_CASES} (bench.studies.sweep.MAX_CASES)")
    return LoadedSweep(loaded.path, sweep, {variant.name: Path(variant.scenario)})


def run_monte_carlo(variant: Variant, ranges: str | Path, draws: int, out: Path, workers: int,
                    dask: Any, progress: bool) -> dict:
    """Fly (or resume) one variant's Monte Carlo; its departure probability and percentiles."""
    from bench.studies.sweep.monte_carlo import summarise
    from bench.studies.sweep.run import run_sweep
    t0 = time.perf_counter()
    sweep = monte_carlo_sweep(variant, ranges, draws)
    result = run_sweep(sweep, out / "monte_carlo" / variant.name, workers=workers, dask=dask,
                       progress=progress)
    if result.interrupted:
        raise KeyboardInterrupt
    row = summarise(result.table).iloc[0].to_dict()
    return {"kind": "monte_carlo", "ranges": str(sweep.path), "runs": len(result.ran),
            "wall_time_s": time.perf_counter() - t0,
            **{k: (float(v) if isinstance(v, (int, float)) else v) for k, v in row.items()}}


# ------------------------------------------------------------------------------ driver
def flight_defaults(variants: Sequence[Variant]) -> dict:
    """What a flying-wing evaluation uses unless told otherwise: the shipped Monte Carlo ranges
    (their keys are the wing's aerodynamic scale factors and actuator), failure set,
    requirements and search requirement; ``{}`` for any other plant (none ships for it)."""
    from bench.config.scenario import load_scenario
    scenario, _ = load_scenario(variants[0].scenario, variants[0].overrides)
    if scenario.plant.type != "flying_wing":
        return {}
    return {"ranges": DEFAULT_RANGES, "failures": DEFAULT_FAILURES,
            "requirements": DEFAULT_REQUIREMENTS, "requirement": DEFAULT_SEARCH_REQUIREMENT}


def evaluate(scenarios: Sequence[str | Path], out_dir: str | Path, budgets: Budgets = FULL,
             overrides: Mapping[str, Any] | Sequence[str] = (),
             workers: int = 1, dask: Any = None, ranges: str | Path | None = None,
             failures: str | Path | None = None, requirements: str | None = None,
             requirement: str | None = None, progress: bool = True,
             say: Callable[[str], None] = lambda line: None, warn: Warn = warn_on_stderr) -> dict:
    """Evaluate the baseline and adaptive variants of ``scenarios``; write the scorecard.

    Parameters
    ----------
    scenarios : scenario files or shipped names (see :func:`variants_of`)
    out_dir : where ``parts/``, ``monte_carlo/``, ``worst_case/`` and the scorecard go
    budgets : :data:`QUICK`, :data:`FULL` or your own
    overrides : keys set in every variant (a mapping or ``--set`` strings)
    workers, dask : local worker processes, or a ``dask.distributed`` client
    ranges : a sweep file with a ``random`` section (default: :func:`flight_defaults`)
    failures : a failure-set file (default: :func:`flight_defaults`)
    requirements : an STL requirements file whose robustness each flight reports
        (default :data:`DEFAULT_REQUIREMENTS` for the flying wing)
    requirement : the requirement the worst-case search falsifies
        (default :data:`DEFAULT_SEARCH_REQUIREMENT` with the default requirements)
    say : called with one line per finished job (progress)
    warn : told, once before anything flies, of each command that never moves in the run
        (:func:`bench.studies.notices.warn_idle_commands`: its margins cannot be judged)

    Returns
    -------
    dict
        The scorecard (as written to ``scorecard.json``).
    """
    from bench.studies.delay_margin import override_mapping
    from bench.errors import ScenarioError
    from bench.io.atomic_files import remove_stale_temporaries
    from bench.io.outdir import DirLock, check_out_dir
    from bench.config.scenario import load_scenario, resolve_path
    t0 = time.perf_counter()
    variants = variants_of(scenarios, overrides)
    defaults = flight_defaults(variants)
    warn_idle_commands(load_scenario(variants[0].scenario, variants[0].overrides)[0], warn)
    ranges = ranges if ranges is not None else defaults.get("ranges")
    failures = failures if failures is not None else defaults.get("failures")
    if requirements is None and defaults:
        requirements = defaults["requirements"]
        requirement = requirement or defaults["requirement"]
    if requirement is not None and requirements is None:
        raise ScenarioError(f"--requirement {requirement}: name the requirements file too "
                            f"(--requirements FILE)")
    if requirements is not None:                    # refused before anything flies
        from bench.analysis.requirements import find_requirement, load_requirements
        loaded = load_requirements(requirements)
        if requirement is not None:
            find_requirement(loaded, requirement)
    cases = []
    if failures is not None:
        from bench.config.failure_sets import load_failure_set
        try:
            cases = load_failure_set(failures)
        except ScenarioError as exc:
            raise ScenarioError(f"--failures {failures}: {exc}") from None
        check_failure_cases(variants, cases, failures)
    if requirements is not None:
        check_requirements_fit(variants, cases, loaded)
    if ranges is not None and budgets.monte_carlo_draws:
        for v in variants:                 # a bad ranges file stops here, before anything flies
            monte_carlo_sweep(v, ranges, budgets.monte_carlo_draws)
    out = check_out_dir(out_dir, replace=False, kind="evaluation")
    card: dict[str, Any] = {"scenarios": [str(s) for s in scenarios], "budgets": asdict(budgets),
                            "overrides": override_mapping(resolve_path(scenarios[0]), overrides),
                            "ranges": None if ranges is None else str(ranges),
                            "failures": None if failures is None else str(failures),
                            "requirements": requirements, "search_requirement": requirement,
                            "tracking_bound_pct": TRACKING_BOUND_PCT,
                            "variants": {v.name: {"scenario": v.scenario, "law": v.law,
                                                  "overrides": v.overrides} for v in variants}}
    with DirLock(out):
        out.mkdir(parents=True, exist_ok=True)
        # what an evaluation killed mid-write left (its Monte Carlo sweeps clean their own)
        remove_stale_temporaries([out, out / "worst_case", *(out / "parts").glob("*")])
        jobs = margin_jobs(variants, budgets, requirements) + failure_jobs(variants, cases, requirements)
        if ranges is not None and requirement is not None and budgets.search_runs:
            jobs += search_jobs(variants, ranges, requirement, requirements, budgets.search_runs, out)
        results: dict[tuple[str, str], dict] = {}
        todo = []
        for job in jobs:
            done = read_part(out, job)
            if done is not None:
                results[(job.variant.name, job.name)] = done
            else:
                todo.append(job)
        if results:
            say(f"evaluate: {len(results)} of {len(jobs)} jobs already done in {out}, resuming")
        # closing: an interrupt unwinds the generator at once, so its worker pool shuts down
        # (and frees its semaphores) before the command exits, not at garbage collection
        try:
            with contextlib.closing(execute(todo, workers, dask)) as finished:
                for k, (job, result) in enumerate(finished, start=1):
                    write_part(out, job, result)
                    results[(job.variant.name, job.name)] = result
                    say(f"evaluate: [{k + len(jobs) - len(todo)}/{len(jobs)}] {job.variant.name} {job.name}: "
                        f"{one_line(result)} ({result['runs']} runs, {result['wall_time_s']:.1f} s)")
        except WorkerLostError as exc:
            raise WorkerLostError(f"{exc}; the {len(results)} of {len(jobs)} jobs finished are kept in "
                                  f"{out / 'parts'}: run the same command again to go on from them, "
                                  f"or with --workers 1 to fly everything in this process") from None
        for job in jobs:                 # in job order (the failure set's), not as they finished
            variant, name = job.variant.name, job.name
            result = results[(variant, name)]
            entry = card["variants"][variant]
            if name.startswith("failure:"):
                result = judge_recovery(result, results[(variant, "nominal")])
                entry.setdefault("failures", {})[name.split(":", 1)[1]] = result
            else:
                entry[name] = result
        if ranges is not None and budgets.monte_carlo_draws:
            for v in variants:
                say(f"evaluate: Monte Carlo of {v.name} over {ranges}")
                mc = run_monte_carlo(v, ranges, budgets.monte_carlo_draws, out, workers, dask, progress)
                card["variants"][v.name]["monte_carlo"] = mc
                say(f"evaluate: {v.name} monte_carlo: {one_line(mc)}")
        card["wall_time_s"] = time.perf_counter() - t0
        from bench.report.scorecard import write_scorecard
        card["files"] = [str(p) for p in write_scorecard(card, out)]
    return card


def one_line(result: Mapping) -> str:
    """A job's result in a few words (progress lines)."""
    kind = result["kind"]
    if kind == "nominal":
        return ("departs at %.1f s" % result["departure_time_s"] if result["departed"]
                else f"peak error {result['peak_tracking_error_pct']:.1f} %")
    if kind == "delay_margin":
        from bench.studies.delay_margin import describe
        return describe(result)
    if kind.startswith("gain_"):
        from bench.studies.gain_margin import describe
        return describe(result)
    if kind == "failure":
        return (f"departs at {result['departure_time_s']:.1f} s" if result["departed"]
                else f"peak error {result['peak_tracking_error_pct']:.1f} %")
    if kind == "worst_case":
        verdict = "violates" if result["violated"] else "no violation found"
        return f"{result['requirement']}: robustness {result['robustness']:.3g} ({verdict})"
    if kind == "monte_carlo":
        return (f"P(departure) {result['p_departure']:.3f} [{result['p_departure_lo']:.3f}, "
                f"{result['p_departure_hi']:.3f}] over {int(result['draws'])} draws")
    return ""
